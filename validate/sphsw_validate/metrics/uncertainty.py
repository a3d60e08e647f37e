"""The uncertainty of a score: the instruments' own error beside each norm.

A norm measures the run against a reference, and the reference is itself
in error; so is the scoring where it interpolates. At each scored time and
for each of the nine norms (score.NORM_KEYS):

  reference_error_<n>_<q>      the reference's own error at that day:
                               0 for an analytic reference (exact values
                               at the points scored), the group
                               error_estimate of a spectral reference
                               (docs/user/file_contract.md), None where the
                               reference carries no estimate;
  interpolation_error_<n>_<q>  the scoring's own error: 0 where the run is
                               on the reference's points, None where the
                               scoring remapped and did not measure it;
  uncertainty_<n>_<q>          their sum (None if either is unknown).

and for each quantity q

  at_reference_accuracy_<q>    True when l2_<q> <= AT_REFERENCE_FACTOR times
                               uncertainty_l2_<q>: the run is as close to
                               the truth as the instruments can tell, a
                               figure not to rank; None when the
                               uncertainty is unknown.
"""

from __future__ import annotations

import math

import numpy as np

from ..constants import TIME_TOL_DAYS

QUANTITIES = ("h", "wind", "zeta")
NORMS = ("l1", "l2", "linf")
# A norm within twice the combined uncertainty cannot be told from it:
# both the reference's and the run's errors are estimates of the same size.
AT_REFERENCE_FACTOR = 2.0
GROUP = "error_estimate"


def reference_errors(ref, day: float) -> tuple[dict[str, float | None], str | None]:
    """({"<n>_<q>": error}, note) of the reference at 'day'."""
    method = str(ref.attrs.get("method", "")).strip().lower()
    if method == "analytic":
        return {f"{n}_{q}": 0.0 for q in QUANTITIES for n in NORMS}, None
    g = ref.groups.get(GROUP)
    if g is None:
        return ({f"{n}_{q}": None for q in QUANTITIES for n in NORMS},
                f"reference {ref.path} carries no error estimate (group {GROUP}): "
                f"its own error is unknown, no verdict of reference accuracy")
    days = np.asarray(g.variables.get("days", np.empty(0)), dtype=float)
    k = int(np.argmin(np.abs(days - day))) if days.size else None
    if k is None or abs(days[k] - day) > TIME_TOL_DAYS:
        return ({f"{n}_{q}": None for q in QUANTITIES for n in NORMS},
                f"reference {ref.path} has no error estimate at day {day:g}")
    out = {}
    for q in QUANTITIES:
        for n in NORMS:
            values = g.variables.get(f"{q}_{n}")
            out[f"{n}_{q}"] = None if values is None else float(values[k])
    return out, None


def add(row: dict, ref_errors: dict, interpolation_errors: dict) -> None:
    """The uncertainty keys into one score row (headline or per_time)."""
    for q in QUANTITIES:
        for n in NORMS:
            key = f"{n}_{q}"
            r, i = ref_errors.get(key), interpolation_errors.get(key)
            row[f"reference_error_{key}"] = r
            row[f"interpolation_error_{key}"] = i
            row[f"uncertainty_{key}"] = None if r is None or i is None else r + i
        u, value = row[f"uncertainty_l2_{q}"], row.get(f"l2_{q}")
        if u is None or value is None or not math.isfinite(value):
            row[f"at_reference_accuracy_{q}"] = None
        else:
            row[f"at_reference_accuracy_{q}"] = bool(value <= AT_REFERENCE_FACTOR * u)


def floor(row: dict, measure: str) -> float | None:
    """The error of `measure` (e.g. 'l2_h') at or below which a score row (a
    headline or per_time row) is at reference accuracy: AT_REFERENCE_FACTOR
    times its combined uncertainty (None: unknown). The floor of a
    convergence table's rung (convergence.py)."""
    u = row.get(f"uncertainty_{measure}")
    return None if u is None else AT_REFERENCE_FACTOR * u


def exact_interpolation() -> dict[str, float]:
    """The interpolation error where the run's values are at the reference's points."""
    return {f"{n}_{q}": 0.0 for q in QUANTITIES for n in NORMS}


def unknown_interpolation() -> dict[str, None]:
    return {f"{n}_{q}": None for q in QUANTITIES for n in NORMS}
