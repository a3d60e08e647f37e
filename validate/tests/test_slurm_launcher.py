"""`validate campaign --launcher slurm` (campaign/slurm.py; issue 35, item 4).

The first half needs no Slurm: the batch script, the sbatch options, how
R > 1 ranks start, what squeue, scontrol and sacct print (their real output,
captured from Debian 12's slurm-wlm 22.05) and the reason a run's ERROR row
gives, the shared poll, and that the rank count and the launcher are not in
the run digest.

The second half runs campaigns on a real one-node Slurm cluster that the
module starts itself (tests/support/slurm_cluster.sh: slurmctld, slurmd and
munged from Debian's slurm-wlm and munge, a slurm.conf in a folder under
/tmp, stopped at the end); skipped, with the reason, where slurm-wlm is not
installed or the tests do not run as root. The campaigns run the fake solver
(fake_sphsw.py, files in a second) as jobs, and one the real solver at two
ranks through srun.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from sphsw_validate.campaign import execute, slurm
from sphsw_validate.campaign.planned_run import Run
from sphsw_validate.errors import ValidationError

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"
CLUSTER = ROOT / "tests" / "support" / "slurm_cluster.sh"
SPHSW = ROOT / "build" / "solver" / "sphsw"

# Captured from the test cluster (slurm-wlm 22.05.8): a job cancelled while
# running (scancel), one past its --time, and squeue of two jobs.
SCONTROL_CANCELLED = (
    "JobId=2 JobName=wrap UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901758 "
    "Nice=0 Account=(null) QOS=(null) JobState=CANCELLED Reason=None Dependency=(null) "
    "Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:00:02 "
    "TimeLimit=UNLIMITED TimeMin=N/A SubmitTime=2026-12-25T14:29:17 NodeList=localhost "
    "BatchHost=localhost NumNodes=1 NumCPUs=1 NumTasks=1 CPUs/Task=1 ReqB:S:C:T=0:0:*:* "
    "TRES=cpu=1,node=1,billing=1 Command=(null) WorkDir=/tmp StdErr=/tmp/c.out "
    "StdIn=/dev/null StdOut=/tmp/c.out Power= \n")
SCONTROL_TIMEOUT = SCONTROL_CANCELLED.replace("JobId=2", "JobId=3").replace(
    "JobState=CANCELLED Reason=None", "JobState=TIMEOUT Reason=TimeLimit")
LOG_CANCELLED = ("step 1 of 3\n"
                 "slurmstepd-localhost: error: *** JOB 2 ON localhost CANCELLED AT "
                 "2026-12-25T14:29:19 ***\n")
LOG_TIMEOUT = ("slurmstepd-localhost: error: *** JOB 3 ON localhost CANCELLED AT "
               "2026-12-25T14:30:35 DUE TO TIME LIMIT ***\n")
SQUEUE = "7|RUNNING|None\n8|PENDING|Resources\n9|COMPLETING|None\n"


def args(**kw):
    base = dict(launcher="local", slurm_partition=None, slurm_account=None, slurm_time=None,
                slurm_option=[], slurm_setup=[], slurm_mpi="auto", ranks=1)
    base.update(kw)
    return SimpleNamespace(**base)


# --- no Slurm needed -----------------------------------------------------------

def test_parse_squeue_scontrol_sacct():
    assert slurm.parse_squeue(SQUEUE) == {"7": ("RUNNING", "None"), "8": ("PENDING", "Resources"),
                                          "9": ("COMPLETING", "None")}
    f = slurm.parse_scontrol(SCONTROL_CANCELLED)
    assert (f["JobId"], f["JobState"], f["Reason"], f["ExitCode"]) == \
        ("2", "CANCELLED", "None", "0:15")
    assert f["TRES"] == "cpu=1,node=1,billing=1" and f["Power"] == ""
    # the multi-line form reads the same
    assert slurm.parse_scontrol(SCONTROL_CANCELLED.replace(" Requeue", "\n   Requeue")) == f
    assert slurm.parse_sacct("12|CANCELLED by 0|0:0|None\n", "12") == \
        {"state": "CANCELLED by 0", "exit_code": "0:0", "reason": "None"}
    assert slurm.parse_sacct("12|COMPLETED|0:0|None\n", "13") is None


@pytest.mark.parametrize("end, log, expected", [
    ({"state": "CANCELLED by 0", "reason": "None"}, LOG_CANCELLED,
     "Slurm job 2 CANCELLED by 0: *** JOB 2 ON localhost CANCELLED AT 2026-12-25T14:29:19 ***"),
    ({"state": "CANCELLED", "reason": "None"}, LOG_CANCELLED,
     "Slurm job 2 CANCELLED: *** JOB 2 ON localhost CANCELLED AT 2026-12-25T14:29:19 ***"),
    ({"state": "TIMEOUT", "reason": "TimeLimit"}, LOG_TIMEOUT,
     "Slurm job 2 TIMEOUT (TimeLimit): *** JOB 3 ON localhost CANCELLED AT "
     "2026-12-25T14:30:35 DUE TO TIME LIMIT ***"),
    ({"state": "NODE_FAIL", "reason": "NodeDown"}, "", "Slurm job 2 NODE_FAIL (NodeDown)"),
    ({"state": "CANCELLED", "reason": "JobHeldUser"}, "", "Slurm job 2 CANCELLED (JobHeldUser)"),
    ({"state": "COMPLETED", "reason": "None"}, "", None),
    ({"state": "FAILED", "reason": "NonZeroExitCode"}, "", None),   # the run's own exit status
])
def test_scheduler_reason(end, log, expected):
    assert slurm.scheduler_reason("2", end, log) == expected


def test_scontrol_end_read_into_the_reason():
    f = slurm.parse_scontrol(SCONTROL_TIMEOUT)
    end = {"state": f["JobState"], "reason": f["Reason"]}
    assert slurm.scheduler_reason("3", end, LOG_TIMEOUT).startswith(
        "Slurm job 3 TIMEOUT (TimeLimit)")


def test_batch_script_runs_and_records_the_exit_status(tmp_path):
    opts = slurm.SlurmOptions(partition="short", account="proj42", time="0:30:00",
                              options=("--qos=debug",), setup=("export SETUP_RAN=yes",))
    cmd = ["/bin/sh", "-c", 'echo "setup $SETUP_RAN" ; exit 3', "it's quoted"]
    text = slurm.batch_script("W2 alpha=0 N642 1d", tmp_path, cmd, 4, opts, "ab" * 32)
    lines = text.splitlines()
    assert lines[0] == "#!/bin/bash"
    for want in ("#SBATCH --job-name=sphsw-W2_alpha=0_N642_1d",
                 f"#SBATCH --output={tmp_path}/run.log", "#SBATCH --ntasks=4",
                 "#SBATCH --cpus-per-task=1",
                 "#SBATCH --partition=short", "#SBATCH --account=proj42",
                 "#SBATCH --time=0:30:00", "#SBATCH --qos=debug", "export SETUP_RAN=yes"):
        assert want in lines, want
    # sbatch reads #SBATCH lines only before the first command
    first_cmd = next(i for i, x in enumerate(lines[1:], 1) if x and not x.startswith("#"))
    assert all(not x.startswith("#SBATCH") for x in lines[first_cmd:])
    # the script itself, run as a job would run it
    (tmp_path / "job.sh").write_text(text)
    p = subprocess.run(["bash", str(tmp_path / "job.sh")], cwd="/", capture_output=True,
                       text=True, env={**os.environ, "SLURM_JOB_ID": "77"})
    assert p.returncode == 3 and p.stdout == "setup yes\n"
    rec = slurm.read_job_record(tmp_path, "77")
    assert rec["exit_status"] == 3 and rec["end"] >= rec["start"] > 1e9
    assert slurm.read_job_record(tmp_path, "78") is None    # another job's record


def test_ranks_start_through_srun_or_mpirun():
    assert slurm.choose_mpi("auto", "MPI plugin types are...\n\tpmix\n\tnone\n") == "pmix"
    assert slurm.choose_mpi("auto", "MPI plugin types are...\n\tnone\n\tpmi2\n") == "mpirun"
    assert slurm.choose_mpi("pmi2", "") == "pmi2"
    assert slurm.SlurmMpi("pmix").prefix(1) == []
    assert slurm.SlurmMpi("pmix").prefix(4) == ["srun", "--mpi=pmix", "-n", "4"]
    assert slurm.SlurmMpi("mpirun").prefix(4) == ["mpirun", "-n", "4"]


def test_options_checked_and_forwarded():
    a = args(launcher="slurm", slurm_partition="p", slurm_account="acc", slurm_time="1-00:00:00",
             slurm_option=["--qos=x"], slurm_setup=["module load openmpi"], slurm_mpi="mpirun")
    opts = slurm.check_args(a)
    assert opts.sbatch_options() == ["--partition=p", "--account=acc", "--time=1-00:00:00",
                                     "--qos=x"]
    assert slurm.forwarded_args(a) == [
        "--launcher", "slurm", "--slurm-partition", "p", "--slurm-account", "acc",
        "--slurm-time", "1-00:00:00", "--slurm-option=--qos=x",
        "--slurm-setup", "module load openmpi", "--slurm-mpi", "mpirun"]
    assert slurm.forwarded_args(args()) == []
    with pytest.raises(ValidationError, match="--slurm-partition is for --launcher slurm"):
        slurm.check_args(args(slurm_partition="p"))
    with pytest.raises(ValidationError, match="--slurm-time '30 minutes'"):
        slurm.check_args(args(launcher="slurm", slurm_time="30 minutes"))
    with pytest.raises(ValidationError, match="--slurm-option 'qos=x'"):
        slurm.check_args(args(launcher="slurm", slurm_option=["qos=x"]))


def test_scheduler_commands_and_their_answers(tmp_path):
    calls = []
    answers = {"sbatch": (0, "12;cluster1\n", ""),
               "squeue": (0, "7|RUNNING|None\n8|COMPLETED|None\n", ""),
               "sacct": (1, "", "sacct: error: Slurm accounting storage is disabled\n"),
               "scontrol": (0, SCONTROL_CANCELLED, ""), "scancel": (0, "", "")}

    def run(cmd, env=None, timeout=120):
        calls.append(cmd)
        return answers[cmd[0]]
    sched = slurm.Scheduler(run)
    assert sched.submit(tmp_path / "job.sh", {}) == "12"
    assert calls[-1] == ["sbatch", "--parsable", str(tmp_path / "job.sh")]
    assert sched.active(["7", "8"]) == {"7": ("RUNNING", "None")}   # 8 has ended
    assert calls[-1] == ["squeue", "-h", "-o", "%i|%T|%r", "-j", "7,8"]
    assert sched.end("2") == {"state": "CANCELLED", "reason": "None", "exit_code": "0:15"}
    assert [c[0] for c in calls[-2:]] == ["sacct", "scontrol"] and sched.accounting is False
    n = len(calls)
    sched.end("2")
    assert [c[0] for c in calls[n:]] == ["scontrol"]   # no sacct again
    answers["sacct"] = (0, "2|CANCELLED by 0|0:0|None\n", "")
    sched.accounting = None
    assert sched.end("2")["state"] == "CANCELLED by 0"
    answers["sacct"] = (0, "2|RUNNING|0:0|None\n", "")       # accounting behind the queue
    assert sched.end("2")["state"] == "CANCELLED"
    answers["squeue"] = (1, "", "slurm_load_jobs error: Invalid job id specified\n")
    assert sched.active(["9"]) == {}
    answers["squeue"] = (1, "", "slurm_load_jobs error: Unable to contact slurm controller\n")
    assert sched.active(["9"]) is None        # taken as still queued
    answers["sbatch"] = (1, "", "sbatch: error: Batch job submission failed: Invalid account\n")
    with pytest.raises(ValidationError, match="sbatch refused the job: sbatch: error: Batch job "
                                              "submission failed: Invalid account"):
        sched.submit(tmp_path / "job.sh", {})


class FakeScheduler(slurm.Scheduler):
    """Jobs in the queue for `polls` squeue calls, each then writing its
    job.json (a job that ends COMPLETED or FAILED) and leaving the queue."""

    def __init__(self, ends: dict[str, dict], polls: int = 2, exit_status=0):
        super().__init__(run=None)
        self.ends, self.polls, self.exit_status = ends, polls, exit_status
        self.squeue_calls, self.queue, self.next, self.cancelled = 0, {}, 100, []
        self.folders = {}

    def submit(self, script, env):
        self.next += 1
        job = str(self.next)
        self.queue[job] = self.polls
        self.folders[job] = script.parent
        (script.parent / "run.log").write_text(self.ends.get(job, {}).get("log", "ok\n"))
        return job

    def finish(self, job):
        if self.ends.get(job, {}).get("state", "COMPLETED") in ("COMPLETED", "FAILED"):
            (self.folders[job] / "job.json").write_text(json.dumps(
                {"job_id": job, "host": "n1", "exit_status": self.exit_status,
                 "start": 1e9, "end": 1e9 + 2.5}))

    def active(self, ids):
        self.squeue_calls += 1
        out = {}
        for j in ids:
            if self.queue.get(j, 0) > 0:
                self.queue[j] -= 1
                out[j] = ("RUNNING", "None")
                if self.queue[j] == 0:
                    self.finish(j)
        return out

    def end(self, job):
        return self.ends.get(job, {"state": "COMPLETED", "reason": "None", "exit_code": "0:0"})

    def cancel(self, ids):
        self.cancelled += ids


def fake_launcher(sched, **opts):
    clock = [0.0]
    poller = slurm.Poller(sched, clock=lambda: clock[0],
                          sleep=lambda s: clock.__setitem__(0, clock[0] + s))
    return slurm.SlurmLauncher(slurm.SlurmOptions(**opts), lambda s: None, sched, poller,
                               slurm.SlurmMpi("pmix"))


def test_execute_a_finished_job(tmp_path):
    sched = FakeScheduler({})
    got = fake_launcher(sched).execute("W2", tmp_path, ["true"], 1, {})
    assert got["exit_status"] == 0 and got["wall_seconds_measured"] == 2.5
    assert got["slurm_job_id"] == "101" and got["slurm_state"] == "COMPLETED"
    assert "error" not in got and (tmp_path / "job.sh").exists()


def test_execute_a_cancelled_job_is_an_error_with_the_reason(tmp_path):
    sched = FakeScheduler({"101": {"state": "CANCELLED by 0", "reason": "None",
                                   "log": LOG_CANCELLED}})
    got = fake_launcher(sched).execute("W2", tmp_path, ["true"], 1, {})
    assert got["exit_status"] == -1
    assert got["error"].startswith("Slurm job 101 CANCELLED by 0: *** JOB 2 ON localhost")


def test_execute_a_job_refused_by_sbatch(tmp_path):
    class Refusing(FakeScheduler):
        def submit(self, script, env):
            raise ValidationError("sbatch refused the job: sbatch: error: Batch job submission "
                                  "failed: Requested node configuration is not available")
    got = fake_launcher(Refusing({})).execute("W2", tmp_path, ["true"], 64, {})
    assert got["exit_status"] == -1 and "Requested node configuration" in got["error"]
    assert "Requested node configuration" in (tmp_path / "run.log").read_text()


def test_one_squeue_call_serves_every_waiting_job(tmp_path):
    import concurrent.futures as cf
    sched = FakeScheduler({}, polls=3)
    launcher = fake_launcher(sched)
    launcher.poller = slurm.Poller(sched, min_interval=0.05)   # the real clock
    folders = [tmp_path / str(i) for i in range(8)]
    for f in folders:
        f.mkdir()
    with cf.ThreadPoolExecutor(8) as ex:
        got = list(ex.map(lambda f: launcher.execute(f.name, f, ["true"], 1, {}), folders))
    assert all(g["exit_status"] == 0 for g in got)
    assert len(launcher.submitted) == 8
    assert sched.squeue_calls <= 8 + 4, sched.squeue_calls   # not 8 jobs x 4 polls each


def test_poll_interval_grows_while_nothing_changes():
    clock = [0.0]
    p = slurm.Poller(FakeScheduler({}), clock=lambda: clock[0])
    assert p.interval() == 1.0
    clock[0] = 100.0
    assert p.interval() == 10.0
    clock[0] = 1000.0
    assert p.interval() == 30.0


def test_stop_cancels_the_queued_jobs():
    sched = FakeScheduler({})
    launcher = fake_launcher(sched)
    launcher.poller.add("5")
    launcher.poller.add("6")
    assert launcher.stop() == 2 and sched.cancelled == ["5", "6"]


def sph_run(tmp: Path) -> Run:
    v = {"name": "default", "alpha": 0.0, "output_days": [1.0]}
    return Run("W2", v, "sph", 642, 1.0, [1.0], tmp, "analytic", {"id": "W2"})


def test_rank_count_and_launcher_are_not_in_the_run_digest(tmp_path):
    """The solver is bitwise the same at any rank count: a run made at one rank
    here is the run of --ranks 4 under mpirun or srun (it was not: the digest
    had mpirun's words)."""
    r = sph_run(tmp_path)
    ompi = execute.MpiLauncher("/usr/bin/mpirun", True)
    digests, commands = set(), set()
    for ranks, launcher, batch in [(1, None, None), (2, ompi, None), (4, ompi, None),
                                   (4, None, fake_launcher(FakeScheduler({})))]:
        runner = execute.Runner(FAKE, None, ranks, False, print, launcher, 2, batch=batch)
        cmd = runner.command(r, r.run_file)
        commands.add(tuple(cmd))
        digests.add(runner.run_digest(r, cmd, FAKE)[0])
    assert len(commands) == 4 and len(digests) == 1
    # what is in it still counts
    runner = execute.Runner(FAKE, None, 2, False, print, ompi, 2)
    r2 = sph_run(tmp_path)
    r2.n = 2562
    assert runner.run_digest(r2, runner.command(r2, r2.run_file), FAKE)[0] not in digests


# --- a real one-node Slurm cluster -----------------------------------------------

TIER = """
[tiers.tiny]
description = "the fake solver's two cases"
variants = "first"
ladder = [642]
spectral = []
"""


def _why_no_cluster() -> str | None:
    missing = [p for p in ("slurmctld", "slurmd", "munged", "sbatch", "squeue")
               if shutil.which(p) is None and not Path("/usr/sbin", p).exists()]
    if missing:
        return (f"slurm-wlm and munge are not installed ({', '.join(missing)} missing; "
                f"bash tests/install_dependencies.sh)")
    if os.geteuid() != 0:
        return "the test Slurm cluster runs slurmd as root; the tests are not root"
    return None


@pytest.fixture(scope="module")
def cluster():
    why = _why_no_cluster()
    if why:
        pytest.skip(why)
    folder = Path(tempfile.mkdtemp(prefix="sphsw-slurm.", dir="/tmp"))
    env = {**os.environ, "PATH": os.environ.get("PATH", "") + ":/usr/sbin:/sbin"}
    p = subprocess.run(["bash", str(CLUSTER), "start", str(folder)], capture_output=True,
                       text=True, env=env, timeout=180)
    if p.returncode != 0:
        subprocess.run(["bash", str(CLUSTER), "stop", str(folder)], env=env, timeout=120)
        pytest.fail(f"the test Slurm cluster did not start: {p.stderr.strip()}")
    conf = folder / "slurm.conf"
    assert f"export SLURM_CONF={conf}" in p.stdout
    try:
        yield {**env, "SLURM_CONF": str(conf)}
    finally:
        subprocess.run(["bash", str(CLUSTER), "stop", str(folder)], env=env, timeout=120)
        shutil.rmtree(folder, ignore_errors=True)


def campaign(tmp: Path, env: dict, *extra, wait=True, sphsw=FAKE, tier=True):
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--sphsw", str(sphsw),
           "--no-spectral", "--out", str(tmp / "runs"), "--report-dir", str(tmp / "reports"),
           *extra]
    if tier:
        (tmp / "tiers.toml").write_text(TIER)
        cmd[4:4] = ["--tier", "tiny", "--tiers", str(tmp / "tiers.toml")]
    if not wait:
        return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)


