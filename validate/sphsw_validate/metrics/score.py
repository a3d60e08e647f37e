"""One run's metrics: what `sphsw-validate score RUN.nc` prints.

score(run_path, reference_path=None, time_days=None, ..., case=None) reads
the run (any model's file: fields.py) and gets the reference's values at
the run's own points, in the first way that applies:

  1. `case` given (--case ID [--alpha A] [--variant NAME]): the case's exact
     solution evaluated at the run's points by `sphsw reference --points`
     (files/solver.py), no reference file;
  2. a reference file on the run's points (an sphsw run on the 1-degree
     grid): its values as they are;
  3. a spectral reference with its coefficients (group `coefficients`):
     synthesised exactly at the run's points (files/spectral.py), checked
     against the file's own 1-degree values first;
  4. an analytic reference file: the exact solution of its case and variant
     evaluated at the run's points, checked against the file's own values
     first;
  5. otherwise (a spectral reference without coefficients, no solver) the
     fallback: the run remapped to the reference's grid by the first-order
     conservative remap (files/remap.py), and the remap's own error measured
     (the reference interpolated to the run's points by bicubic
     interpolation and remapped back: files/interpolate.py) and reported as
     interpolation_error_<n>_<q>.

Norms are integrals over the run's own cells (its quadrature: cell areas
from its bounds or cell_measures, Gaussian weights, half-cells at pole
rows, a cell list's areas). Every scored run output time is matched to a
reference time. The result is a dict, JSON-ready (non-finite numbers become
None by `jsonable`), with

  - l1_h, l2_h, linf_h, l1_wind, l2_wind, linf_wind, l1_zeta, l2_zeta,
    linf_zeta at the last scored time (or at --time-days D), and `per_time`;
    None where not computed (no wind in the file, no zeta in one of the two:
    `norms_not_computed` lists them);
  - the instruments' error beside each norm (uncertainty.py);
  - mass_drift ... (final drift), max_abs_<inv>_drift, and `drift_series`;
  - wall_seconds, core_seconds, steps, ranks (cost);
  - the three verdict words, kept apart:
      verdict / valid      PASS / true: the run is valid: finished, finite
                           everywhere, h within its bounds, every norm and
                           drift finite (stability.py). Not accuracy.
      within_catalog_threshold   true / false against the catalog's
                           [thresholds] for the case (None when the catalog
                           has none that apply, or was not looked up);
      at_reference_accuracy      true when every scored quantity's error is
                           within twice the instruments' uncertainty
                           (at_reference_accuracy_<q>), None when unknown;
  - provenance of the run and attributes of the reference.

The height measured is the free-surface height h + hs when the case has a
topography and the run gives it (a surface variable, or its depth h with
its hs), Williamson's h; the depth against the reference's depth when the
run gives a depth and no topography; else the depth h. `height_measure`
says which.
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import fields, integrity, interpolate, reference, remap, solver, spectral
from ..files.fields import FieldFile
from . import conservation, convergence, norms, stability, uncertainty

PROVENANCE_KEYS = ("git_commit", "git_dirty", "compiler", "build_type", "compiler_flags",
                   "mpi_library", "netcdf_library", "ranks", "host", "start_utc", "end_utc",
                   "wall_seconds", "core_seconds", "command_line", "time_step", "dt",
                   "run_digest", "scheme", "scheme_departures")

NORM_KEYS = tuple(f"{n}_{q}" for q in ("h", "wind", "zeta") for n in ("l1", "l2", "linf"))
UNCERTAINTY_PREFIXES = ("reference_error_", "interpolation_error_", "uncertainty_", "at_reference_accuracy_")
DRIFT_NAMES = conservation.INVARIANTS

# The synthesis and the exact evaluation are checked against the reference
# file's own 1-degree values before they are trusted at other points. Both
# compute the same numbers by other routes (libsharp's spin-1 synthesis
# against three scalar syntheses of the Cartesian wind; the same formulas
# at the same points): they agree to ~1e-14 of the field's largest value
# (measured 5e-15 on W5 T42). 1e-10 is far above that and far below any
# mistake of convention (a sign, a phase, a shifted longitude: O(1)).
EVALUATION_CHECK_RTOL = 1e-10

SAME_POINTS = "same points"
EXACT = "exact solution at the run's points (sphsw reference --points)"
SYNTHESIS = "spectral synthesis at the run's points (the reference's coefficients)"
REMAP = "run remapped to the reference grid (fallback: first-order conservative)"


@dataclasses.dataclass
class Comparison:
    run: FieldFile                 # the run's values at the points scored
    ref: FieldFile                 # the reference's at the same points
    source: FieldFile | None       # the reference file as read (None: --case)
    pairs: list                    # (run index, reference index) per scored time
    evaluation: str
    notes: list
    measured: list | None = None   # per pair, the remap's measured errors (fallback)
    original: FieldFile | None = None   # the run on its own grid, before a remap
    reference_sha256: str | None = None  # the reference file's, when recorded and checked


def _match(days: np.ndarray, t: float) -> int | None:
    if days.size == 0:
        return None
    j = int(np.argmin(np.abs(days - t)))
    return j if abs(days[j] - t) <= TIME_TOL_DAYS else None


def _days_list(days: np.ndarray) -> str:
    return ", ".join(f"{d:g}" for d in days) if days.size else "none"


def _height(run: FieldFile, ref: FieldFile, source: FieldFile):
    """(run height, reference height, measure name, note) over (time, points)."""
    ref_topography = source.hs is not None and bool(np.any(source.hs != 0.0)) or \
        (ref.hs is not None and bool(np.any(ref.hs != 0.0)))

    def ref_surface():
        if "surface" in ref.fields:
            return ref.fields["surface"]
        return ref.require("h") + ref.hs if ref.hs is not None else ref.require("h")

    if run.height_role == "surface":
        return run.fields["surface"], ref_surface(), "h+hs" if ref_topography else "h", None
    h = run.fields["h"]
    if run.hs is not None and ref_topography:
        return h + run.hs, ref_surface(), "h+hs", None
    if run.hs is not None and not ref_topography:
        if np.all(run.hs == 0.0):
            return h, ref.require("h") if "h" in ref.fields else ref_surface(), "h", None
        raise ValidationError(f"{run.path} has a topography hs and {source.path} has none; "
                              f"the free-surface heights cannot be compared")
    if ref_topography:
        if "h" not in ref.fields:
            raise ValidationError(f"{run.path} gives a depth and no hs, and the reference's depth "
                                  f"at its points is not known")
        return h, ref.fields["h"], "h", (
            f"{run.path} gives a depth and no topography: its depth is scored against the "
            f"reference's depth (the case's free surface h + hs is Williamson's measure: give "
            f"--var hs=NAME or --var surface=NAME)")
    return h, ref.fields["h"] if "h" in ref.fields else ref_surface(), "h", None


def _for_stability(run: FieldFile, case: str) -> FieldFile:
    """The run as stability.py reads it: its depth h (a surface less its hs),
    its case (the reference's when the file names none: W1's h is a tracer)."""
    if not run.case and case:
        run = dataclasses.replace(run, attrs={**run.attrs, "case": case})
    if run.height_role != "surface":
        return run
    s = run.fields["surface"]
    depth = s - run.hs if run.hs is not None else s
    return dataclasses.replace(run, fields={**run.fields, "h": depth})


def _thresholds_variant(entry: dict, run: FieldFile, ref: FieldFile) -> dict | None:
    attrs = {**ref.attrs, **{k: v for k, v in run.attrs.items() if k in ("alpha", "perturbed", "variant")}}
    name = attrs.get("variant")
    for v in entry.get("variants", []):
        if name and v.get("name") == name:
            return v
    for v in entry.get("variants", []):
        if v.get("parameters") and not name:
            continue
        if reference._same(attrs.get("alpha"), v.get("alpha", 0.0), None, "alpha") and \
                bool(float(attrs.get("perturbed", 0) or 0)) == bool(v.get("perturbed", False)):
            return v
    return None


def _catalog_thresholds(result: dict, run: FieldFile, ref: FieldFile, catalog, notes) -> None:
    """within_catalog_threshold and what it judged (the catalog's [thresholds],
    as the campaign applies them: campaign/run_status.py)."""
    result.update(within_catalog_threshold=None, catalog_thresholds={},
                  catalog_thresholds_missed=[], catalog_thresholds_note=None)
    if catalog is None:
        result["catalog_thresholds_note"] = "the catalog was not looked up"
        return
    cid = (result["case"] or "").upper()
    entry = next((e for e in catalog if str(e.get("id", "")).upper() == cid), None)
    why = None
    limits = {}
    if entry is None:
        why = f"no catalog case {cid!r}" if cid else "the file names no case"
    else:
        limits = {k: v for k, v in (entry.get("thresholds") or {}).items()
                  if k not in ("expected_failure", "order", "particles")}
        at_n = (entry.get("thresholds") or {}).get("particles")
        method = str(run.attrs.get("method", "")).lower()
        variant = _thresholds_variant(entry, run, ref)
        if not limits:
            why = "no thresholds in the catalog for this case"
        elif method == "spectral":
            why = "the catalog's thresholds judge SPH runs and other models, not the spectral model"
        elif method == "sph" and at_n is not None and str(run.attrs.get("resolution")) != f"N{int(at_n)}":
            why = f"the catalog's thresholds are for N{int(at_n)}"
        elif variant is None:
            why = "the file's variant is not one of the catalog's"
        elif variant.get("judged") is False:
            why = "the catalog's thresholds do not judge this variant"
        elif abs(float(variant["days"]) - float(result["time_days"])) > TIME_TOL_DAYS:
            why = f"the catalog's thresholds are at day {float(variant['days']):g}"
    if why:
        result["catalog_thresholds_note"] = why
        return
    missed = []
    for k, lim in limits.items():
        val = result.get(k)
        if val is None or not abs(val) <= lim:
            missed.append(f"{k} = {val if val is None else f'{val:.3g}'} > {lim:g}")
    result["catalog_thresholds"] = limits
    result["catalog_thresholds_missed"] = missed
    result["within_catalog_threshold"] = not missed
    if str(run.attrs.get("method", "")).lower() != "sph" and entry.get("thresholds", {}).get("particles"):
        result["catalog_thresholds_note"] = (f"the catalog's limits, set for SPH at "
                                             f"N = {int(entry['thresholds']['particles'])}")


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
          reference_dir=None, names: dict[str, str] | None = None, case: dict | None = None,
          start_date: str | None = None, catalog: list | None = None) -> dict:
    """names: the run file's variables (--var); case: {'case', 'alpha', 'perturbed',
    'variant'} to score against the exact solution with no reference file; start_date:
    the date of the case's t = 0 in the run's time units; catalog: `sphsw cases --json`,
    to judge the catalog's thresholds (None: not judged)."""
    # A file whose sha256 is recorded (run.json beside a campaign's run.nc,
    # SHA256SUMS beside the stored references) must be that file (files/integrity.py).
    run_sha = integrity.check(run_path)
    run = fields.read(run_path, names, time_days, start_date)
    if run.height_role is None:
        raise ValidationError(f"{run.path}: no height variable (h, the depth, or surface, the "
                              f"free surface; --var h=NAME or --var surface=NAME)")
    run_indices = _scored_indices(run, time_days)
    if case is not None:
        cmp = _exact_comparison(run, case, run_indices)
    else:
        cmp = _file_comparison(run, reference_path, reference_dir, run_indices,
                               _parameter_names(catalog, run))
    run, ref = cmp.run, cmp.ref
    notes = list(run.notes) + cmp.notes
    for name in ("u", "v"):
        ref.require(name)
    reasons: list[str] = []
    height, height_ref, height_measure, note = _height(run, ref, cmp.source or ref)
    if note:
        notes.append(note)
    not_computed = []
    if run.has("u") != run.has("v"):
        run.require("u")
        run.require("v")   # one wind component alone is bad input
    with_wind = run.has("u") and run.has("v")
    if not with_wind:
        not_computed += ["l1_wind", "l2_wind", "linf_wind"]
        notes.append(f"{run.path} has no wind (u and v): wind not scored")
    with_zeta = ref.has("zeta") and run.has("zeta")
    if not with_zeta:
        not_computed += ["l1_zeta", "l2_zeta", "linf_zeta"]
    if ref.has("zeta") and not run.has("zeta"):
        notes.append("reference has zeta, run has none: vorticity not scored")
    per_time = _norms_per_time(run, ref, cmp.pairs, height, height_ref, with_wind, with_zeta)
    if cmp.evaluation == REMAP:
        cmp.measured = _measure_remap(cmp, height_ref, with_wind, with_zeta)
    _uncertainty(per_time, cmp, notes)
    headline = per_time[-1]

    result: dict = {
        "run": run.path,
        "reference": ref.path,
        "case": run.case or ref.case,
        "variant": {k: run.attrs[k] for k in reference.VARIANT_PARAMETERS if k in run.attrs},
        "method": run.attrs.get("method"),
        "resolution": run.attrs.get("resolution"),
        "time_days": headline["time_days"],
        "height_measure": height_measure,
        "grid": (cmp.original or run).grid,
        "grid_points": int((cmp.original or run).area.size),
        "grid_spacing_km": convergence.grid_spacing((cmp.original or run).area),
        "reference_evaluation": cmp.evaluation,
    }
    for key in NORM_KEYS:
        result[key] = headline[key]
        value = headline[key]
        if value is not None and not math.isfinite(value):
            reasons.append(f"{key} is {value} at day {headline['time_days']:g}")
    result["norms_not_computed"] = not_computed
    result.update({k: v for k, v in headline.items() if k.startswith(UNCERTAINTY_PREFIXES)})
    _conservation(run, result, reasons, notes)
    result.update(_cost(run))
    stab = stability.assess(_for_stability(run, ref.case), cmp.source)
    if cmp.source is None and ref.nonfinite:
        stab["reasons"] += [f"NaN/Inf in {ref.path}: {n}" for n in ref.nonfinite]
        stab["finite"], stab["stable"] = False, False
    result["stability"] = stab
    reasons = stab["reasons"] + reasons
    result["per_time"] = per_time
    result["verdict"] = "PASS" if not reasons else "FAIL"
    result["valid"] = not reasons
    result["reasons"] = reasons
    _catalog_thresholds(result, run, ref, catalog, notes)
    flags = [headline.get(f"at_reference_accuracy_{q}") for q in ("h", "wind", "zeta")
             if headline.get(f"l2_{q}") is not None]
    result["at_reference_accuracy"] = None if not flags or any(f is None for f in flags) \
        else all(flags)
    result["notes"] = notes
    result["provenance"] = {k: run.attrs[k] for k in PROVENANCE_KEYS if k in run.attrs}
    result["reference_attributes"] = dict(ref.attrs)
    result["run_sha256"] = run_sha
    result["reference_sha256"] = cmp.reference_sha256
    return result


