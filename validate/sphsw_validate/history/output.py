"""What `validate history` prints: the figures chosen by --figure, and for
each a table of its points in commit order; or the same as one CSV; or the
list of figures.
"""

from __future__ import annotations

import csv
import datetime as dt
import fnmatch
import io

from ..errors import ValidationError
from .points import Point, instant

COLUMNS = ("commit", "committed (UTC)", "tier", "value", "vs prev.", "measured (UTC)", "machine",
           "source")
CSV_COLUMNS = ("figure", "commit", "commit_key", "committed", "tier", "value", "measured_utc",
               "machine", "source")


def by_figure(points: list[Point]) -> dict[str, list[Point]]:
    """Figure -> its points (in the points' order): the campaigns' and the
    compares' own figures first, then the runs', each group by name."""
    out: dict[str, list[Point]] = {}
    for p in points:
        out.setdefault(p.figure, []).append(p)
    runs_last = sorted(out, key=lambda f: (_is_run_figure(out[f][0]), f))
    return {f: out[f] for f in runs_last}


def _is_run_figure(p: Point) -> bool:
    return not (p.figure.startswith(p.tier + " ") or p.figure.startswith("compare "))


def select(figures: dict[str, list[Point]], patterns: list[str] | None) -> dict[str, list[Point]]:
    """The figures matching any of the globs (case-insensitive); all without any.
    A glob that matches nothing is an error, so that a typo is not an empty answer."""
    if not patterns:
        return figures
    chosen = {}
    for pattern in patterns:
        hits = [f for f in figures if fnmatch.fnmatchcase(f.lower(), pattern.lower())]
        if not hits:
            raise ValidationError(f"--figure {pattern!r} matches no figure (sphsw-validate "
                                  f"history --list names them)")
        chosen.update((f, figures[f]) for f in hits)
    return {f: figures[f] for f in figures if f in chosen}


def value_text(v: float) -> str:
    return str(v) if isinstance(v, int) else f"{v:.4g}"


def change_text(p: Point, previous: Point | None) -> str:
    """This value over the previous point's of the same tier ('x1.05'); '' for the first."""
    if previous is None or isinstance(p.value, int) or not previous.value:
        return ""
    return f"x{p.value / previous.value:.3g}"


def day(text: str | None) -> str:
    """'2026-12-22 13:19' (UTC) of an ISO time; '–' when unknown."""
    t = instant(text)
    return "–" if t is None else t.astimezone(dt.timezone.utc).strftime("%Y-%m-%d %H:%M")


def table(figure: str, points: list[Point]) -> str:
    rows, last = [COLUMNS], {}
    for p in points:
        rows.append((p.key, day(p.committed), p.tier, value_text(p.value),
                     change_text(p, last.get(p.tier)), day(p.measured), p.machine, p.source))
        last[p.tier] = p
    widths = [max(len(r[i]) for r in rows) for i in range(len(COLUMNS))]
    lines = [figure] + ["  " + "  ".join(x.ljust(w) for x, w in zip(r, widths)).rstrip()
                        for r in rows]
    return "\n".join(lines)


def tables(figures: dict[str, list[Point]]) -> str:
    return "\n\n".join(table(f, ps) for f, ps in figures.items()) + "\n"


def csv_text(figures: dict[str, list[Point]]) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for f, ps in figures.items():
        for p in ps:
            w.writerow((f, p.commit, p.key, p.committed or "", p.tier,
                        p.value if isinstance(p.value, int) else repr(p.value), p.measured,
                        p.machine, p.source))
    return out.getvalue()


def listing(figures: dict[str, list[Point]]) -> str:
    rows = [("figure", "points", "tiers")] + [
        (f, str(len(ps)), ", ".join(dict.fromkeys(p.tier for p in ps)))
        for f, ps in figures.items()]
    width = max(len(r[0]) for r in rows)
    return "\n".join(f"{r[0].ljust(width)}  {r[1]:>6}  {r[2]}" for r in rows) + "\n"
