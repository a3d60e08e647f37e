"""Synthesis of a spectral reference at any points, from the coefficients it
stores (group `coefficients` of a `sphsw-spectral run --coefficients` file,
docs/user/file_contract.md).

The coefficients are libsharp's: orthonormal spherical harmonics with the
Condon-Shortley phase, a real field being

    f(lat, lon) = sum_l a_l0 Y_l0 + 2 Re sum_{m > 0} sum_l a_lm Y_lm,
    Y_lm = P_lm(sin lat) e^{i m lon},  integral of |Y_lm|^2 over the unit sphere = 1.

The normalised associated Legendre functions are evaluated by the standard
three-term recurrence in l at fixed m, in Holmes and Featherstone's (2002, J.
Geodesy 76, 279) modified form: the recurrence runs on P_lm / cos(lat)^m,
which neither underflows near the poles nor overflows, and the factor
cos(lat)^m is applied by Horner's scheme in m while summing over m. They
show this stable to degree 2700 at every latitude; the l-recurrence is

    P~_mm     = -sqrt((2m+1)/(2m)) P~_{m-1,m-1},   P~_00 = 1/sqrt(4 pi)
    P~_{m+1,m} = sqrt(2m+3) x P~_mm
    P~_lm     = a_lm (x P~_{l-1,m} - P~_{l-2,m} / a_{l-1,m}),
    a_lm = sqrt((4 l^2 - 1)/(l^2 - m^2)),  x = sin(lat).

The wind is stored as its three Cartesian components (band-limited at T+1
for a T-truncated vorticity and divergence), each a scalar field; east and
north come from them with the local unit vectors of each point's latitude
and longitude (a pole point gets those of its meridian).

Legendre functions depend on the latitude alone, so they are computed once
per distinct latitude (a lat-lon grid's rows) and gathered to the points.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError

GROUP = "coefficients"
SCALARS = ("surface_height", "vorticity")
WIND = ("wind_x", "wind_y", "wind_z")


def _complex(values: np.ndarray) -> np.ndarray:
    """(..., n, 2) real and imaginary parts -> (..., n) complex."""
    return values[..., 0] + 1j * values[..., 1]


def synthesise(coefficients: np.ndarray, degree: np.ndarray, order: np.ndarray,
               lat_deg: np.ndarray, lon_deg: np.ndarray) -> np.ndarray:
    """Values at the points of the real fields whose coefficients are given.

    coefficients (nf, ncoef) complex, degree and order (ncoef,) the (l, m)
    of each; lat_deg, lon_deg (npts,). Returns (nf, npts)."""
    a = np.atleast_2d(np.asarray(coefficients, dtype=complex))
    degree, order = np.asarray(degree, dtype=int), np.asarray(order, dtype=int)
    T = int(degree.max())
    table = np.zeros((a.shape[0], T + 1, T + 1), dtype=complex)   # [field, m, l]
    table[:, order, degree] = a
    lat = np.asarray(lat_deg, dtype=float).ravel()
    lon = np.radians(np.asarray(lon_deg, dtype=float).ravel())
    uniq, inverse = np.unique(lat, return_inverse=True)
    x = np.sin(np.radians(uniq))
    u_point = np.cos(np.radians(lat))
    u_point[np.abs(lat) == 90.0] = 0.0
    nf = a.shape[0]
    acc = np.zeros((nf, lat.size))
    pmm = 1.0 / np.sqrt(4.0 * np.pi)
    pmms = [pmm]
    for m in range(1, T + 1):
        pmm = -np.sqrt((2.0 * m + 1.0) / (2.0 * m)) * pmm
        pmms.append(pmm)
    for m in range(T, -1, -1):
        n = T - m + 1                      # degrees l = m .. T
        p = np.empty((n, uniq.size))
        p[0] = pmms[m]
        if n > 1:
            p[1] = np.sqrt(2.0 * m + 3.0) * x * p[0]
        a_prev = np.sqrt(2.0 * m + 3.0)    # a_{m+1,m}
        for k in range(2, n):
            l = m + k
            a_lm = np.sqrt((4.0 * l * l - 1.0) / (l * l - m * m))
            p[k] = a_lm * (x * p[k - 1] - p[k - 2] / a_prev)
            a_prev = a_lm
        g = table[:, m, m:] @ p            # (nf, nuniq) complex: sum over l of a_lm P~_lm
        term = (g[:, inverse] * np.exp(1j * m * lon)[None, :]).real
        acc = acc * u_point[None, :] + (1.0 if m == 0 else 2.0) * term
    return acc


class Coefficients:
    """A spectral reference's stored coefficients (the file's group)."""

    def __init__(self, group, path: str):
        v = group.variables
        for k in (*SCALARS, *WIND, "degree", "order", "degree_wind", "order_wind", "time"):
            if k not in v:
                raise ValidationError(f"{path}: group {GROUP} has no variable {k}")
        self.path = path
        self.days = np.asarray(v["time"], dtype=float) / 86400.0
        self.degree, self.order = v["degree"].astype(int), v["order"].astype(int)
        self.degree_wind, self.order_wind = v["degree_wind"].astype(int), v["order_wind"].astype(int)
        self.scalars = {k: _complex(np.asarray(v[k])) for k in SCALARS}
        self.wind = {k: _complex(np.asarray(v[k])) for k in WIND}

    def index(self, day: float, tol: float) -> int | None:
        if self.days.size == 0:
            return None
        j = int(np.argmin(np.abs(self.days - day)))
        return j if abs(self.days[j] - day) <= tol else None

    def at(self, indices: list[int], lat_deg: np.ndarray, lon_deg: np.ndarray) -> dict[str, np.ndarray]:
        """{'surface', 'u', 'v', 'zeta'}: (len(indices), npts) at the stored times given."""
        lat = np.asarray(lat_deg, dtype=float).ravel()
        lon = np.asarray(lon_deg, dtype=float).ravel()
        k = len(indices)
        s = synthesise(np.concatenate([self.scalars["surface_height"][indices],
                                       self.scalars["vorticity"][indices]]),
                       self.degree, self.order, lat, lon)
        w = synthesise(np.concatenate([self.wind[c][indices] for c in WIND]),
                       self.degree_wind, self.order_wind, lat, lon)
        wx, wy, wz = w[:k], w[k:2 * k], w[2 * k:]
        th, la = np.radians(lat), np.radians(lon)
        east = -np.sin(la) * wx + np.cos(la) * wy
        north = -np.sin(th) * np.cos(la) * wx - np.sin(th) * np.sin(la) * wy + np.cos(th) * wz
        return {"surface": s[:k], "zeta": s[k:], "u": east, "v": north}


def of(ref) -> Coefficients | None:
    """The coefficients of a read reference (fields.FieldFile), or None."""
    g = ref.groups.get(GROUP)
    return None if g is None else Coefficients(g, ref.path)
