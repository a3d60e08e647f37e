"""The subcommands that score field files: `score` (one run's metrics as
JSON), `convergence` (a table over a resolution ladder) and `find-reference`
(the stored reference a run would be scored against).

Exit status: 0 verdict PASS (valid), 1 verdict FAIL (the JSON is still
printed), 2 bad input.
"""

from __future__ import annotations

import argparse
import json

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import fields, reference, solver
from . import convergence, score

EXIT_PASS, EXIT_FAIL = 0, 1


def add_parsers(sub) -> None:
    s = sub.add_parser(
        "score", help="one run's norms, drifts, cost and verdicts as JSON",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Print one run's metrics as JSON: l1/l2/linf of h, wind (and zeta where "
                    "referenced) at the last output time or --time-days, per output time, "
                    "the instruments' uncertainty, invariant drifts, cost, verdicts and "
                    "provenance. The reference is evaluated at the file's own points: the "
                    "exact solution (--case, or an analytic reference), a spectral "
                    "reference's synthesis from its coefficients; else the file is remapped "
                    "to the reference's grid and the remap's own error is measured.",
        epilog="Three verdicts, kept apart:\n"
               "  verdict, valid       PASS/true: the run is valid (finished, finite, h within\n"
               "                       its bounds, every norm and drift finite). Not accuracy.\n"
               "  within_catalog_threshold  true/false: the errors against the catalog's\n"
               "                       [thresholds] for the case; null when none apply.\n"
               "  at_reference_accuracy     true: every error within twice the instruments'\n"
               "                       uncertainty (reference error + interpolation error):\n"
               "                       a figure not to rank; null when unknown.\n"
               "Exit status: 0 valid, 1 not valid (the JSON is still printed), 2 bad input.")
    s.add_argument("run", metavar="RUN.nc", help="run (or any model's field) file to score")
    s.add_argument("--reference", metavar="REF.nc",
                   help="reference field file (default: looked up under reference/ "
                        "from the run's case, alpha and perturbed attributes)")
    s.add_argument("--reference-dir", metavar="DIR",
                   help="where to look up references (default ./reference)")
    s.add_argument("--case", metavar="ID",
                   help="score against the case's exact solution evaluated at the file's points "
                        "(sphsw reference --points), no reference file: a case with an exact "
                        "solution (W1, W2, W3, W4, LSB, GAL unperturbed)")
    s.add_argument("--alpha", metavar="A", type=float, help="with --case: the variant's alpha [rad]")
    s.add_argument("--perturbed", action="store_true", help="with --case: the perturbed variant")
    s.add_argument("--variant", metavar="NAME", help="with --case: a catalog variant by name")
    s.add_argument("--time-days", metavar="D", type=float,
                   help="score only the output at day D (default: every run output time, "
                        "headline numbers at the last); the day of a file without time")
    s.add_argument("--start-date", metavar="DATE",
                   help="the date of the case's t = 0 in the file's time units (default: "
                        "2000-01-01 00:00:00, the file contract's nominal date)")
    s.add_argument("--var", metavar="h=NAME,u=NAME,v=NAME",
                   help="the run file's variables: h (fluid depth) or surface (free surface "
                        "h + hs), u, v, zeta, hs (topography, added to a depth h only when "
                        "named); default: the contract's names, else CF standard names")
    s.add_argument("--indent", type=int, default=2, help="JSON indent (default 2)")

    c = sub.add_parser("convergence", help="convergence table over a resolution ladder",
                       description="Score each run (against the same reference) and print "
                                   "a convergence table of one measure as JSON.")
    c.add_argument("runs", metavar="RUN.nc", nargs="+", help="runs of one case at several resolutions")
    c.add_argument("--measure", default="l2_h", choices=score.NORM_KEYS,
                   help="which error to tabulate (default l2_h)")
    c.add_argument("--reference", metavar="REF.nc", help="reference for every run")
    c.add_argument("--reference-dir", metavar="DIR", help="where to look up references")
    c.add_argument("--time-days", metavar="D", type=float, help="output time (default: last)")
    c.add_argument("--indent", type=int, default=2, help="JSON indent (default 2)")

    f = sub.add_parser("find-reference", help="print the reference file a run would be scored against")
    f.add_argument("run", metavar="RUN.nc")
    f.add_argument("--reference-dir", metavar="DIR")



def _case(a) -> dict | None:
    if a.case is None:
        if a.alpha is not None or a.perturbed or a.variant:
            raise ValidationError("--alpha, --perturbed and --variant go with --case")
        return None
    if a.reference:
        raise ValidationError("give --case or --reference, not both")
    return {"case": a.case, "alpha": a.alpha, "perturbed": 1 if a.perturbed else None,
            "variant": a.variant}


def _catalog() -> list | None:
    try:
        return solver.catalog()
    except ValidationError:
        return None   # no solver: the catalog's thresholds are not judged (the JSON says so)


def score_main(a) -> int:
    names = fields.parse_names(a.var) or None
    result = score.jsonable(score.score(a.run, a.reference, a.time_days, a.reference_dir, names,
                                        case=_case(a), start_date=a.start_date,
                                        catalog=_catalog()))
    print(json.dumps(result, indent=a.indent, allow_nan=False))
    return EXIT_PASS if result["verdict"] == "PASS" else EXIT_FAIL


def convergence_main(a) -> int:
    entries, runs, case = [], [], None
    for path in a.runs:
        r = score.score(path, a.reference, a.time_days, a.reference_dir)
        if case is not None and (r["case"], r["variant"]) != case:
            raise ValidationError(f"{path} is {r['case']} {r['variant']}, not {case[0]} {case[1]}")
        case = (r["case"], r["variant"])
        if runs and abs(r["time_days"] - runs[0]["time_days"]) > TIME_TOL_DAYS:
            raise ValidationError(f"{path} is scored at day {r['time_days']:g}, the first run at "
                                  f"day {runs[0]['time_days']:g}; give --time-days")
        if r["resolution"] is None:
            raise ValidationError(f"{path}: no 'resolution' attribute")
        value = r[a.measure]
        if value is None and a.measure.endswith("_zeta"):
            raise ValidationError(f"{path}: {a.measure} not available (no zeta in run or reference)")
        entries.append((r["resolution"], float("nan") if value is None else value))
        runs.append({"run": path, "resolution": r["resolution"], "verdict": r["verdict"],
                     "time_days": r["time_days"], "core_seconds": r["core_seconds"]})
    table = convergence.table(entries, a.measure)
    table["case"], table["variant"], table["runs"] = case[0], case[1], runs
    bad_runs = [x["run"] for x in runs if x["verdict"] != "PASS"]
    if bad_runs:
        table["reasons"].append(f"runs with verdict FAIL: {', '.join(bad_runs)}")
        table["pass"] = False
    print(json.dumps(score.jsonable(table), indent=a.indent, allow_nan=False))
    return EXIT_PASS if table["pass"] else EXIT_FAIL


def find_reference_main(a) -> int:
    run = fields.read(a.run)
    print(reference.find(run.attrs, a.reference_dir, run_days=list(run.days), exclude=run.path))
    return EXIT_PASS
