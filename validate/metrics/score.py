"""One run's metrics: what `python3 -m validate score RUN.nc` prints.

score(run_path, reference_path=None, time_days=None) reads the run and its
reference (found by reference.find when not given), matches every scored
run output time to a reference time (a run time missing from the reference
is an error), and returns a dict, JSON-ready (non-finite numbers become
None by `jsonable`), with

  - l1_h, l2_h, linf_h, l1_wind, l2_wind, linf_wind, l1_zeta, l2_zeta,
    linf_zeta (None where the reference has no zeta), at the last scored
    time (or at --time-days D), and `per_time`: the same at every time;
  - mass_drift, energy_drift, enstrophy_drift, angular_momentum_drift
    (final drift), max_abs_<inv>_drift, and `drift_series`;
  - wall_seconds, core_seconds, steps, ranks (cost);
  - stability (see stability.py), verdict PASS/FAIL with reasons, notes;
  - provenance of the run and attributes of the reference.

The height measured is the free-surface height h + hs when the files carry
a topography hs (Williamson's h is the free-surface height, his h* the
depth), else the depth h; `height_measure` says which.

The verdict here is about validity, not accuracy: FAIL when the run is
unstable (stability.py), a norm or drift is NaN/Inf, or an SPH run has no
diagnostics. Accuracy thresholds belong to the case catalog and the
campaign, which read these numbers.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import fields, reference
from . import conservation, norms, stability, uncertainty

PROVENANCE_KEYS = ("git_commit", "git_dirty", "compiler", "build_type", "compiler_flags",
                   "mpi_library", "netcdf_library", "ranks", "host", "start_utc", "end_utc",
                   "wall_seconds", "core_seconds", "command_line", "time_step", "dt")

NORM_KEYS = tuple(f"{n}_{q}" for q in ("h", "wind", "zeta") for n in ("l1", "l2", "linf"))
UNCERTAINTY_PREFIXES = ("reference_error_", "interpolation_error_", "uncertainty_", "at_reference_accuracy_")
DRIFT_NAMES = conservation.INVARIANTS


def _match(days: np.ndarray, t: float) -> int | None:
    if days.size == 0:
        return None
    j = int(np.argmin(np.abs(days - t)))
    return j if abs(days[j] - t) <= TIME_TOL_DAYS else None


def _days_list(days: np.ndarray) -> str:
    return ", ".join(f"{d:g}" for d in days) if days.size else "none"


def _height(run: fields.FieldFile, ref: fields.FieldFile):
    """(run height, reference height, measure name) as arrays over (time, lat, lon)."""
    h, h_ref = run.require("h"), ref.require("h")
    if run.hs is None and ref.hs is None:
        return h, h_ref, "h"
    if run.hs is None or ref.hs is None:
        only, other = (ref, run) if run.hs is None else (run, ref)
        if np.all(only.hs == 0.0):
            return h, h_ref, "h"
        raise ValidationError(f"{only.path} has a topography hs and {other.path} has none; "
                              f"the free-surface heights cannot be compared")
    return h + run.hs, h_ref + ref.hs, "h+hs"


def same_case(run: fields.FieldFile, ref: fields.FieldFile) -> list[str]:
    """Raise unless run and reference are the same case and variant (alpha,
    perturbed; issue 13, defect 8); the notes when a file does not say."""
    rc, fc = run.case.strip(), ref.case.strip()
    if not rc or not fc:
        who = run.path if not rc else ref.path
        return [f"{who} has no 'case' attribute: case and variant not checked"]
    if rc.upper() != fc.upper():
        raise ValidationError(f"{run.path} is case {rc}, its reference {ref.path} is case {fc}")
    for k in reference.VARIANT_PARAMETERS:
        if k in run.attrs or k in ref.attrs:
            if not reference._same(run.attrs.get(k), ref.attrs.get(k), None, k):
                raise ValidationError(
                    f"{run.path} is {rc} {k}={run.attrs.get(k, 0)}, its reference {ref.path} "
                    f"has {k}={ref.attrs.get(k, 0)}")
    # a variant of other case parameters (sphsw run --variant) names itself
    rv, fv = str(run.attrs.get("variant", "")), str(ref.attrs.get("variant", ""))
    if rv != fv:
        raise ValidationError(f"{run.path} is {rc} variant {rv or '(none named)'!r}, its "
                              f"reference {ref.path} is variant {fv or '(none named)'!r}")
    return []


def _cost(run: fields.FieldFile) -> dict:
    diag = run.diagnostics
    wall = run.attrs.get("wall_seconds")
    if wall is None and diag is not None and diag.variables.get("wall_seconds", np.empty(0)).size:
        wall = float(diag.variables["wall_seconds"][-1])
    ranks = run.attrs.get("ranks")
    core = run.attrs.get("core_seconds")
    if core is None and wall is not None and ranks is not None:
        core = float(wall) * float(ranks)
    steps = diag.attrs.get("steps") if diag is not None else None
    if steps is None:
        steps = run.attrs.get("steps")
    return {"wall_seconds": None if wall is None else float(wall),
            "core_seconds": None if core is None else float(core),
            "steps": None if steps is None else int(steps),
            "ranks": None if ranks is None else int(ranks)}


def score(run_path, reference_path=None, time_days: float | None = None,
          reference_dir=None, names: dict[str, str] | None = None) -> dict:
    """names: the run file's variables for h, u, v, zeta, hs (--var), for another
    model's output; a run on another grid is remapped conservatively to the
    reference's (fields.remapped)."""
    run = fields.read(run_path, names, time_days)
    run_indices = _scored_indices(run, time_days)
    run, ref, notes, remapped = _comparable_reference(run, reference_path, reference_dir, run_indices)
    pairs = _time_pairs(run, ref, run_indices)
    reasons: list[str] = []
    height, height_ref, height_measure = _height(run, ref)
    with_zeta = ref.has("zeta") and run.has("zeta")
    if ref.has("zeta") and not run.has("zeta"):
        notes.append("reference has zeta, run has none: vorticity not scored")
    per_time = _norms_per_time(run, ref, pairs, height, height_ref, with_zeta)
    _uncertainty(per_time, ref, remapped, notes)
    headline = per_time[-1]

    result: dict = {
        "run": run.path,
        "reference": ref.path,
        "case": run.case,
        "variant": {k: run.attrs[k] for k in reference.VARIANT_PARAMETERS if k in run.attrs},
        "method": run.attrs.get("method"),
        "resolution": run.attrs.get("resolution"),
        "time_days": headline["time_days"],
        "height_measure": height_measure,
    }
    for key in NORM_KEYS:
        result[key] = headline[key]
        value = headline[key]
        if value is not None and not math.isfinite(value):
            reasons.append(f"{key} is {value} at day {headline['time_days']:g}")
    result.update({k: v for k, v in headline.items() if k.startswith(UNCERTAINTY_PREFIXES)})
    _conservation(run, result, reasons, notes)
    result.update(_cost(run))
    stab = stability.assess(run, ref)
    result["stability"] = stab
    reasons = stab["reasons"] + reasons
    result["per_time"] = per_time
    result["verdict"] = "PASS" if not reasons else "FAIL"
    result["reasons"] = reasons
    result["notes"] = notes
    result["provenance"] = {k: run.attrs[k] for k in PROVENANCE_KEYS if k in run.attrs}
    result["reference_attributes"] = dict(ref.attrs)
    return result


