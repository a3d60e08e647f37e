"""Stability verdicts: did the run finish, is everything finite, is h sane.

- finished: the run reached its end. Decided from, in order,
  1. the global attribute `completed` (1/0), if the writer gives it;
  2. the global attribute `run_days`, else `days` (the requested length in
     days, as the solver's run command writes it), compared with the last
     output time and the last diagnostics time;
  3. the reference's last output time (a run is expected to cover it);
  otherwise (and for a file of one state without time, scored at the day
  given) unknown (null), which is reported but does not fail.
- finite: no NaN or Inf anywhere in the run file (every variable of the
  root group, particles, diagnostics) nor in the reference. A NaN in only
  one of the two files is a failure; nothing is skipped.
- h bounds: depth must stay positive (h > 0) except in tracer cases (W1,
  where h is a tracer that is zero outside the bell and an undershoot is an
  accuracy matter measured by the norms), and below MAX_GROWTH times its
  initial maximum (a blow-up bound, not an accuracy test). Checked on
  the grid fields and on the particles' diagnostics h_min / h_max.
"""

from __future__ import annotations

import numpy as np

from ..constants import DAY, TIME_TOL_DAYS
from ..files.fields import FieldFile

# Cases whose h is a passive tracer, allowed to touch or undershoot zero.
TRACER_CASES = {"W1"}

# No catalog case raises its maximum depth by more than a few per cent over
# its run (steady states; W5, W6, GAL, LSB move O(100 m) on O(5-10 km);
# W1's bell keeps its 1000 m peak). 1.5x can only be a blow-up (a W5 run at
# N = 642 that went unstable reached 2x), not an accuracy matter.
MAX_GROWTH = 1.5


def _finished(run: FieldFile, reference: FieldFile | None) -> tuple[bool | None, str]:
    # a checkpoint or a last good state is never a finished run, whatever its
    # `completed` says (a flipped byte there must not make it one: issue 37)
    for key in ("checkpoint_of", "incomplete"):
        if key in run.attrs:
            return False, f"attribute {key}: a checkpoint or last good state, not a finished run"
    if "completed" in run.attrs:
        try:
            return bool(int(run.attrs["completed"])), "attribute completed"
        except (TypeError, ValueError):
            return False, f"attribute completed = {run.attrs['completed']!r} is not 0/1"
    if run.timeless:
        return None, "one state without a time coordinate (at --time-days)"
    ends = [float(run.days[-1])] if run.days.size else []
    diag = run.diagnostics
    if diag is not None and "time" in diag.variables and diag.variables["time"].size:
        ends.append(float(diag.variables["time"][-1] / DAY))
    last = max(ends) if ends else -np.inf
    for key in ("run_days", "days"):
        if key in run.attrs:
            try:
                want = float(run.attrs[key])
            except (TypeError, ValueError):
                return False, f"attribute {key} = {run.attrs[key]!r} is not a number"
            return bool(last >= want - TIME_TOL_DAYS), f"last time {last:g} d vs {key} {want:g}"
    if reference is not None and reference.days.size:
        want = float(reference.days[-1])
        return bool(last >= want - TIME_TOL_DAYS), \
            f"last time {last:g} d vs reference's last {want:g} d"
    return None, "no completed/run_days/days attribute and no reference"


def assess(run: FieldFile, reference: FieldFile | None = None) -> dict:
    """Stability summary of a run; `reasons` lists every failure (empty: stable)."""
    reasons: list[str] = []
    finished, basis = _finished(run, reference)
    if finished is False:
        reasons.append(f"run did not finish ({basis})")

    nonfinite = [f"{run.path}: {n}" for n in run.nonfinite]
    if reference is not None:
        nonfinite += [f"{reference.path}: {n}" for n in reference.nonfinite]
    reasons += [f"NaN/Inf in {n}" for n in nonfinite]

    # Bounds on h, from the grid fields and the particles' diagnostics.
    lows, highs, initial_max = [], [], None
    diag = run.diagnostics
    if diag is not None and "h_min" in diag.variables and diag.variables["h_min"].size:
        lows.append(diag.variables["h_min"])
    if diag is not None and "h_max" in diag.variables and diag.variables["h_max"].size:
        highs.append(diag.variables["h_max"])
        initial_max = float(diag.variables["h_max"][0])
    if run.has("h") and run.fields["h"].size:
        h = run.fields["h"]
        lows.append(h.reshape(h.shape[0], -1).min(axis=1))
        highs.append(h.reshape(h.shape[0], -1).max(axis=1))
        if initial_max is None or not np.isfinite(initial_max):
            initial_max = float(np.max(h[0]))
    h_min = float(np.nanmin(np.concatenate(lows))) if lows and np.any(
        [np.isfinite(x).any() for x in lows]) else None
    h_max = float(np.nanmax(np.concatenate(highs))) if highs and np.any(
        [np.isfinite(x).any() for x in highs]) else None

    lower = None if run.case.upper() in TRACER_CASES else 0.0
    upper = MAX_GROWTH * initial_max if initial_max is not None and np.isfinite(initial_max) \
        and initial_max > 0 else None
    if h_min is None and h_max is None:
        reasons.append("no finite h to check (no h field, no diagnostics h_min/h_max)")
    if lower is not None and h_min is not None and not h_min > lower:
        reasons.append(f"h_min = {h_min:g} m, depth must stay > {lower:g}")
    if upper is not None and h_max is not None and not h_max <= upper:
        reasons.append(f"h_max = {h_max:g} m exceeds {MAX_GROWTH:g} x initial max ({upper:g} m)")

    cfl = None
    if diag is not None and "cfl_max" in diag.variables and diag.variables["cfl_max"].size:
        cfl = float(np.max(diag.variables["cfl_max"]))

    return {
        "finished": finished,
        "finished_basis": basis,
        "finite": not nonfinite,
        "nonfinite": nonfinite,
        "h_min": h_min,
        "h_max": h_max,
        "h_lower_bound": lower,
        "h_upper_bound": upper,
        "cfl_max": cfl,
        "stable": not reasons,
        "reasons": reasons,
    }
