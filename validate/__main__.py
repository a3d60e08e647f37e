"""Command line: python3 -m validate {score,convergence,find-reference,campaign,report,
                                     compare,bitwise} ...

Exit status: 0 verdict PASS, 1 verdict FAIL (the JSON is still printed),
2 bad input or usage (one line on stderr, nothing on stdout).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from . import campaign, convergence, reference, score
from .constants import TIME_TOL_DAYS
from .errors import ValidationError
from .version import version_text

EXIT_PASS, EXIT_FAIL, EXIT_INPUT = 0, 1, 2


class OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr and exit status 2 (argparse's own
    print the whole usage first); subcommands' parsers are of this class too."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message} (see --help)\n")


def _parser(prog: str = "python3 -m validate") -> argparse.ArgumentParser:
    p = OneLineParser(
        prog=prog,
        description="Score sphsw field files against references "
                    "(Williamson et al. 1992, sec. 4). Talks to the solver only through files.",
        epilog="Exit status: 0 PASS, 1 FAIL (JSON still printed), 2 bad input.")
    p.add_argument("--version", action="version", version=version_text(prog),
                   help="version, git commit and where the code comes from")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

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

    campaign.add_parser(sub)
    from . import report
    report.add_parser(sub)
    from . import bitwise, compare
    compare.add_parser(sub)
    bitwise.add_parser(sub)
    from . import wave_phase
    wave_phase.add_parser(sub)
    return p


def _score(a) -> int:
    from . import fields
    names = fields.parse_names(a.var)
    result = score.jsonable(score.score(a.run, a.reference, a.time_days, a.reference_dir, names))
    print(json.dumps(result, indent=a.indent, allow_nan=False))
    return EXIT_PASS if result["verdict"] == "PASS" else EXIT_FAIL


def _convergence(a) -> int:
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


def _find(a) -> int:
    from . import fields
    run = fields.read(a.run)
    print(reference.find(run.attrs, a.reference_dir, run_days=list(run.days), exclude=run.path))
    return EXIT_PASS


def _report(a) -> int:
    from . import report
    return report.main(a)


def _compare(a) -> int:
    from . import compare
    return compare.main(a)


def _wave_phase(a) -> int:
    from . import wave_phase
    return wave_phase.main(a)


def _bitwise(a) -> int:
    from . import bitwise
    return bitwise.main(a)


def main(argv=None, prog: str = "python3 -m validate") -> int:
    a = _parser(prog).parse_args(argv)
    try:
        return {"score": _score, "convergence": _convergence, "find-reference": _find,
                "campaign": campaign.main, "report": _report, "compare": _compare,
                "bitwise": _bitwise, "wave-phase": _wave_phase}[a.command](a)
    except ValidationError as e:
        print(f"validate: {e}", file=sys.stderr)
        return EXIT_INPUT
    except Exception as e:  # a malformed file can upset netCDF4/numpy in other ways
        if os.environ.get("VALIDATE_DEBUG"):
            raise
        msg = " ".join(f"{type(e).__name__}: {e}".split())
        print(f"validate: unexpected error (set VALIDATE_DEBUG=1 for a traceback): {msg}",
              file=sys.stderr)
        return EXIT_INPUT


def console() -> None:
    """The `sphsw-validate` command."""
    sys.exit(main(prog="sphsw-validate"))


if __name__ == "__main__":
    sys.exit(main())
