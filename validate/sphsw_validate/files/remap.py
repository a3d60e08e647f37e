"""First-order conservative remapping between longitude-latitude grids.

The value on a target cell T is the area-weighted mean of the source
values over the source cells S it overlaps (Jones 1999, Mon. Wea. Rev.
127, eq. 3, first order; what `cdo remapcon` computes):

    F_T = sum_S F_S |S n T| / sum_S |S n T|.

On grids whose cells are bounded by meridians and parallels the overlap is
exact and separable: on the sphere of radius a,

    |S n T| = a^2 L(S, T) Z(S, T),
    L = length of the overlap of the two longitude intervals [rad] (periodic),
    Z = length of the overlap of the two intervals of sin(latitude),

so the remap is two small matrices, W_lat (Z) and W_lon (L), and
F_T = (W_lat F W_lon^T) / (row sums of W_lat x row sums of W_lon). It
conserves the global integral exactly (up to rounding) when both grids
cover the sphere, maps a constant to itself, and is the identity between
identical grids. Its error for a smooth field is first order in the source
spacing (the field is taken as constant on each source cell).
"""

from __future__ import annotations

import numpy as np


def latitude_weights(src_edges_deg: np.ndarray, dst_edges_deg: np.ndarray) -> np.ndarray:
    """Z[t, s]: overlap of the sin(latitude) intervals of target band t and source band s."""
    s = np.sin(np.radians(np.asarray(src_edges_deg, float)))
    d = np.sin(np.radians(np.asarray(dst_edges_deg, float)))
    lo = np.maximum(d[:-1, None], s[None, :-1])
    hi = np.minimum(d[1:, None], s[None, 1:])
    return np.maximum(hi - lo, 0.0)


def longitude_weights(src_edges_deg: np.ndarray, dst_edges_deg: np.ndarray) -> np.ndarray:
    """L[t, s]: overlap [rad] of the longitude intervals, modulo 360 degrees."""
    s = np.asarray(src_edges_deg, float)
    d = np.asarray(dst_edges_deg, float)
    w = np.zeros((d.size - 1, s.size - 1))
    for shift in (-720.0, -360.0, 0.0, 360.0, 720.0):
        lo = np.maximum(d[:-1, None], s[None, :-1] + shift)
        hi = np.minimum(d[1:, None], s[None, 1:] + shift)
        w += np.maximum(hi - lo, 0.0)
    return np.radians(w)


class Remap:
    """The remap from one grid (cell edges in degrees) to another."""

    def __init__(self, src_lat_edges, src_lon_edges, dst_lat_edges, dst_lon_edges):
        self.wlat = latitude_weights(src_lat_edges, dst_lat_edges)
        self.wlon = longitude_weights(src_lon_edges, dst_lon_edges)
        self.norm = np.outer(self.wlat.sum(axis=1), self.wlon.sum(axis=1))
        if np.any(self.norm <= 0):
            raise ValueError("the source grid does not cover every target cell")

    def __call__(self, values: np.ndarray) -> np.ndarray:
        """values (..., nlat_src, nlon_src) -> (..., nlat_dst, nlon_dst). A NaN is not
        skipped: it spreads (through the zero weights too) and the run fails as it would
        on its own grid."""
        v = np.asarray(values, float)
        out = np.einsum("ij,...jk,lk->...il", self.wlat, v, self.wlon, optimize=True)
        return out / self.norm
