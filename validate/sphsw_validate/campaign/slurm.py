"""`validate campaign --launcher slurm`: each run of the campaign one Slurm
batch job (issue 35, item 4).

The campaign plans, reuses, scores and reports exactly as with the local
launcher (execute.py); only the step that runs a run's command differs.
Runner.run(r) hands the command to SlurmLauncher.execute, which

    writes <run folder>/job.sh    a batch script: #SBATCH lines (job name,
                                  --ntasks = the run's ranks, --cpus-per-task=1,
                                  --output = run.log, and --partition/--account/
                                  --time/--slurm-option; it starts in the
                                  campaign's folder, as a local run),
                                  the --slurm-setup lines (e.g. `module load
                                  openmpi`), then the command; the script itself
                                  writes job.json (the command's exit status, its
                                  start and end, host, job id) when it ends
    submits it                    sbatch --parsable (the campaign's environment
                                  goes with it: sbatch's default --export=ALL)
    waits                         for its job.json, or for the job to leave the
                                  queue: one squeue call for all the campaign's
                                  jobs at a time (Poller), every 1 s while jobs
                                  end, less often (up to 30 s) when none does
    reads the end                 sacct where there is accounting, otherwise
                                  `scontrol show job` (kept MinJobAge, 300 s by
                                  default, after the job ends), and job.json

and returns the exit status, the wall time the job measured (not the time
in the queue) and, for a job that did not finish on its own, the
scheduler's reason as the run's error: "Slurm job 12 CANCELLED by 0",
"TIMEOUT (TimeLimit)", "NODE_FAIL", with slurmstepd's line from run.log.
The campaign's row is then ERROR with that reason, as for any failed run.

SPH runs of --ranks R > 1 start in the job as `srun --mpi=pmix -n R sphsw
run ...` when this Slurm has the pmix plugin (`srun --mpi=list`; Debian 12's
slurm-wlm has it and Debian's Open MPI 4.1 runs under it), otherwise as
`mpirun -n R ...` inside the allocation (Open MPI reads the allocation from
the job's environment); --slurm-mpi chooses. The launcher's words are not
in the run digest (execute.py), so a run made at one rank, locally, is
reused at any rank count and by either launcher, and the other way round.

A campaign stopped by SIGTERM, SIGINT or SIGHUP cancels its jobs (scancel)
as the local launcher stops its programs.
"""

from __future__ import annotations

import copy
import json
import os
import re
import shlex
import shutil
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ValidationError

LAUNCHERS = ("local", "slurm")
MPI_CHOICES = ("auto", "pmix", "pmi2", "mpirun")

# Job states (squeue %T, scontrol JobState, sacct State) of a job not yet ended.
ACTIVE_STATES = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED",
                 "REQUEUE_HOLD", "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT",
                 "RESV_DEL_HOLD", "STOPPED", "SPECIAL_EXIT"}
# A job that ended without its command finishing on its own: the run is an
# ERROR with this state as the reason, whatever job.json says.
SCHEDULER_ENDS = {"CANCELLED", "TIMEOUT", "NODE_FAIL", "PREEMPTED", "BOOT_FAIL", "DEADLINE",
                  "OUT_OF_MEMORY", "REVOKED"}

JOB_RECORD = "job.json"
JOB_SCRIPT = "job.sh"


@dataclass(frozen=True)
class SlurmOptions:
    """Where and how the jobs go (`validate campaign --help`, "Slurm")."""
    partition: str | None = None
    account: str | None = None
    time: str | None = None
    options: tuple[str, ...] = ()     # further sbatch options, verbatim (--slurm-option)
    setup: tuple[str, ...] = ()       # shell lines before the run (--slurm-setup)
    mpi: str = "auto"

    def sbatch_options(self) -> list[str]:
        out = []
        if self.partition:
            out.append(f"--partition={self.partition}")
        if self.account:
            out.append(f"--account={self.account}")
        if self.time:
            out.append(f"--time={self.time}")
        return out + list(self.options)


