"""What `validate compare` writes: the comparison as a JSON-able dict (--json),
the terminal table, the pull-request comment (--markdown) and the HTML
report with the changed runs' errors side by side (--report-dir).

Every renderer reads only the dict that result() makes, so a report can be
redrawn from compare.json.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import shlex
import sys
from pathlib import Path

from . import classify, revisions

HEADLINE_NORMS = ("l1_h", "l2_h", "linf_h", "l1_wind", "l2_wind", "linf_wind",
                  "l1_zeta", "l2_zeta", "linf_zeta")
FINAL_DRIFTS = ("mass_drift", "energy_drift", "enstrophy_drift", "angular_momentum_drift")
CLASS_COLOURS = {"regressed": "#cf222e", "failed": "#8250df", "improved": "#1a7f37",
                 "new": "#0969da", "removed": "#9a6700", "roundoff": "#6e7781",
                 "identical": "#6e7781"}
CLASS_MEANINGS = {
    "identical": "every field, particle, diagnostic and restart value bitwise equal "
                 "(wall-clock column and attributes aside)",
    "roundoff": "values differ, every error norm and drift within the round-off tolerance",
    "improved": "status better, or an error norm or drift better beyond the tolerance and "
                "none worse",
    "regressed": "status worse, or an error norm or drift worse beyond the tolerance",
    "failed": "did not run or could not be scored on a side",
    "new": "in HEAD's campaign only",
    "removed": "in BASE's campaign only",
}


# ---------------------------------------------------------------- the result

def side_info(s, repo) -> dict:
    from .compare import subject
    info = {"spec": s.spec, "kind": s.kind, "commit": s.commit, "state": s.state,
            "subject": subject(repo, s.commit) if s.kind != "baseline" else "",
            "metrics": None if s.metrics_path is None else str(s.metrics_path),
            "error": s.error, "notes": s.notes}
    if s.kind == "baseline":
        c = s.metrics["campaign"]
        info.update(campaign_id=c.get("id"), tier=c.get("tier"), dirty=c.get("dirty"),
                    scored_utc=c.get("end_utc"))
    else:
        b = s.build
        info.update(source=str(s.source), build=None if b is None else {
            "sphsw": b.sphsw and str(b.sphsw), "spectral": b.spectral and str(b.spectral),
            "seconds": b.seconds, "reused": b.reused, "error": b.error,
            "log": b.log and str(b.log)},
            campaign_seconds=s.campaign_seconds, runs_made=s.made, runs_reused=s.reused,
            repeats=[m["_path"] for m in s.repeats])
    return info


def binaries(rows: list[dict]) -> dict:
    """Compiler, flags, build type, ranks as the run files record them."""
    out = {}
    for r in rows:
        p = r.get("provenance") or {}
        for k in ("compiler", "compiler_flags", "build_type", "mpi_library", "host"):
            v = p.get(k)
            if v is not None and str(v) not in out.setdefault(k, []):
                out[k].append(str(v))
    return out


def result(comparison: classify.Comparison, base, head, ruler, tier, cases, repeat, repo,
           started: str, seconds: float) -> dict:
    counts = comparison.counts()
    status = comparison.exit_status
    machine = next((s.metrics["campaign"].get("machine") for s in (head, base)
                    if s.metrics and s.metrics.get("campaign", {}).get("machine")), None)
    from .compare import ROOT
    tool = revisions.tree_state(repo)[0] if repo else None
    return {
        "base": side_info(base, repo), "head": side_info(head, repo),
        "ruler": None if ruler is None else {
            "root": str(ruler.root), "state": ruler.state, "what": ruler.what,
            "catalog_digest": ruler.digest, "legacy_runs_key": ruler.legacy},
        "tier": tier, "cases": cases, "repeat": repeat,
        "tolerance": {"relative": comparison.tolerance.relative,
                      "absolute": comparison.tolerance.absolute,
                      "rule": "|head - base| <= relative * max(|base|, |head|) + absolute"},
        "runs": [r.jsonable() for r in comparison.runs],
        "overall": {
            "result": "FAIL" if status else "PASS", "exit_status": status, "counts": counts,
            "summary": summary_line(counts, status),
            "core_seconds": comparison.total_core_seconds(),
            "speed_flags": {f: sum(1 for r in comparison.runs if r.speed and r.speed.flag == f)
                            for f in ("slower", "faster")},
        },
        "binaries": {"base": binaries(base.rows), "head": binaries(head.rows)},
        "machine": machine,
        "timing": {"start_utc": started, "wall_seconds": seconds,
                   "build_seconds": {s.role: (s.build.seconds if s.build else 0.0)
                                     for s in (base, head)},
                   "campaign_seconds": {s.role: s.campaign_seconds for s in (base, head)},
                   "runs_made": {s.role: s.made for s in (base, head)}},
        "tool": {"root": str(ROOT), "state": tool,
                 "command_line": shlex.join([sys.executable, "-m", "validate", *sys.argv[1:]])},
    }


def summary_line(counts: dict, status: int) -> str:
    total = sum(counts.values())
    parts = ", ".join(f"{counts[c]} {c}" for c in classify.CLASSES if counts.get(c))
    verdict = "FAIL" if status else "PASS"
    bad = [c for c in classify.FAILING_CLASSES if counts.get(c)]
    why = f"{' and '.join(bad)} runs" if bad else "nothing regressed or failed"
    return f"{verdict} ({why}): {total} runs: {parts or 'none'}"


# ---------------------------------------------------------------- formatting

def e(x, fmt="{:.3e}") -> str:
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)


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


# ---------------------------------------------------------------- terminal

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
        rows.append((r["class"], run_label(r), status_text(r), e(b.get("l2_h")),
                     e(h.get("l2_h")), largest_text(r), speed_text(r)))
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


# ---------------------------------------------------------------- markdown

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


def markdown(res: dict) -> str:
    o = res["overall"]
    changed = [r for r in res["runs"] if r["class"] in classify.CHANGED]
    roundoff = [r for r in res["runs"] if r["class"] == "roundoff"]
    out = [f"**sphsw compare** `{res['base']['spec']}` → `{res['head']['spec']}` "
           f"(tier {res['tier']}{', cases ' + ','.join(res['cases']) if res['cases'] else ''}): "
           f"**{o['summary']}**", ""]
    for role in ("base", "head"):
        if res[role]["error"]:
            out += [f"{role.upper()}: {res[role]['error']}", ""]
    if changed:
        out += ["| class | run | status | metric | base | head | head/base | core-s head/base |",
                "|---|---|---|---|---:|---:|---:|---:|"]
        for r in changed:
            lines = changed_rows(r) or [("", "", "", "")]
            for i, (m, b, h, ratio) in enumerate(lines):
                first = i == 0
                out.append(f"| {'**' + r['class'] + '**' if first else ''} | "
                           f"{run_label(r) if first else ''} | {status_text(r) if first else ''} | "
                           f"{m} | {b} | {h} | {ratio} | {speed_text(r) if first else ''} |")
            for n in r["notes"]:
                out.append(f"| | | | *{md_cell(n)}* | | | | |")
        out.append("")
        out.append("▲ worse, ▼ better beyond the round-off tolerance; norms at the output day "
                   "shown, drifts at the end of the run.")
    else:
        out.append("No run changed beyond round-off.")
    if roundoff:
        big = max(roundoff, key=lambda r: abs((r["largest_change"] or {})
                                              .get("relative_change", 0.0)))
        lc = big["largest_change"]
        out += ["", f"{len(roundoff)} run(s) differ in their bits but every metric is within "
                    f"the round-off tolerance" + (f" (largest: {run_label(big)}, "
                                                  f"{roundoff_text(lc)})" if lc else "") + "."]
    ident = o["counts"].get("identical", 0)
    if ident:
        out += ["", f"{ident} run(s) bitwise identical." + "".join(
            f" {n} ({k} of them)." for n, k in unchanged_notes(res))]
    out += ["", speed_summary(res) + ".", "", "<details><summary>Commits, ruler, machine"
            "</summary>", "", "| | |", "|---|---|"]
    for k, v in provenance(res):
        out.append(f"| {k} | {md_cell(v)} |")
    out += ["", "</details>", ""]
    return "\n".join(out)


def md_cell(v) -> str:
    return str(v).replace("|", "\\|").replace("\n", " ")


def provenance(res: dict) -> list[tuple[str, str]]:
    rows = []
    for role in ("base", "head"):
        s = res[role]
        t = side_text(s) + (f" \"{s['subject']}\"" if s.get("subject") else "")
        if s["kind"] != "baseline" and s.get("build"):
            b = s["build"]
            built = "reused" if b["reused"] else f"{b['seconds']:.0f} s"
            t += (f"; build {built}"
                  f"; campaign {s['campaign_seconds']:.0f} s, {s['runs_made']} runs made, "
                  f"{s['runs_reused']} reused")
        rows.append((role.upper(), t))
        bins = res["binaries"][role]
        if bins:
            rows.append((f"{role.upper()} binaries", "; ".join(
                f"{k} {', '.join(v)}" for k, v in bins.items())))
    if res["ruler"]:
        rows.append(("ruler", f"{res['ruler']['what']}: validate/, tiers.toml, cases/ "
                              f"(digest {res['ruler']['catalog_digest']}), reference/"))
    t = res["tolerance"]
    wider = sorted({(r["case"], r["resolution"], r["tolerance"]["relative"],
                     r["tolerance"]["absolute"]) for r in res["runs"] if r.get("tolerance")
                    and (r["tolerance"]["relative"], r["tolerance"]["absolute"])
                    != (t["relative"], t["absolute"])})
    rows.append(("round-off tolerance", f"{t['rule']}, relative {t['relative']:g}, "
                                        f"absolute {t['absolute']:g}" + "".join(
                                            f"; {c} {res_}: {rel:g}, {ab:g} (catalog)"
                                            for c, res_, rel, ab in wider)))
    m = res["machine"] or {}
    if m:
        rows.append(("machine", f"{m.get('host', '')}: {m.get('cpu', '')}, {m.get('cores', '')} "
                                f"cores, {m.get('system', '')}"))
    tm = res["timing"]
    rows.append(("wall time", f"{tm['wall_seconds']:.0f} s (builds "
                              f"{tm['build_seconds']['base']:.0f} + "
                              f"{tm['build_seconds']['head']:.0f} s, campaigns "
                              f"{tm['campaign_seconds']['base']:.0f} + "
                              f"{tm['campaign_seconds']['head']:.0f} s), "
                              f"started {tm['start_utc']}"))
    rows.append(("command", f"`{res['tool']['command_line']}` (validate at "
                            f"{res['tool']['state']})"))
    return rows


# ---------------------------------------------------------------- HTML

def _bars(ax, labels, b, h, title):
    import numpy as np
    x = np.arange(len(labels))
    w = 0.38
    floor = 1e-17

    def clip(v):
        return [max(abs(y), floor) if y is not None else float("nan") for y in v]
    ax.bar(x - w / 2, clip(b), w, label="BASE", color="#8c959f")
    ax.bar(x + w / 2, clip(h), w, label="HEAD", color="#0969da")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=45, ha="right", fontsize=7)
    ax.tick_params(axis="y", labelsize=7)
    ax.set_title(title, fontsize=8)
    ax.grid(axis="y", alpha=0.3)


def run_figure(r: dict, path: Path) -> str | None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    b, h = r["base"] or {}, r["head"] or {}
    norms = [k for k in HEADLINE_NORMS if b.get(k) is not None and h.get(k) is not None]
    drifts = [k for k in FINAL_DRIFTS if b.get(k) is not None and h.get(k) is not None]
    if not norms and not drifts:
        return None
    fig, axes = plt.subplots(1, 2 if drifts else 1, figsize=(9 if drifts else 5, 3.2),
                             squeeze=False)
    day = h.get("time_days")
    _bars(axes[0][0], norms, [b[k] for k in norms], [h[k] for k in norms],
          f"normalised errors at day {day:g}" if day is not None else "normalised errors")
    if drifts:
        _bars(axes[0][1], [k.replace("_drift", "") for k in drifts], [b[k] for k in drifts],
              [h[k] for k in drifts], "|drift| at the end (zero drawn at 1e-17)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"{run_label(r)}: {r['class']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)
    return path.name


def overview_figure(res: dict, path: Path) -> str | None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rs = [r for r in res["runs"] if (r["base"] or {}).get("l2_h") is not None
          or (r["head"] or {}).get("l2_h") is not None]
    if not rs:
        return None
    fig, ax = plt.subplots(figsize=(max(5, 0.45 * len(rs) + 2), 3.4))
    _bars(ax, [run_label(r) for r in rs], [(r["base"] or {}).get("l2_h") for r in rs],
          [(r["head"] or {}).get("l2_h") for r in rs], "l2(h) of every run, BASE and HEAD")
    for lab, r in zip(ax.get_xticklabels(), rs):
        lab.set_color(CLASS_COLOURS[r["class"]])
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=72)
    plt.close(fig)
    return path.name


def write_report(folder: Path, res: dict) -> None:
    """index.html (figures embedded), index.md (the pull-request comment),
    compare.json and the PNGs, each written under a temporary name first."""
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("run_*.png"):
        old.unlink()
    figs = []
    ov = overview_figure(res, folder / "overview.png")
    for i, r in enumerate(res["runs"]):
        if r["class"] in ("improved", "regressed"):
            f = run_figure(r, folder / f"run_{i:02d}.png")
            if f:
                figs.append((r, f))

    def img(name):
        return "data:image/png;base64," + base64.b64encode((folder / name).read_bytes()).decode()

    x = html.escape
    o = res["overall"]
    colour = "#cf222e" if o["exit_status"] else "#1a7f37"
    p = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>sphsw compare "
         f"{x(res['base']['spec'])} .. {x(res['head']['spec'])}</title><style>{CSS}</style>"
         f"</head><body>",
         f"<h1>sphsw compare <code>{x(res['base']['spec'])}</code> → "
         f"<code>{x(res['head']['spec'])}</code></h1>",
         f"<p>Tier <b>{x(res['tier'])}</b>"
         + (f", cases {x(','.join(res['cases']))}" if res["cases"] else "")
         + f". <b style=\"color: {colour}\">{x(o['summary'])}</b>. {x(speed_summary(res))}.</p>"]
    for role in ("base", "head"):
        if res[role]["error"]:
            p.append(f"<p><b>{role.upper()}:</b> {x(res[role]['error'])}</p>")
        for n in res[role]["notes"]:
            p.append(f"<p><i>Note ({role}):</i> {x(n)}</p>")
    p.append("<h2>Runs</h2><table><tr><th class=l>class</th><th class=l>run</th>"
             "<th class=l>status</th><th>l2(h) BASE</th><th>l2(h) HEAD</th>"
             "<th class=l>change beyond round-off (largest first)</th>"
             "<th>core-s HEAD/BASE [noise band]</th><th class=l>notes</th></tr>")
    for r in res["runs"]:
        b, h = r["base"] or {}, r["head"] or {}
        p.append(f"<tr><td class=l style=\"color: {CLASS_COLOURS[r['class']]}\"><b>"
                 f"{r['class']}</b></td><td class=l>{x(run_label(r))}</td>"
                 f"<td class=l>{x(status_text(r))}</td><td>{e(b.get('l2_h'))}</td>"
                 f"<td>{e(h.get('l2_h'))}</td><td class=l>"
                 + "<br>".join(x(f"{m}: {bb} → {hh} (×{ra})") for m, bb, hh, ra in changed_rows(r)
                               if bb or hh)
                 + f"</td><td>{x(speed_text(r))}</td><td class=l>{x('; '.join(r['notes']))}"
                 f"</td></tr>")
    p.append("</table><p>Classes: " + "; ".join(f"<b>{k}</b> {x(v)}"
                                                for k, v in CLASS_MEANINGS.items()) + ".</p>")
    if ov:
        p.append(f"<h2>l2(h), every run</h2><img alt=\"overview\" src=\"{img(ov)}\">")
    p.append("<h2>Changed runs: errors and drifts side by side</h2>")
    if figs:
        for r, f in figs:
            p.append(f"<h3>{x(run_label(r))}: {r['class']}</h3><img alt=\"{x(run_label(r))}\" "
                     f"src=\"{img(f)}\">")
    else:
        p.append("<p>No run improved or regressed.</p>")
    p.append("<h2>Commits, ruler, machine</h2><table>")
    for k, v in provenance(res):
        p.append(f"<tr><th class=l>{x(k)}</th><td class=l>{x(str(v).replace('`', ''))}</td></tr>")
    p.append("</table></body></html>\n")
    md = markdown(res)
    if ov or figs:
        md += "\n" + (f"![l2(h), every run]({ov})\n" if ov else "") + "".join(
            f"\n![{run_label(r)}]({f})\n" for r, f in figs)
    for name, text in (("index.html", "\n".join(p)), ("index.md", md),
                       ("compare.json", json.dumps(res, indent=1, allow_nan=False) + "\n")):
        tmp = folder / f"{name}.partial"
        tmp.write_text(text)
        os.replace(tmp, folder / name)


CSS = """body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto;
padding: 0 1em; color: #1f2328; } table { border-collapse: collapse; font-size: 12px;
margin: 0.5em 0 1.5em; } th, td { border: 1px solid #d0d7de; padding: 2px 6px;
text-align: right; vertical-align: top; } th { background: #f6f8fa; } .l { text-align: left; }
img { max-width: 100%; } code { background: #f6f8fa; padding: 0 3px; }"""
