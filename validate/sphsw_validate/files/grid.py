"""The common longitude-latitude grid and its exact cell areas.

docs/user/file_contract.md: the 1-degree cell-centred grid, lat = -89.5 .. 89.5 (180),
lon = 0.5 .. 359.5 (360). Finer regular grids are accepted by the reader
(the 1-degree one is the one every method is measured on).

The area of the cell between latitudes th_s < th_n and longitudes
la_w < la_e on the sphere of radius a is exactly

    A = a^2 (la_e - la_w) (sin th_n - sin th_s)
      = a^2 (la_e - la_w) 2 cos((th_n + th_s)/2) sin((th_n - th_s)/2),

the second form being used here because it has no cancellation next to
the poles. These areas are recomputed from the bounds, independently of
the cell_area variable that the writer stores, and checked against it.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError

# Coordinates are decimal degrees written by a program; a regular grid's
# centres agree with k*d + d/2 to rounding (~1e-13 deg). 1e-9 deg (0.1 mm
# on the ground) is far above rounding and far below any real grid shift.
COORD_TOL_DEG = 1e-9


def regular_centres(n: int, start: float, stop: float) -> np.ndarray:
    """Centres of n equal cells between start and stop (degrees)."""
    d = (stop - start) / n
    return start + d * (np.arange(n) + 0.5)


def regular_bounds(n: int, start: float, stop: float) -> np.ndarray:
    """The n + 1 edges of n equal cells between start and stop (degrees)."""
    return start + (stop - start) / n * np.arange(n + 1)


def one_degree() -> tuple[np.ndarray, np.ndarray]:
    """(lat, lon) cell centres of the common 1-degree grid, in degrees."""
    return regular_centres(180, -90.0, 90.0), regular_centres(360, 0.0, 360.0)


def check_global_regular(lat: np.ndarray, lon: np.ndarray, where: str) -> None:
    """Raise unless lat/lon are the centres of a regular global cell-centred grid."""
    lat = np.asarray(lat, dtype=float)
    lon = np.asarray(lon, dtype=float)
    if lat.ndim != 1 or lon.ndim != 1 or lat.size < 2 or lon.size < 2:
        raise ValidationError(f"{where}: lat and lon must be 1-d coordinate variables")
    if 2 * lat.size != lon.size:
        raise ValidationError(
            f"{where}: grid is {lat.size} x {lon.size}; a regular cell-centred global "
            f"grid has twice as many longitudes as latitudes")
    want_lat = regular_centres(lat.size, -90.0, 90.0)
    want_lon = regular_centres(lon.size, 0.0, 360.0)
    if np.max(np.abs(lat - want_lat)) > COORD_TOL_DEG:
        raise ValidationError(
            f"{where}: lat is not the cell-centred grid {want_lat[0]} .. {want_lat[-1]} "
            f"(south to north)")
    if np.max(np.abs(lon - want_lon)) > COORD_TOL_DEG:
        raise ValidationError(
            f"{where}: lon is not the cell-centred grid {want_lon[0]} .. {want_lon[-1]}")


def exact_cell_areas(lat_bounds_deg: np.ndarray, lon_bounds_deg: np.ndarray,
                     radius: float) -> np.ndarray:
    """Exact spherical cell areas [m^2], shape (nlat, nlon), from the cell edges."""
    tb = np.radians(np.asarray(lat_bounds_deg, dtype=float))
    lb = np.radians(np.asarray(lon_bounds_deg, dtype=float))
    if np.any(np.diff(tb) <= 0) or np.any(np.diff(lb) <= 0):
        raise ValidationError("cell bounds must increase")
    band = 2.0 * np.cos(0.5 * (tb[1:] + tb[:-1])) * np.sin(0.5 * (tb[1:] - tb[:-1]))
    return radius * radius * np.outer(band, np.diff(lb))


def bounds_from_centres(centres: np.ndarray, start: float, stop: float) -> np.ndarray:
    """Edges of a regular cell-centred axis, rebuilt from its centres' count."""
    return regular_bounds(len(centres), start, stop)


# --- Any model's regular longitude-latitude or Gaussian grid -----------------
#
# Another model's file may have no cell bounds: they are worked out from the
# centres. Latitudes: the regular cell-centred edges when the centres are
# those of n equal cells; the Gaussian edges when they are the Gauss-Legendre
# latitudes of n points (sin of the edges = -1 + the cumulative Gauss weights,
# so that each cell's exact area is its quadrature weight, the area the
# model's own Gaussian quadrature gives the point); otherwise midway
# between centres, the poles closing the end cells. Longitudes: a regular
# global axis, edges midway between centres (periodic).

# Gaussian latitudes in files are printed to 4-6 decimals; the nodes of
# neighbouring counts differ by far more (> 0.01 deg up to n = 2000).
GAUSSIAN_TOL_DEG = 1e-3


