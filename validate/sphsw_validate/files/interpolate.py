"""Bicubic (4 x 4 point Lagrange) interpolation from a lon-lat grid to any
points: the scorer's measure of its own remap's error (metrics/score.py).
When a model's file can only be remapped to its reference's grid, the error
the remap adds is measured by remapping the reference itself: the reference
interpolated to the model's points, remapped back, against the reference.
Cubic interpolation errs by O(dx^4) of the reference's spacing (1 degree:
~1e-7 relative for a smooth field), the first-order remap by O(dx) of the
model's (a 2-degree grid: ~1e-3), so the measured figure is the remap's to a
part in 1e4 or better.

Longitudes are periodic (a regular axis); the stencil in latitude is the
four nearest rows, moved inwards at the poles (one-sided there), with the
Lagrange weights of the actual latitudes.
"""

from __future__ import annotations

import numpy as np


def _lagrange(nodes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Weights (npts, 4) of the cubic through 4 nodes (npts, 4) at x (npts,)."""
    w = np.ones(nodes.shape)
    for j in range(4):
        for k in range(4):
            if k != j:
                w[:, j] *= (x - nodes[:, k]) / (nodes[:, j] - nodes[:, k])
    return w


def cubic(values: np.ndarray, lat_c: np.ndarray, lon_c: np.ndarray, lat: np.ndarray,
          lon: np.ndarray) -> np.ndarray:
    """values (..., nlat, nlon) on centres lat_c (increasing), lon_c (regular,
    increasing) -> (..., npts) at the points lat, lon [deg]."""
    lat = np.asarray(lat, dtype=float).ravel()
    lon = np.asarray(lon, dtype=float).ravel()
    nlat, nlon = lat_c.size, lon_c.size
    d = 360.0 / nlon
    s = np.mod(lon - lon_c[0], 360.0) / d
    i0 = np.floor(s).astype(int)
    t = s - i0
    cols = np.mod(i0[:, None] + np.arange(-1, 3)[None, :], nlon)
    lon_nodes = np.arange(-1, 3)[None, :].astype(float)
    wl = _lagrange(np.broadcast_to(lon_nodes, (lon.size, 4)), t)
    j = np.searchsorted(lat_c, lat) - 2
    j = np.clip(j, 0, nlat - 4)
    rows = j[:, None] + np.arange(4)[None, :]
    wt = _lagrange(lat_c[rows], lat)
    out = np.zeros(values.shape[:-2] + (lat.size,))
    for a in range(4):
        for b in range(4):
            out += values[..., rows[:, a], cols[:, b]] * (wt[:, a] * wl[:, b])
    return out