def options_from_args(a) -> SlurmOptions:
    """The Slurm options of a campaign's command line, checked."""
    mpi = getattr(a, "slurm_mpi", None) or "auto"
    if mpi not in MPI_CHOICES:
        raise ValidationError(f"--slurm-mpi {mpi!r}: one of {', '.join(MPI_CHOICES)}")
    opts = tuple(getattr(a, "slurm_option", None) or ())
    for o in opts:
        if not o.startswith("-"):
            raise ValidationError(f"--slurm-option {o!r}: an sbatch option such as "
                                  f"--qos=normal or --mem-per-cpu=2G")
    t = getattr(a, "slurm_time", None)
    if t is not None and not re.fullmatch(r"(\d+-)?\d+(:\d+){0,2}|UNLIMITED|INFINITE", t):
        raise ValidationError(f"--slurm-time {t!r}: a Slurm time limit (MM, HH:MM:SS or "
                              f"D-HH:MM:SS)")
    return SlurmOptions(getattr(a, "slurm_partition", None), getattr(a, "slurm_account", None),
                        t, opts, tuple(getattr(a, "slurm_setup", None) or ()), mpi)


def add_options(p) -> None:
    """--launcher and the Slurm options (validate campaign and validate compare)."""
    p.add_argument("--launcher", choices=LAUNCHERS, default="local",
                   help="where the runs run: local (default: on this machine, --jobs at a "
                        "time) or slurm (each run a batch job, sbatch; the campaign waits, "
                        "collects and reports as with local; docs/user/campaign.md, 'Slurm')")
    g = p.add_argument_group("Slurm (--launcher slurm; sbatch's own SBATCH_* variables "
                             "work too)")
    g.add_argument("--slurm-partition", metavar="P", help="sbatch --partition")
    g.add_argument("--slurm-account", metavar="A", help="sbatch --account")
    g.add_argument("--slurm-time", metavar="LIMIT",
                   help="sbatch --time of every job (e.g. 0:30:00; default the partition's)")
    g.add_argument("--slurm-option", metavar="OPT", action="append", default=[],
                   help="a further sbatch option, verbatim (repeatable: --slurm-option="
                        "--qos=short --slurm-option=--mem-per-cpu=2G)")
    g.add_argument("--slurm-setup", metavar="LINE", action="append", default=[],
                   help="a shell line the job runs before the run (repeatable: "
                        "--slurm-setup 'module load openmpi netcdf')")
    g.add_argument("--slurm-mpi", choices=MPI_CHOICES, default="auto",
                   help="how a job starts R > 1 ranks: srun --mpi=pmix, --mpi=pmi2, or "
                        "mpirun inside the allocation; auto: pmix when `srun --mpi=list` "
                        "has it, else mpirun")


def forwarded_args(a) -> list[str]:
    """The --launcher/--slurm-* words of a's command line, for a campaign that
    validate compare starts ([] for the local launcher)."""
    if getattr(a, "launcher", "local") == "local":
        return []
    out = ["--launcher", a.launcher]
    for opt, key in (("--slurm-partition", "slurm_partition"), ("--slurm-account", "slurm_account"),
                     ("--slurm-time", "slurm_time")):
        if getattr(a, key, None):
            out += [opt, getattr(a, key)]
    for o in getattr(a, "slurm_option", None) or ():
        out.append(f"--slurm-option={o}")
    for s in getattr(a, "slurm_setup", None) or ():
        out += ["--slurm-setup", s]
    if getattr(a, "slurm_mpi", "auto") != "auto":
        out += ["--slurm-mpi", a.slurm_mpi]
    return out


# --- what the scheduler's commands print --------------------------------------

def parse_squeue(text: str) -> dict[str, tuple[str, str]]:
    """`squeue -h -o '%i|%T|%r'`: {job id: (state, reason)}."""
    out = {}
    for line in text.splitlines():
        parts = line.strip().split("|")
        if len(parts) >= 2 and parts[0]:
            out[parts[0].strip()] = (parts[1].strip().upper(),
                                     parts[2].strip() if len(parts) > 2 else "")
    return out


