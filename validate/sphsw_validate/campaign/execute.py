"""The campaign's second step: running the planned runs, or reusing them.

Runner.run(run) starts `sphsw run` (under an MPI launcher with --ranks R >
1) or `sphsw-spectral run` in the run's folder and records what happened:

    run.nc      the run file (both programs write it atomically)
    run.json    the command, its run digest, exit status, wall seconds
                measured here, and the sha256 of the run.nc it wrote
    run.log     the program's stdout and stderr

A run is reused by content, not by name (issue 37): its run digest is the
sha256 of everything that determines its result, namely the program's own
content (sha256 of the sphsw / sphsw-spectral executable), the case as the
solver reads it (its `sphsw cases --json` entry, after --cases-dir), and
every word of its command line (numbers with all their digits; the --out
path as its file name) but not the MPI launcher's words before it (mpirun
-n R, srun -n R: the solver is bitwise the same at any rank count, so a run
is reused across rank counts and launchers; issue 35). The digest goes to
the program (`--run-digest HEX`, stored as the run file's attribute
run_digest) and into run.json. A folder whose run.json records the same
digest, exit status 0 and the sha256 of the run.nc that is there is reused
(--force reruns it); one of other inputs (another digest, or none) is not
overwritten: it is moved aside to <folder>@<its digest12> (or
@undigested-N), and a folder moved aside earlier whose digest is this
run's is moved back and reused. A run.nc
that is not the file its run wrote (another sha256) is not reused but
reported (ERROR, "changed since its run wrote it"). A run of a measured
scheme (tiers.toml `schemes`) that blew up (exit status 3, its last good
state in run.nc.last-good.nc) is reused the same way: the blow-up is that
scheme's result for those inputs. Analytic references are
made with `sphsw reference` per variant, named by their own digest
(reference_<days>d-<digest12>.nc next to the variant's run folders, with a
.json recording its digest and sha256), so a reference of other output
days, another catalog or another solver is another file.

With --launcher slurm (slurm.py) a run's command is a batch job instead of
a child process; everything else here is the same.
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
from ..files import integrity
from .planned_run import Run, days_csv, exact, fmt_days, variant_args

# sphsw's exit status for a run it stopped as unstable (NaN, h <= 0, ...).
EXIT_UNSTABLE = 3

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
        self.on_stop = []    # more to stop (slurm.py: the campaign's jobs cancelled)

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
        for stop in self.on_stop:
            stop()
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
    return ["--checkpoint-every", exact(r.days / 10), "--resume"]


class Runner:
    def __init__(self, sphsw: Path, spectral: Path | None, ranks: int, force: bool, log,
                 launcher: MpiLauncher | None = None, cores: int | None = None,
                 catalog_dir: Path | None = None, batch=None):
        self.sphsw, self.spectral, self.ranks, self.force, self.log = (
            sphsw, spectral, ranks, force, log)
        # The catalog the campaign planned from is the one the programs read.
        self.catalog_dir = catalog_dir
        # --launcher slurm: a slurm.SlurmLauncher that runs each command as a
        # job (None: here, as a child process); its ranks start as it says.
        self.batch = batch
        if batch is not None:
            launcher = batch.mpi
        if ranks > 1 and launcher is None:
            launcher = find_mpi_launcher()
        self.launcher, self.cores = launcher, cores or os.cpu_count() or 1
        self.lock = threading.Lock()
        self.ref_locks: dict[str, threading.Lock] = {}
        self.made: set[str] = set()   # references made by this campaign (--force: once)
        self.children = Children()
        if batch is not None:
            self.children.on_stop.append(batch.stop)
        self.digest_options: dict[str, bool] = {}

    def program(self, r: Run) -> Path:
        return self.sphsw if r.method == "sph" else self.spectral

    def ranks_of(self, r: Run) -> int:
        return self.ranks if r.method == "sph" else 1

    def launcher_words(self, r: Run) -> list[str]:
        """The MPI launcher's words before r's program (none for one rank)."""
        if r.method == "sph" and self.ranks > 1:
            return self.launcher.prefix(self.ranks, self.cores)
        return []

    def command(self, r: Run, out: Path) -> list[str]:
        return [*self.launcher_words(r), *self.program_command(r, out)]

    def program_command(self, r: Run, out: Path) -> list[str]:
        """r's program's own command line (the launcher's words left out)."""
        # The solver applies the catalog's [solver] settings itself.
        if r.method == "sph":
            return [str(self.sphsw), "run", "-q", "--case", r.case, *variant_args(r.variant),
                    "--particles", str(r.n), "--days", exact(r.days),
                    "--output-days", days_csv(r.output_days), "--out", str(out),
                    *(["--scheme", r.scheme] if r.scheme else []),
                    *r.extra_args, *checkpoint_args(r)]
        return [str(self.spectral), "run", "-q", "--threads", "1", "--case", r.case,
                *variant_args(r.variant), "--truncation", str(r.n),
                "--days", exact(r.days), "--output-days", days_csv(r.output_days),
                "--out", str(out)]

    def takes_run_digest(self, program: Path) -> bool:
        """Whether `program run` has --run-digest (a solver older than issue 37
        has not: validate compare runs old revisions); asked once per program."""
        key = str(program)
        with self.lock:
            if key in self.digest_options:
                return self.digest_options[key]
        ok = takes_option(program, "--run-digest", self.env())
        with self.lock:
            self.digest_options[key] = ok
        return ok

    def run_digest(self, r: Run, cmd: list[str], program: Path) -> tuple[str, dict]:
        """(the run digest, what it is made of): the program's content, the case's
        catalog entry as the solver read it, every word of the program's command
        (the program's path and the --out path left out: the content and the
        folder stand for them; an MPI launcher's words before the program left
        out: the result is bitwise the same at any rank count)."""
        if cmd and cmd[0] != str(program) and str(program) in cmd:
            cmd = cmd[cmd.index(str(program)):]
        words = []
        for i, w in enumerate(cmd):
            if w == str(program):
                w = "<program>"
            elif i > 0 and cmd[i - 1] in ("--out", "-o"):
                w = Path(w).name
            words.append(w)
        case = {k: v for k, v in r.catalog.items() if k != "file"}
        inputs = {"program_sha256": integrity.program_sha256(program),
                  "case_sha256": integrity.digest_of(case), "arguments": words}
        return integrity.digest_of(inputs), inputs

    def env(self) -> dict:
        env = run_env()
        if self.catalog_dir is not None:
            env["SPHSW_CATALOG_DIR"] = str(self.catalog_dir)
        return env

    def run(self, r: Run) -> dict:
        """Run (or reuse) one run; returns the run record (run.json)."""
        program = self.program(r)
        cmd = self.command(r, r.run_file)
        digest, inputs = self.run_digest(r, cmd, program)
        in_file = self.takes_run_digest(program)
        if in_file:
            cmd = [*cmd, "--run-digest", digest]
        key = shlex.join(cmd)
        with self.lock:   # folders of other inputs moved aside, one matching moved back
            rec = self.claim(r.folder, digest)
        if rec is not None and not self.force and r.measured_only \
                and rec.get("exit_status") == EXIT_UNSTABLE and last_good_file(r).exists():
            # a measured scheme's blow-up is its result (bitwise the same for the
            # same inputs): reused like a finished run, not run again each campaign
            rec["reused"] = True
            return rec
        if rec is not None and not self.force and rec.get("exit_status") == 0 \
                and r.run_file.exists():
            rec["reused"] = True
            try:
                sha = integrity.sha256_file(r.run_file)
            except OSError as e:
                sha = f"unreadable ({e})"
            if sha != rec.get("run_file_sha256"):
                rec["changed"] = (f"{r.run_file} is not the file its run wrote: its sha256 "
                                  f"{sha[:16]}... differs from the {str(rec.get('run_file_sha256'))[:16]}"
                                  f"... in run.json (corrupt or replaced; --force reruns it)")
            return rec
        r.folder.mkdir(parents=True, exist_ok=True)
        record_path = r.folder / "run.json"
        # Both programs write their file atomically (a temporary name, then
        # renamed), with the attributes completed and run_days.
        if r.run_file.exists():
            r.run_file.unlink()
        last_good_file(r).unlink(missing_ok=True)   # an earlier attempt's, if any
        self.log(f"  run   {r.label}")
        done = self.execute(r, cmd, digest)
        status = done.pop("exit_status")
        rec = {"command": key, "run_digest": digest, "run_digest_in_file": in_file,
               "inputs": inputs, "exit_status": status, "ranks": self.ranks_of(r),
               "launcher": "slurm" if self.batch is not None else "local", **done,
               "reused": False}
        if status == 0 and not r.run_file.exists():
            rec["exit_status"] = -1
            rec["error"] = "exit status 0 but no run file"
        if rec["exit_status"] == 0:
            rec["run_file_sha256"] = integrity.sha256_file(r.run_file)
        else:
            try:
                text = (r.folder / "run.log").read_text(errors="replace")
            except OSError:
                text = ""
            rec["error"] = rec.get("error") or f"exit status {status}: {failure_lines(text)}"
        write_json_atomic(record_path, rec)
        return rec

    def execute(self, r: Run, cmd: list[str], digest: str) -> dict:
        """Run r's command (here, or as a Slurm job with --launcher slurm):
        {exit_status, wall_seconds_measured, start_utc, end_utc[, error, ...]}."""
        if self.batch is not None:
            try:
                return self.batch.execute(r.label, r.folder, cmd, self.ranks_of(r), self.env(),
                                          digest)
            except OSError as e:
                return {"exit_status": 127, "error": f"not submitted: {e}",
                        "wall_seconds_measured": 0.0}
        t0, start = time.monotonic(), utc_now()
        try:
            with open(r.folder / "run.log", "w") as logf:
                status = self.children.run(cmd, stdout=logf, stderr=subprocess.STDOUT,
                                           env=self.env())
        except OSError:
            status = 127
        return {"exit_status": status, "wall_seconds_measured": time.monotonic() - t0,
                "start_utc": start, "end_utc": utc_now()}

    def claim(self, folder: Path, digest: str) -> dict | None:
        """The run record of `folder` when it holds a run of this digest (None
        otherwise); a folder of other inputs is moved aside first, and one moved
        aside earlier with this digest is moved back."""
        rec = read_record(folder)
        if rec is not None and rec.get("run_digest") == digest:
            return rec
        if folder.exists() and any(folder.iterdir()):
            old = rec.get("run_digest") if rec else None
            tag = old[:12] if isinstance(old, str) and old else "undigested"
            aside = folder.with_name(f"{folder.name}@{tag}")
            k = 1
            while aside.exists():
                k += 1
                aside = folder.with_name(f"{folder.name}@{tag}-{k}")
            os.replace(folder, aside)
            self.log(f"  kept  {folder.name} of other inputs as {aside.name}")
        back = folder.with_name(f"{folder.name}@{digest[:12]}")
        rec = read_record(back)
        if rec is not None and rec.get("run_digest") == digest:
            if folder.exists():
                folder.rmdir()
            os.replace(back, folder)
            return rec
        return None

    def analytic_reference(self, r: Run) -> Path:
        """The analytic reference at r's output days: one file per digest of its
        inputs (the solver's content, the case's catalog entry, the command), made
        once; remade when its file is not the one made (another sha256)."""
        base = f"reference_{fmt_days(r.days)}d"
        cmd = [str(self.sphsw), "reference", "--case", r.case, *variant_args(r.variant),
               "--output-days", days_csv(r.output_days)]
        case = {k: v for k, v in r.catalog.items() if k != "file"}
        inputs = {"program_sha256": integrity.program_sha256(self.sphsw),
                  "case_sha256": integrity.digest_of(case), "arguments": ["<program>", *cmd[1:]]}
        digest = integrity.digest_of(inputs)
        path = (r.reference_folder or r.folder.parent) / f"{base}-{digest[:12]}.nc"
        side = path.with_suffix(".json")
        with self.lock:
            lock = self.ref_locks.setdefault(str(path), threading.Lock())
        with lock:
            if path.exists() and not self.force_ref(path):
                try:
                    kept = json.loads(side.read_text())
                    if kept.get("digest") == digest and \
                            kept.get("sha256") == integrity.sha256_file(path):
                        return path
                except (OSError, ValueError, AttributeError):
                    pass
                self.log(f"  remake {path.name}: not the file made for these inputs")
            err = path.with_name(path.name + ".log")
            side.unlink(missing_ok=True)
            try:
                with open(err, "w") as logf:
                    status = self.children.run([*cmd, "--out", str(path)],
                                               stdout=subprocess.DEVNULL, stderr=logf,
                                               env=self.env())
                text = err.read_text(errors="replace").strip()
            finally:
                err.unlink(missing_ok=True)
            if status != 0 or not path.exists():
                raise ValidationError(f"sphsw reference failed (exit status {status}): {text}")
            write_json_atomic(side, {"digest": digest, "inputs": inputs,
                                     "command": shlex.join([*cmd, "--out", str(path)]),
                                     "sha256": integrity.sha256_file(path)})
            self.made.add(str(path))
            return path

    def force_ref(self, path: Path) -> bool:
        return self.force and str(path) not in self.made


def takes_option(program: Path, option: str, env: dict | None = None) -> bool:
    """Whether `program run --help` lists `option` (--run-digest since issue 37,
    --scheme since 190bf6f: validate compare runs older solvers)."""
    try:
        p = subprocess.run([str(program), "run", "--help"], capture_output=True, text=True,
                           timeout=60, env=env if env is not None else run_env())
        return option in p.stdout + p.stderr
    except (OSError, subprocess.SubprocessError):
        return False


def last_good_file(r: Run) -> Path:
    """The last state that passed the stability check of a run that blew up
    (sphsw exit status 3: OUT.last-good.nc, a run file with completed = 0 and
    the attribute `incomplete` saying where it blew up)."""
    return r.run_file.with_name(r.run_file.name + ".last-good.nc")


def read_record(folder: Path) -> dict | None:
    try:
        rec = json.loads((folder / "run.json").read_text())
        return rec if isinstance(rec, dict) else None
    except (OSError, ValueError):
        return None


def utc_now() -> str:
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def write_json_atomic(path: Path, obj) -> None:
    tmp = path.with_name(path.name + f".partial.{os.getpid()}")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)
