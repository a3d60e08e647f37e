"""`sphsw-validate history [FOLDER ...]`: every figure of the campaigns
and comparisons kept under the folders (default reports/) against commit,
printed as a table per figure, as CSV, or plotted (points.py says which
figures a metrics.json and a compare.json give).

Exit status: 0 the history was printed; 2 bad input (a folder that is not
there, a file that is not a campaign's metrics.json or a compare.json, a
--figure that matches nothing, no metrics under the folders).
"""

from __future__ import annotations

import sys
from pathlib import Path

from .. import locations
from . import output, plot, points


def add_parser(sub) -> None:
    p = sub.add_parser(
        "history", help="every figure of the kept campaigns and compares against commit",
        description="Read every campaign's metrics.json and every comparison's compare.json "
                    "under the folders (recursively) and print each figure (a campaign's wall "
                    "and core-seconds, its runs by status, each run's l2(h) and "
                    "core-seconds; a comparison's core-seconds ratio and runs by class) "
                    "against commit: commit date (where git knows the commit), tier, value, "
                    "when it was measured and on what machine, ordered by commit date.",
        epilog="Exit status: 0 printed, 2 bad input or no metrics under the folders.")
    p.add_argument("folders", metavar="FOLDER", nargs="*",
                   help="report folders or folders of them, or metrics.json / compare.json "
                        "files (default reports/)")
    p.add_argument("--figure", metavar="GLOB", action="append",
                   help="only the figures matching GLOB, case-insensitive (repeatable), e.g. "
                        "'W2*l2_h', 'standard wall_seconds', '* runs PASS'")
    p.add_argument("--list", action="store_true", help="list the figures, with their points")
    p.add_argument("--csv", action="store_true",
                   help="one CSV of every chosen point instead of the tables")
    p.add_argument("--plot", metavar="FILE.png",
                   help="also plot each chosen figure against commit (at most "
                        f"{plot.MAX_FIGURES} figures)")


def main(a) -> int:
    folders = [Path(f) for f in a.folders] or [locations.work_dir() / "reports"]
    figures = output.select(output.by_figure(points.collect(folders)), a.figure)
    if a.plot:
        plot.plot(figures, Path(a.plot))
    if a.list:
        sys.stdout.write(output.listing(figures))
    elif a.csv:
        sys.stdout.write(output.csv_text(figures))
    else:
        sys.stdout.write(output.tables(figures))
    if a.plot and not a.csv:
        print(f"plot: {a.plot}")
    return 0