def _scored_indices(run: fields.FieldFile, time_days: float | None) -> list[int]:
    """The run's output times to score: the one at time_days, else every one."""
    if run.days.size == 0:
        raise ValidationError(f"{run.path}: no output times")
    if time_days is None:
        return list(range(run.days.size))
    i = _match(run.days, float(time_days))
    if i is None:
        raise ValidationError(f"{run.path} has no output at day {time_days:g} "
                              f"(has days {_days_list(run.days)})")
    return [i]


def _comparable_reference(run: fields.FieldFile, reference_path, reference_dir,
                          run_indices: list[int]):
    """(run, reference, notes, remapped): the reference (given, else found for
    the run's case, variant and days) of the same case and variant, the run on
    its grid (remapped when it is on another regular grid), both with h, u
    and v."""
    if reference_path is None:
        reference_path = reference.find(run.attrs, reference_dir,
                                        run_days=[float(run.days[i]) for i in run_indices],
                                        exclude=run.path)
    ref = fields.read(reference_path)
    notes = same_case(run, ref)
    remapped = False
    if not fields.on_same_grid(run, ref):
        if run.lat.size * run.lon.size > 0 and ref.grid.startswith("regular"):
            notes.append(f"run on the {run.grid} grid remapped to the reference's "
                         f"{ref.grid} grid (first-order conservative, exact cell "
                         f"overlaps: validate/files/remap.py)")
            run = fields.remapped(run, ref)
            remapped = True
        else:
            fields.same_grid(run, ref)
    for f in (run, ref):
        for name in ("h", "u", "v"):
            f.require(name)
    return run, ref, notes, remapped


