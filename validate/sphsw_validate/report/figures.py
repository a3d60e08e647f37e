"""The campaign report's figures drawn from metrics.json's rows and the run
files (report/diagnostics.py draws those of how a run went): the maps of
the runs the verdicts judged, the convergence over the ladders, speed
against error, the invariants' drift. PNG, matplotlib's Agg backend, each
figure in a worker process of figure_pool().
"""

from __future__ import annotations

import concurrent.futures
import math
import multiprocessing
import os
from pathlib import Path

import numpy as np

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..metrics.verdict import row_series  # noqa: E402
from ..files import fields  # noqa: E402
from .render import number  # noqa: E402

DPI = 90
FONT = 9
INVARIANT_LABELS = {"mass": "mass", "energy": "total energy",
                    "enstrophy": "potential enstrophy", "angular_momentum": "|angular momentum|"}


def _save(fig, path: Path) -> str:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path.name


class InlinePool:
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


def figure_pool():
    """Worker processes for the figures, one per available core. Forked: they
    inherit the imported matplotlib and the Agg backend, no figure is open."""
    workers = len(os.sched_getaffinity(0))
    if workers < 2:
        return InlinePool()
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("fork"))


# Variants whose flow crosses the poles get polar views of the error: W2/W3
# at alpha >= pi/3 carry the jet (or the solid-body flow's maximum) within
# 30 degrees of, or over, the geographic poles, where a lon-lat map
# stretches it out of sight.
OVER_POLE_ALPHA = math.pi / 3 - 1e-9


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
            ax.loglog(ns, es, style, ms=3, label=f"{m} (order {number(p, '{:.2f}')})")
        tab = c["tables"]["l2_h"]
        for a, b in zip(tab["rows"][:-1], tab["rows"][1:]):
            if b["order"] is not None and a["error"] and b["error"]:
                ax.annotate(f"{b['order']:.2f}", (math.sqrt(a["n"] * b["n"]),
                                                  math.sqrt(a["error"] * b["error"])),
                            fontsize=FONT - 1, color="0.3")
        ax.set_title(f"{c['case']} {c['variant']} ({c.get('series') or c['method']}), "
                     f"day {c['time_days']:g}", fontsize=FONT)
        _log_ticks(ax)
        ns = [row["n"] for row in c["tables"]["l2_h"]["rows"]]
        ax.set_xticks(ns)
        ax.set_xticklabels([str(x) for x in ns])
        ax.set_xlim(min(ns) / 1.25, max(ns) * 1.25)
        kind = c["tables"]["l2_h"].get("kind") or ("particles" if c["method"] == "sph" else "spectral")
        ax.set_xlabel({"particles": "particles N", "spectral": "truncation T"}.get(
            kind, "grid points (spacing from the grid)"), fontsize=FONT)
        ax.set_ylabel("normalised error", fontsize=FONT)
        ax.tick_params(labelsize=FONT - 1)
        ax.legend(fontsize=FONT - 1)
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    return _save(fig, out / "convergence.png")


def speed_points(runs: list[dict]) -> dict[str, dict]:
    """Per case (first variant scored): day common to all its scored runs and, per
    series (a method; for SPH each scheme apart: "SPH remapped", "SPH paper"),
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
            methods.setdefault(row_series(r), []).append((cost, p["l2_h"], r["resolution"]))
        for v in methods.values():
            v.sort(key=lambda x: (x[0], x[2]))
        out[case] = {"variant": variant, "day": day, "methods": methods}
    return out


# The series of sphsw's default scheme (a run file from before the presets says none).
DEFAULT_SERIES = ("SPH remapped", "SPH")


def speed_figure(points: dict, out: Path) -> str | None:
    if not points:
        return None
    n = len(points)
    cols = min(n, 4)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 3.0 * rows), squeeze=False,
                             constrained_layout=True)
    styles = {"spectral": ("s--", "C3")}
    # sphsw's default scheme blue; its other schemes (tiers.toml `schemes`) orange,
    # brown...; other models (report/models.py) each a style of their own
    schemes = [("^-.", "C1"), ("v-.", "C5"), ("<-.", "C8")]
    others = [("x-", "C2"), ("D-.", "C4"), ("v:", "C9"), ("P-", "C6"), ("*--", "C7")]
    names = list(dict.fromkeys(m for p in points.values() for m in p["methods"]))
    sph = [m for m in names if m == "SPH" or m.startswith("SPH ")]
    default = next((m for m in sph if m in DEFAULT_SERIES), sph[0] if sph else None)
    for method in names:
        if method in styles:
            continue
        if method == default or method == "sph":
            styles[method] = ("o-", "C0")
        elif method in sph:
            styles[method] = schemes[sum(1 for m in styles if m in sph and m != default)
                                     % len(schemes)]
        else:
            styles[method] = others[sum(1 for m in styles if m not in sph and m != "spectral")
                                    % len(others)]
    for ax, (case, p) in zip(axes.flat, points.items()):
        for method, pts in p["methods"].items():
            st, col = styles[method]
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