def _parameter_names(catalog, run: FieldFile) -> list[str] | None:
    """The case's parameter names (catalog parameters and its variants'), to
    tell a variant's stored reference from another's; None without a catalog."""
    if not catalog:
        return None
    cid = run.case.strip().upper()
    entry = next((e for e in catalog if str(e.get("id", "")).upper() == cid), None)
    if entry is None:
        return None
    names = set((entry.get("parameters") or {}).keys())
    for v in entry.get("variants", []):
        names |= set((v.get("parameters") or {}).keys())
    return sorted(names)


def _on_run_points(run: FieldFile, path: str, attrs: dict, days: np.ndarray, values: dict,
                   hs, groups=None, nonfinite=None) -> FieldFile:
    """A reference FieldFile on the run's points from values (ndays, npts)."""
    shape = run.area.shape
    flds = {k: np.asarray(v, dtype=float).reshape((len(days),) + shape) for k, v in values.items()}
    bad = list(nonfinite or [])
    for k, v in flds.items():
        n = int(np.count_nonzero(~np.isfinite(v)))
        if n:
            bad.append(f"{k}: {n} non-finite values at the run's points")
    return dataclasses.replace(
        run, path=path, attrs=dict(attrs), time=np.asarray(days, float) * 86400.0,
        days=np.asarray(days, float), fields=flds,
        hs=None if hs is None else np.asarray(hs, dtype=float).reshape(shape),
        groups=groups or {}, nonfinite=bad, timeless=False, notes=[])