def _uncertainty(per_time: list[dict], ref: fields.FieldFile, remapped: bool, notes: list[str]) -> None:
    """Each row's reference and interpolation errors (uncertainty.py)."""
    interpolation = uncertainty.unknown_interpolation() if remapped else uncertainty.exact_interpolation()
    if remapped:
        notes.append("the remap's own interpolation error is not measured: no verdict of reference accuracy")
    said = set()
    for row in per_time:
        errors, note = uncertainty.reference_errors(ref, row["time_days"])
        uncertainty.add(row, errors, interpolation)
        if note and note not in said:
            notes.append(note)
            said.add(note)


def _time_pairs(run: fields.FieldFile, ref: fields.FieldFile,
                run_indices: list[int]) -> list[tuple[int, int]]:
    """(run index, reference index) of each scored time; a run time the
    reference lacks is an error."""
    pairs = []
    for i in run_indices:
        j = _match(ref.days, float(run.days[i]))
        if j is None:
            raise ValidationError(f"reference {ref.path} has no output at day {run.days[i]:g} "
                                  f"(has days {_days_list(ref.days)})")
        pairs.append((i, j))
    return pairs


def _norms_per_time(run: fields.FieldFile, ref: fields.FieldFile, pairs, height, height_ref,
                    with_zeta: bool) -> list[dict]:
    """The nine norms (NORM_KEYS) at each scored time; zeta's None without it."""
    per_time = []
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        for i, j in pairs:
            row = {"time_days": float(run.days[i])}
            for q, vals in (("h", norms.scalar(height[i], height_ref[j], run.area, "h")),
                            ("wind", norms.vector(run.fields["u"][i], run.fields["v"][i],
                                                  ref.fields["u"][j], ref.fields["v"][j],
                                                  run.area, "wind"))):
                for n, value in vals.items():
                    row[f"{n}_{q}"] = value
            if with_zeta:
                for n, value in norms.scalar(run.fields["zeta"][i], ref.fields["zeta"][j],
                                             run.area, "zeta").items():
                    row[f"{n}_zeta"] = value
            else:
                for n in ("l1", "l2", "linf"):
                    row[f"{n}_zeta"] = None
            per_time.append(row)
    return per_time


def _conservation(run: fields.FieldFile, result: dict, reasons: list[str],
                  notes: list[str]) -> None:
    """The invariants' drifts into result (None without a diagnostics group,
    which fails an SPH run: it always writes one)."""
    diag = run.diagnostics
    if diag is not None:
        cons = conservation.summarise(diag, run.path)
        for name in DRIFT_NAMES:
            result[f"{name}_drift"] = cons[name]["final"]
            result[f"max_abs_{name}_drift"] = cons[name]["max_abs"]
            if not math.isfinite(cons[name]["max_abs"]):
                reasons.append(f"{name} drift is not finite")
        result["drift_series"] = {"time_days": cons["time_days"],
                                  **{n: cons[n]["series"] for n in DRIFT_NAMES}}
        if cons["first_days"] != 0.0:
            notes.append(f"drifts are relative to the first diagnostics row, "
                         f"at day {cons['first_days']:g}, not day 0")
        return
    for name in DRIFT_NAMES:
        result[f"{name}_drift"] = None
        result[f"max_abs_{name}_drift"] = None
    result["drift_series"] = None
    msg = "no diagnostics group: conservation not measured"
    if str(run.attrs.get("method", "")).lower() == "sph":
        reasons.append(msg)
    else:
        notes.append(msg)


def jsonable(obj):
    """Deep copy with NaN/Inf as None and numpy scalars as Python numbers."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return str(obj)
