"""The campaign's second step: running the planned runs, or reusing them.

Runner.run(run) starts `sphsw run` (under an MPI launcher with --ranks R >
1) or `sphsw-spectral run` in the run's folder and records what happened:

    run.nc      the run file (both programs write it atomically)
    run.json    the command, exit status, wall seconds measured here
    run.log     the program's stdout and stderr

A run whose run.nc exists and whose run.json records the same command and
exit status 0 is reused (--force reruns it), so a killed campaign resumes
where it stopped. Analytic references are made once per variant and run
length with `sphsw reference` (reference_<days>d.nc next to the variant's
run folders).
"""

from __future__ import annotations

import datetime as dt
import json
import os
import shlex
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from ..errors import ValidationError
from .planned_run import Run, days_csv, fmt_days, variant_args

# --ranks R > 1: SPH runs are started as `<launcher> -n R sphsw run ...`.
MPI_LAUNCHERS = ("mpirun", "mpiexec")


@dataclass(frozen=True)
class MpiLauncher:
    path: str
    open_mpi: bool      # Open MPI: needs --oversubscribe for more ranks than slots

    def prefix(self, ranks: int, cores: int) -> list[str]:
        """The launcher words before the solver's command ([] for one rank)."""
        if ranks <= 1:
            return []
        cmd = [self.path, "-n", str(ranks)]
        # Open MPI refuses more ranks than slots (by default its count of
        # cores: os.cpu_count() counts hardware threads, so an SMT machine may
        # still refuse R between the two); MPICH's mpiexec oversubscribes
        # without being asked and has no such option.
        if self.open_mpi and ranks > cores:
            cmd.append("--oversubscribe")
        return cmd


def is_open_mpi(version_text: str) -> bool:
    return "Open MPI" in version_text or "OpenRTE" in version_text


def find_mpi_launcher(which=None, version=None) -> MpiLauncher:
    """The first of mpirun, mpiexec on PATH; a ValidationError if neither."""
    which = which or shutil.which
    for name in MPI_LAUNCHERS:
        path = which(name)
        if path:
            text = version(path) if version else launcher_version(path)
            return MpiLauncher(path, is_open_mpi(text))
    raise ValidationError(f"--ranks > 1 runs SPH runs under MPI, but neither "
                          f"{' nor '.join(MPI_LAUNCHERS)} is on PATH (install an MPI, e.g. "
                          f"Debian's openmpi-bin: bash tests/install_dependencies.sh)")


def launcher_version(path: str) -> str:
    try:
        p = subprocess.run([path, "--version"], capture_output=True, text=True, timeout=60)
        return p.stdout + p.stderr
    except (OSError, subprocess.SubprocessError):
        return ""


