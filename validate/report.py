"""A campaign's report: reports/<campaign-id>/index.md and index.html.

Made from metrics.json (campaign.py) and the run files it names; nothing
is recomputed except the maps, which are drawn from the run and reference
fields. Figures are PNG (matplotlib, Agg backend), written next to the
index files and embedded in index.html (base64), so the HTML file alone is
self-contained and the folder renders as Markdown too.

    python3 -m validate report reports/<campaign-id>/metrics.json

redraws a report from its metrics.json.
"""

from __future__ import annotations

import base64
import concurrent.futures
import json
import math
import multiprocessing
import os
import shutil
import sys
from pathlib import Path

import numpy as np

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import jinja2  # noqa: E402

from . import fields, verdict  # noqa: E402

DPI = 90
INVARIANT_LABELS = {"mass": "mass", "energy": "total energy",
                    "enstrophy": "potential enstrophy", "angular_momentum": "|angular momentum|"}
STATUS_COLOURS = {"PASS": "#1a7f37", "FAIL": "#cf222e", "ERROR": "#8250df", "NOREF": "#9a6700",
                  "XFAIL": "#6e7781", "XPASS": "#0969da", "SKIP": "#6e7781"}


def _e(x, fmt="{:.3e}"):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)


def _save(fig, path: Path) -> str:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path.name


