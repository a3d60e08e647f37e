"""A campaign's report: reports/<campaign-id>/index.md and index.html.

Made from metrics.json (campaign/command.py) and the run files it names;
nothing is recomputed except the maps, which are drawn from the run and
reference fields. Figures are PNG (figures.py, diagnostics.py), written
next to the index files and embedded in index.html (base64), so the HTML
file alone is self-contained and the folder renders as Markdown too. The
two index files are the templates campaign.md.j2 and campaign.html.j2
(render.py).

    sphsw-validate report reports/<campaign-id>/metrics.json

redraws a report from its metrics.json.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from pathlib import Path

from ..errors import ValidationError
from ..files import metrics_paths
from ..metrics import verdict
from ..metrics.verdict import row_series
from . import diagnostics, figures, folder
from .render import embedded_png, number, render, write_files

STATUS_COLOURS = {"PASS": "#1a7f37", "FAIL": "#cf222e", "ERROR": "#8250df", "NOREF": "#9a6700",
                  "XFAIL": "#6e7781", "XPASS": "#0969da", "SKIP": "#6e7781"}


def headline_runs(runs: list[dict]) -> dict[str, dict]:
    """Per case: the run its verdict judged (verdict.headline_run), as in the summary."""
    out = {}
    for case in dict.fromkeys(r["case"] for r in runs):
        head = verdict.headline_run([r for r in runs if r["case"] == case
                                     and r.get("per_time") is not None])
        if head is not None:
            out[case] = head
    return out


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
            parts.append(f"{k} {number(v, '{:.2e}')} ≤ {lim:g} {'✓' if ok else '✗'}")
        return "; ".join(parts)
    return f"n/a ({r.get('thresholds_note') or 'not scored'})"


SECTIONS = (("summary", "Summary"), ("verdicts", "Verdicts"), ("runs", "Runs"),
            ("schemes", "Schemes"),
            ("maps", "Fields and errors"), ("convergence", "Convergence"),
            ("speed", "Speed against error"), ("conservation", "Conservation"),
            ("disorder", "Particle disorder"), ("wave", "W6 wave"),
            ("provenance", "Provenance"), ("files", "Files"))


def sections(m: dict, wave_fig: str | None) -> tuple:
    """The report's sections: the verdicts only for a tier of run groups
    (campaign/run_groups.py), the W6 wave only where a W6 run was measured, the
    schemes only where a tier measures a named scheme."""
    return tuple((k, t) for k, t in SECTIONS
                 if (k != "verdicts" or m.get("groups")) and (k != "wave" or wave_fig)
                 and (k != "schemes" or measured_runs(m["runs"]) or scheme_skips(m)))


def measured_runs(runs: list[dict]) -> list[dict]:
    """The runs of the named schemes (tiers.toml `schemes`): measured, not judged."""
    return [r for r in runs if r.get("judged") is False]


def scheme_skips(m: dict) -> list[dict]:
    return [s for s in m.get("skipped") or [] if s.get("scheme")]


def status_text(r: dict) -> str:
    """A run's status, "(measured)" after a named scheme's, which is not judged."""
    return r["status"] + (" (measured)" if r.get("judged") is False else "")


def outcome_text(r: dict) -> str:
    """What happened to a measured run: its blow-up (day, step, why; the last good
    state's `incomplete` attribute), or its error at the scored day."""
    b = r.get("blow_up")
    if b:
        when = (f"blew up at day {b['day']:g} (step {b['step']})" if b.get("day") is not None
                else "blew up")
        out = f"{when}: {b.get('why') or 'exit status 3'}"
        if b.get("last_good_day") is not None:
            out += f"; last good state at day {b['last_good_day']:g}"
        if b.get("incomplete"):
            out += f" (its file: “{b['incomplete']}”)"
        return out
    if r.get("l2_h") is not None:
        return "; ".join(r.get("reasons") or []) or "ran to its end"
    return "; ".join(r.get("reasons") or []) or r["status"]


def verdict_mark(met) -> str:
    return "met" if met is True else "NOT MET" if met is False else "not run"


def convergence_text(t: dict) -> str:
    """The verdict of a convergence table in words (metrics/convergence.py); a named
    scheme's, measured, says it is not judged."""
    text = _convergence_text(t)
    if t.get("judged") is False:
        text = (f"measured, not judged ({t.get('scheme')} scheme: the catalog's expected order "
                f"is the default's): " + text.replace(" (FAIL)", "").replace("FAIL: ", ""))
    if t.get("missing"):
        text += "; not in the ladder: " + "; ".join(t["missing"])
    return text


def _convergence_text(t: dict) -> str:
    exp = t.get("expected_order")
    # a metrics.json from before the verdicts were recorded: FAIL or not judged
    v = t.get("verdict") or ("FAIL" if not t["pass"] else "pass" if exp is not None
                             else "measured")
    ls = t["tables"]["l2_h"]["least_squares_order"]
    if v == "round-off":
        return "round-off: the errors are at machine precision, no order is computed"
    if v == "at reference accuracy":
        return ("at reference accuracy: fewer than two rungs lie above the instruments' floor, "
                "no order is computed")
    if v == "not converging":
        return "NOT CONVERGING (FAIL): " + "; ".join(t["reasons"])
    if v == "saturates":
        return "saturates, as the catalog expects: " + "; ".join(t["reasons"])
    if v == "FAIL":
        return "FAIL: " + "; ".join(t["reasons"])
    if v == "pass":
        return f"pass: l2(h) order {number(ls, '{:.2f}')}, expected {exp:g} (catalog)"
    return (f"measured: l2(h) order {number(ls, '{:.2f}')}; no expected order in the catalog, "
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
    report_dir = Path(report_dir)
    base = Path(base) if base is not None else report_dir
    report_dir.mkdir(parents=True, exist_ok=True)
    runs = complete_rows(m["runs"])                       # paths as written (relative)
    resolved = complete_rows(metrics_paths.resolve({**m, "runs": runs}, base)["runs"])
    heads = headline_runs(resolved)
    drawn = draw_figures(m, resolved, heads, report_dir)
    maps, report_notes = kept_maps(heads, drawn["maps"], report_dir, base)
    # The verdict as metrics.json has it (metrics/verdict.py; worked out there
    # for a metrics.json written before it was recorded).
    result = m.get("overall") or verdict.overall(m["cases"], runs)

    def links(r):
        """Links to the files of a run that exist (a crashed run has a log, no run.nc)."""
        out = []
        for name, key in (("run.nc", "run_file"), ("log", "run_log"), ("reference", "reference")):
            f = metrics_paths.resolve_path(r.get(key), base)
            if f is not None and f.exists():
                out.append((name, Path(os.path.relpath(f, base.resolve())).as_posix()))
        return out

    ctx = dict(c=m["campaign"], cases=m["cases"], runs=runs, conv=m["convergence"],
               heads=heads, maps=maps, figs=drawn["figs"], counts=result["run_counts"],
               overall=result["status"],
               forced=sorted(case for case, r in heads.items() if r.get("forced")),
               prov=provenance(m), e=number, sections=sections(m, drawn["wave_fig"]),
               report_notes=report_notes, groups=m.get("groups") or [], mark=verdict_mark,
               disorder_figs=drawn["disorder_figs"], remaps=drawn["remaps"],
               disorder_notes=drawn["disorder_notes"] + drawn["wave_notes"],
               wave_fig=drawn["wave_fig"], waves=drawn["waves"],
               reused=sum(1 for r in runs if r.get("reused")), links=links,
               headline=headline_text, conv_text=convergence_text,
               run_wall=sum(r.get("wall_seconds_measured") or 0.0 for r in runs), th=threshold_text,
               colour=lambda s: STATUS_COLOURS.get(s, "#1f2328"),
               measured=measured_runs(runs), scheme_skips=scheme_skips(m), series=row_series,
               status_text=status_text, outcome=outcome_text,
               measured_counts=result.get("measured_run_counts") or {},
               img=lambda name: embedded_png(report_dir, name))
    write_files(report_dir, {"index.md": render("campaign.md.j2", **ctx),
                             "index.html": render("campaign.html.j2", **ctx)})
    return report_notes


def draw_figures(m: dict, resolved: list[dict], heads: dict[str, dict], out: Path) -> dict:
    """Every figure of the report, drawn into `out`: their file names (None where
    there was nothing to draw), the W6 wave and remap tables, the notes on runs
    without the data.

    The figures are independent and each is drawn by matplotlib alone (11 s
    of the standard tier's report, one core, 19 figures): drawn in worker
    processes, the largest first, while this one waits."""
    with figures.figure_pool() as pool:
        disorder_job = pool.submit(diagnostics.disorder, resolved, out)
        map_jobs = {case: pool.submit(figures.map_figure, r, out) for case, r in heads.items()}
        convergence_job = pool.submit(figures.convergence_figure, m["convergence"], out)
        wave_job = pool.submit(diagnostics.wave, resolved, out)
        speed_job = pool.submit(figures.speed_figure, figures.speed_points(resolved), out)
        conservation_job = pool.submit(figures.conservation_figure, heads, out)
        disorder_figs, remaps, disorder_notes = disorder_job.result()
        wave_fig, waves, wave_notes = wave_job.result()
        return {"disorder_figs": disorder_figs, "remaps": remaps,
                "disorder_notes": disorder_notes, "wave_fig": wave_fig, "waves": waves,
                "wave_notes": wave_notes,
                "figs": {"convergence": convergence_job.result(), "speed": speed_job.result(),
                         "conservation": conservation_job.result()},
                "maps": {case: job.result() for case, job in map_jobs.items()}}


def kept_maps(heads: dict[str, dict], drawn: dict[str, str | None], report_dir: Path,
              base: Path) -> tuple[dict[str, str], list[str]]:
    """The map of each case: drawn, or, when its run or reference file is not
    found (a report redrawn away from its runs), the folder's earlier one,
    with a note either way."""
    maps, notes = {}, []
    for case, r in heads.items():
        f = drawn[case]
        if f is None:
            old = base / f"map_{case}.png"
            missing = [x for x in (r["run_file"], r["reference"]) if not x or not Path(x).exists()]
            where = (", ".join(os.path.relpath(x, base.resolve()) if x else "(none)"
                               for x in missing) + " not found relative to the folder"
                     if missing else "its files could not be read")
            if old.is_file() and old.resolve() != (report_dir / old.name).resolve():
                shutil.copy2(old, report_dir / old.name)
                f = old.name
                notes.append(f"map of {case} kept from the earlier report: not redrawn, "
                             f"{where}")
            else:
                notes.append(f"no map of {case}: {where}")
        if f:
            maps[case] = f
    return maps, notes


GENERATED = ("index.md", "index.html")


def main(a) -> int:
    if getattr(a, "models", None) is None and (getattr(a, "campaign", None) or getattr(a, "out", None)):
        raise ValidationError("--campaign and --out go with --models")
    if a.metrics is None:
        raise ValidationError("give a campaign's METRICS.json, or --models MODELS.toml")
    path = Path(a.metrics)
    try:
        m = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ValidationError(f"{path}: cannot read a metrics.json ({e})") from None
    if not isinstance(m, dict) or "campaign" not in m or "runs" not in m:
        raise ValidationError(f"{path}: not a campaign's metrics.json (no 'campaign' and 'runs')")
    report_dir = path.resolve().parent
    notes = []

    def fill(tmp: Path) -> None:
        # Everything of the folder but what the report draws is kept.
        for f in report_dir.iterdir():
            if f.is_file() and f.name not in GENERATED and f.suffix != ".png":
                shutil.copy2(f, tmp / f.name)
        notes.extend(write(tmp, m, base=report_dir))

    folder.write_whole(report_dir, fill)
    for n in notes:
        print(f"validate report: {n}", file=sys.stderr)
    print(report_dir / "index.html")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("report", help="redraw a campaign report from its metrics.json, or report "
                                      "other models' scores beside a campaign's (--models)",
                       description="Redraw index.md/html and the figures of a report folder "
                                   "from its metrics.json and the run files it names (relative "
                                   "to the folder). A map whose run file is not found is kept "
                                   "from the folder if it has one, and said so on stderr. "
                                   "With --models: score the files a manifest lists (models, "
                                   "files, resolutions, core seconds, variables) and report them "
                                   "beside the sphsw and spectral rows of a campaign's "
                                   "metrics.json (docs/user/scoring.md).")
    p.add_argument("metrics", metavar="METRICS.json", nargs="?",
                   help="the campaign's metrics.json whose report to redraw")
    p.add_argument("--models", metavar="MODELS.toml",
                   help="a manifest (TOML or JSON) of other models' files to score and report")
    p.add_argument("--campaign", metavar="METRICS.json",
                   help="with --models: the campaign whose sphsw and spectral rows go beside "
                        "them (default: the manifest's `campaign`)")
    p.add_argument("--out", metavar="DIR",
                   help="with --models: the report folder (default reports/models-<manifest>)")