def metrics(tmp: Path) -> dict:
    (m,) = (tmp / "reports").glob("*/metrics.json")
    return json.loads(m.read_text())


def test_campaign_through_slurm_and_reused_by_the_local_launcher(cluster, tmp_path):
    p = campaign(tmp_path, cluster, "--launcher", "slurm", "--jobs", "2")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "slurm: 2 job(s) submitted" in p.stdout
    m = metrics(tmp_path)
    assert m["campaign"]["launcher"] == "slurm"
    assert m["campaign"]["slurm"]["jobs_submitted"] == 2
    assert all(r["status"] in ("PASS", "XFAIL", "XPASS") for r in m["runs"])
    recs = [json.loads(f.read_text()) for f in (tmp_path / "runs").rglob("run.json")]
    assert len(recs) == 2 and all(r["launcher"] == "slurm" and r["slurm_job_id"] for r in recs)
    # the state when job.json was seen: the job may not have left the queue yet
    assert all(r["slurm_state"] in ("COMPLETED", "COMPLETING", "RUNNING")
               and r["exit_status"] == 0 for r in recs)
    # the local launcher, and Slurm at another rank count, reuse every run
    p = campaign(tmp_path, cluster)
    assert p.returncode == 0, p.stdout + p.stderr
    assert all(r["reused"] for r in metrics(tmp_path)["runs"])
    p = campaign(tmp_path, cluster, "--launcher", "slurm", "--ranks", "2")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "slurm: 0 job(s) submitted" in p.stdout
    assert all(r["reused"] for r in metrics(tmp_path)["runs"])


