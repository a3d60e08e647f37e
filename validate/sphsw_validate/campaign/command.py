"""The campaign: `sphsw-validate campaign --tier smoke|standard|full`.

Its steps, one module each (this one strings them together):

    catalog.py      the case catalog, as the solver reads it (sphsw cases --json)
    plan.py         the catalog and a tier (validate/sphsw_validate/tiers.toml) to the runs
                    (run_groups.py for a tier of run groups; planned_run.py)
    execute.py      running them (sphsw, and sphsw-spectral as a second method
                    where it is built and the catalog has a [spectral] table),
                    or reusing those already done; analytic references
                    (slurm.py: each run a Slurm batch job, --launcher slurm)
    run_status.py   each run against its reference (metrics/score.py, in the
                    main thread: HDF5 is not thread-safe) and its status
    metrics/verdict.py, metrics/group_verdicts.py
                    the cases', the run groups' and the campaign's verdict
    tables.py       convergence tables, metrics.csv
    report/         the report: reports/<campaign-id>/index.{md,html}

then writes metrics.json (docs/user/file_contract.md, "Metrics files") and
prints a PASS/FAIL summary with one row per case (summary.py).
"""

from __future__ import annotations

import concurrent.futures as cf
import os
import platform
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .. import locations
from ..errors import ValidationError
from ..files import metrics_paths
from ..metrics import group_verdicts, verdict
from ..report import campaign_report, folder
from ..version import commit_key
from . import catalog, execute, options, plan, progress, run_status, slurm, tables
from .planned_run import Run
from .summary import print_summary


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


def main(a) -> int:
    try:
        return campaign(a)
    except execute.Interrupted as e:
        print(f"validate: campaign stopped by {e}: its runs were stopped; finished runs are "
              f"kept and reused by the next campaign", file=sys.stderr, flush=True)
        return 128 + e.signum


def campaign(a) -> int:
    t_start, started = time.monotonic(), execute.utc_now()
    setup = prepare(a)
    log = (lambda s: print(s, flush=True)) if not a.quiet else (lambda s: None)
    announce(setup, a.tier, log)
    runner = execute.Runner(setup.sphsw, setup.spectral if setup.spectral_ok else None,
                            setup.ranks, a.force, log, setup.launcher, setup.cores,
                            setup.cases_dir, setup.batch)
    ref_dir = Path(a.reference_dir) if a.reference_dir else locations.reference_dir()
    rows = run_and_score(setup.runs, runner, ref_dir, setup.jobs, log)
    if setup.batch is not None:
        log(f"  slurm: {len(setup.batch.submitted)} job(s) submitted"
            + (f" ({', '.join(setup.batch.submitted)})" if setup.batch.submitted else "")
            + f", {sum(1 for r in rows if r.get('reused'))} run(s) reused")
    conv, summary, groups, result = judge(rows, setup.tier, setup.skipped)
    metrics = {"campaign": campaign_record(a, setup, started, execute.utc_now(),
                                           time.monotonic() - t_start),
               "overall": result, "cases": summary, "convergence": conv, "runs": rows,
               "groups": groups, "skipped": setup.skipped}
    write_folder(setup.report_dir, metrics, a.no_report)
    print_summary(metrics, setup.report_dir, a.no_report)
    return 1 if metrics["overall"]["status"] == "FAIL" else 0


@dataclass
class Setup:
    """What the command line and the catalog decide before any run starts."""
    tier: dict
    sphsw: Path
    spectral: Path
    spectral_ok: bool
    notes: list[str]
    cores: int
    ranks: int
    jobs: int
    launcher: execute.MpiLauncher | None
    commit: str
    key: str
    dirty: bool
    runs_root: Path
    campaign_id: str
    report_dir: Path
    cases_dir: Path | None
    runs: list[Run]
    skipped: list[dict]
    batch: slurm.SlurmLauncher | None = None


def prepare(a) -> Setup:
    """Check the options, find the programs, plan the runs; a ValidationError
    (exit 2) before anything runs or is written."""
    cases, particles, days = options.check(a)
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
    # --launcher slurm: jobs in the queue at a time (default all), ranks as the job starts them
    batch = slurm.make(a, lambda s: None if a.quiet else print(s, flush=True))
    launcher = batch.mpi if batch else execute.find_mpi_launcher() if ranks > 1 else None
    full, key, dirty = commit_key()
    if a.runs_key:
        key = a.runs_key
    runs_root = Path(a.out).resolve() / key
    campaign_id = a.campaign_id or options.default_id(a.tier, key, cases, particles, days,
                                                      a.max_particles)
    # validate compare plans both sides with HEAD's solver's reading of the catalog
    entries = catalog.load(Path(a.catalog_sphsw) if a.catalog_sphsw else sphsw, cases_dir)
    if cases:
        options.unknown_cases(cases, entries)
    runs, skipped = plan.plan(entries, tier, runs_root, cases, spectral_ok, particles, days,
                              a.max_particles)
    runs, skipped, why = without_unknown_schemes(runs, skipped, sphsw)
    if why:
        notes.append(why)
    if not runs:
        raise ValidationError("the tier selects no runs")
    if batch is not None:
        jobs = a.jobs or len(runs)
    return Setup(tier, sphsw, spectral, spectral_ok, notes, cores, ranks, jobs, launcher, full,
                 key, dirty, runs_root, campaign_id, Path(a.report_dir).resolve() / campaign_id,
                 cases_dir, runs, skipped, batch)


