"""A comparison's runs, changes and speeds in words: the cells and lines
the terminal table, index.md and index.html of `validate compare` share.
Each reads the dict of result.py.
"""

from __future__ import annotations

from ..report.render import number as e
from . import classify


def run_label(r: dict) -> str:
    return f"{r['case']} {r['variant']} {r['method']} {r['resolution']} {r['days']:g}d"


def status_text(r: dict) -> str:
    b = (r["base"] or {}).get("status")
    h = (r["head"] or {}).get("status")
    if r["base"] is None:
        return f"– -> {h}"
    if r["head"] is None:
        return f"{b} -> –"
    return b if b == h else f"{b} -> {h}"


def change_text(c: dict) -> str:
    """'l2_h day 5 x0.187 ▼': head/base, ▼ smaller (better), ▲ larger (worse)."""
    day = "" if c["day"] is None else f" day {c['day']:g}"
    ratio = "" if c["ratio"] is None else f" x{c['ratio']:.3g}"
    arrow = {"better": " ▼", "worse": " ▲"}.get(c["direction"], "")
    return f"{c['metric']}{day}{ratio}{arrow}"


def roundoff_text(c: dict) -> str:
    day = "" if c["day"] is None else f" day {c['day']:g}"
    return f"max rel. change {abs(c['relative_change']):.1e} ({c['metric']}{day})"


def ordered(changes: list[dict]) -> list[dict]:
    """Worse first; then l2(h), the headline error; then by relative size."""
    return sorted(changes, key=lambda c: (c["direction"] != "worse", c["metric"] != "l2_h",
                                          -abs(c["relative_change"])))


def speed_text(r: dict) -> str:
    s = r.get("speed")
    if not s or s["ratio"] is None:
        return "–"
    t = f"{s['ratio']:.2f}"
    if s["band"]:
        t += f" [{s['band'][0]:.2f}, {s['band'][1]:.2f}]"
    return t + (f" {s['flag']}" if s["flag"] else "")


def side_text(s: dict) -> str:
    if s["kind"] == "baseline":
        return f"baseline {s['metrics']} (commit {(s['commit'] or '?')[:12]})"
    t = f"{s['spec']} = {s['state']}"
    return t + (" (working tree)" if s["kind"] == "tree" else "")


def speed_summary(res: dict) -> str:
    cs = res["overall"]["core_seconds"]
    if not cs["runs"] or cs["ratio"] is None:
        return "speed: no run timed on both sides"
    t = (f"speed: core-seconds head/base {cs['ratio']:.3f} over {cs['runs']} runs "
         f"({cs['head']:.1f} s against {cs['base']:.1f} s)")
    if res["repeat"] < 2:
        return t + "; --repeat 1: no noise band, nothing flagged"
    f = res["overall"]["speed_flags"]
    return t + f"; {f['slower']} slower, {f['faster']} faster outside the noise band of " \
               f"{res['repeat']} repeats"


def largest_text(r: dict) -> str:
    if r["changes"]:
        ch = ordered(r["changes"])
        return change_text(ch[0]) + (f" (+{len(ch) - 1} more)" if len(ch) > 1 else "")
    if r["largest_change"] and r["class"] == "roundoff":
        return roundoff_text(r["largest_change"])
    return ""


def unchanged_notes(res: dict) -> list[tuple[str, int]]:
    """The distinct notes of the identical and roundoff runs, with their counts."""
    counts: dict[str, int] = {}
    for r in res["runs"]:
        if r["class"] not in classify.CHANGED:
            for n in r["notes"]:
                if not n.startswith("values differ"):
                    counts[n] = counts.get(n, 0) + 1
    return list(counts.items())


def changed_rows(r: dict, limit: int = 4) -> list[tuple[str, str, str, str]]:
    """(metric, base, head, ratio) lines of a changed run."""
    b, h = r["base"] or {}, r["head"] or {}
    if r["class"] in ("new", "removed"):
        side = h if r["class"] == "new" else b
        return [("l2_h", e(b.get("l2_h")), e(h.get("l2_h")), "–")] if side.get("l2_h") else []
    if r["class"] == "failed":
        return []
    out = []
    ch = ordered(r["changes"])
    for c in ch[:limit]:
        day = "" if c["day"] is None else f" (day {c['day']:g})"
        out.append((f"{c['metric']}{day} {'▲' if c['direction'] == 'worse' else '▼'}",
                    e(c["base"]), e(c["head"]), e(c["ratio"], "{:.4g}")))
    if len(ch) > limit:
        out.append((f"… {len(ch) - limit} more", "", "", ""))
    return out
