"""The campaign's third step: each finished run scored against its
reference and given its status (metrics/verdict.py lists the statuses and
works out the cases' and the campaign's verdicts from them).

Catalog thresholds ([thresholds] of a case: a limit per metric key, e.g.
l2_h) apply, as the catalog says, to the last output time of an SPH run at
N = thresholds.particles over the variant's full run length; for other runs
they are reported as not applicable.
"""

from __future__ import annotations

from pathlib import Path

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import reference
from ..metrics import score
from ..metrics.verdict import SCORED_KEYS
from .planned_run import DAYS_TOL, Run, days_csv

# sphsw's exit status for a run it stopped as unstable (NaN, h <= 0, ...):
# an invalid result (FAIL), not a crash (ERROR).
EXIT_UNSTABLE = 3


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
           "method": r.method, "resolution": r.resolution, "n": r.n, "days": r.days,
           "output_days": r.output_days, "ranks": runner.ranks if r.method == "sph" else 1,
           "run_folder": str(r.folder), "run_file": str(r.run_file),
           "command": rec.get("command"), "reused": rec.get("reused", False),
           "wall_seconds_measured": rec.get("wall_seconds_measured"),
           "reference_kind": r.reference_kind, "reasons": [], "notes": [],
           **{k: None for k in SCORED_KEYS}}
    xfail = expected_failure(r)
    row["expected_failure"] = xfail
    row["run_log"] = str(r.folder / "run.log")
    order = r.catalog.get("thresholds", {}).get("order")
    row["expected_order"] = float(order) if order is not None and r.method == "sph" else None
    # The catalog's [saturates] table: this method's ladder is expected not to
    # converge, and why (metrics/convergence.py).
    row["saturates"] = (r.catalog.get("saturates") or {}).get(r.method)
    if rec.get("exit_status") == EXIT_UNSTABLE and r.method == "sph":
        row.update(status="FAIL", verdict="FAIL")
        row["reasons"].append(f"unstable: {rec.get('error', 'exit status 3')}")
        return finish_status(row, xfail)
    if rec.get("exit_status") != 0:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to run: {rec.get('error', 'unknown error')}")
        return finish_status(row, xfail)
    row["extra_args"] = list(r.extra_args)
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
            ref = reference.find({"case": r.case, **row["variant_parameters"]}, reference_dir,
                                 run_days=r.output_days)
        header = reference._header(Path(ref))
        missing = [d for d in r.output_days
                   if header is None or not any(abs(d - t) <= TIME_TOL_DAYS for t in header[1])]
        if missing:
            raise ValidationError(f"reference {ref} has no output at day(s) "
                                  f"{days_csv(missing)}")
    except ValidationError as e:
        row.update(status="NOREF", verdict=None)
        row["notes"].append(f"not scored: {e}")
        cost_only(row, r)
        return finish_status(row, xfail)
    try:
        s = score.jsonable(score.score(r.run_file, ref))
    except ValidationError as e:
        row.update(status="ERROR", verdict=None)
        row["reasons"].append(f"failed to score: {e}")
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


def cost_only(row: dict, r: Run) -> None:
    try:
        import netCDF4
        with netCDF4.Dataset(r.run_file) as d:
            for k in ("wall_seconds", "core_seconds", "steps"):
                row[k] = float(d.getncattr(k)) if k in d.ncattrs() else None
            row["provenance"] = {k: score.jsonable(d.getncattr(k))
                                 for k in score.PROVENANCE_KEYS if k in d.ncattrs()}
    except OSError:
        pass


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
