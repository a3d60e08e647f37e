"""The subcommands that score field files: `score` (one run's metrics as
JSON), `convergence` (a table over a resolution ladder) and `find-reference`
(the stored reference a run would be scored against).

Exit status: 0 verdict PASS, 1 verdict FAIL (the JSON is still printed),
2 bad input.
"""

from __future__ import annotations

import json

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import fields, reference
from . import convergence, score

EXIT_PASS, EXIT_FAIL = 0, 1


def add_parsers(sub) -> None:
    s = sub.add_parser("score", help="one run's norms, drifts, cost and verdict as JSON",
                       description="Print one run's metrics as JSON: l1/l2/linf of h, wind "
                                   "(and zeta where referenced) at the last output time or "
                                   "--time-days, per output time, invariant drifts, cost, "
                                   "stability verdict and provenance.")
    s.add_argument("run", metavar="RUN.nc", help="run (or any field) file to score")
    s.add_argument("--reference", metavar="REF.nc",
                   help="reference field file (default: looked up under reference/ "
                        "from the run's case, alpha and perturbed attributes)")
    s.add_argument("--reference-dir", metavar="DIR",
                   help="where to look up references (default ./reference)")
    s.add_argument("--time-days", metavar="D", type=float,
                   help="score only the output at day D (default: every run output time, "
                        "headline numbers at the last); the day of a file without time")
    s.add_argument("--var", metavar="h=NAME,u=NAME,v=NAME",
                   help="the run file's variable names for h (depth), u, v, zeta, hs, for "
                        "another model's output (default: the names themselves)")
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



def score_main(a) -> int:
    names = fields.parse_names(a.var)
    result = score.jsonable(score.score(a.run, a.reference, a.time_days, a.reference_dir, names))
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
