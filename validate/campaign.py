"""The campaign: `python3 -m validate campaign --tier smoke|standard|full`.

Its steps, one module each:

    catalog.py   the case catalog, as the solver reads it (sphsw cases --json)
    plan.py      the catalog and a tier (validate/tiers.toml) to the runs
    execute.py   running them (sphsw, and sphsw-spectral as a second method
                 where it is built and the catalog has a [spectral] table),
                 or reusing those already done; analytic references
    score.py     each run against its reference (in the main thread: HDF5
                 is not thread-safe)
    verdict.py   thresholds, statuses, the cases' and the campaign's verdict
    tables.py    convergence tables, metrics.csv
    report.py    the report: reports/<campaign-id>/index.{md,html}

This module strings them together, writes metrics.json (docs/file_contract.md,
"Metrics files") and prints a PASS/FAIL summary with one row per case.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import platform
import shlex
import sys
import time
from pathlib import Path

from . import (catalog, execute, group_verdicts, locations, metrics_paths, plan, progress,
               report_folder, tables, verdict)
from .errors import ValidationError

ROOT = Path(__file__).resolve().parent.parent


def machine() -> dict:
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    return {"host": platform.node(), "system": f"{platform.system()} {platform.release()}",
            "machine": platform.machine(), "cpu": cpu, "cores": os.cpu_count(),
            "python": platform.python_version(), "numpy": numpy.__version__}


def options(a) -> tuple[list[str] | None, list[int] | None, float | None]:
    """(--cases, --particles, --days) checked before anything runs: one line and exit 2
    for a bad value (issue 13, defect 12)."""
    cases = particles = None
    if a.cases is not None:
        cases = [c.strip() for c in a.cases.split(",") if c.strip()]
        if not cases:
            raise ValidationError(f"--cases {a.cases!r} names no case")
    if a.particles is not None:
        particles = []
        for x in a.particles.split(","):
            try:
                n = int(x.strip())
            except ValueError:
                raise ValidationError(f"--particles {a.particles!r}: {x.strip()!r} is not a "
                                      f"whole number (e.g. --particles 642,2562)") from None
            if n <= 0:
                raise ValidationError(f"--particles {a.particles!r}: {n} is not a positive count")
            particles.append(n)
        if len(set(particles)) != len(particles):
            raise ValidationError(f"--particles {a.particles!r} repeats a count")
    if a.days is not None and not (math.isfinite(a.days) and a.days > 0):
        raise ValidationError(f"--days {a.days:g}: the run length must be a positive number "
                              f"of days")
    if a.jobs < 0:
        raise ValidationError(f"--jobs {a.jobs}: must be 0 (the cores) or more")
    if a.max_particles is not None and a.max_particles < 642:
        raise ValidationError(f"--max-particles {a.max_particles}: below the smallest particle "
                              f"set (642)")
    if a.ranks < 1:
        raise ValidationError(f"--ranks {a.ranks}: must be 1 or more")
    if a.campaign_id is not None and (not a.campaign_id or "/" in a.campaign_id
                                      or a.campaign_id.startswith(".")):
        raise ValidationError(f"--campaign-id {a.campaign_id!r}: a folder name (no '/', not "
                              f"starting with '.')")
    return cases, particles, a.days


def default_id(tier: str, key: str, cases, particles, days, max_particles=None) -> str:
    """<tier>-<commit12>[-dirty], and what a subset changes, so that a subset never
    replaces the whole tier's report (issue 13, defect 13):
    e.g. smoke-0123456789ab-cases-W2-LSB-N642-days0.2."""
    parts = [tier, key]
    if cases:
        parts += ["cases", *[c.upper() for c in cases]]
    if particles:
        parts.append("N" + "+".join(str(n) for n in particles))
    if days is not None:
        parts.append(f"days{days:g}")
    if max_particles is not None:
        parts.append(f"max{max_particles}")
    return "-".join(parts)


def unknown_cases(cases: list[str], entries: list[dict]) -> None:
    known = {str(c["id"]).upper() for c in entries}
    bad = [c for c in cases if c.upper() not in known]
    if bad:
        raise ValidationError(f"--cases: no case {', '.join(bad)} in the catalog (cases: "
                              f"{', '.join(str(c['id']) for c in entries)})")


def main(a) -> int:
    try:
        return campaign(a)
    except execute.Interrupted as e:
        print(f"validate: campaign stopped by {e}: its runs were stopped; finished runs are "
              f"kept and reused by the next campaign", file=sys.stderr, flush=True)
        return 128 + e.signum


def campaign(a) -> int:
    t_start, started = time.monotonic(), execute.utc_now()
    cases, particles, days = options(a)
    cases_dir = Path(a.cases_dir).resolve() if a.cases_dir else None
    tiers = plan.load_tiers(Path(a.tiers) if a.tiers else None)
    if a.tier not in tiers:
        raise ValidationError(f"unknown tier {a.tier!r}; tiers: {', '.join(tiers)}")
    tier = tiers[a.tier]
    sphsw = Path(a.sphsw) if a.sphsw else locations.program("sphsw")
    if not sphsw.exists():
        raise ValidationError(f"no solver at {sphsw}: build it first (bash tests/build.sh)")
    spectral = Path(a.spectral) if a.spectral else locations.program("sphsw-spectral")
    notes = []
    if a.no_spectral:
        spectral_ok = False
        notes.append("spectral model not run (--no-spectral)")
    else:
        spectral_ok = spectral.exists()
        if not spectral_ok:
            notes.append(f"spectral model not built ({spectral}): no second method in the "
                         f"speed-against-error plot")
    cores = os.cpu_count() or 1
    ranks = max(1, a.ranks)
    jobs = execute.parallel_runs(a.jobs, cores, ranks)
    launcher = execute.find_mpi_launcher() if ranks > 1 else None
    full, key, dirty = execute.commit_key()
    if a.runs_key:
        key = a.runs_key
    runs_root = Path(a.out).resolve() / key
    campaign_id = a.campaign_id or default_id(a.tier, key, cases, particles, days,
                                                   a.max_particles)
    report_dir = Path(a.report_dir).resolve() / campaign_id
    # validate compare plans both sides with HEAD's solver's reading of the catalog
    entries = catalog.load(Path(a.catalog_sphsw) if a.catalog_sphsw else sphsw, cases_dir)
    if cases:
        unknown_cases(cases, entries)
    runs, skipped = plan.plan(entries, tier, runs_root, cases, spectral_ok, particles, days,
                              a.max_particles)
    if not runs:
        raise ValidationError("the tier selects no runs")
    log = (lambda s: print(s, flush=True)) if not a.quiet else (lambda s: None)
    log(f"campaign {campaign_id}: tier {a.tier}, {len(runs)} runs, {jobs} in parallel, "
        f"{ranks} rank(s) each; runs in {runs_root}")
    if launcher:
        log(f"  SPH runs under {shlex.join(launcher.prefix(ranks, cores))}"
            + (f" ({ranks} ranks > {cores} cores)" if ranks > cores else ""))
    for n in notes:
        log(f"  note: {n}")
    runner = execute.Runner(sphsw, spectral if spectral_ok else None, ranks, a.force, log, launcher,
                            cores, cases_dir)
    ref_dir = Path(a.reference_dir) if a.reference_dir else locations.reference_dir()

    # Runs (subprocesses) in worker threads; reading netCDF (HDF5, not
    # thread-safe) only here in the main thread, as the runs finish.
    def job(r: plan.Run) -> dict:
        rec = runner.run(r)
        if rec.get("exit_status") == 0 and r.reference_kind == "analytic":
            try:
                runner.analytic_reference(r)
            except ValidationError:
                pass  # reported when scoring
        return rec

    counter = progress.Progress([r.cost_estimate() for r in runs])

    def scored(r: plan.Run, rec: dict) -> dict:
        row = verdict.score_run(r, rec, runner, ref_dir)
        tag = "reused" if row["reused"] else f"{row['wall_seconds_measured'] or 0:.1f} s"
        l2 = row.get("l2_h")
        k = counter.finished(r.cost_estimate(), bool(row["reused"]))
        log(f"  {k} {row['status']:<5} {r.label:<34} l2(h) {'-' if l2 is None else f'{l2:.3e}'}"
            f"  ({tag})  {counter.eta()}")
        return row

    order = sorted(range(len(runs)), key=lambda i: -runs[i].cost_estimate())
    results: dict[int, dict] = {}
    # A run scored against another run of the campaign (a group's spectral
    # run, run_groups.py) is scored once every run has finished.
    deferred: list[tuple[int, dict]] = []
    with runner.children.guard(), cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        futs = {ex.submit(job, runs[i]): i for i in order}
        for f in cf.as_completed(futs):
            i = futs[f]
            if runs[i].reference_run is not None:
                deferred.append((i, f.result()))
            else:
                results[i] = scored(runs[i], f.result())
    for i, rec in deferred:
        results[i] = scored(runs[i], rec)
    rows = [results[i] for i in range(len(runs))]
    conv = tables.convergence_tables(rows)
    summary = verdict.case_summary(rows, conv, skipped)
    groups = group_verdicts.judge(tier.get("groups", []), rows, skipped) if tier.get("groups") \
        else []
    result = verdict.overall(summary, rows, groups)
    ended = execute.utc_now()
    metrics = {
        "campaign": {
            "id": campaign_id, "tier": a.tier, "description": tier.get("description", ""),
            "commit": full, "commit_key": key, "dirty": dirty, "runs_dir": str(runs_root),
            "start_utc": started, "end_utc": ended,
            "wall_seconds": time.monotonic() - t_start, "jobs": jobs, "ranks": ranks,
            "machine": machine(), "solver": str(sphsw),
            "spectral": str(spectral) if spectral_ok else None, "notes": notes,
            "command_line": shlex.join([sys.executable, "-m", "validate", *sys.argv[1:]]),
        },
        "overall": result, "cases": summary, "convergence": conv, "runs": rows,
        "groups": groups, "skipped": skipped,
    }

    # No path of this machine in the files: relative to the report folder.
    written = metrics_paths.relative(metrics, report_dir)

    def fill(folder: Path) -> None:
        execute.write_json_atomic(folder / "metrics.json", written)
        tables.write_csv(folder / "metrics.csv", written["runs"])
        if not a.no_report:
            from . import report
            report.write(folder, written, base=report_dir)

    # Written whole: a temporary folder, then renamed over the old one.
    report_folder.write_whole(report_dir, fill)
    print_summary(metrics, report_dir, a.no_report)
    return 1 if result["status"] == "FAIL" else 0


def print_summary(m: dict, report_dir: Path, no_report: bool) -> None:
    c = m["campaign"]
    print(f"\n{'case':<6} {'status':<6} {'runs':>4} {'wall s':>8} {'core s':>8}  "
          f"{'headline l2(h)':<34} reasons")
    for s in m["cases"]:
        h = s["headline"]
        head = "-" if not h or h["l2_h"] is None else (
            f"{h['l2_h']:.3e} ({h['resolution']}, day {h['time_days']:g})")
        why = "; ".join(s["reasons"] + s["convergence_failures"])
        print(f"{s['case']:<6} {s['status']:<6} {s['runs']:>4} {s['wall_seconds']:>8.1f} "
              f"{s['core_seconds']:>8.1f}  {head:<34} {why[:120]}")
    result = m["overall"]
    err = [r for r in m["runs"] if r["status"] == "ERROR"]
    fail = [r for r in m["runs"] if r["status"] == "FAIL"]
    if err:
        print("\nFailed to run or score:")
        for r in err:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    if fail:
        print("\nMissed thresholds or invalid:")
        for r in fail:
            print(f"  {r['case']} {r['variant']} {r['resolution']}: {'; '.join(r['reasons'])}")
    if m.get("groups"):
        print("\nVerdicts (validate/tiers.toml groups):")
        for g in m["groups"]:
            for v in g["verdicts"]:
                mark = "met" if v["met"] else "NOT MET" if v["met"] is False else "not run"
                print(f"  {g['id']:<28} {mark:<8} {v['rule'][:60]:<60} {'; '.join(v['figures'])[:150]}")
    print(f"\n{result['status']}: " + ", ".join(f"{v} {k}" for k, v in result["run_counts"].items())
          + f" runs; campaign {c['id']} took {c['wall_seconds']:.0f} s")
    print(f"metrics: {report_dir / 'metrics.json'}")
    if not no_report:
        print(f"report:  {report_dir / 'index.html'}  ({report_dir / 'index.md'})")


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="run a tier of the verification campaign and report",
                       description="Run a campaign tier (validate/tiers.toml) over the case "
                                   "catalog (cases/*.toml), score every run, write "
                                   "metrics.json/csv and reports/<campaign-id>/index.{md,html}.",
                       epilog="Exit status: 0 no case FAIL or ERROR (expected failures and "
                              "missing references do not count), 1 otherwise, 2 bad input.")
    p.add_argument("--tier", required=True, help="smoke | standard | full | hard (validate/tiers.toml)")
    p.add_argument("--force", action="store_true", help="rerun runs already done")
    p.add_argument("--jobs", type=int, default=0, help="runs in parallel (default: the cores)")
    p.add_argument("--ranks", type=int, default=1,
                   help="MPI ranks per SPH run (default 1): R > 1 starts each SPH run as "
                        "mpirun -n R (or mpiexec; --oversubscribe with Open MPI when R "
                        "exceeds the cores) and runs cores // R of them in parallel")
    p.add_argument("--out", default=str(locations.work_dir() / "runs"), help="runs directory (default runs/)")
    p.add_argument("--report-dir", default=str(locations.work_dir() / "reports"),
                   help="reports directory (default reports/): writes <campaign-id>/ in it")
    p.add_argument("--campaign-id", help="default <tier>-<commit>[-dirty]")
    p.add_argument("--runs-key", help="run folder key instead of <commit12>[-dirty], to reuse "
                                      "the runs of another commit (e.g. after a commit that "
                                      "changed only the catalog or the docs)")
    p.add_argument("--cases", help="comma-separated case ids (default: every available case)")
    p.add_argument("--particles", help="comma-separated particle counts instead of the tier's "
                                       "ladder (no spectral runs then)")
    p.add_argument("--days", type=float, help="run length instead of the tier's")
    p.add_argument("--max-particles", type=int, metavar="N",
                   help="leave out the SPH runs of more than N particles (listed as left out "
                        "in the report; e.g. the hard tier without its N = 163842 run)")
    p.add_argument("--tiers", help="tiers file (default validate/tiers.toml)")
    p.add_argument("--cases-dir", help="catalog directory (default: the solver's, cases/); read "
                                        "through sphsw cases --json and given to every run")
    p.add_argument("--reference-dir", help="stored references (default reference/)")
    p.add_argument("--sphsw", help="solver (default build/solver/sphsw)")
    p.add_argument("--catalog-sphsw", metavar="SPHSW",
                   help="the solver whose `sphsw cases --json` plans the runs (default: --sphsw); "
                        "validate compare gives HEAD's, so that an older BASE solver runs the "
                        "runs HEAD's reading of the catalog plans")
    p.add_argument("--spectral", help="spectral model (default build/reference/spectral/sphsw-spectral)")
    p.add_argument("--no-spectral", action="store_true", help="do not run the spectral model")
    p.add_argument("--no-report", action="store_true", help="metrics only, no report")
    p.add_argument("--quiet", action="store_true", help="summary only")