def _identity(attrs: dict) -> dict:
    """The case and variant a file names (the options of sphsw reference)."""
    return {"case": str(attrs.get("case", "")).strip(), "alpha": attrs.get("alpha"),
            "perturbed": attrs.get("perturbed"), "variant": attrs.get("variant") or None}


def _exact_comparison(run: FieldFile, case: dict, run_indices: list[int]) -> Comparison:
    days = [float(run.days[i]) for i in run_indices]
    lat, lon = run.points
    try:
        got = solver.at_points(case, lat, lon, days)
    except solver.SolverUnavailable as e:
        raise ValidationError(f"--case needs the solver: {e}") from None
    except ValidationError as e:
        if "no analytic solution" in str(e):
            raise ValidationError(f"--case {case['case']}: the case has no exact solution (its "
                                  f"reference is spectral): give --reference") from None
        raise
    if "h" not in got:
        raise ValidationError(f"case {case['case']} has no exact solution: give --reference")
    values = {k: got[k] for k in ("h", "u", "v", "zeta") if k in got}
    ref = _on_run_points(run, solver.describe(case), got["attrs"], np.asarray(days), values,
                         got.get("hs"))
    notes = same_case(run, ref)
    notes = [n for n in notes if "case and variant not checked" not in n or ref.path not in n]
    return Comparison(run, ref, None, [(i, k) for k, i in enumerate(run_indices)], EXACT, notes)