_FIELD = re.compile(r"(?:^|\s)([A-Za-z][A-Za-z0-9_:/]*)=(.*?)(?=\s+[A-Za-z][A-Za-z0-9_:/]*=|\s*$)")


def parse_scontrol(text: str) -> dict[str, str]:
    """`scontrol show job -o ID` (or its multi-line form): its Key=Value fields."""
    return {m.group(1): m.group(2) for m in _FIELD.finditer(" ".join(text.split()))}


def parse_sacct(text: str, job_id: str) -> dict[str, str] | None:
    """`sacct -n -P -X -j ID -o JobID,State,ExitCode,Reason`: the job's line."""
    for line in text.splitlines():
        parts = line.strip().split("|")
        if len(parts) >= 3 and parts[0] == job_id:
            return {"state": parts[1].strip(), "exit_code": parts[2].strip(),
                    "reason": parts[3].strip() if len(parts) > 3 else ""}
    return None


def base_state(state: str) -> str:
    """'CANCELLED by 0' -> 'CANCELLED'."""
    return (state or "").split()[0].upper() if state and state.split() else ""


def stepd_line(log_text: str) -> str | None:
    """slurmstepd's own line in the job's output, e.g. '*** JOB 12 ON node1
    CANCELLED AT 2026-12-25T14:30:35 DUE TO TIME LIMIT ***'."""
    for line in reversed(log_text.splitlines()):
        if "slurmstepd" in line and "***" in line:
            return line[line.index("***"):].strip()
    return None


def scheduler_reason(job_id: str, end: dict, log_text: str) -> str | None:
    """The reason of a job the scheduler ended (CANCELLED, TIMEOUT, NODE_FAIL,
    ...) as the run's error; None when it ended on its own."""
    state = end.get("state") or ""
    if base_state(state) not in SCHEDULER_ENDS:
        return None
    text = f"Slurm job {job_id} {state}"
    reason = end.get("reason") or ""
    if reason and reason not in ("None", "(null)"):
        text += f" ({reason})"
    line = stepd_line(log_text)
    if line:
        text += f": {line}"
    return text


# --- the batch script ---------------------------------------------------------

def job_name(label: str) -> str:
    return "sphsw-" + re.sub(r"[^A-Za-z0-9.=_-]+", "_", label).strip("_")[:100]


def batch_script(label: str, folder: Path, cmd: list[str], ntasks: int, opts: SlurmOptions,
                 digest: str = "") -> str:
    """The batch script of one run: its #SBATCH lines, the setup lines, the
    command, then job.json with the command's exit status and times. The job
    starts in the campaign's folder (sbatch's default), as a local run does."""
    record = folder / JOB_RECORD
    lines = ["#!/bin/bash",
             f"#SBATCH --job-name={job_name(label)}",
             f"#SBATCH --output={folder / 'run.log'}",
             f"#SBATCH --ntasks={ntasks}",
             "#SBATCH --cpus-per-task=1",
             *[f"#SBATCH {o}" for o in opts.sbatch_options()],
             f"# sphsw-validate campaign --launcher slurm: {label}"
             + (f", run digest {digest}" if digest else ""),
             *opts.setup,
             "started=$(date +%s.%N)",
             shlex.join(cmd),
             "status=$?",
             "ended=$(date +%s.%N)",
             "printf '{\"job_id\": \"%s\", \"host\": \"%s\", \"exit_status\": %d, "
             "\"start\": %s, \"end\": %s}\\n' \"${SLURM_JOB_ID:-}\" \"$(hostname)\" "
             f"\"$status\" \"$started\" \"$ended\" > {shlex.quote(str(record))}.partial "
             f"&& mv -f {shlex.quote(str(record))}.partial {shlex.quote(str(record))}",
             "exit $status", ""]
    return "\n".join(lines)