def gaussian_latitudes(n: int) -> np.ndarray:
    """The n Gauss-Legendre latitudes [deg], south to north."""
    x, _ = np.polynomial.legendre.leggauss(n)
    return np.degrees(np.arcsin(x))


def gaussian_bounds(n: int) -> np.ndarray:
    """The n + 1 edges [deg] of a Gaussian grid: sin(edge) = -1 + cumulative weights."""
    _, w = np.polynomial.legendre.leggauss(n)
    s = np.concatenate([[-1.0], -1.0 + np.cumsum(w)])
    s[-1] = 1.0
    return np.degrees(np.arcsin(np.clip(s, -1.0, 1.0)))


def latitude_bounds(lat: np.ndarray, where: str) -> tuple[np.ndarray, str]:
    """(edges south to north, kind) of latitude centres given south to north.

    A grid whose first or last row is a pole (lat = -90 or 90: the pole
    points of a regular grid that includes them) gets the half-cells at the
    poles: the edges are midway between rows, and the pole row's cell is the
    polar cap from the pole to the first midpoint, shared by its nlon points
    (each point is the pole; each gets 1/nlon of the cap)."""
    lat = np.asarray(lat, dtype=float)
    n = lat.size
    if n < 2 or np.any(np.diff(lat) <= 0) or lat[0] < -90.0 - COORD_TOL_DEG \
            or lat[-1] > 90.0 + COORD_TOL_DEG:
        raise ValidationError(f"{where}: lat must be strictly monotonic within [-90, 90]")
    south_pole = abs(lat[0] + 90.0) <= COORD_TOL_DEG
    north_pole = abs(lat[-1] - 90.0) <= COORD_TOL_DEG
    mid = 0.5 * (lat[1:] + lat[:-1])
    edges = np.concatenate([[-90.0], mid, [90.0]])
    if south_pole or north_pole:
        if south_pole and north_pole and \
                np.max(np.abs(lat - np.linspace(-90.0, 90.0, n))) <= COORD_TOL_DEG:
            return edges, "regular with pole points"
        return edges, "irregular latitudes with pole points"
    if np.max(np.abs(lat - regular_centres(n, -90.0, 90.0))) <= COORD_TOL_DEG:
        return regular_bounds(n, -90.0, 90.0), "regular"
    if np.max(np.abs(lat - gaussian_latitudes(n))) <= GAUSSIAN_TOL_DEG:
        return gaussian_bounds(n), "Gaussian"
    return edges, "irregular latitudes"


def unit_vectors(lat_deg: np.ndarray, lon_deg: np.ndarray) -> np.ndarray:
    """Points on the unit sphere, shape (..., 3)."""
    th, la = np.radians(lat_deg), np.radians(lon_deg)
    return np.stack([np.cos(th) * np.cos(la), np.cos(th) * np.sin(la), np.sin(th)], axis=-1)


def polygon_areas(lat_vertices: np.ndarray, lon_vertices: np.ndarray, radius: float) -> np.ndarray:
    """Areas [m^2] of spherical polygons (cells of a cell list, CF vertex bounds
    (ncells, nv), great-circle edges), as the sum of the fan of triangles from
    the first vertex; each triangle's spherical excess E by Van Oosterom and
    Strackee (1983): tan(E/2) = a.(b x c) / (1 + a.b + b.c + c.a). Repeated
    vertices (a cell of fewer corners padded with its last) add nothing."""
    p = unit_vectors(lat_vertices, lon_vertices)
    a = p[:, :1, :]
    b, c = p[:, 1:-1, :], p[:, 2:, :]
    triple = np.einsum("nkj,nkj->nk", np.broadcast_to(a, b.shape), np.cross(b, c))
    den = 1.0 + np.einsum("nkj,nkj->nk", np.broadcast_to(a, b.shape), b) \
        + np.einsum("nkj,nkj->nk", b, c) + np.einsum("nkj,nkj->nk", c, np.broadcast_to(a, c.shape))
    excess = 2.0 * np.arctan2(triple, den)
    return radius * radius * np.abs(excess.sum(axis=1))


def longitude_bounds(lon: np.ndarray, where: str) -> np.ndarray:
    """Edges of a regular global longitude axis (centres increasing)."""
    lon = np.asarray(lon, dtype=float)
    n = lon.size
    d = 360.0 / n if n else 0.0
    if n < 2 or np.max(np.abs(np.diff(lon) - d)) > 1e-6 * d:
        raise ValidationError(f"{where}: lon is not a regular global axis "
                              f"({n} longitudes, spacing 360/{n} expected)")
    return np.concatenate([lon - 0.5 * d, [lon[-1] + 0.5 * d]])