def _file_comparison(run: FieldFile, reference_path, reference_dir, run_indices,
                     parameters=None) -> Comparison:
    if reference_path is None:
        reference_path = reference.find(run.attrs, reference_dir,
                                        run_days=[float(run.days[i]) for i in run_indices],
                                        exclude=run.path, parameters=parameters)
    ref_sha = integrity.check(reference_path)
    src = fields.read(reference_path)
    notes = same_case(run, src)
    cmp = _file_comparison_of(run, src, run_indices, notes)
    cmp.reference_sha256 = ref_sha
    return cmp


def _file_comparison_of(run: FieldFile, src: FieldFile, run_indices, notes) -> Comparison:
    if fields.on_same_grid(run, src):
        return Comparison(run, src, src, _time_pairs(run, src, run_indices), SAME_POINTS, notes)
    coefficients = spectral.of(src)
    if coefficients is not None:
        return _synthesised(run, src, coefficients, run_indices, notes)
    if str(src.attrs.get("method", "")).strip().lower() == "analytic" and src.case:
        try:
            cmp = _exact_from_file(run, src, run_indices, notes)
            if cmp is not None:
                return cmp
        except solver.SolverUnavailable as e:
            notes.append(f"the exact solution could not be evaluated at the run's points ({e})")
    return _remapped(run, src, run_indices, notes)


