"""The campaign's third step: each finished run scored against its
reference and given its status (metrics/verdict.py lists the statuses and
works out the cases' and the campaign's verdicts from them).

Catalog thresholds ([thresholds] of a case: a limit per metric key, e.g.
l2_h) apply, as the catalog says, to the last output time of an SPH run at
N = thresholds.particles over the variant's full run length; for other runs
they are reported as not applicable.

Runs of a named scheme preset (tiers.toml `schemes`, e.g. the seed paper's
purely Lagrangian `paper`) are a method measured beside the default, not
judged: the catalog's thresholds, set for the default scheme, do not apply
(thresholds_for); the row says `judged: false`, and its FAIL (an invalid
result, or a blow-up: sphsw's exit status 3) fails neither its case nor
the campaign (metrics/verdict.py). A blow-up of any SPH run is recorded as
`blow_up`: the step and day it blew up at and why (the solver's line on
stderr), the last good state's file and its `incomplete` attribute, and the
last day that state reached.
"""

from __future__ import annotations

import re
from pathlib import Path

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import integrity, isolated, reference
from ..metrics import score
from ..metrics.verdict import SCORED_KEYS
from .planned_run import DAYS_TOL, Run, days_csv

# sphsw's exit status for a run it stopped as unstable (NaN, h <= 0, ...):
# an invalid result (FAIL), not a crash (ERROR).
EXIT_UNSTABLE = 3

# sphsw's line for a blow-up (solver/cli/run_command.cpp, report_blow_up):
# "sphsw: unstable: step 1234, day 5.67: particle 17: depth h = -3 (must be > 0); ..."
_UNSTABLE_LINE = re.compile(r"sphsw: unstable: step (\d+), day ([0-9.eE+-]+): ([^;]*)")


def blow_up(r: Run, rec: dict) -> dict:
    """When and why an SPH run blew up (exit status 3): from its log (the solver's
    line) and its last good state's file (attribute `incomplete`, last output day)."""
    from .execute import last_good_file
    out = {"step": None, "day": None, "why": None, "last_good_file": None,
           "incomplete": None, "last_good_day": None}
    try:
        text = (r.folder / "run.log").read_text(errors="replace")
    except OSError:
        text = rec.get("error") or ""
    m = _UNSTABLE_LINE.search(text)
    if m:
        out.update(step=int(m.group(1)), day=float(m.group(2)), why=m.group(3).strip())
    else:
        out["why"] = rec.get("error") or "exit status 3"
    f = last_good_file(r)
    if f.is_file():
        out["last_good_file"] = str(f)
        try:
            out.update(isolated.call(_last_good, str(f), files=[f]))
        except ValidationError as e:
            out["incomplete"] = f"unreadable: {e}"
    return out


def _last_good(path: str) -> dict:
    """In a child: the last good state's `incomplete` attribute and its last day."""
    import netCDF4
    with netCDF4.Dataset(path) as d:
        inc = d.getncattr("incomplete") if "incomplete" in d.ncattrs() else None
        day = None
        if "time" in d.variables and d.variables["time"].size:
            day = float(d.variables["time"][-1]) / 86400.0
        return {"incomplete": None if inc is None else str(inc), "last_good_day": day}


def blow_up_text(b: dict) -> str:
    """"blew up at day 8.31 (step 2210): particle 17: depth h = -3 (must be > 0)"."""
    when = (f"day {b['day']:g} (step {b['step']})" if b.get("day") is not None
            else "an unknown day")
    return f"blew up at {when}: {b.get('why') or 'exit status 3'}"


def thresholds_for(r: Run) -> tuple[dict, str | None]:
    """(limits applicable to this run, why not applicable or None)."""
    th = dict(r.catalog.get("thresholds", {}))
    th.pop("expected_failure", None)
    th.pop("order", None)          # the expected convergence order (tables.py), not a limit
    at_n = th.pop("particles", None)
    if not th:
        return {}, "no thresholds in the catalog"
    if r.method != "sph":
        return {}, "thresholds are for SPH runs"
    if r.measured_only:
        return {}, (f"the catalog's thresholds judge the default scheme; the {r.scheme} scheme "
                    f"is measured, not judged")
    if r.variant.get("judged") is False:
        return {}, "the catalog's thresholds do not judge this variant"
    if at_n is not None and int(at_n) != r.n:
        return {}, f"thresholds at N{int(at_n)}"
    if abs(r.days - float(r.variant["days"])) > DAYS_TOL:
        return {}, f"thresholds at day {float(r.variant['days']):g}"
    return th, None