def test_a_cancelled_job_is_an_error_row_with_the_reason(cluster, tmp_path):
    """scancel of a running job: its run is ERROR 'Slurm job N CANCELLED ...',
    the other run passes, the report is written."""
    env = {**cluster, "FAKE_SPHSW": "W2=sleep:60"}
    p = campaign(tmp_path, env, "--launcher", "slurm", wait=False)
    job = None
    deadline = time.monotonic() + 120
    while job is None:
        assert time.monotonic() < deadline and p.poll() is None, p.communicate()
        q = subprocess.run(["squeue", "-h", "-o", "%i|%T|%j"], capture_output=True, text=True,
                           env=env)
        for line in q.stdout.splitlines():
            i, state, name = line.split("|")
            if state == "RUNNING" and name.startswith("sphsw-W2"):
                job = i
        time.sleep(0.3)
    time.sleep(1)
    subprocess.run(["scancel", job], env=env, check=True)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 1, out + err
    rows = {r["case"]: r for r in metrics(tmp_path)["runs"]}
    assert rows["W2"]["status"] == "ERROR"
    reason = rows["W2"]["reasons"][0]
    assert reason.startswith(f"failed to run: Slurm job {job} CANCELLED"), reason
    assert "*** JOB" in reason
    assert rows["W3"]["status"] in ("XFAIL", "XPASS", "PASS")
    assert list((tmp_path / "reports").glob("*/index.html"))