def _check_against_file(src: FieldFile, j: int, got: dict, what: str) -> float:
    """Largest difference of evaluated values to the file's own at its points,
    relative to each field's largest value."""
    worst = 0.0
    for k, v in got.items():
        stored = (src.fields["h"][j] + src.hs) if k == "surface" and src.hs is not None else \
            src.fields.get("h" if k == "surface" else k, [None] * (j + 1))[j]
        if stored is None:
            continue
        scale = float(np.max(np.abs(stored))) or 1.0
        worst = max(worst, float(np.max(np.abs(np.asarray(v).reshape(stored.shape) - stored))) / scale)
    return worst


def _synthesised(run, src, coefficients, run_indices, notes) -> Comparison:
    pairs, idx = [], []
    for i in run_indices:
        j = coefficients.index(float(run.days[i]), TIME_TOL_DAYS)
        if j is None:
            raise ValidationError(f"reference {src.path} has no coefficients at day {run.days[i]:g} "
                                  f"(has days {_days_list(coefficients.days)})")
        pairs.append((i, len(idx)))
        idx.append(j)
    # the synthesis checked at the file's own points, at the scored days
    lat_f, lon_f = src.points
    check = coefficients.at(idx, lat_f.ravel(), lon_f.ravel())
    worst = 0.0
    for n, j in enumerate(idx):
        k = _match(src.days, float(coefficients.days[j]))
        if k is not None:
            worst = max(worst, _check_against_file(src, k, {q: v[n] for q, v in check.items()},
                                                   "synthesis"))
    if not worst <= EVALUATION_CHECK_RTOL:
        raise ValidationError(f"{src.path}: its coefficients synthesised at its own grid differ "
                              f"from its fields by {worst:.3g} relative: the file is inconsistent")
    lat, lon = run.points
    got = coefficients.at(idx, lat.ravel(), lon.ravel())
    hs = None
    if src.hs is not None and run.height_role == "h" and run.hs is None:
        try:
            hs = solver.topography(_identity(src.attrs), lat, lon)
        except solver.SolverUnavailable as e:
            raise ValidationError(f"{run.path} gives a depth and no hs: its reference depth needs "
                                  f"the case's topography at its points ({e})") from None
    values = dict(got)
    if hs is not None:
        values["h"] = got["surface"] - np.asarray(hs).ravel()[None, :]
    days = coefficients.days[idx]
    ref = _on_run_points(run, src.path, src.attrs, days, values, hs, src.groups, src.nonfinite)
    notes.append(f"reference synthesised at the run's {run.grid} points from its T"
                 f"{int(coefficients.degree.max())} coefficients (checked against its own grid "
                 f"to {worst:.1e})")
    return Comparison(run, ref, src, pairs, SYNTHESIS, notes)