def expected_failure(r: Run) -> str | None:
    return r.catalog.get("thresholds", {}).get("expected_failure") or None


def score_run(r: Run, rec: dict, runner, reference_dir: Path) -> dict:
    row = {"case": r.case, "variant": r.variant["name"], "group": r.group, "variant_parameters":
           {k: r.variant[k] for k in ("alpha", "perturbed") if k in r.variant},
           "method": r.method, "scheme": r.scheme, "judged": not r.measured_only,
           "resolution": r.resolution, "n": r.n, "days": r.days,
           "output_days": r.output_days,
           # the ranks that made the run (a reused run may be of another --ranks)
           "ranks": rec.get("ranks") or (runner.ranks if r.method == "sph" else 1),
           "run_folder": str(r.folder), "run_file": str(r.run_file),
           "command": rec.get("command"), "reused": rec.get("reused", False),
           "wall_seconds_measured": rec.get("wall_seconds_measured"),
           "reference_kind": r.reference_kind, "reasons": [], "notes": [],
           **{k: None for k in SCORED_KEYS}}
    # the catalog's expected-failure marks are the default scheme's
    xfail = None if r.measured_only else expected_failure(r)
    row["expected_failure"] = xfail
    row["run_log"] = str(r.folder / "run.log")
    order = r.catalog.get("thresholds", {}).get("order")
    row["expected_order"] = float(order) if order is not None and r.method == "sph" else None
    # The catalog's [saturates] table: this method's ladder is expected not to
    # converge, and why (metrics/convergence.py).
    row["saturates"] = (r.catalog.get("saturates") or {}).get(r.method)
    if rec.get("exit_status") == EXIT_UNSTABLE and r.method == "sph":
        row.update(status="FAIL", verdict="FAIL")
        row["blow_up"] = b = blow_up(r, rec)
        row["run_digest"] = rec.get("run_digest")
        row["reasons"].append(f"unstable: {blow_up_text(b)}" if b.get("day") is not None
                              else f"unstable: {rec.get('error', 'exit status 3')}")
        if b.get("incomplete"):
            row["notes"].append(f"last good state ({Path(b['last_good_file']).name}"
                                + (f", day {b['last_good_day']:g}" if b.get("last_good_day")
                                   is not None else "") + f"): {b['incomplete']}")
        return finish_status(row, None if r.measured_only else xfail)
    if rec.get("exit_status") != 0:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to run: {rec.get('error', 'unknown error')}")
        return finish_status(row, xfail)
    row["extra_args"] = list(r.extra_args)
    row["run_digest"] = rec.get("run_digest")
    row["run_file_sha256"] = rec.get("run_file_sha256")
    if rec.get("changed"):
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"not scored: {rec['changed']}")
        return finish_status(row, xfail)
    try:
        if r.reference_run is not None:
            # a group's own spectral run over the same days (run_groups.py)
            ref = r.reference_run.run_file
            if not ref.exists():
                raise ValidationError(f"its reference run {r.reference_run.label} has no "
                                      f"run file (it failed or was not run)")
        elif r.reference_kind == "analytic":
            ref = runner.analytic_reference(r)
        else:
            ref = None
    except ValidationError as e:
        return not_scored(row, r, xfail, str(e))
    if ref is None:
        # the stored reference, found in a child too: its candidates' headers are read
        try:
            ref = isolated.call(_find_stored, r.case, row["variant_parameters"],
                                r.variant.get("name") if r.variant.get("parameters") else None,
                                str(reference_dir), list(r.output_days),
                                _parameter_names(r.catalog),
                                files=sorted(Path(reference_dir).rglob(f"{r.case}*.nc"))
                                if Path(reference_dir).is_dir() else [])
        except ValidationError as e:
            return not_scored(row, r, xfail, str(e))
    # Every netCDF file is read in a child process: a corrupt file that stops
    # the HDF5 library (SIGABRT, SIGSEGV) is this run's ERROR, not the
    # campaign's end (issue 37, defect 9; files/isolated.py).
    try:
        got = isolated.call(_find_and_score, r.case, row["variant_parameters"],
                            r.variant.get("name") if r.variant.get("parameters") else None,
                            str(r.run_file), None if ref is None else str(ref),
                            str(reference_dir), list(r.output_days),
                            files=[r.run_file, ref])
    except ValidationError as e:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to score: {e}")
        return finish_status(row, xfail)
    row["reference_sha256"] = got.get("reference_sha256")
    if got["kind"] == "noref":
        row.update(got.get("cost") or {})
        return not_scored(row, r, xfail, got["why"])
    s = got["score"]
    stored = (s.get("provenance") or {}).get("run_digest")
    if rec.get("run_digest_in_file") and stored != rec.get("run_digest"):
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"not scored: {r.run_file} records run_digest {stored!r}, not this "
                              f"run's {rec.get('run_digest')}: it is not the result of these inputs")
        return finish_status(row, xfail)
    for k in SCORED_KEYS:
        row[k] = s.get(k)
    row["reasons"] += s["reasons"]
    row["notes"] += s["notes"]
    if r.catalog.get("physics", {}).get("forcing"):
        # The catalog says the case has source terms (W4): its invariants are
        # not conserved by the equations, so their drifts are reported as
        # measures of the run, not of conservation (docs/user/cases.md, "W4").
        row["forced"] = True
        row["notes"].append("forced case (catalog physics.forcing): the invariants' drifts include "
                            "what the sources add; not a conservation measure")
    limits, why = thresholds_for(r)
    row["thresholds"] = limits
    row["thresholds_note"] = why
    missed = []
    for k, lim in limits.items():
        val = s.get(k)
        if val is None or not (abs(val) <= lim):
            missed.append(f"{k} = {val if val is None else f'{val:.3g}'} > {lim:g}")
    row["thresholds_missed"] = missed
    row["reasons"] += [f"threshold: {m}" for m in missed]
    row["status"] = "PASS" if s["verdict"] == "PASS" and not missed else "FAIL"
    return finish_status(row, xfail)