class _InlinePool:
    """A pool of one: each job runs when submitted (a single available core)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def submit(self, f, *args):
        future = concurrent.futures.Future()
        try:
            future.set_result(f(*args))
        except BaseException as e:  # re-raised by result(), as from a worker
            future.set_exception(e)
        return future


def _figure_pool():
    """Worker processes for the figures, one per available core. Forked: they
    inherit the imported matplotlib and the Agg backend, no figure is open."""
    workers = len(os.sched_getaffinity(0))
    if workers < 2:
        return _InlinePool()
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("fork"))


def headline_runs(runs: list[dict]) -> dict[str, dict]:
    """Per case: the run its verdict judged (verdict.headline_run), as in the summary."""
    out = {}
    for case in dict.fromkeys(r["case"] for r in runs):
        head = verdict.headline_run([r for r in runs if r["case"] == case
                                     and r.get("per_time") is not None])
        if head is not None:
            out[case] = head
    return out


# Variants whose flow crosses the poles get polar views of the error: W2/W3
# at alpha >= pi/3 carry the jet (or the solid-body flow's maximum) within
# 30 degrees of, or over, the geographic poles, where a lon-lat map
# stretches it out of sight.
OVER_POLE_ALPHA = math.pi / 3 - 1e-9
FONT = 9


def _colorbar(fig, pc, ax, label):
    cb = fig.colorbar(pc, ax=ax, shrink=0.85, pad=0.02)
    cb.ax.tick_params(labelsize=FONT - 1)
    cb.formatter.set_powerlimits((-2, 3))
    cb.update_ticks()
    cb.set_label(label, fontsize=FONT)


def _limits(data, symmetric):
    if not symmetric:
        return {}
    m = float(np.nanmax(np.abs(data))) or 1.0
    return {"vmin": -m, "vmax": m}


def _map_panel(fig, ax, lon, lat, data, title, units, cmap, symmetric=False):
    pc = ax.pcolormesh(lon, lat, data, cmap=cmap, shading="auto", rasterized=True,
                       **_limits(data, symmetric))
    ax.set_title(title, fontsize=FONT)
    ax.set_xticks(range(0, 361, 60))
    ax.set_yticks(range(-90, 91, 30))
    ax.set_xlabel("longitude [°E]", fontsize=FONT)
    ax.set_ylabel("latitude [°N]", fontsize=FONT)
    ax.tick_params(labelsize=FONT - 1)
    _colorbar(fig, pc, ax, units)


def _polar_panel(fig, ax, lon, lat, data, title, units, cmap, ccrs):
    """An orthographic view of a hemisphere (cartopy), parallels every 30 degrees."""
    pc = ax.pcolormesh(lon, lat, data, cmap=cmap, shading="auto", rasterized=True,
                       transform=ccrs.PlateCarree(), **_limits(data, True))
    ax.set_global()
    ax.gridlines(xlocs=range(-180, 181, 60), ylocs=range(-60, 61, 30), linewidth=0.4,
                 color="0.5")
    ax.set_title(title, fontsize=FONT)
    _colorbar(fig, pc, ax, units)


def _log_ticks(ax):
    from matplotlib.ticker import LogLocator, NullFormatter
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(LogLocator(base=10, numticks=5))
        axis.set_minor_formatter(NullFormatter())


def over_the_pole(r: dict) -> bool:
    alpha = (r.get("variant_parameters") or {}).get("alpha")
    return alpha is not None and abs(float(alpha)) >= OVER_POLE_ALPHA


def _reference_name(r: dict) -> str:
    if r.get("reference_kind") == "analytic":
        return "the analytic solution"
    return f"the stored {r.get('reference_kind') or ''} reference ({Path(r['reference']).name})"


def map_figure(r: dict, out: Path) -> str | None:
    """h (or h+hs) and its error against the reference at the scored day; zeta for GAL;
    polar views of the error for the over-the-pole variants. r has resolved paths."""
    try:
        run, ref = fields.read(r["run_file"]), fields.read(r["reference"])
    except Exception:  # noqa: BLE001 - a missing file: the caller says so
        return None
    t = r["time_days"]
    i = int(np.argmin(np.abs(run.days - t)))
    j = int(np.argmin(np.abs(ref.days - t)))
    h = run.fields["h"][i] + (run.hs if run.hs is not None else 0.0)
    hr = ref.fields["h"][j] + (ref.hs if ref.hs is not None else 0.0)
    name = "h+hs (free surface)" if run.hs is not None else "h (depth)"
    who = f"{r['case']} {r['variant']}, {r['resolution']}, day {t:g}"
    panels = [(h, f"{who}: {name}", "m", "viridis", False),
              (h - hr, f"{name} minus {_reference_name(r)}", "m", "RdBu_r", True)]
    if r["case"] == "GAL" and run.has("zeta") and ref.has("zeta"):
        z, zr = run.fields["zeta"][i], ref.fields["zeta"][j]
        panels += [(z, f"{who}: relative vorticity", "s⁻¹", "RdBu_r", True),
                   (z - zr, "vorticity minus the reference", "s⁻¹", "RdBu_r", True)]
    polar = over_the_pole(r)
    rows = len(panels) // 2 + (1 if polar else 0)
    fig = plt.figure(figsize=(11, 3.4 * rows), constrained_layout=True)
    gs = fig.add_gridspec(rows, 2)
    for k, (data, title, units, cmap, sym) in enumerate(panels):
        ax = fig.add_subplot(gs[k // 2, k % 2])
        _map_panel(fig, ax, run.lon, run.lat, data, title, units, cmap, sym)
    if polar:
        import cartopy.crs as ccrs
        for col, lat0 in enumerate((90, -90)):
            ax = fig.add_subplot(gs[rows - 1, col],
                                 projection=ccrs.Orthographic(0, lat0))
            _polar_panel(fig, ax, run.lon, run.lat, h - hr,
                         f"error, {'north' if lat0 > 0 else 'south'} polar view (orthographic)",
                         "m", "RdBu_r", ccrs)
    return _save(fig, out / f"map_{r['case']}.png")


def convergence_figure(conv: list[dict], out: Path) -> str | None:
    if not conv:
        return None
    n = len(conv)
    cols = min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.0 * cols, 3.3 * rows), squeeze=False,
                             constrained_layout=True)
    for ax, c in zip(axes.flat, conv):
        for m, style in (("l1_h", "o-"), ("l2_h", "s-"), ("linf_h", "^-")):
            tab = c["tables"][m]
            ns = [row["n"] for row in tab["rows"]]
            es = [row["error"] for row in tab["rows"]]
            p = tab["least_squares_order"]
            ax.loglog(ns, es, style, ms=3, label=f"{m} (order {_e(p, '{:.2f}')})")
        tab = c["tables"]["l2_h"]
        for a, b in zip(tab["rows"][:-1], tab["rows"][1:]):
            if b["order"] is not None and a["error"] and b["error"]:
                ax.annotate(f"{b['order']:.2f}", (math.sqrt(a["n"] * b["n"]),
                                                  math.sqrt(a["error"] * b["error"])),
                            fontsize=FONT - 1, color="0.3")
        ax.set_title(f"{c['case']} {c['variant']} ({c['method']}), day {c['time_days']:g}",
                     fontsize=FONT)
        _log_ticks(ax)
        ns = [row["n"] for row in c["tables"]["l2_h"]["rows"]]
        ax.set_xticks(ns)
        ax.set_xticklabels([str(x) for x in ns])
        ax.set_xlim(min(ns) / 1.25, max(ns) * 1.25)
        ax.set_xlabel("particles N" if c["method"] == "sph" else "truncation T", fontsize=FONT)
        ax.set_ylabel("normalised error", fontsize=FONT)
        ax.tick_params(labelsize=FONT - 1)
        ax.legend(fontsize=FONT - 1)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    return _save(fig, out / "convergence.png")


def speed_points(runs: list[dict]) -> dict[str, dict]:
    """Per case (first variant scored): day common to all its scored runs and, per method,
    (core-seconds to that day, l2_h at that day, resolution) sorted by cost."""
    out = {}
    for case in dict.fromkeys(r["case"] for r in runs):
        rs = [r for r in runs if r["case"] == case and r.get("per_time")]
        if not rs:
            continue
        variant = rs[0]["variant"]
        rs = [r for r in rs if r["variant"] == variant]
        common = set.intersection(*[{round(p["time_days"], 6) for p in r["per_time"]}
                                    for r in rs])
        if not common:
            continue
        day = max(common)
        methods: dict[str, list] = {}
        for r in rs:
            p = next(p for p in r["per_time"] if round(p["time_days"], 6) == day)
            if r.get("core_seconds") is None or p["l2_h"] is None:
                continue
            cost = r["core_seconds"] * day / r["days"]
            methods.setdefault(r["method"], []).append((cost, p["l2_h"], r["resolution"]))
        for v in methods.values():
            v.sort(key=lambda x: (x[0], x[2]))
        out[case] = {"variant": variant, "day": day, "methods": methods}
    return out


def speed_figure(points: dict, out: Path) -> str | None:
    if not points:
        return None
    n = len(points)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 3.0 * rows), squeeze=False,
                             constrained_layout=True)
    styles = {"sph": ("o-", "C0"), "spectral": ("s--", "C3")}
    for ax, (case, p) in zip(axes.flat, points.items()):
        for method, pts in p["methods"].items():
            st, col = styles.get(method, ("x-", "C2"))
            ax.loglog([x[0] for x in pts], [x[1] for x in pts], st, color=col, ms=3,
                      label=method)
            for x in pts:
                ax.annotate(x[2], (x[0], x[1]), fontsize=FONT - 2, color=col)
        _log_ticks(ax)
        ax.set_title(f"{case} {p['variant']}, day {p['day']:g}", fontsize=FONT)
        ax.set_xlabel("core-seconds", fontsize=FONT)
        ax.set_ylabel("l2(h)", fontsize=FONT)
        ax.tick_params(labelsize=FONT - 1)
        ax.legend(fontsize=FONT - 1)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    return _save(fig, out / "speed_error.png")


def conservation_figure(heads: dict[str, dict], out: Path) -> str | None:
    heads = {c: r for c, r in heads.items() if r.get("drift_series")}
    if not heads:
        return None
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.3), constrained_layout=True)
    for ax, inv in zip(axes, INVARIANT_LABELS):
        for k, (case, r) in enumerate(heads.items()):
            s = r["drift_series"]
            t = np.asarray(s["time_days"], float)
            d = np.abs(np.asarray([np.nan if x is None else x for x in s[inv]], float))
            ax.semilogy(t[1:], np.maximum(d[1:], 1e-17), lw=1, color=f"C{k}",
                        label=f"{case} {r['resolution']}")
        ax.set_title(f"|drift| of {INVARIANT_LABELS[inv]}", fontsize=FONT)
        ax.set_xlabel("day", fontsize=FONT)
        ax.tick_params(labelsize=FONT - 1)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=FONT - 1)
    return _save(fig, out / "conservation.png")


def provenance(m: dict) -> dict:
    c = m["campaign"]
    keys = ("git_commit", "git_dirty", "compiler", "build_type", "compiler_flags",
            "mpi_library", "netcdf_library", "ranks", "host")
    seen = {k: [] for k in keys}
    starts, ends = [], []
    for r in m["runs"]:
        p = r.get("provenance") or {}
        for k in keys:
            if k in p and p[k] not in seen[k]:
                seen[k].append(p[k])
        if p.get("start_utc"):
            starts.append(p["start_utc"])
        if p.get("end_utc"):
            ends.append(p["end_utc"])
    mach = c.get("machine", {})
    rows = [("campaign", c["id"]), ("tier", c["tier"]),
            ("commit (campaign)", c["commit"]), ("dirty tree", "yes" if c["dirty"] else "no")]
    names = {"git_commit": "commit (binaries)", "git_dirty": "dirty (binaries)",
             "compiler": "compiler", "build_type": "build type", "compiler_flags": "flags",
             "mpi_library": "MPI", "netcdf_library": "netCDF", "ranks": "ranks per run",
             "host": "host (run files)"}
    for k in keys:
        vals = seen[k]
        if k == "git_dirty":
            vals = ["yes" if float(v) else "no" for v in vals]
        if k == "ranks":
            vals = [f"{float(v):g}" for v in vals]
        if vals:
            rows.append((names[k], ", ".join(str(v) for v in vals)))
    rows += [("machine", f"{mach.get('host', '')}: {mach.get('cpu', '')}, "
                         f"{mach.get('cores', '')} cores, {mach.get('system', '')}"),
             ("python / numpy", f"{mach.get('python', '')} / {mach.get('numpy', '')}"),
             ("jobs in parallel", str(c["jobs"])),
             ("campaign start / end (UTC)", f"{c['start_utc']} / {c['end_utc']}"),
             ("campaign wall seconds", f"{c['wall_seconds']:.0f}")]
    if starts:
        rows.append(("runs start / end (UTC)", f"{min(starts)} / {max(ends) if ends else ''}"))
    rows.append(("command", c.get("command_line", "")))
    return rows


def threshold_text(r: dict) -> str:
    if r.get("thresholds"):
        parts = []
        for k, lim in r["thresholds"].items():
            v = r.get(k)
            ok = v is not None and abs(v) <= lim
            parts.append(f"{k} {_e(v, '{:.2e}')} ≤ {lim:g} {'✓' if ok else '✗'}")
        return "; ".join(parts)
    return f"n/a ({r.get('thresholds_note') or 'not scored'})"


SECTIONS = (("summary", "Summary"), ("verdicts", "Verdicts"), ("runs", "Runs"),
            ("maps", "Fields and errors"), ("convergence", "Convergence"),
            ("speed", "Speed against error"), ("conservation", "Conservation"),
            ("disorder", "Particle disorder"), ("wave", "W6 wave"),
            ("provenance", "Provenance"), ("files", "Files"))


def sections(m: dict, wave_fig: str | None) -> tuple:
    """The report's sections: the verdicts only for a tier of run groups
    (run_groups.py), the W6 wave only where a W6 run was measured."""
    return tuple((k, t) for k, t in SECTIONS
                 if (k != "verdicts" or m.get("groups")) and (k != "wave" or wave_fig))


def verdict_mark(met) -> str:
    return "met" if met is True else "NOT MET" if met is False else "not run"


def convergence_text(t: dict) -> str:
    """The verdict of a convergence table in words (convergence.py)."""
    exp = t.get("expected_order")
    # a metrics.json from before the verdicts were recorded: FAIL or not judged
    v = t.get("verdict") or ("FAIL" if not t["pass"] else "pass" if exp is not None
                             else "measured")
    ls = t["tables"]["l2_h"]["least_squares_order"]
    if v == "round-off":
        return "round-off: the errors are at machine precision, no order is computed"
    if v == "FAIL":
        return "FAIL: " + "; ".join(t["reasons"])
    if v == "pass":
        return f"pass: l2(h) order {_e(ls, '{:.2f}')}, expected {exp:g} (catalog)"
    return (f"measured: l2(h) order {_e(ls, '{:.2f}')}; no expected order in the catalog, "
            f"so not judged")


def headline_text(s: dict) -> str:
    h = s.get("headline")
    if not h or h.get("l2_h") is None:
        return "–"
    th = h.get("thresholds") or {}
    limit = f" vs limit {th['l2_h']:g}" if "l2_h" in th else ""
    which = "judged" if h.get("judged") else "most particles; no threshold applies"
    return (f"{h['l2_h']:.3e}{limit} ({h['variant']}, {h['resolution']}, day "
            f"{h['time_days']:g}; {which})")


MD = """# sphsw campaign {{ c.id }}

