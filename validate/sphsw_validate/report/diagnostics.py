"""The report's figures of how a run went, read from the run files (issue
10): the particle arrangement's disorder over time (the diagnostics group's
kernel_sum_rms/max, first_moment_rms/max, spacing_min_over_mean, measured
before a remap on the steps that have one: docs/user/file_contract.md), how often
the particles were remapped (run attributes remaps and remap_every), and
W6's wavenumber-4 wave over time (metrics/wave_phase.py) against its
reference and the analytic angular speed.

A run whose file lacks the diagnostics is listed as missing them: the
figure is never drawn from nothing.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..errors import ValidationError  # noqa: E402
from ..metrics import wave_phase  # noqa: E402
from .figures import DPI, FONT  # noqa: E402

DISORDER = (("kernel_sum_rms", "kernel-sum deviation, rms", "log"),
            ("kernel_sum_max", "kernel-sum deviation, max", "log"),
            ("first_moment_rms", "first moment H|sum V grad W|, rms", "log"),
            ("first_moment_max", "first moment H|sum V grad W|, max", "log"),
            ("spacing_min_over_mean", "min spacing / mean spacing", "linear"))


def run_label(r: dict) -> str:
    """'N2562 paper fibonacci jitter 0.2 5 d': the resolution, the scheme of a
    named scheme's run (tiers.toml `schemes`), the options a run group added
    (campaign/run_groups.py; the particle set by its name) and the length."""
    args = list(r.get("extra_args") or [])
    words = [r["scheme"]] if r.get("scheme") else []
    for name, value in zip(args[::2], args[1::2]):
        words.append(value if name == "--particle-set" else f"{name[2:]} {value}")
    return " ".join([r["resolution"], *words, f"{r['days']:g} d"])


def read_disorder(run_file: str) -> dict | None:
    """{name: (days, values)} of the disorder measures, and the remap attributes;
    None when the file has no such diagnostics."""
    import netCDF4
    try:
        with netCDF4.Dataset(run_file) as d:
            g = d.groups.get("diagnostics")
            if g is None or any(n not in g.variables for n, _, _ in DISORDER):
                return None
            t = np.asarray(g.variables["time"][:], float) / 86400.0
            out = {n: (t, np.ma.filled(np.ma.asarray(g.variables[n][:], float), np.nan))
                   for n, _, _ in DISORDER}
            attrs = d.ncattrs()
            out["_remaps"] = float(d.getncattr("remaps")) if "remaps" in attrs else None
            out["_remap_every"] = float(d.getncattr("remap_every")) if "remap_every" in attrs \
                else None
            out["_steps"] = float(d.getncattr("steps")) if "steps" in attrs else None
            return out
    except OSError:
        return None


def disorder(runs: list[dict], out: Path) -> tuple[dict[str, str], list[dict], list[str]]:
    """Per case a figure of the disorder measures over time, one line per SPH run;
    the remap table rows; notes on runs without the data. runs have resolved paths."""
    figs, table, notes = {}, [], []
    by_case: dict[str, list[tuple[dict, dict]]] = {}
    for r in runs:
        if r["method"] != "sph" or not r.get("run_file") or not Path(r["run_file"]).exists():
            continue
        d = read_disorder(r["run_file"])
        if d is None:
            notes.append(f"{r['case']} {r['variant']} {r['resolution']}: the run file has no "
                         f"disorder diagnostics (a run file older than issue 10's diagnostics)")
            continue
        by_case.setdefault(r["case"], []).append((r, d))
        steps, remaps = d["_steps"], d["_remaps"]
        table.append({"case": r["case"], "variant": r["variant"], "label": run_label(r),
                      "group": r.get("group"), "steps": steps, "remaps": remaps,
                      "remap_every": d["_remap_every"],
                      "steps_per_remap": steps / remaps if steps and remaps else None,
                      "spacing_min": float(np.nanmin(d["spacing_min_over_mean"][1]))
                      if np.isfinite(d["spacing_min_over_mean"][1]).any() else None,
                      "kernel_sum_rms_max": float(np.nanmax(d["kernel_sum_rms"][1][1:]))
                      if d["kernel_sum_rms"][1].size > 1
                      and np.isfinite(d["kernel_sum_rms"][1][1:]).any() else None})
    for case, items in by_case.items():
        # one panel per measure and a last one for the legend (a run's label is long)
        fig, all_axes = plt.subplots(1, len(DISORDER) + 1, figsize=(15, 3.2),
                                     constrained_layout=True,
                                     gridspec_kw={"width_ratios": [1] * len(DISORDER) + [1.1]})
        axes, legend_ax = all_axes[:-1], all_axes[-1]
        for k, (r, d) in enumerate(sorted(items, key=lambda x: (x[0]["n"], run_label(x[0])))):
            for ax, (name, title, scale) in zip(axes, DISORDER):
                t, v = d[name]
                if scale == "log":
                    # the first row is the initial set (a regular set: ~1e-15)
                    ax.semilogy(t, np.maximum(v, 1e-17), lw=0.9, color=f"C{k % 10}",
                                label=f"{r['variant']}: {run_label(r)}")
                else:
                    ax.plot(t, v, lw=0.9, color=f"C{k % 10}", label=f"{r['variant']}: {run_label(r)}")
        for ax, (name, title, _) in zip(axes, DISORDER):
            ax.set_title(title, fontsize=FONT)
            ax.set_xlabel("day", fontsize=FONT)
            ax.tick_params(labelsize=FONT - 1)
            ax.grid(True, which="both", alpha=0.3)
        handles, labels = axes[0].get_legend_handles_labels()
        legend_ax.axis("off")
        legend_ax.legend(handles, labels, loc="center left", fontsize=FONT - 2, frameon=False)
        fig.suptitle(f"{case}: particle disorder over time", fontsize=FONT + 1)
        name = f"disorder_{case}.png"
        fig.savefig(out / name, dpi=DPI)
        plt.close(fig)
        figs[case] = name
    return figs, table, notes


def wave(runs: list[dict], out: Path) -> tuple[str | None, list[dict], list[str]]:
    """W6's wave over time for every scored W6 SPH run against its reference
    (wave_phase.measure): crest longitude against the analytic motion,
    amplitude ratio and phase error against the reference."""
    series, notes = [], []
    for r in runs:
        if r["case"] != "W6" or r["method"] != "sph" or not r.get("run_file"):
            continue
        if not Path(r["run_file"]).exists():
            continue
        ref = r.get("reference") if r.get("reference") and Path(r["reference"]).exists() else None
        try:
            w = wave_phase.measure(r["run_file"], ref)
        except (ValidationError, OSError, KeyError) as e:
            notes.append(f"W6 {r['resolution']}: wave phase not measured ({e})")
            continue
        for x in w["times"]:
            x.setdefault("phase_error_deg", None)
            x.setdefault("amplitude_ratio", None)
        # the reference by its file name (a campaign's run by its folder too),
        # no path of this machine in the report
        name = None if ref is None else Path(ref).name if Path(ref).name != "run.nc" else \
            f"{Path(ref).parent.name}/run.nc"
        series.append({**w, "label": run_label(r), "reference": name,
                       "l2_h": {round(p["time_days"], 6): p["l2_h"] for p in r.get("per_time") or []}})
    if not series:
        return None, [], notes
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), constrained_layout=True)
    analytic = series[0]["analytic_speed_deg_per_day"]
    for k, s in enumerate(series):
        t = np.array([x["day"] for x in s["times"]])
        c = f"C{k % 10}"
        axes[0].plot(t, [x["crest_deg"] - analytic * x["day"] for x in s["times"]], "o-", ms=3,
                     lw=1, color=c, label=s["label"])
        axes[1].plot(t, [x["amplitude_m"] for x in s["times"]], "o-", ms=3, lw=1, color=c)
        if any("amplitude_ratio" in x for x in s["times"]):
            axes[2].plot(t, [math.nan if x["amplitude_ratio"] is None else x["amplitude_ratio"]
                             for x in s["times"]], "o-", ms=3,
                         lw=1, color=c)
        axes[3].semilogy(t, [s["l2_h"].get(round(x["day"], 6)) or math.nan for x in s["times"]],
                         "o-", ms=3, lw=1, color=c)
    titles = ("crest minus the analytic motion (deg)", "wave-4 amplitude of h (m)",
              "amplitude / reference's", "l2(h) against the reference")
    for ax, title in zip(axes, titles):
        ax.set_title(title, fontsize=FONT)
        ax.set_xlabel("day", fontsize=FONT)
        ax.tick_params(labelsize=FONT - 1)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].axhline(0, color="k", lw=0.6)
    axes[2].axhline(1, color="k", lw=0.6)
    axes[0].legend(fontsize=FONT - 2)
    name = "wave_W6.png"
    fig.savefig(out / name, dpi=DPI)
    plt.close(fig)
    return name, series, notes