def not_scored(row: dict, r: Run, xfail: str | None, why: str) -> dict:
    """A run with nothing scored is an ERROR with the reason, never a PASS
    (issue 37: it was NOREF, which a campaign counted as passing)."""
    row.update(status="ERROR", verdict=None)
    row["reasons"].append(f"not scored: {why}")
    return finish_status(row, xfail)


def cost_of(run_file: str) -> dict:
    """The cost and provenance attributes of a run file (in the child)."""
    out = {}
    try:
        import netCDF4
        with netCDF4.Dataset(run_file) as d:
            for k in ("wall_seconds", "core_seconds", "steps"):
                out[k] = float(d.getncattr(k)) if k in d.ncattrs() else None
            out["provenance"] = {k: score.jsonable(d.getncattr(k))
                                 for k in score.PROVENANCE_KEYS if k in d.ncattrs()}
    except (OSError, RuntimeError, ValueError, TypeError):
        pass
    return out


def _parameter_names(entry: dict) -> list[str]:
    names = set((entry.get("parameters") or {}).keys())
    for v in entry.get("variants", []):
        names |= set((v.get("parameters") or {}).keys())
    return sorted(names)


def _find_stored(case: str, parameters: dict, variant: str | None, reference_dir: str,
                 output_days: list[float], names: list[str]) -> str:
    """In a child process: the run's stored reference (case, variant, parameters)."""
    return str(reference.find({"case": case, **parameters,
                               **({"variant": variant} if variant else {})},
                              reference_dir, run_days=output_days, parameters=names))


def _find_and_score(case: str, parameters: dict, variant: str | None, run_file: str,
                    ref: str, reference_dir: str, output_days: list[float]) -> dict:
    """In a child process (files/isolated.py): the check that the reference
    covers the output days, and the score; {"kind": "noref", "why"} or
    {"kind": "scored", "score", "reference_sha256"}."""
    try:
        header = reference._header(Path(ref))
        if header is None:
            raise ValidationError(f"reference {ref} is not a readable netCDF file")
        missing = [d for d in output_days
                   if not any(abs(d - t) <= TIME_TOL_DAYS for t in header[1])]
        if missing:
            raise ValidationError(f"reference {ref} has no output at day(s) "
                                  f"{days_csv(missing)}")
    except ValidationError as e:
        return {"kind": "noref", "why": str(e), "cost": cost_of(run_file)}
    s = score.jsonable(score.score(run_file, ref))
    return {"kind": "scored", "score": s,
            "reference_sha256": s.get("reference_sha256")
            or (integrity.sha256_file(ref) if Path(ref).is_file() else None)}


def finish_status(row: dict, xfail: str | None) -> dict:
    """Expected failures: FAIL -> XFAIL; PASS -> XPASS only where the catalog's
    thresholds applied (a valid run outside them stays PASS, with the note).
    ERROR stays ERROR: a crash is not the expected failure of a scheme."""
    if xfail:
        if row["status"] == "FAIL":
            row["status"] = "XFAIL"
        elif row["status"] == "PASS" and row.get("thresholds"):
            row["status"] = "XPASS"
        row["notes"].append(f"expected failure (catalog): {xfail}")
    return row