def _exact_from_file(run, src, run_indices, notes) -> Comparison | None:
    """The exact solution of the analytic reference's case at the run's points,
    evaluated with the reference's own points in the same call and checked
    against its values (None, and a note, when they differ)."""
    pairs = _time_pairs(run, src, run_indices)
    days = [float(src.days[j]) for _, j in pairs]
    lat, lon = run.points
    lat_f, lon_f = src.points
    n = lat.size
    got = solver.at_points(_identity(src.attrs), np.concatenate([lat.ravel(), lat_f.ravel()]),
                           np.concatenate([lon.ravel(), lon_f.ravel()]), days)
    worst = 0.0
    for k, (_, j) in enumerate(pairs):
        worst = max(worst, _check_against_file(
            src, j, {q: got[q][k, n:] for q in ("h", "u", "v", "zeta") if q in got and q in src.fields},
            "exact"))
    if not worst <= EVALUATION_CHECK_RTOL:
        notes.append(f"{src.path}: its values differ from the exact solution of its case by "
                     f"{worst:.3g} relative: scored against the file itself")
        return None
    values = {q: got[q][:, :n] for q in ("h", "u", "v", "zeta") if q in got}
    hs = None if got.get("hs") is None else got["hs"][:n]
    ref = _on_run_points(run, src.path, src.attrs, np.asarray(days), values, hs, src.groups,
                         src.nonfinite)
    notes.append(f"reference: the exact solution of {solver.describe(_identity(src.attrs))[16:]} at "
                 f"the run's {run.grid} points (checked against {src.path} to {worst:.1e})")
    return Comparison(run, ref, src, [(i, k) for k, (i, _) in enumerate(pairs)], EXACT, notes)