def test_campaign_stopped_cancels_its_jobs(cluster, tmp_path):
    env = {**cluster, "FAKE_SPHSW": "W2=sleep:60,W3=sleep:60"}
    p = campaign(tmp_path, env, "--launcher", "slurm", wait=False)
    deadline = time.monotonic() + 120
    while True:
        q = subprocess.run(["squeue", "-h", "-o", "%i|%j"], capture_output=True, text=True,
                           env=env)
        ours = [x.split("|")[0] for x in q.stdout.splitlines() if "|sphsw-" in x]
        if len(ours) == 2:
            break
        assert time.monotonic() < deadline and p.poll() is None, p.communicate()
        time.sleep(0.3)
    p.terminate()
    out, err = p.communicate(timeout=120)
    assert p.returncode == 128 + 15, out + err
    deadline = time.monotonic() + 60
    while True:
        q = subprocess.run(["squeue", "-h", "-o", "%i", "-j", ",".join(ours)],
                           capture_output=True, text=True, env=env)
        if not q.stdout.strip():
            break
        assert time.monotonic() < deadline, f"jobs still queued: {q.stdout}"
        time.sleep(0.5)


def test_slurm_option_without_slurm_is_exit_2(tmp_path):
    p = campaign(tmp_path, dict(os.environ), "--slurm-partition", "debug")
    assert p.returncode == 2 and "--slurm-partition is for --launcher slurm" in p.stderr