def without_unknown_schemes(runs: list[Run], skipped: list[dict], sphsw: Path,
                            takes=execute.takes_option) -> tuple[list[Run], list[dict], str | None]:
    """The runs of scheme presets left out when the solver has no --scheme (one
    before 190bf6f, as validate compare runs on an older revision): each listed
    as skipped, "not available" with the reason; (runs, skipped, a note or None)."""
    named = [r for r in runs if r.scheme]
    if not named or takes(sphsw, "--scheme"):
        return runs, skipped, None
    schemes = sorted({r.scheme for r in named})
    why = (f"not available: {sphsw} has no --scheme (a solver before 190bf6f, which had "
           f"only its default scheme)")
    skipped = skipped + [{"case": r.case, "scheme": r.scheme, "n": r.n, "days": r.days,
                          "variant": r.variant["name"], "reason": f"{r.label}: {why}"}
                         for r in named]
    note = (f"the {', '.join(schemes)} scheme's {len(named)} runs are {why}")
    return [r for r in runs if not r.scheme], skipped, note


def announce(s: Setup, tier_name: str, log) -> None:
    log(f"campaign {s.campaign_id}: tier {tier_name}, {len(s.runs)} runs, {s.jobs} in parallel, "
        f"{s.ranks} rank(s) each; runs in {s.runs_root}")
    if s.batch:
        log(f"  {s.batch.describe(s.ranks)}")
    elif s.launcher:
        log(f"  SPH runs under {shlex.join(s.launcher.prefix(s.ranks, s.cores))}"
            + (f" ({s.ranks} ranks > {s.cores} cores)" if s.ranks > s.cores else ""))
    for n in s.notes:
        log(f"  note: {n}")


def run_and_score(runs: list[Run], runner: execute.Runner, ref_dir: Path, jobs: int,
                  log) -> list[dict]:
    """Every run run (or reused) and scored; its row in the order of `runs`.

    The runs (subprocesses) go in worker threads, the largest first; their
    netCDF files (HDF5, not thread-safe) are read only here in the main
    thread, as the runs finish. A run scored against another run of the
    campaign (a group's spectral run, run_groups.py) is scored once every run
    has finished."""
    def job(r: Run) -> dict:
        rec = runner.run(r)
        if rec.get("exit_status") == 0 and r.reference_kind == "analytic":
            try:
                runner.analytic_reference(r)
            except ValidationError:
                pass  # reported when scoring
        return rec

    counter = progress.Progress([r.cost_estimate() for r in runs])

    def scored(r: Run, rec: dict) -> dict:
        row = run_status.score_run(r, rec, runner, ref_dir)
        tag = "reused" if row["reused"] else f"{row['wall_seconds_measured'] or 0:.1f} s"
        l2 = row.get("l2_h")
        k = counter.finished(r.cost_estimate(), bool(row["reused"]))
        log(f"  {k} {row['status']:<5} {r.label:<34} l2(h) {'-' if l2 is None else f'{l2:.3e}'}"
            f"  ({tag})  {counter.eta()}")
        return row

    order = sorted(range(len(runs)), key=lambda i: -runs[i].cost_estimate())
    results: dict[int, dict] = {}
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
    return [results[i] for i in range(len(runs))]


def judge(rows: list[dict], tier: dict, skipped: list[dict]) -> tuple[list, list, list, dict]:
    """(convergence tables, the cases' summary, the run groups' verdicts, the
    overall verdict) of the scored rows."""
    conv = tables.convergence_tables(rows)
    summary = verdict.case_summary(rows, conv, skipped)
    groups = group_verdicts.judge(tier.get("groups", []), rows, skipped) if tier.get("groups") \
        else []
    return conv, summary, groups, verdict.overall(summary, rows, groups)


def campaign_record(a, s: Setup, started: str, ended: str, wall_seconds: float) -> dict:
    """metrics.json's "campaign": what ran, where, when, with what."""
    return {
        "id": s.campaign_id, "tier": a.tier, "description": s.tier.get("description", ""),
        "commit": s.commit, "commit_key": s.key, "dirty": s.dirty, "runs_dir": str(s.runs_root),
        "start_utc": started, "end_utc": ended,
        "wall_seconds": wall_seconds, "jobs": s.jobs, "ranks": s.ranks,
        "launcher": "slurm" if s.batch else "local",
        **({"slurm": {"jobs_submitted": len(s.batch.submitted),
                      "sbatch_options": s.batch.opts.sbatch_options(),
                      "mpi": s.batch.mpi.mode if s.batch.mpi else None}} if s.batch else {}),
        "machine": machine(), "solver": str(s.sphsw),
        "spectral": str(s.spectral) if s.spectral_ok else None, "notes": s.notes,
        "command_line": shlex.join([sys.executable, "-m", "sphsw_validate", *sys.argv[1:]]),
    }


def write_folder(report_dir: Path, metrics: dict, no_report: bool) -> None:
    """metrics.json, metrics.csv and the report, written whole: a temporary
    folder, then renamed over the old one (report/folder.py)."""
    # No path of this machine in the files: relative to the report folder.
    written = metrics_paths.relative(metrics, report_dir)

    def fill(tmp: Path) -> None:
        execute.write_json_atomic(tmp / "metrics.json", written)
        tables.write_csv(tmp / "metrics.csv", written["runs"])
        if not no_report:
            campaign_report.write(tmp, written, base=report_dir)

    folder.write_whole(report_dir, fill)
