"""What `validate compare --report-dir DIR` writes: index.md (the
pull-request comment, also --markdown), index.html with the figures
embedded and links to compare.json and index.md, compare.json and the PNGs: the l2(h) of every run, BASE and HEAD,
and the errors and drifts of each run that improved or regressed. The two
index files are the templates compare.md.j2 and compare.html.j2
(report/render.py); every figure and cell comes from the dict of result.py.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..report.render import embedded_png, number, render, write_files  # noqa: E402
from . import classify  # noqa: E402
from .wording import (changed_rows, roundoff_text, run_label, side_text,  # noqa: E402
                      speed_summary, speed_text, status_text, unchanged_notes)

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


def markdown(res: dict, overview: str | None = None, figures=()) -> str:
    """The pull-request comment; with the report's figures (file names) linked
    at its end when given."""
    return render("compare.md.j2", **context(res), overview=overview, figures=list(figures))


def html(res: dict, folder: Path, overview: str | None, figures) -> str:
    return render("compare.html.j2", **context(res), overview=overview, figures=list(figures),
                  img=lambda name: embedded_png(folder, name))


def context(res: dict) -> dict:
    """What both templates read: the dict and the words for it."""
    runs = res["runs"]
    return dict(res=res, o=res["overall"],
                changed=[r for r in runs if r["class"] in classify.CHANGED],
                roundoff_sentence=roundoff_sentence(res),
                identical_sentence=identical_sentence(res),
                speed=speed_summary(res), prov=provenance(res),
                class_colours=CLASS_COLOURS, class_meanings=CLASS_MEANINGS,
                e=number, label=run_label, status=status_text, speed_text=speed_text,
                changed_rows=changed_rows, md_cell=md_cell)


def roundoff_sentence(res: dict) -> str | None:
    """How many runs differ in their bits within the tolerance, and the largest change."""
    roundoff = [r for r in res["runs"] if r["class"] == "roundoff"]
    if not roundoff:
        return None
    big = max(roundoff, key=lambda r: abs((r["largest_change"] or {})
                                          .get("relative_change", 0.0)))
    lc = big["largest_change"]
    return (f"{len(roundoff)} run(s) differ in their bits but every metric is within the "
            f"round-off tolerance" + (f" (largest: {run_label(big)}, {roundoff_text(lc)})"
                                      if lc else "") + ".")


def identical_sentence(res: dict) -> str | None:
    ident = res["overall"]["counts"].get("identical", 0)
    if not ident:
        return None
    return f"{ident} run(s) bitwise identical." + "".join(
        f" {n} ({k} of them)." for n, k in unchanged_notes(res))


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


def _bars(ax, labels, b, h, title):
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
    write_files(folder, {"index.html": html(res, folder, ov, figs),
                         "index.md": markdown(res, ov, figs),
                         "compare.json": json.dumps(res, indent=1, allow_nan=False) + "\n"})
