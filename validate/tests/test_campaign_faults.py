"""The campaign's faults and bad input (issue 13, defects 4, 9, 10, 11, 12, 13),
on a fake solver (fake_sphsw.py: a two-case catalog, files in a second), so
they need no build. Each asserts the exit status, the message, and that
nothing was written or lost.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from sphsw_validate.report import folder as report_folder

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"

TIER = """
[tiers.tiny]
description = "the fake solver's two cases"
variants = "first"
ladder = [642]
spectral = []
"""


def campaign(tmp: Path, *args, env=None, wait=True, report=True):
    (tmp / "tiers.toml").write_text(TIER)
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny",
           "--tiers", str(tmp / "tiers.toml"), "--sphsw", str(FAKE), "--no-spectral",
           "--out", str(tmp / "runs"), "--report-dir", str(tmp / "reports"), *args]
    if not report:
        cmd.append("--no-report")
    e = {**os.environ, "FAKE_SPHSW_PIDS": str(tmp / "pids"), **(env or {})}
    (tmp / "pids").mkdir(exist_ok=True)
    if not wait:
        return subprocess.Popen(cmd, cwd=ROOT, env=e, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
    return subprocess.run(cmd, cwd=ROOT, env=e, capture_output=True, text=True, timeout=300)


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.mark.parametrize("args, message", [
    (["--particles", "abc"], "--particles 'abc': 'abc' is not a whole number"),
    (["--particles", "642,x"], "'x' is not a whole number"),
    (["--particles", "-5"], "-5 is not a positive count"),
    (["--particles", "0"], "0 is not a positive count"),
    (["--particles", "642,642"], "repeats a count"),
    (["--days", "-1"], "--days -1: the run length must be a positive number of days"),
    (["--days", "0"], "--days 0: the run length"),
    (["--days", "nan"], "--days nan: the run length"),
    (["--days", "inf"], "--days inf: the run length"),
    (["--cases", "W2,NOSUCH"], "--cases: no case NOSUCH in the catalog (cases: W2, W3)"),
    (["--cases", "nosuch,W9"], "no case nosuch, W9 in the catalog"),
    (["--cases", ","], "--cases ',' names no case"),
    (["--jobs", "-1"], "--jobs -1: must be 0"),
    (["--ranks", "0"], "--ranks 0: must be 1 or more"),
    (["--campaign-id", "../x"], "--campaign-id '../x'"),
    (["--tier", "nosuch"], "unknown tier 'nosuch'"),
])
def test_bad_option_is_exit_2_before_any_run(tmp_path, args, message):
    """Defects 9 and 12: one line, exit 2, no run started, nothing written; an
    existing report folder is left as it was."""
    old = tmp_path / "reports" / "keep"
    old.mkdir(parents=True)
    (old / "index.html").write_text("an earlier report")
    p = campaign(tmp_path, *args)
    assert p.returncode == 2, p.stdout + p.stderr
    assert p.stderr.startswith("validate: ") and message in p.stderr, p.stderr
    assert p.stderr.count("\n") == 1, p.stderr
    assert p.stdout == ""
    assert not list((tmp_path / "pids").iterdir()), "a run was started"
    assert not (tmp_path / "runs").exists()
    assert [x.name for x in (tmp_path / "reports").iterdir()] == ["keep"]
    assert snapshot(old) == {"index.html": b"an earlier report"}


def report_folders(tmp: Path) -> dict[str, Path]:
    return {p.name: p for p in (tmp / "reports").iterdir()}


def test_error_runs_subsets_and_expected_failures(tmp_path):
    """Defects 10, 11, 13 on three campaigns of one tier and commit."""
    # 1. W3 (expected failure) stops as unstable: a FAIL of the scheme, XFAIL; exit 0.
    p = campaign(tmp_path, env={"FAKE_SPHSW": "W3=unstable"})
    assert p.returncode == 0, p.stdout + p.stderr
    (full_id, full), = report_folders(tmp_path).items()
    assert "cases" not in full_id
    m = json.loads((full / "metrics.json").read_text())
    assert {r["case"]: r["status"] for r in m["runs"]} == {"W2": "PASS", "W3": "XFAIL"}
    (full / "map_STALE.png").write_bytes(b"a figure of an older report")
    full_before = snapshot(full)

    # 2. A --cases subset whose one run crashes: its own report id (defect 13), the
    #    report written with its ERROR row and exit 1 (defect 10).
    p = campaign(tmp_path, "--cases", "W2", "--force", env={"FAKE_SPHSW": "W2=crash"})
    assert p.returncode == 1, p.stdout + p.stderr
    assert "ERROR" in p.stdout and "a fake crash" in p.stdout
    folders = report_folders(tmp_path)
    assert set(folders) == {full_id, full_id + "-cases-W2"}, folders
    assert snapshot(full) == full_before, "a subset touched the whole tier's report"
    sub = folders[full_id + "-cases-W2"]
    m = json.loads((sub / "metrics.json").read_text())
    (row,) = m["runs"]
    assert row["status"] == "ERROR" and row["l2_h"] is None and row["time_days"] is None
    assert m["overall"]["status"] == "FAIL" and m["overall"]["failing_cases"] == ["W2"]
    html = (sub / "index.html").read_text()
    md = (sub / "index.md").read_text()
    assert "a fake crash" in html and "| W2 | **ERROR** |" in md
    assert {x.name for x in sub.iterdir()} >= {"metrics.json", "metrics.csv", "index.md",
                                               "index.html"}

    # 3. The whole tier again, W3 (expected failure) crashing: ERROR, not XFAIL
    #    (defect 11), exit 1; its folder replaced whole: no stale figure stays.
    p = campaign(tmp_path, "--force", env={"FAKE_SPHSW": "W3=crash"})
    assert p.returncode == 1, p.stdout + p.stderr
    m = json.loads((full / "metrics.json").read_text())
    assert {r["case"]: r["status"] for r in m["runs"]} == {"W2": "PASS", "W3": "ERROR"}
    assert not (full / "map_STALE.png").exists()
    assert "| W3 | **ERROR** |" in (full / "index.md").read_text()
    assert not [x for x in (tmp_path / "reports").iterdir() if x.name.startswith(".")]


def test_folder_written_whole_or_not_at_all(tmp_path):
    """Defect 10/13: a report that fails half-way leaves the old folder as it was and no
    temporary folder; one that succeeds replaces every file."""
    final = tmp_path / "r"
    final.mkdir()
    (final / "metrics.json").write_text("old")
    (final / "index.html").write_text("old")

    def broken(folder):
        (folder / "metrics.json").write_text("new")
        raise RuntimeError("the report failed")

    with pytest.raises(RuntimeError):
        report_folder.write_whole(final, broken)
    assert snapshot(final) == {"metrics.json": b"old", "index.html": b"old"}
    assert [x.name for x in tmp_path.iterdir()] == ["r"]
    report_folder.write_whole(final, lambda f: (f / "metrics.json").write_text("new"))
    assert snapshot(final) == {"metrics.json": b"new"}
    assert [x.name for x in tmp_path.iterdir()] == ["r"]


def alive(pid: int) -> bool:
    """Running (a zombie left to a container's init that does not reap is dead)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")


@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 128 + signal.SIGTERM),
                                         (signal.SIGINT, 128 + signal.SIGINT),
                                         (signal.SIGKILL, -signal.SIGKILL)])
def test_runs_die_with_the_campaign(tmp_path, sig, status):
    """Defect 4: the runs of a killed campaign (TERM, INT, even KILL) stop with it and
    never write run.nc later. The fake runs sleep 3 s, then would write it."""
    p = campaign(tmp_path, "--jobs", "2", env={"FAKE_SPHSW": "W2=sleep:3,W3=sleep:3"},
                 wait=False)
    deadline = time.monotonic() + 60
    while len(list((tmp_path / "pids").iterdir())) < 2:
        assert time.monotonic() < deadline and p.poll() is None, p.communicate()
        time.sleep(0.1)
    pids = [int(x.name) for x in (tmp_path / "pids").iterdir()]
    assert all(alive(x) for x in pids)
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    assert p.returncode == status, out + err
    if sig != signal.SIGKILL:
        assert f"campaign stopped by {signal.Signals(sig).name}" in err
    deadline = time.monotonic() + 10
    while any(alive(x) for x in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(x) for x in pids), "a run outlived its campaign"
    time.sleep(4)   # past the fake runs' 3 s
    assert not list((tmp_path / "runs").rglob("run.nc"))
    assert not (tmp_path / "reports").exists() or not list((tmp_path / "reports").iterdir())
