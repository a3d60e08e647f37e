"""What `validate compare` prints: the sides, one row per run (changed runs
first), the notes, the speed and the verdict.
"""

from __future__ import annotations

from ..report.render import number
from . import classify
from .wording import (largest_text, run_label, side_text, speed_summary, speed_text, status_text,
                      unchanged_notes)


def terminal(res: dict) -> str:
    lines = [f"compare {side_text(res['base'])}  ->  {side_text(res['head'])}",
             f"tier {res['tier']}" + (f", cases {','.join(res['cases'])}" if res["cases"] else "")
             + (f"; ruler: {res['ruler']['what']}" if res["ruler"] else "")]
    for role in ("base", "head"):
        s = res[role]
        if s["error"]:
            lines.append(f"{role.upper()}: {s['error']}")
        for n in s["notes"]:
            lines.append(f"note ({role}): {n}")
    rows = [("class", "run", "status", "l2(h) base", "l2(h) head", "change", "core-s h/b")]
    for r in res["runs"]:
        b, h = r["base"] or {}, r["head"] or {}
        rows.append((r["class"], run_label(r), status_text(r), number(b.get("l2_h")),
                     number(h.get("l2_h")), largest_text(r), speed_text(r)))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines.append("")
    for row in rows:
        lines.append("  ".join(x.ljust(w) for x, w in zip(row, widths)).rstrip())
    notes = [(r, n) for r in res["runs"] for n in r["notes"]
             if r["class"] in classify.CHANGED]
    if notes:
        lines.append("")
        for r, n in notes:
            lines.append(f"  {run_label(r)}: {n}")
    unchanged = unchanged_notes(res)
    if unchanged:
        lines.append("")
        for n, k in unchanged:
            lines.append(f"  {k} unchanged run(s): {n}")
    lines += ["", speed_summary(res), res["overall"]["summary"],
              f"took {res['timing']['wall_seconds']:.0f} s"]
    return "\n".join(lines)