def parallel_runs(jobs: int, cores: int, ranks: int) -> int:
    """Runs at a time: --jobs (default the cores), at most cores // ranks, at least 1."""
    return max(1, min(jobs or cores, max(1, cores // ranks)))


def failure_lines(log_text: str) -> str:
    """What to quote of a failed run's log: its last 3 lines, or, when the
    program wrote 'error:' lines (under mpirun they come before the
    launcher's own report), the first of those."""
    lines = [x.strip() for x in log_text.strip().splitlines() if x.strip()]
    errors = [x for x in lines if "error:" in x.lower()]
    return errors[0] if errors else " | ".join(lines[-3:])


def run_env(base: dict | None = None, euid: int | None = None) -> dict:
    """The environment of a run: Open MPI's mpirun refuses to run as root
    unless told that it is meant."""
    env = dict(os.environ if base is None else base)
    if (os.geteuid() if euid is None else euid) == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return env


class Interrupted(Exception):
    """The campaign got SIGTERM, SIGINT or SIGHUP; its programs were stopped."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class Children:
    """The programs a campaign starts, which die with it (issue 13, defect 4).

    Each starts in its own session (so that a signal to the group reaches
    mpirun and its ranks alike) under `setpriv --pdeathsig TERM` (util-linux,
    in every Debian): the kernel sends it SIGTERM when the thread that
    started it dies, so even a campaign killed by SIGKILL leaves no orphan
    to write run.nc later. `guard()` makes SIGTERM, SIGINT and SIGHUP of the
    campaign stop them (SIGTERM, then SIGKILL after GRACE_SECONDS) and
    raise Interrupted; no program starts after that.
    """

    GRACE_SECONDS = 5.0
    SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)

    def __init__(self):
        self.lock = threading.Lock()
        self.procs: set[subprocess.Popen] = set()
        self.stopped = False
        self.setpriv = shutil.which("setpriv")

    def run(self, cmd: list[str], **kw) -> int:
        """Run cmd to its end (kw as for Popen); its exit status."""
        full = [self.setpriv, "--pdeathsig", "TERM", "--", *cmd] if self.setpriv else cmd
        with self.lock:
            if self.stopped:
                raise OSError("the campaign is stopping")
            p = subprocess.Popen(full, start_new_session=True, **kw)
            self.procs.add(p)
        try:
            return p.wait()
        finally:
            with self.lock:
                self.procs.discard(p)

    def stop(self) -> int:
        """Stop every running program; how many there were."""
        with self.lock:
            self.stopped = True
            procs = list(self.procs)
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for p in procs:
                if p.poll() is None:
                    try:
                        os.killpg(p.pid, sig)
                    except ProcessLookupError:
                        pass
            deadline = time.monotonic() + self.GRACE_SECONDS
            while time.monotonic() < deadline and any(p.poll() is None for p in procs):
                time.sleep(0.05)
        return len(procs)

    def guard(self):
        """Context manager: the campaign's signals stop the programs, then raise Interrupted."""
        children = self

        class _Guard:
            def __enter__(self):
                def handler(signum, frame):
                    children.stop()
                    raise Interrupted(signum)
                self.old = {s: signal.signal(s, handler) for s in children.SIGNALS}
                return children

            def __exit__(self, *exc):
                for s, h in self.old.items():
                    signal.signal(s, h)
                return False

        return _Guard()


# A run of at least this many particle-days (W6 at N = 40962 for 10 days:
# about 10 minutes of one core with the default scheme) checkpoints ten
# times, so a killed campaign resumes it where it stopped (the finished file
# is bitwise the uninterrupted run's: tests/cli/test_checkpoint.py). With
# --resume and no checkpoint the solver simply starts, so the command is the
# same for the first and every later attempt.
CHECKPOINT_PARTICLE_DAYS = 40962 * 10


def checkpoint_args(r: Run) -> list[str]:
    if r.method != "sph" or r.n * r.days < CHECKPOINT_PARTICLE_DAYS:
        return []
    return ["--checkpoint-every", f"{r.days / 10:g}", "--resume"]


class Runner:
    def __init__(self, sphsw: Path, spectral: Path | None, ranks: int, force: bool, log,
                 launcher: MpiLauncher | None = None, cores: int | None = None,
                 catalog_dir: Path | None = None):
        self.sphsw, self.spectral, self.ranks, self.force, self.log = (
            sphsw, spectral, ranks, force, log)
        # The catalog the campaign planned from is the one the programs read.
        self.catalog_dir = catalog_dir
        if ranks > 1 and launcher is None:
            launcher = find_mpi_launcher()
        self.launcher, self.cores = launcher, cores or os.cpu_count() or 1
        self.lock = threading.Lock()
        self.ref_locks: dict[str, threading.Lock] = {}
        self.made: set[str] = set()   # references made by this campaign (--force: once)
        self.children = Children()

    def command(self, r: Run, out: Path) -> list[str]:
        # The solver applies the catalog's [solver] settings itself.
        if r.method == "sph":
            cmd = [str(self.sphsw), "run", "-q", "--case", r.case, *variant_args(r.variant),
                   "--particles", str(r.n), "--days", f"{r.days:g}",
                   "--output-days", days_csv(r.output_days), "--out", str(out),
                   *r.extra_args, *checkpoint_args(r)]
            if self.ranks > 1:
                cmd = [*self.launcher.prefix(self.ranks, self.cores), *cmd]
            return cmd
        return [str(self.spectral), "run", "-q", "--threads", "1", "--case", r.case,
                *variant_args(r.variant), "--truncation", str(r.n),
                "--days", f"{r.days:g}", "--output-days", days_csv(r.output_days),
                "--out", str(out)]

    def env(self) -> dict:
        env = run_env()
        if self.catalog_dir is not None:
            env["SPHSW_CATALOG_DIR"] = str(self.catalog_dir)
        return env

    def run(self, r: Run) -> dict:
        """Run (or reuse) one run; returns the run record (run.json)."""
        r.folder.mkdir(parents=True, exist_ok=True)
        record_path = r.folder / "run.json"
        # Both programs write their file atomically (a temporary name, then
        # renamed), with the attributes completed and run_days.
        cmd = self.command(r, r.run_file)
        key = shlex.join(cmd)
        if not self.force and r.run_file.exists() and record_path.exists():
            try:
                rec = json.loads(record_path.read_text())
                if rec.get("command") == key and rec.get("exit_status") == 0:
                    rec["reused"] = True
                    return rec
            except (OSError, ValueError):
                pass
        if r.run_file.exists():
            r.run_file.unlink()
        self.log(f"  run   {r.label}")
        t0, start = time.monotonic(), utc_now()
        try:
            with open(r.folder / "run.log", "w") as logf:
                status = self.children.run(cmd, stdout=logf, stderr=subprocess.STDOUT,
                                           env=self.env())
        except OSError:
            status = 127
        wall = time.monotonic() - t0
        rec = {"command": key, "exit_status": status, "wall_seconds_measured": wall,
               "start_utc": start, "end_utc": utc_now(), "reused": False}
        if status == 0 and not r.run_file.exists():
            rec["exit_status"] = -1
            rec["error"] = "exit status 0 but no run file"
        if rec["exit_status"] != 0:
            text = (r.folder / "run.log").read_text(errors="replace")
            rec["error"] = rec.get("error") or f"exit status {status}: {failure_lines(text)}"
        write_json_atomic(record_path, rec)
        return rec

    def analytic_reference(self, r: Run) -> Path:
        """The analytic reference at r's output days (made once per variant and days)."""
        path = r.folder.parent / f"reference_{fmt_days(r.days)}d.nc"
        with self.lock:
            lock = self.ref_locks.setdefault(str(path), threading.Lock())
        with lock:
            if path.exists() and not self.force_ref(path):
                return path
            cmd = [str(self.sphsw), "reference", "--case", r.case, *variant_args(r.variant),
                   "--output-days", days_csv(r.output_days), "--out", str(path)]
            err = path.with_name(path.name + ".log")
            try:
                with open(err, "w") as logf:
                    status = self.children.run(cmd, stdout=subprocess.DEVNULL, stderr=logf,
                                               env=self.env())
                text = err.read_text(errors="replace").strip()
            finally:
                err.unlink(missing_ok=True)
            if status != 0 or not path.exists():
                raise ValidationError(f"sphsw reference failed (exit status {status}): {text}")
            self.made.add(str(path))
            return path

    def force_ref(self, path: Path) -> bool:
        return self.force and str(path) not in self.made


def utc_now() -> str:
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def write_json_atomic(path: Path, obj) -> None:
    tmp = path.with_name(path.name + f".partial.{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)