def _remapped(run, src, run_indices, notes) -> Comparison:
    if run.cells or src.cells or not src.grid.startswith("regular") or not run.area.size:
        fields.same_grid(run, src)   # raises: nothing to remap
    notes.append(f"run on the {run.grid} grid remapped to the reference's {src.grid} grid "
                 f"(first-order conservative, exact cell overlaps: validate/sphsw_validate/files/remap.py); its "
                 f"error is measured and reported as interpolation_error")
    original = run
    run = fields.remapped(run, src)
    pairs = _time_pairs(run, src, run_indices)
    return Comparison(run, src, src, pairs, REMAP, notes, measured=[], original=original)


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


def _measure_remap(cmp: Comparison, height_ref, with_wind: bool, with_zeta: bool) -> list[dict]:
    """The fallback remap's own error at each scored time: the reference
    interpolated (bicubic) to the run's own points, remapped back to the
    reference's grid as the run was, against the reference; the nine norms
    (None where not scored)."""
    orig, ref = cmp.original, cmp.ref
    r = remap.Remap(orig.lat_edges, orig.lon_edges, ref.lat_edges, ref.lon_edges)
    lat, lon = orig.points
    shape = orig.area.shape

    def there_and_back(values):
        at = interpolate.cubic(values, ref.lat, ref.lon, lat.ravel(), lon.ravel()).reshape(shape)
        return r(at)

    out = []
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        for _, j in cmp.pairs:
            row = {f"{n}_{q}": None for q in ("h", "wind", "zeta") for n in ("l1", "l2", "linf")}
            quantities = [("h", there_and_back(height_ref[j]), height_ref[j])]
            if with_wind:
                u, v = ref.fields["u"][j], ref.fields["v"][j]
                quantities.append(("wind", (there_and_back(u), there_and_back(v)), (u, v)))
            if with_zeta:
                z = ref.fields["zeta"][j]
                quantities.append(("zeta", there_and_back(z), z))
            for q, a, b in quantities:
                for n, value in _norm_row(q, a, b, ref.area).items():
                    row[f"{n}_{q}"] = value
            out.append(row)
    return out


def _uncertainty(per_time: list[dict], cmp: Comparison, notes: list[str]) -> None:
    """Each row's reference and interpolation errors (uncertainty.py): 0 for a
    reference at the run's points, the measured error of the remap otherwise."""
    src = cmp.source or cmp.ref
    said = set()
    for k, row in enumerate(per_time):
        errors, note = uncertainty.reference_errors(src, row["time_days"])
        interpolation = cmp.measured[k] if cmp.measured is not None else uncertainty.exact_interpolation()
        uncertainty.add(row, errors, interpolation)
        if note and note not in said:
            notes.append(note)
            said.add(note)


def _time_pairs(run: FieldFile, ref: FieldFile, run_indices: list[int]) -> list[tuple[int, int]]:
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


def _norm_row(q: str, run_vals, ref_vals, area) -> dict:
    if q == "wind":
        return norms.vector(*run_vals, *ref_vals, area, "wind")
    return norms.scalar(run_vals, ref_vals, area, q)


def _norms_per_time(run: FieldFile, ref: FieldFile, pairs, height, height_ref,
                    with_wind: bool, with_zeta: bool, measured: list | None = None,
                    cmp: Comparison | None = None) -> list[dict]:
    """The nine norms (NORM_KEYS) at each scored time; None where not computed."""
    per_time = []
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        for i, j in pairs:
            row = {"time_days": float(run.days[i])}
            quantities = [("h", height[i], height_ref[j])]
            if with_wind:
                quantities.append(("wind", (run.fields["u"][i], run.fields["v"][i]),
                                   (ref.fields["u"][j], ref.fields["v"][j])))
            if with_zeta:
                quantities.append(("zeta", run.fields["zeta"][i], ref.fields["zeta"][j]))
            for q in ("h", "wind", "zeta"):
                for n in ("l1", "l2", "linf"):
                    row[f"{n}_{q}"] = None
            for q, a, b in quantities:
                for n, value in _norm_row(q, a, b, run.area).items():
                    row[f"{n}_{q}"] = value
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