Tier **{{ c.tier }}**: {{ c.description }}.
Generated by `python3 -m validate campaign` from [metrics.json](metrics.json) (one row per run; also
[metrics.csv](metrics.csv)) and the run files. Overall: **{{ overall }}**
({% for k, v in counts.items() %}{{ v }} {{ k }}{% if not loop.last %}, {% endif %}{% endfor %} runs).
{% if reused %}{{ reused }} of {{ runs|length }} runs were reused from an earlier campaign (their wall seconds are as measured then; the runs' own wall seconds sum to {{ "%.0f"|format(run_wall) }} s).
{% endif %}{% for n in c.notes + report_notes %}
*Note:* {{ n }}.
{% endfor %}

Contents: {% for id, title in sections %}[{{ title }}](#{{ title|lower|replace(" ", "-") }}){% if not loop.last %} · {% endif %}{% endfor %}

Statuses: PASS valid and within the catalog's thresholds where they apply;
FAIL scored and invalid or over a threshold; ERROR failed to run or to score;
NOREF ran but no reference covers its days; XFAIL/XPASS an expected failure
(catalog) that failed/passed; SKIP the case is unavailable.

## Summary

The headline is the run the case's verdict judged (the catalog's thresholds applied to it).

| case | status | runs | wall s | core s | headline l2(h) | reasons / notes |
|---|---|---:|---:|---:|---|---|
{% for s in cases -%}
| {{ s.case }} | **{{ s.status }}** | {{ s.runs }} | {{ "%.1f"|format(s.wall_seconds) }} | {{ "%.1f"|format(s.core_seconds) }} | {{ headline(s) }} | {{ (s.reasons + s.convergence_failures)|join("; ") }} |
{% endfor %}
{% if groups %}
## Verdicts

Each group of the tier (validate/tiers.toml) and its rules: survived (ran
to its end without the solver's stability stop), bounded (a measure within
its bound over the whole run), converged (the error falls with N at an
observed order of at least the one asked). Figures per run.
{% for g in groups %}
### {{ g.id }}

{{ g.about }} (case {{ g.case }}{% if g.variant %}, variant {{ g.variant }}{% endif %}, {{ "%g"|format(g.days) if g.days is not none else "?" }} days, {{ g.resolutions|join(", ") or "no run" }}{% for k, v in g.options.items() %}, --{{ k }} {{ v }}{% endfor %}{% if g.reference != "catalog" %}, scored against the group's {{ g.reference }} run{% endif %}).{% for x in g.left_out %} *Left out:* {{ x }}.{% endfor %}

| rule | verdict | figures | why this bound |
|---|---|---|---|
{% for v in g.verdicts -%}
| {{ v.rule }} | **{{ mark(v.met) }}** | {{ v.figures|join("; ") }} | {{ v.why }} |
{% endfor %}{% endfor %}{% endif %}
## Runs

| case | variant | method | res. | day | l1(h) | l2(h) | linf(h) | l2(wind) | l2(zeta) | energy drift | core s | steps | status | thresholds | files |
|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---|
{% for r in runs -%}
| {{ r.case }} | {{ r.variant }} | {{ r.method }} | {{ r.resolution }} | {{ "%g"|format(r.time_days if r.time_days is not none else r.days) }} | {{ e(r.l1_h) }} | {{ e(r.l2_h) }} | {{ e(r.linf_h) }} | {{ e(r.l2_wind) }} | {{ e(r.l2_zeta) }} | {{ e(r.energy_drift, "{:.2e}") }} | {{ e(r.core_seconds, "{:.1f}") }} | {{ r.steps if r.steps is not none else "–" }} | {{ r.status }} | {{ th(r) }} | {% for name, href in links(r) %}[{{ name }}]({{ href }}){% if not loop.last %} {% endif %}{% endfor %} |
{% endfor %}
Run files, logs and references are linked relative to this folder (in the repository: `reports/<id>/` next to `runs/`).

## Fields and errors
{% if maps %}
The run each case's verdict judged, at its scored day: the height (h, or
h+hs with topography) and its difference from the reference (analytic, or
the stored spectral run){% if "GAL" in maps %}; for GAL also the relative vorticity and its error{% endif %}; polar views of the error for variants whose flow crosses the poles.
{% for case, f in maps.items() %}
### {{ case }}

![{{ case }} maps]({{ f }})
{% endfor %}{% else %}
No map: no scored run.
{% endif %}
## Convergence
{% if conv %}
Normalised errors against the particle count (spacing ~ N^-1/2) or the
truncation; order between neighbours and least-squares order, at the last
day every rung reached. The verdict is on l2(h) against the case's expected
order (catalog `[thresholds] order`); "round-off" when the errors are at
machine precision.

![convergence]({{ figs.convergence }})
{% for t in conv %}
**{{ t.case }} {{ t.variant }}{% if t.get("group") %} (group {{ t.group }}){% endif %}, {{ t.method }}, day {{ "%g"|format(t.time_days) }}** — {{ conv_text(t) }}

| resolution | l1(h) | order | l2(h) | order | linf(h) | order | l2(wind) | order |
|---|---:|---:|---:|---:|---:|---:|---:|---:|
{% for i in range(t.tables.l2_h.rows|length) -%}
| {{ t.tables.l2_h.rows[i].resolution }} {% for m in ["l1_h", "l2_h", "linf_h", "l2_wind"] %}| {{ e(t.tables[m].rows[i].error) }} | {{ e(t.tables[m].rows[i].order, "{:.2f}") }} {% endfor %}|
{% endfor -%}
| least squares {% for m in ["l1_h", "l2_h", "linf_h", "l2_wind"] %}| | {{ e(t.tables[m].least_squares_order, "{:.2f}") }} {% endfor %}|
{% endfor %}
{% else %}
No case has two or more resolutions in this tier (the standard tier has ladders).
{% endif %}
## Speed against error
{% if figs.speed %}
l2(h) against the core-seconds spent to reach the plotted day (the run's
core-seconds scaled by day / run length), one curve per method: SPH
(sphsw) and, where built, the spectral transform model (sphsw-spectral) at
low truncations, scored against the same reference.

![speed against error]({{ figs.speed }})
{% else %}
No scored runs.
{% endif %}
## Conservation
{% if figs.conservation %}
Normalised drift |I(t) - I(0)| / I(0) of the invariants from the solver's
diagnostics, for the run each case's verdict judged. Mass is
exact (constant particle masses): its drift is round-off or zero (zero
is drawn at 1e-17); topography (W5,
LSB) exerts a torque on the angular momentum.{% if forced %} {{ forced|join(", ") }}:
forced (catalog `physics.forcing`): the sources change every invariant, so
these drifts are not conservation measures (docs/cases.md).{% endif %}

![conservation]({{ figs.conservation }})

| case | res. | mass | energy | potential enstrophy | angular momentum |
|---|---|---:|---:|---:|---:|
{% for case, r in heads.items() -%}
| {{ case }} | {{ r.resolution }} | {{ e(r.mass_drift, "{:.2e}") }} | {{ e(r.energy_drift, "{:.2e}") }} | {{ e(r.enstrophy_drift, "{:.2e}") }} | {{ e(r.angular_momentum_drift, "{:.2e}") }} |
{% endfor %}
{% else %}
No diagnostics.
{% endif %}
## Particle disorder
{% if disorder_figs %}
The arrangement's disorder from the solver's diagnostics (measured before a
remap on the steps that have one, docs/file_contract.md), one line per SPH
run of the case: the deviation of the kernel sum sum_j V_j W_ij from 1, the
first moment H |sum_j V_j grad_i W_ij|, and the smallest
nearest-neighbour spacing over the mean.
{% for case, f in disorder_figs.items() %}
### {{ case }} disorder

![{{ case }} disorder]({{ f }})
{% endfor %}
Remapping (`sphsw run --remap-every K`: every K steps the flow is
remapped onto the initial particle set; 0 never): how often it happened.

| case | variant | run | steps | remap every | remaps | steps per remap | min spacing / mean | max kernel-sum rms |
|---|---|---|---:|---:|---:|---:|---:|---:|
{% for t in remaps -%}
| {{ t.case }} | {{ t.variant }} | {{ t.label }} | {{ e(t.steps, "{:.0f}") }} | {{ e(t.remap_every, "{:.0f}") }} | {{ e(t.remaps, "{:.0f}") }} | {{ e(t.steps_per_remap, "{:.1f}") }} | {{ e(t.spacing_min, "{:.3f}") }} | {{ e(t.kernel_sum_rms_max, "{:.2e}") }} |
{% endfor %}{% else %}
No SPH run file with disorder diagnostics.
{% endif %}{% for n in disorder_notes %}
*Note:* {{ n }}.
{% endfor %}{% if wave_fig %}
## W6 wave

The wavenumber-4 wave of W6 (`python3 -m validate wave-phase RUN --reference REF`):
its crest's longitude against the analytic angular speed
({{ "%.2f"|format(waves[0].analytic_speed_deg_per_day) }} deg/day, Williamson et al. 1992 eq. 142), its
amplitude, the amplitude over the reference's and l2(h) against the reference, at every output day.

![W6 wave]({{ wave_fig }})
{% for w in waves %}
**{{ w.label }}** against {{ w.reference or "no reference" }}: speed {{ "%.2f"|format(w.speed_deg_per_day) }} deg/day ({{ "%.3f"|format(w.speed_over_analytic) }} of the analytic){% if w.reference_speed_deg_per_day is defined %}, the reference's {{ "%.2f"|format(w.reference_speed_deg_per_day) }}{% endif %}.

| day | crest (deg) | phase error (deg) | amplitude (m) | amplitude ratio | l2(h) |
|---:|---:|---:|---:|---:|---:|
{% for x in w.times -%}
| {{ "%g"|format(x.day) }} | {{ "%.1f"|format(x.crest_deg) }} | {{ e(x.phase_error_deg, "{:.2f}") }} | {{ "%.1f"|format(x.amplitude_m) }} | {{ e(x.amplitude_ratio, "{:.3f}") }} | {{ e(w.l2_h.get(x.day|round(6)), "{:.2e}") }} |
{% endfor %}{% endfor %}{% endif %}
## Provenance

| | |
|---|---|
{% for k, v in prov -%}
| {{ k }} | {{ v|replace("|", "\\\\|") }} |
{% endfor %}

## Files

[metrics.json](metrics.json) (every figure of this report) · [metrics.csv](metrics.csv) (one row per run) · [index.html](index.html)
"""

HTML = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>sphsw campaign {{ c.id }}</title>
<style>
body { font-family: system-ui, sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; color: #1f2328; font-size: 15px; }
.scroll { overflow-x: auto; margin: 0.5em 0 1.5em; }
table { border-collapse: collapse; font-size: 13px; }
th, td { border: 1px solid #d0d7de; padding: 2px 6px; text-align: right; white-space: nowrap; }
td.wrap { white-space: normal; min-width: 20em; }
th { background: #f6f8fa; position: sticky; top: 0; }
table.sortable th { cursor: pointer; }
table.sortable th:hover { background: #eaeef2; }
td.l, th.l { text-align: left; }
img { max-width: 100%; }
.st { font-weight: bold; }
code { background: #f6f8fa; padding: 0 3px; }
nav { background: #f6f8fa; padding: 0.4em 1em; border-radius: 6px; }
nav a { margin-right: 1em; }
</style></head><body>
<h1>sphsw campaign {{ c.id }}</h1>
<p>Tier <b>{{ c.tier }}</b>: {{ c.description }}. Generated by <code>python3 -m validate campaign</code>
from <a href="metrics.json">metrics.json</a> (one row per run; also <a href="metrics.csv">metrics.csv</a>) and the run files.
Overall: <b style="color: {{ colour(overall) }}">{{ overall }}</b>
({% for k, v in counts.items() %}{{ v }} {{ k }}{% if not loop.last %}, {% endif %}{% endfor %} runs).
{% if reused %}{{ reused }} of {{ runs|length }} runs were reused from an earlier campaign (their wall seconds are as measured then; the runs' own wall seconds sum to {{ "%.0f"|format(run_wall) }} s).{% endif %}</p>
{% for n in c.notes + report_notes %}<p><i>Note:</i> {{ n }}.</p>{% endfor %}
<nav>Contents: {% for id, title in sections %}<a href="#{{ id }}">{{ title }}</a>{% endfor %}</nav>
<p>Statuses: PASS valid and within the catalog's thresholds where they apply; FAIL scored and invalid or
over a threshold; ERROR failed to run or to score; NOREF ran but no reference covers its days;
XFAIL/XPASS an expected failure (catalog) that failed/passed; SKIP the case is unavailable.
Click a column's heading to sort a table.</p>
<h2 id="summary">Summary</h2>
<p>The headline is the run the case's verdict judged (the catalog's thresholds applied to it).</p>
<div class="scroll"><table class="sortable"><thead><tr><th class="l">case</th><th class="l">status</th><th>runs</th><th>wall s</th><th>core s</th><th class="l">headline l2(h)</th><th class="l">reasons / notes</th></tr></thead><tbody>
{% for s in cases %}<tr><td class="l">{{ s.case }}</td><td class="l st" style="color: {{ colour(s.status) }}">{{ s.status }}</td><td>{{ s.runs }}</td><td>{{ "%.1f"|format(s.wall_seconds) }}</td><td>{{ "%.1f"|format(s.core_seconds) }}</td>
<td class="l">{{ headline(s) }}</td>
<td class="l wrap">{{ (s.reasons + s.convergence_failures)|join("; ") }}</td></tr>
{% endfor %}</tbody></table></div>
{% if groups %}<h2 id="verdicts">Verdicts</h2>
<p>Each group of the tier (validate/tiers.toml) and its rules: survived (ran to its end without the
solver's stability stop), bounded (a measure within its bound over the whole run), converged (the error
falls with N at an observed order of at least the one asked). Figures per run.</p>
{% for g in groups %}<h3 id="group-{{ g.id }}">{{ g.id }}</h3>
<p>{{ g.about }} (case {{ g.case }}{% if g.variant %}, variant {{ g.variant }}{% endif %}, {{ "%g"|format(g.days) if g.days is not none else "?" }} days, {{ g.resolutions|join(", ") or "no run" }}{% for k, v in g.options.items() %}, <code>--{{ k }} {{ v }}</code>{% endfor %}{% if g.reference != "catalog" %}, scored against the group's {{ g.reference }} run{% endif %}).{% for x in g.left_out %} <i>Left out:</i> {{ x }}.{% endfor %}</p>
<div class="scroll"><table><thead><tr><th class="l">rule</th><th class="l">verdict</th><th class="l">figures</th><th class="l">why this bound</th></tr></thead><tbody>
{% for v in g.verdicts %}<tr><td class="l wrap">{{ v.rule }}</td><td class="l st" style="color: {{ colour("PASS" if v.met else "FAIL" if v.met is false else "SKIP") }}">{{ mark(v.met) }}</td><td class="l wrap">{{ v.figures|join("; ") }}</td><td class="l wrap">{{ v.why }}</td></tr>
{% endfor %}</tbody></table></div>{% endfor %}{% endif %}
<h2 id="runs">Runs</h2>
<div class="scroll"><table class="sortable"><thead><tr><th class="l">case</th><th class="l">variant</th><th class="l">method</th><th class="l">res.</th><th>day</th><th>l1(h)</th><th>l2(h)</th><th>linf(h)</th><th>l2(wind)</th><th>l2(zeta)</th><th>energy drift</th><th>core s</th><th>steps</th><th class="l">status</th><th class="l">thresholds</th><th class="l">files</th></tr></thead><tbody>
{% for r in runs %}<tr><td class="l">{{ r.case }}</td><td class="l">{{ r.variant }}</td><td class="l">{{ r.method }}</td><td class="l" data-v="{{ r.n }}">{{ r.resolution }}</td><td>{{ "%g"|format(r.time_days if r.time_days is not none else r.days) }}</td>
<td>{{ e(r.l1_h) }}</td><td>{{ e(r.l2_h) }}</td><td>{{ e(r.linf_h) }}</td><td>{{ e(r.l2_wind) }}</td><td>{{ e(r.l2_zeta) }}</td><td>{{ e(r.energy_drift, "{:.2e}") }}</td><td>{{ e(r.core_seconds, "{:.1f}") }}</td><td>{{ r.steps if r.steps is not none else "–" }}</td>
<td class="l st" style="color: {{ colour(r.status) }}">{{ r.status }}</td><td class="l">{{ th(r) }}</td><td class="l">{% for name, href in links(r) %}<a href="{{ href }}">{{ name }}</a> {% endfor %}</td></tr>
{% endfor %}</tbody></table></div>
<p>Run files, logs and references are linked relative to this folder (in the repository: <code>reports/&lt;id&gt;/</code> next to <code>runs/</code>).</p>
<h2 id="maps">Fields and errors</h2>
{% if maps %}<p>The run each case's verdict judged, at its scored day: the height (h, or h+hs with
topography) and its difference from the reference{% if "GAL" in maps %}; for GAL also the relative vorticity and its error{% endif %};
polar views of the error for variants whose flow crosses the poles.</p>
{% for case, f in maps.items() %}<h3>{{ case }}</h3><img alt="{{ case }} maps" src="{{ img(f) }}">
{% endfor %}{% else %}<p>No map: no scored run.</p>{% endif %}
<h2 id="convergence">Convergence</h2>
{% if conv %}<p>Normalised errors against the particle count (spacing ~ N<sup>-1/2</sup>) or the truncation;
order between neighbours and least-squares order, at the last day every rung reached. The verdict is on
l2(h) against the case's expected order (catalog <code>[thresholds] order</code>); "round-off" when the
errors are at machine precision.</p>
<img alt="convergence" src="{{ img(figs.convergence) }}">
{% for t in conv %}<p><b>{{ t.case }} {{ t.variant }}{% if t.get("group") %} (group {{ t.group }}){% endif %}, {{ t.method }}, day {{ "%g"|format(t.time_days) }}</b> — {{ conv_text(t) }}</p>
<div class="scroll"><table><thead><tr><th class="l">resolution</th>{% for m in ["l1_h", "l2_h", "linf_h", "l2_wind"] %}<th>{{ m }}</th><th>order</th>{% endfor %}</tr></thead><tbody>
{% for i in range(t.tables.l2_h.rows|length) %}<tr><td class="l">{{ t.tables.l2_h.rows[i].resolution }}</td>{% for m in ["l1_h", "l2_h", "linf_h", "l2_wind"] %}<td>{{ e(t.tables[m].rows[i].error) }}</td><td>{{ e(t.tables[m].rows[i].order, "{:.2f}") }}</td>{% endfor %}</tr>
{% endfor %}<tr><td class="l">least squares</td>{% for m in ["l1_h", "l2_h", "linf_h", "l2_wind"] %}<td></td><td>{{ e(t.tables[m].least_squares_order, "{:.2f}") }}</td>{% endfor %}</tr></tbody></table></div>
{% endfor %}{% else %}<p>No case has two or more resolutions in this tier (the standard tier has ladders).</p>{% endif %}
<h2 id="speed">Speed against error</h2>
{% if figs.speed %}<p>l2(h) against the core-seconds spent to reach the plotted day (the run's core-seconds scaled
by day / run length), one curve per method: SPH (sphsw) and, where built, the spectral transform model
(sphsw-spectral) at low truncations, scored against the same reference.</p>
<img alt="speed against error" src="{{ img(figs.speed) }}">{% else %}<p>No scored runs.</p>{% endif %}
<h2 id="conservation">Conservation</h2>
{% if figs.conservation %}<p>Normalised drift |I(t) - I(0)| / I(0) of the invariants from the solver's diagnostics, for the
run each case's verdict judged. Mass is exact (constant particle masses): its drift is
round-off or zero (zero is drawn at 1e-17); topography (W5, LSB) exerts a torque on the angular momentum.{% if forced %}
{{ forced|join(", ") }}: forced (catalog <code>physics.forcing</code>): the sources change every invariant, so these
drifts are not conservation measures (docs/cases.md).{% endif %}</p>
<img alt="conservation" src="{{ img(figs.conservation) }}">
<div class="scroll"><table class="sortable"><thead><tr><th class="l">case</th><th class="l">res.</th><th>mass</th><th>energy</th><th>potential enstrophy</th><th>angular momentum</th></tr></thead><tbody>
{% for case, r in heads.items() %}<tr><td class="l">{{ case }}</td><td class="l">{{ r.resolution }}</td><td>{{ e(r.mass_drift, "{:.2e}") }}</td><td>{{ e(r.energy_drift, "{:.2e}") }}</td><td>{{ e(r.enstrophy_drift, "{:.2e}") }}</td><td>{{ e(r.angular_momentum_drift, "{:.2e}") }}</td></tr>
{% endfor %}</tbody></table></div>{% else %}<p>No diagnostics.</p>{% endif %}
<h2 id="disorder">Particle disorder</h2>
{% if disorder_figs %}<p>The arrangement's disorder from the solver's diagnostics (measured before a remap on the
steps that have one, docs/file_contract.md), one line per SPH run of the case: the deviation of the kernel
sum &sum;<sub>j</sub> V<sub>j</sub> W<sub>ij</sub> from 1, the first moment H |&sum;<sub>j</sub> V<sub>j</sub> &nabla;<sub>i</sub>W<sub>ij</sub>|,
and the smallest nearest-neighbour spacing over the mean.</p>
{% for case, f in disorder_figs.items() %}<h3>{{ case }} disorder</h3><img alt="{{ case }} disorder" src="{{ img(f) }}">
{% endfor %}<p>Remapping (<code>sphsw run --remap-every K</code>: every K steps the flow is remapped onto the
initial particle set; 0 never): how often it happened.</p>
<div class="scroll"><table class="sortable"><thead><tr><th class="l">case</th><th class="l">variant</th><th class="l">run</th><th>steps</th><th>remap every</th><th>remaps</th><th>steps per remap</th><th>min spacing / mean</th><th>max kernel-sum rms</th></tr></thead><tbody>
{% for t in remaps %}<tr><td class="l">{{ t.case }}</td><td class="l">{{ t.variant }}</td><td class="l">{{ t.label }}</td><td>{{ e(t.steps, "{:.0f}") }}</td><td>{{ e(t.remap_every, "{:.0f}") }}</td><td>{{ e(t.remaps, "{:.0f}") }}</td><td>{{ e(t.steps_per_remap, "{:.1f}") }}</td><td>{{ e(t.spacing_min, "{:.3f}") }}</td><td>{{ e(t.kernel_sum_rms_max, "{:.2e}") }}</td></tr>
{% endfor %}</tbody></table></div>{% else %}<p>No SPH run file with disorder diagnostics.</p>{% endif %}
{% for n in disorder_notes %}<p><i>Note:</i> {{ n }}.</p>{% endfor %}
{% if wave_fig %}<h2 id="wave">W6 wave</h2>
<p>The wavenumber-4 wave of W6 (<code>python3 -m validate wave-phase RUN --reference REF</code>): its crest's
longitude against the analytic angular speed ({{ "%.2f"|format(waves[0].analytic_speed_deg_per_day) }} deg/day,
Williamson et al. 1992 eq. 142), its amplitude, the amplitude over the reference's and l2(h) against the
reference, at every output day.</p>
<img alt="W6 wave" src="{{ img(wave_fig) }}">
{% for w in waves %}<p><b>{{ w.label }}</b> against {{ w.reference or "no reference" }}: speed {{ "%.2f"|format(w.speed_deg_per_day) }} deg/day
({{ "%.3f"|format(w.speed_over_analytic) }} of the analytic){% if w.reference_speed_deg_per_day is defined %}, the reference's {{ "%.2f"|format(w.reference_speed_deg_per_day) }}{% endif %}.</p>
<div class="scroll"><table><thead><tr><th>day</th><th>crest (deg)</th><th>phase error (deg)</th><th>amplitude (m)</th><th>amplitude ratio</th><th>l2(h)</th></tr></thead><tbody>
{% for x in w.times %}<tr><td>{{ "%g"|format(x.day) }}</td><td>{{ "%.1f"|format(x.crest_deg) }}</td><td>{{ e(x.phase_error_deg, "{:.2f}") }}</td><td>{{ "%.1f"|format(x.amplitude_m) }}</td><td>{{ e(x.amplitude_ratio, "{:.3f}") }}</td><td>{{ e(w.l2_h.get(x.day|round(6)), "{:.2e}") }}</td></tr>
{% endfor %}</tbody></table></div>{% endfor %}{% endif %}
<h2 id="provenance">Provenance</h2>
<div class="scroll"><table>{% for k, v in prov %}<tr><th class="l">{{ k }}</th><td class="l wrap">{{ v }}</td></tr>{% endfor %}</table></div>
<h2 id="files">Files</h2>
<p><a href="metrics.json">metrics.json</a> (every figure of this report) · <a href="metrics.csv">metrics.csv</a> (one row per run) · <a href="index.md">index.md</a></p>
<script>
// Sort a table by the clicked column: numbers (the cell's data-v, else its text) before words.
document.querySelectorAll("table.sortable th").forEach(function (th, col) {
  th.title = "sort";
  th.addEventListener("click", function () {
    var body = th.closest("table").tBodies[0], up = th.dataset.up !== "1";
    th.dataset.up = up ? "1" : "0";
    var key = function (tr) {
      var c = tr.cells[col], s = c.dataset.v !== undefined ? c.dataset.v : c.textContent.trim();
      var x = parseFloat(s);
      return isNaN(x) ? [1, s] : [0, x];
    };
    Array.from(body.rows).sort(function (a, b) {
      var x = key(a), y = key(b);
      var d = x[0] - y[0] || (x[1] < y[1] ? -1 : x[1] > y[1] ? 1 : 0);
      return up ? d : -d;
    }).forEach(function (tr) { body.appendChild(tr); });
  });
});
</script>
</body></html>
"""


def complete_rows(runs: list[dict]) -> list[dict]:
    """Rows with every key the report reads (None where a run was not scored: an ERROR
    row of an older metrics.json has only its identity, status and reasons)."""
    keys = (*verdict.SCORED_KEYS, "thresholds", "thresholds_note", "reasons", "notes",
            "run_file", "run_log", "variant_parameters", "reference_kind")
    out = []
    for r in runs:
        r = dict(r)
        for k in keys:
            r.setdefault(k, [] if k in ("reasons", "notes") else None)
        if r["run_log"] is None and r.get("run_folder"):
            r["run_log"] = str(Path(r["run_folder"]) / "run.log")
        out.append(r)
    return out


def write(report_dir: Path, m: dict, base: Path | None = None) -> list[str]:
    """Draw the report into report_dir from m (its paths relative to `base`, the folder
    the report will be in; default report_dir). Returns the notes on what could not be
    drawn (also shown in the report)."""
    from . import metrics_paths
    report_dir = Path(report_dir)
    base = Path(base) if base is not None else report_dir
    report_dir.mkdir(parents=True, exist_ok=True)
    runs = complete_rows(m["runs"])                       # paths as written (relative)
    resolved = complete_rows(metrics_paths.resolve({**m, "runs": runs}, base)["runs"])
    heads = headline_runs(resolved)
    from . import report_diagnostics
    # The figures are independent and each is drawn by matplotlib alone (11 s
    # of the standard tier's report, one core, 19 figures): drawn in worker
    # processes, the largest first, while this one waits.
    with _figure_pool() as pool:
        disorder_job = pool.submit(report_diagnostics.disorder, resolved, report_dir)
        map_jobs = {case: pool.submit(map_figure, r, report_dir) for case, r in heads.items()}
        convergence_job = pool.submit(convergence_figure, m["convergence"], report_dir)
        wave_job = pool.submit(report_diagnostics.wave, resolved, report_dir)
        speed_job = pool.submit(speed_figure, speed_points(resolved), report_dir)
        conservation_job = pool.submit(conservation_figure, heads, report_dir)
        disorder_figs, remaps, disorder_notes = disorder_job.result()
        wave_fig, waves, wave_notes = wave_job.result()
        figs = {"convergence": convergence_job.result(), "speed": speed_job.result(),
                "conservation": conservation_job.result()}
        map_files = {case: job.result() for case, job in map_jobs.items()}
    maps, report_notes = {}, []
    for case, r in heads.items():
        f = map_files[case]
        if f is None:
            old = base / f"map_{case}.png"
            missing = [x for x in (r["run_file"], r["reference"]) if not x or not Path(x).exists()]
            where = (", ".join(os.path.relpath(x, base.resolve()) if x else "(none)"
                               for x in missing) + " not found relative to the folder"
                     if missing else "its files could not be read")
            if old.is_file() and old.resolve() != (report_dir / old.name).resolve():
                shutil.copy2(old, report_dir / old.name)
                f = old.name
                report_notes.append(f"map of {case} kept from the earlier report: not redrawn, "
                                    f"{where}")
            else:
                report_notes.append(f"no map of {case}: {where}")
        if f:
            maps[case] = f
    disorder_notes += wave_notes
    # The verdict as metrics.json has it (verdict.py; worked out there for a
    # metrics.json written before it was recorded).
    result = m.get("overall") or verdict.overall(m["cases"], runs)
    counts, overall = result["run_counts"], result["status"]

    def img(name):
        data = (report_dir / name).read_bytes()
        return "data:image/png;base64," + base64.b64encode(data).decode("ascii")

    def links(r):
        """Links to the files of a run that exist (a crashed run has a log, no run.nc)."""
        out = []
        for name, key in (("run.nc", "run_file"), ("log", "run_log"), ("reference", "reference")):
            f = metrics_paths.resolve_path(r.get(key), base)
            if f is not None and f.exists():
                out.append((name, Path(os.path.relpath(f, base.resolve())).as_posix()))
        return out

    env = jinja2.Environment(autoescape=False, trim_blocks=False, lstrip_blocks=False,
                             undefined=jinja2.StrictUndefined)
    ctx = dict(c=m["campaign"], cases=m["cases"], runs=runs, conv=m["convergence"],
               heads=heads, maps=maps, figs=figs, counts=counts, overall=overall,
               forced=sorted(case for case, r in heads.items() if r.get("forced")),
               prov=provenance(m), e=_e, sections=sections(m, wave_fig),
               report_notes=report_notes, groups=m.get("groups") or [], mark=verdict_mark,
               disorder_figs=disorder_figs, remaps=remaps, disorder_notes=disorder_notes,
               wave_fig=wave_fig, waves=waves,
               reused=sum(1 for r in runs if r.get("reused")), links=links,
               headline=headline_text, conv_text=convergence_text,
               run_wall=sum(r.get("wall_seconds_measured") or 0.0 for r in runs), th=threshold_text,
               colour=lambda s: STATUS_COLOURS.get(s, "#1f2328"), img=img)
    md = env.from_string(MD).render(**ctx)
    html_env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    html = html_env.from_string(HTML).render(**ctx)
    for name, text in (("index.md", md), ("index.html", html)):
        tmp = report_dir / (name + ".partial")
        tmp.write_text(text)
        os.replace(tmp, report_dir / name)
    return report_notes


GENERATED = ("index.md", "index.html")


def main(a) -> int:
    from . import report_folder
    from .errors import ValidationError
    path = Path(a.metrics)
    try:
        m = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValidationError(f"{path}: cannot read a metrics.json ({e})") from None
    if not isinstance(m, dict) or "campaign" not in m or "runs" not in m:
        raise ValidationError(f"{path}: not a campaign's metrics.json (no 'campaign' and 'runs')")
    folder = path.resolve().parent
    notes = []

    def fill(tmp: Path) -> None:
        # Everything of the folder but what the report draws is kept.
        for f in folder.iterdir():
            if f.is_file() and f.name not in GENERATED and f.suffix != ".png":
                shutil.copy2(f, tmp / f.name)
        notes.extend(write(tmp, m, base=folder))

    report_folder.write_whole(folder, fill)
    for n in notes:
        print(f"validate report: {n}", file=sys.stderr)
    print(folder / "index.html")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="redraw a campaign report from its metrics.json",
                       description="Redraw index.md/html and the figures of a report folder "
                                   "from its metrics.json and the run files it names (relative "
                                   "to the folder). A map whose run file is not found is kept "
                                   "from the folder if it has one, and said so on stderr.")
    p.add_argument("metrics", metavar="METRICS.json")