def test_no_controller_is_exit_2(tmp_path):
    if shutil.which("sbatch") is None:
        pytest.skip("slurm-client is not installed")
    conf = tmp_path / "slurm.conf"
    conf.write_text("ClusterName=none\nSlurmctldHost=localhost\nSlurmctldPort=1\n"
                    "MessageTimeout=1\nNodeName=localhost CPUs=1\n"
                    "PartitionName=debug Nodes=localhost\n")
    p = campaign(tmp_path, {**os.environ, "SLURM_CONF": str(conf)}, "--launcher", "slurm")
    assert p.returncode == 2 and "the Slurm controller does not answer" in p.stderr, p.stderr


def test_real_solver_two_ranks_through_srun_is_the_one_rank_run(cluster, tmp_path):
    """The real solver as a job of two ranks (srun --mpi=pmix, or mpirun in the
    allocation) writes the file of a one-rank run here (`validate bitwise`),
    under the same run digest."""
    if not SPHSW.exists():
        pytest.skip(f"no solver at {SPHSW} (bash tests/build.sh)")
    if (os.cpu_count() or 1) < 2:
        pytest.skip("a job of two ranks needs a node of two CPUs")
    sub = ["--tier", "smoke", "--cases", "W2", "--particles", "642", "--days", "0.05",
           "--no-report"]
    a, b = tmp_path / "a", tmp_path / "b"
    p = campaign(a, cluster, *sub, "--launcher", "slurm", "--ranks", "2", sphsw=SPHSW, tier=False)
    assert p.returncode == 0, p.stdout + p.stderr
    # the default scheme's run (the smoke tier also runs the paper scheme's,
    # in its own folder <variant>/paper/)
    def default_runs(root, name):
        return [f for f in (root / "runs").rglob(name) if "paper" not in f.parts]

    (rec_file,) = default_runs(a, "run.json")
    rec = json.loads(rec_file.read_text())
    assert rec["ranks"] == 2 and rec["launcher"] == "slurm"
    assert rec["command"].startswith(("srun --mpi=pmix -n 2 ", "mpirun -n 2 "))
    p = campaign(b, cluster, *sub, sphsw=SPHSW, tier=False)
    assert p.returncode == 0, p.stdout + p.stderr
    (local_file,) = default_runs(b, "run.nc")
    q = subprocess.run([sys.executable, "-m", "sphsw_validate", "bitwise", str(local_file),
                        str(rec_file.parent / "run.nc"), "--ignore-attributes",
                        "--skip-variable", "diagnostics/wall_seconds"],
                       cwd=ROOT, capture_output=True, text=True)
    assert q.returncode == 0, q.stdout + q.stderr
    # the same run digest: either campaign would reuse the other's run
    assert json.loads(default_runs(b, "run.json")[0].read_text())["run_digest"] == \
        rec["run_digest"]