def read_job_record(folder: Path, job_id: str) -> dict | None:
    try:
        rec = json.loads((folder / JOB_RECORD).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or str(rec.get("job_id")) != str(job_id):
        return None
    return rec


# --- the scheduler ------------------------------------------------------------

def _run(cmd: list[str], env: dict | None = None, timeout: float = 120) -> tuple[int, str, str]:
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
        return p.returncode, p.stdout, p.stderr
    except (OSError, subprocess.SubprocessError) as e:
        return 127, "", str(e)


class Scheduler:
    """The Slurm commands the launcher uses; `run` is faked in the tests."""

    def __init__(self, run=_run):
        self.run = run
        self.accounting: bool | None = None

    def submit(self, script: Path, env: dict) -> str:
        rc, out, err = self.run(["sbatch", "--parsable", str(script)], env)
        job = out.strip().split(";")[0].strip()
        if rc != 0 or not job.isdigit():
            msg = " ".join((err or out).split()) or f"exit status {rc}"
            raise ValidationError(f"sbatch refused the job: {msg}")
        return job

    def active(self, ids: list[str]) -> dict[str, tuple[str, str]] | None:
        """{id: (state, reason)} of those of `ids` still in the queue; None
        when squeue did not answer (the jobs are then taken as still there)."""
        if not ids:
            return {}
        rc, out, err = self.run(["squeue", "-h", "-o", "%i|%T|%r", "-j", ",".join(ids)])
        if rc != 0:
            if "Invalid job id" in err:
                return {}       # every one of them has left the queue
            return None
        return {k: v for k, v in parse_squeue(out).items() if v[0] in ACTIVE_STATES}

    def end(self, job_id: str) -> dict:
        """How a job that left the queue ended: {state, reason, exit_code}
        (sacct where there is accounting, else scontrol; state '' when
        neither knows the job any more)."""
        if self.accounting is not False:
            rc, out, err = self.run(["sacct", "-n", "-P", "-X", "-j", job_id,
                                     "-o", "JobID,State,ExitCode,Reason"])
            got = parse_sacct(out, job_id) if rc == 0 else None
            if rc != 0 and ("disabled" in err.lower() or "not running" in err.lower()
                            or rc == 127):
                self.accounting = False
            if got and got["state"]:
                self.accounting = True
                if base_state(got["state"]) not in ACTIVE_STATES:   # sacct may lag squeue
                    return got
        rc, out, _ = self.run(["scontrol", "show", "job", "-o", job_id])
        f = parse_scontrol(out) if rc == 0 else {}
        return {"state": f.get("JobState", ""), "reason": f.get("Reason", ""),
                "exit_code": f.get("ExitCode", "")}

    def cancel(self, ids: list[str]) -> None:
        if ids:
            self.run(["scancel", *ids])

    def mpi_plugins(self) -> str:
        rc, out, err = self.run(["srun", "--mpi=list"])
        return out + err if rc == 0 else ""

    def reachable(self) -> str | None:
        """None when the controller answers, else why not."""
        import pwd
        try:
            user = pwd.getpwuid(os.geteuid()).pw_name
        except KeyError:
            user = str(os.geteuid())
        rc, out, err = self.run(["squeue", "-h", "-o", "%i", "-u", user], timeout=60)
        if rc == 0:
            return None
        return " ".join((err or out).split()) or f"exit status {rc}"


class Poller:
    """One squeue call at a time for all the campaign's jobs: a thread waiting
    for its job shares the answer of the last call. The interval is 1 s while
    jobs leave the queue and grows to 30 s while nothing changes."""

    def __init__(self, scheduler: Scheduler, clock=time.monotonic, sleep=time.sleep,
                 min_interval: float = 1.0, max_interval: float = 30.0):
        self.scheduler, self.clock, self.sleep = scheduler, clock, sleep
        self.min, self.max = min_interval, max_interval
        self.lock = threading.Lock()
        self.jobs: set[str] = set()
        self.gone: set[str] = set()
        self.last_poll = -1e300
        self.last_change = clock()

    def add(self, job: str) -> None:
        with self.lock:
            self.jobs.add(job)
            self.last_change = self.clock()

    def interval(self) -> float:
        quiet = self.clock() - self.last_change
        return max(self.min, min(self.max, 0.1 * quiet))

    def wait(self, job: str, stopped=lambda: False, done=lambda: False) -> None:
        """Until `job` has left the queue, or done() (its job.json is written:
        the command has ended, while the job may still be COMPLETING)."""
        while True:
            finished = done()
            with self.lock:
                if job in self.gone or finished:
                    self.gone.discard(job)
                    self.jobs.discard(job)
                    if finished:
                        self.last_change = self.clock()
                    return
                now = self.clock()
                if now - self.last_poll >= self.interval():
                    self.last_poll = now
                    ids = sorted(self.jobs - self.gone, key=int)
                    active = self.scheduler.active(ids)
                    if active is not None:
                        left = {i for i in ids if i not in active}
                        if left:
                            self.gone |= left
                            self.last_change = self.clock()
                    continue
            if stopped():
                return
            self.sleep(min(self.min, 0.2))

    def active_jobs(self) -> list[str]:
        with self.lock:
            return sorted(self.jobs - self.gone, key=int)


@dataclass
class SlurmMpi:
    """The words before an SPH run's command in a job of R > 1 ranks
    (execute.Runner.command asks `prefix`, as of execute.MpiLauncher)."""
    mode: str          # pmix | pmi2 | mpirun
    mpirun: str = "mpirun"

    def prefix(self, ranks: int, cores: int = 0) -> list[str]:
        if ranks <= 1:
            return []
        if self.mode == "mpirun":
            # inside the allocation: Open MPI and MPICH take the slots from it
            return [self.mpirun, "-n", str(ranks)]
        return ["srun", f"--mpi={self.mode}", "-n", str(ranks)]


def choose_mpi(asked: str, plugins: str) -> str:
    """--slurm-mpi auto: pmix when `srun --mpi=list` lists it, else mpirun."""
    if asked != "auto":
        return asked
    return "pmix" if re.search(r"\bpmix\b", plugins) else "mpirun"


@dataclass
class SlurmLauncher:
    """Runs a run's command as a batch job and waits for it (execute.Runner
    calls `execute`); cancels the campaign's jobs when it is stopped."""
    opts: SlurmOptions
    log: object = print
    scheduler: Scheduler = field(default_factory=Scheduler)
    poller: Poller | None = None
    mpi: SlurmMpi | None = None
    submitted: list[str] = field(default_factory=list)

    def __post_init__(self):
        self.lock = threading.Lock()
        self.stopped = False
        if self.poller is None:
            self.poller = Poller(self.scheduler)

    def check(self, ranks: int, which=shutil.which) -> None:
        """Before anything runs: sbatch and squeue on PATH, the controller
        answering, and how R > 1 ranks start (a ValidationError otherwise)."""
        for prog in ("sbatch", "squeue", "scontrol", "scancel"):
            if which(prog) is None:
                raise ValidationError(f"--launcher slurm needs {prog} on PATH (Slurm's client "
                                      f"commands; Debian: slurm-client)")
        why = self.scheduler.reachable()
        if why:
            raise ValidationError(f"--launcher slurm: the Slurm controller does not answer "
                                  f"({why}); is SLURM_CONF right?")
        if self.mpi is None:
            mode = choose_mpi(self.opts.mpi, self.scheduler.mpi_plugins())
            self.mpi = SlurmMpi(mode)

    def describe(self, ranks: int) -> str:
        where = " ".join(self.opts.sbatch_options()) or "the default partition"
        how = f"; {ranks} ranks as {' '.join(self.mpi.prefix(ranks))}" if ranks > 1 and self.mpi \
            else ""
        return f"runs submitted to Slurm (sbatch {where}){how}"

    def execute(self, label: str, folder: Path, cmd: list[str], ntasks: int, env: dict,
                digest: str = "") -> dict:
        """Submit the run's command, wait for the job, and return {exit_status,
        wall_seconds_measured, start_utc, end_utc, slurm_job_id, slurm_state[,
        error]}; run.log is the job's output."""
        script = folder / JOB_SCRIPT
        script.write_text(batch_script(label, folder, cmd, ntasks, self.opts, digest))
        (folder / JOB_RECORD).unlink(missing_ok=True)
        (folder / "run.log").unlink(missing_ok=True)
        with self.lock:
            if self.stopped:
                raise OSError("the campaign is stopping")
        try:
            job = self.scheduler.submit(script, env)
        except ValidationError as e:
            (folder / "run.log").write_text(f"{e}\n")
            return {"exit_status": -1, "error": str(e), "wall_seconds_measured": 0.0,
                    "slurm_job_id": None, "slurm_state": "NOT_SUBMITTED"}
        with self.lock:
            self.submitted.append(job)
        self.poller.add(job)
        self.log(f"  job   {job} {label}")
        self.poller.wait(job, lambda: self.stopped,
                         lambda: (folder / JOB_RECORD).exists())
        rec = read_job_record(folder, job)
        end = self.scheduler.end(job)
        try:
            log_text = (folder / "run.log").read_text(errors="replace")
        except OSError:
            log_text = ""
        # the state when the campaign saw the end (RUNNING or COMPLETING when
        # job.json came before the job left the queue)
        out = {"slurm_job_id": job, "slurm_state": end.get("state") or None,
               "slurm_exit_code": end.get("exit_code") or None}
        why = scheduler_reason(job, end, log_text)
        if rec is not None:
            out.update(exit_status=int(rec.get("exit_status", -1)),
                       wall_seconds_measured=max(0.0, float(rec["end"]) - float(rec["start"])),
                       start_utc=utc(float(rec["start"])), end_utc=utc(float(rec["end"])),
                       slurm_host=rec.get("host"))
        else:
            out.update(exit_status=-1, wall_seconds_measured=None)
            if why is None and self.stopped:
                why = f"Slurm job {job} cancelled: the campaign was stopped"
            elif why is None:
                state = end.get("state") or "unknown to squeue, sacct and scontrol"
                why = (f"Slurm job {job} ended ({state}) without its command's exit status "
                       f"({JOB_RECORD} not written)")
        if why is not None:
            if out["exit_status"] == 0:
                out["exit_status"] = -1
            out["error"] = why
        return out

    def stop(self) -> int:
        """Cancel the campaign's jobs still in the queue; how many."""
        with self.lock:
            self.stopped = True
        ids = self.poller.active_jobs()
        self.scheduler.cancel(ids)
        return len(ids)


def utc(epoch: float) -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(epoch))


def check_args(a) -> SlurmOptions:
    """The Slurm options of a command line checked (a ValidationError for a
    bad value, or for a --slurm-* option without --launcher slurm)."""
    opts = options_from_args(a)
    if getattr(a, "launcher", "local") != "slurm":
        b = copy.copy(a)
        b.launcher = "slurm"
        given = [w for w in forwarded_args(b) if w.startswith("--slurm-")]
        if given:
            raise ValidationError(f"{given[0].split('=')[0]} is for --launcher slurm")
    return opts


def make(a, log) -> SlurmLauncher | None:
    """The launcher of a campaign's command line (None for local), checked."""
    opts = check_args(a)
    if getattr(a, "launcher", "local") != "slurm":
        return None
    launcher = SlurmLauncher(opts, log)
    launcher.check(max(1, getattr(a, "ranks", 1)))
    return launcher


def checked_forwarded_args(a) -> list[str]:
    """validate compare: its --launcher/--slurm-* options checked as the
    campaign checks them (before anything is built), for its campaigns."""
    check_args(a)
    return forwarded_args(a)
