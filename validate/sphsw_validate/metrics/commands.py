"""The subcommands that score field files: `score` (one run's metrics as
JSON), `convergence` (a table over a resolution ladder) and `find-reference`
(the stored reference a run would be scored against).

Exit status: 0 verdict PASS (valid), 1 verdict FAIL (the JSON is still
printed), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..constants import TIME_TOL_DAYS
from ..errors import ValidationError
from ..files import fields, isolated, reference, solver
from . import convergence, score, uncertainty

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
    _common(s)

    c = sub.add_parser(
        "convergence", help="convergence table over a resolution ladder",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Score each run against the same reference (the options of score) and "
                    "print a convergence table of one measure as JSON: the observed order "
                    "between neighbours and by least squares, over the rungs above the "
                    "instruments' floor (twice the uncertainty of the measure: the "
                    "reference's own error plus the scoring's).",
        epilog="Resolution: each file's label is --labels, else its 'resolution' attribute, "
               "else its file name; a name only. The spacing: from each file's grid "
               "(sqrt of its mean cell area, sqrt(4 pi a^2 / points) for a global grid) "
               "when the files' grids differ, from N<particles> / T<truncation> labels when "
               "they are all on one grid (--spacing to choose).\n"
               "Verdict: round-off (errors <= 1e-12), at reference accuracy (fewer than two "
               "rungs above the floor), not converging, pass / FAIL (--expected-order), "
               "measured.\nExit status: 0 pass, 1 FAIL or not converging, 2 bad input.")
    c.add_argument("runs", metavar="RUN.nc", nargs="+", help="runs of one case at several resolutions")
    c.add_argument("--measure", default="l2_h", choices=score.NORM_KEYS,
                   help="which error to tabulate (default l2_h)")
    _common(c)
    c.add_argument("--labels", metavar="L1,L2,...",
                   help="the runs' resolution labels, in the order of the files (e.g. "
                        "4deg,2deg,1deg; default: each file's 'resolution' attribute, else "
                        "its file name)")
    c.add_argument("--spacing", choices=convergence.SPACING_CHOICES, default="auto",
                   help="the rungs' spacing from their grids or from their N.../T... labels "
                        "(default auto: the grids when they differ)")
    c.add_argument("--expected-order", metavar="P", type=float,
                   help="judge the least-squares order: pass at P - 0.5 or above")

    f = sub.add_parser("find-reference", help="print the reference file a run would be scored against")
    f.add_argument("run", metavar="RUN.nc")
    f.add_argument("--reference-dir", metavar="DIR")


def _common(s) -> None:
    """The options score and convergence share: the reference, the case, the file's time and names."""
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
                        "headline numbers at the last; convergence: the last); the day of a "
                        "file without time")
    s.add_argument("--start-date", metavar="DATE",
                   help="the date of the case's t = 0 in the file's time units (default: "
                        "2000-01-01 00:00:00, the file contract's nominal date)")
    s.add_argument("--var", metavar="h=NAME,u=NAME,v=NAME",
                   help="the run file's variables: h (fluid depth) or surface (free surface "
                        "h + hs), u, v, zeta, hs (topography, added to a depth h only when "
                        "named); default: the contract's names, else CF standard names")
    s.add_argument("--indent", type=int, default=2, help="JSON indent (default 2)")


def _case(a) -> dict | None:
    if a.case is None:
        if a.alpha is not None or a.perturbed or a.variant:
            raise ValidationError("--alpha, --perturbed and --variant go with --case")
        return None
    if a.reference:
        raise ValidationError("give --case or --reference, not both")
    return {"case": a.case, "alpha": a.alpha, "perturbed": 1 if a.perturbed else None,
            "variant": a.variant}


def catalog_or_none() -> list | None:
    try:
        return solver.catalog()
    except ValidationError:
        return None   # no solver: the catalog's thresholds are not judged (the JSON says so)


def _scored(*args, **kw) -> dict:
    return score.jsonable(score.score(*args, **kw))