def test_compare_takes_the_launcher_options():
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "compare", "--help"], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "--launcher {local,slurm}" in p.stdout
    assert "--slurm-partition" in p.stdout and "--slurm-setup" in p.stdout
    # checked before anything is checked out or built
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "compare", "HEAD", "HEAD",
                        "--slurm-time", "5"], cwd=ROOT, capture_output=True, text=True,
                       timeout=60)
    assert p.returncode == 2 and "--slurm-time is for --launcher slurm" in p.stderr, p.stderr


def test_compare_gives_the_launcher_options_to_its_campaigns(tmp_path, monkeypatch):
    from sphsw_validate.compare import campaigns, revisions
    from sphsw_validate.compare.ruler import Ruler
    from sphsw_validate.compare.sides import Side
    seen = []

    class Stop(Exception):
        pass

    def popen(cmd, **kw):
        seen.append(cmd)
        raise Stop
    monkeypatch.setattr(campaigns.subprocess, "Popen", popen)
    side = Side("head", ".", "tree", state="abc",
                build=revisions.Build("abc", Path("/b/sphsw"), None, 0.0, True))
    ruler = Ruler(ROOT, "abc", "test", {}, {}, "d1g")
    words = slurm.forwarded_args(args(launcher="slurm", slurm_partition="compute",
                                      slurm_option=["--qos=short"]))
    with pytest.raises(Stop):
        campaigns.run_campaign(side, ruler, tmp_path, "smoke", None, 0, 1, lambda s: None,
                               launcher_args=words)
    cmd = seen[0]
    i = cmd.index("--launcher")
    assert cmd[i:i + 4] == ["--launcher", "slurm", "--slurm-partition", "compute"]
    assert "--slurm-option=--qos=short" in cmd
