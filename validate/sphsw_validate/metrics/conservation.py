"""Drift of the conserved integrals, from a run file's `diagnostics` group.

Williamson et al. (1992) sec. 4 measure each invariant I[q] by its
normalised change (I[q](t) - I[q](0)) / I[q](0), for

    mass                  q = h
    total energy          q = (1/2) h |v|^2 + (1/2) g ((h + hs)^2 - hs^2)
    potential enstrophy   q = (zeta + f)^2 / (2 h)

The solver computes the integrals on its particles and writes them per
diagnostic step; this module only forms the drifts. Angular momentum is
written as three components; its drift is that of the magnitude
|L| = sqrt(Lx^2 + Ly^2 + Lz^2). (Whether it should be conserved is a
property of the case: topography exerts a torque. This module reports it
for every run; thresholds belong to the catalog.)

I(0) is the first row of the series; if that row is not at t = 0 the
result says so (`first_days`).
"""

from __future__ import annotations

import numpy as np

from ..constants import DAY
from ..errors import ValidationError
from ..files.fields import Group

# Names in the diagnostics group (docs/user/file_contract.md).
SCALAR_INVARIANTS = ("mass", "energy", "enstrophy")
ANGULAR_MOMENTUM = ("angular_momentum_x", "angular_momentum_y", "angular_momentum_z")
INVARIANTS = SCALAR_INVARIANTS + ("angular_momentum",)


def drift(series: np.ndarray, what: str = "invariant") -> np.ndarray:
    """(I(t) - I(0)) / I(0) for a 1-d series; NaN anywhere stays NaN."""
    series = np.asarray(series, dtype=float)
    if series.ndim != 1 or series.size == 0:
        raise ValidationError(f"{what}: expected a non-empty 1-d time series")
    i0 = series[0]
    if i0 == 0.0:
        raise ValidationError(f"{what}: initial value is zero, relative drift undefined")
    return (series - i0) / i0


def invariant_series(diag: Group, where: str = "diagnostics") -> dict[str, np.ndarray]:
    """The invariant time series I(t) of the diagnostics group, by INVARIANTS name."""
    missing = [n for n in ("time",) + SCALAR_INVARIANTS + ANGULAR_MOMENTUM
               if n not in diag.variables]
    if missing:
        raise ValidationError(f"{where}: diagnostics group lacks {', '.join(missing)}")
    n = diag.variables["time"].size
    for name in SCALAR_INVARIANTS + ANGULAR_MOMENTUM:
        if diag.variables[name].shape != (n,):
            raise ValidationError(f"{where}: diagnostics/{name} is not a series like time")
    out = {name: diag.variables[name] for name in SCALAR_INVARIANTS}
    lx, ly, lz = (diag.variables[n] for n in ANGULAR_MOMENTUM)
    out["angular_momentum"] = np.sqrt(lx * lx + ly * ly + lz * lz)
    return out


def summarise(diag: Group, where: str = "diagnostics") -> dict:
    """Final drift, max |drift| over the run, and the drift series, per invariant.

    Returns {"time_days": [...], "first_days": t0,
             "<inv>": {"final": d(T), "max_abs": max_t |d(t)|, "series": [...]}, ...}
    """
    series = invariant_series(diag, where)
    t = np.asarray(diag.variables["time"], dtype=float)
    if t.size == 0:
        raise ValidationError(f"{where}: diagnostics group is empty")
    if np.any(np.diff(t) <= 0):
        raise ValidationError(f"{where}: diagnostics time is not strictly increasing")
    out: dict = {"time_days": (t / DAY).tolist(), "first_days": float(t[0] / DAY)}
    for name, values in series.items():
        d = drift(values, f"{where}: {name}")
        out[name] = {
            "final": float(d[-1]),
            # np.max propagates NaN, so a NaN anywhere makes max_abs NaN.
            "max_abs": float(np.max(np.abs(d))),
            "series": d.tolist(),
        }
    return out