def score_main(a) -> int:
    names = fields.parse_names(a.var) or None
    # read in a child process: a file that stops the HDF5 library (SIGABRT) is
    # "corrupt or unreadable", exit 2 (issue 37, defect 9: files/isolated.py)
    result = isolated.call(_scored, a.run, a.reference, a.time_days, a.reference_dir, names,
                           case=_case(a), start_date=a.start_date, catalog=catalog_or_none(),
                           files=[a.run, a.reference])
    print(json.dumps(result, indent=a.indent, allow_nan=False))
    return EXIT_PASS if result["verdict"] == "PASS" else EXIT_FAIL


def convergence_main(a) -> int:
    labels = None
    if a.labels is not None:
        labels = [x.strip() for x in a.labels.split(",")]
        if len(labels) != len(a.runs) or not all(labels):
            raise ValidationError(f"--labels gives {len(labels)} label(s) for {len(a.runs)} "
                                  f"file(s): one a file, in their order")
    names = fields.parse_names(a.var) or None
    case_opts, catalog = _case(a), None
    results = []
    for k, path in enumerate(a.runs):
        # in a child process, as score_main
        r = isolated.call(score.score, path, a.reference, a.time_days, a.reference_dir, names,
                          case=case_opts, start_date=a.start_date, catalog=catalog,
                          files=[path, a.reference])
        label = labels[k] if labels else (str(r["resolution"]).strip() if r["resolution"]
                                          not in (None, "") else Path(path).stem)
        results.append((path, label, r))
    table = convergence_table(results, a.measure, a.spacing, a.expected_order)
    print(json.dumps(score.jsonable(table), indent=a.indent, allow_nan=False))
    return EXIT_PASS if table["pass"] else EXIT_FAIL


def convergence_table(results, measure: str = "l2_h", spacing: str = "auto",
                      expected_order: float | None = None) -> dict:
    """The convergence table of scored runs [(path, label, score result)] of one case
    and variant at one day: each rung's floor from its uncertainty, the spacing from
    the grids or the labels (convergence.spacings). A run that is not valid fails it."""
    entries, runs, case = [], [], None
    for path, label, r in results:
        if case is not None and (r["case"], r["variant"]) != case:
            raise ValidationError(f"{path} is {r['case']} {r['variant']}, not {case[0]} {case[1]}")
        case = (r["case"], r["variant"])
        if runs and abs(r["time_days"] - runs[0]["time_days"]) > TIME_TOL_DAYS:
            raise ValidationError(f"{path} is scored at day {r['time_days']:g}, the first run at "
                                  f"day {runs[0]['time_days']:g}; give --time-days")
        value = r[measure]
        if value is None and measure.endswith("_zeta"):
            raise ValidationError(f"{path}: {measure} not available (no zeta in run or reference)")
        if value is None and measure.endswith("_wind"):
            raise ValidationError(f"{path}: {measure} not available (no wind in the file)")
        entries.append((label, float("nan") if value is None else value,
                        uncertainty.floor(r, measure)))
        runs.append({"run": path, "resolution": label, "verdict": r["verdict"],
                     "time_days": r["time_days"], "core_seconds": r["core_seconds"],
                     "grid": r["grid"], "grid_points": r["grid_points"],
                     "grid_spacing_km": r["grid_spacing_km"],
                     "reference_evaluation": r["reference_evaluation"]})
    by_grid = convergence.spacings([(x["resolution"], x["grid_points"], x["grid_spacing_km"])
                                    for x in runs], spacing)
    table = convergence.table(entries, measure, expected_order, spacings=by_grid)
    table["spacing_from"] = ("grid: sqrt(mean cell area) [km]" if by_grid is not None else
                             "label: N^-1/2 (particles) or 1/T (truncation)")
    table["case"], table["variant"], table["time_days"] = case[0], case[1], runs[0]["time_days"]
    table["runs"] = runs
    bad_runs = [x["run"] for x in runs if x["verdict"] != "PASS"]
    if bad_runs:
        table["reasons"].append(f"runs with verdict FAIL: {', '.join(bad_runs)}")
        table["pass"] = False
    return table


def _find(path: str, reference_dir) -> str:
    run = fields.read(path)
    return str(reference.find(run.attrs, reference_dir, run_days=list(run.days),
                              exclude=run.path))


def find_reference_main(a) -> int:
    print(isolated.call(_find, a.run, a.reference_dir, files=[a.run]))
    return EXIT_PASS
