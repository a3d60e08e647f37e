"""Checkpoints (issue 13): `sphsw run ... --checkpoint-every DAYS` writes the
state (a run file in the restart format: the outputs so far and the state
as its last time) atomically to OUT.checkpoint; after kill -9 the same
command with --resume continues from it, and the finished file is bitwise
the uninterrupted run's (fields, particles, restart group, diagnostics; not
the wall-clock column, not the attributes: provenance). --resume refuses a
checkpoint of other options."""
import os
import shutil
import subprocess
import sys
import time

import pytest

from conftest import ROOT

netCDF4 = pytest.importorskip("netCDF4")

# 2562 particles to day 6: about 400 steps, about 2 s on 2026's code, so that
# kill -9 (0.3 s after the first checkpoint) lands in the middle of the run
# (day 3 had left about 0.4 s after it once the step got faster).
BASE = ["run", "--case", "W2", "--particles", "2562", "--days", "6", "--output-days", "2,4,6", "-q"]


def bitwise(a, b):
    p = subprocess.run([str(ROOT / "validate" / "sphsw-validate"), "bitwise", str(a), str(b), "--ignore-attributes",
                        "--skip-variable", "diagnostics/wall_seconds"], cwd=ROOT, capture_output=True, text=True)
    return p.returncode, p.stdout[-2000:] + p.stderr


@pytest.fixture(scope="module")
def uninterrupted(sphsw, tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "whole.nc"
    subprocess.run([sphsw] + BASE + ["--out", str(out)], check=True, timeout=300)
    return out


def killed_run(sphsw, out, every, wait_after_first=0.3):
    """Starts the run with checkpoints, kill -9s it once a checkpoint exists."""
    cmd = [sphsw] + BASE + ["--checkpoint-every", every, "--out", str(out)]
    proc = subprocess.Popen(cmd)
    checkpoint = out.with_name(out.name + ".checkpoint")
    deadline = time.time() + 240
    while not checkpoint.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    time.sleep(wait_after_first)
    proc.kill()
    proc.wait()
    assert proc.returncode == -9, "the run ended before kill -9 could interrupt it"
    assert checkpoint.exists() and not out.exists()
    return cmd, checkpoint


@pytest.mark.parametrize("every", ["0.25", "1"], ids=["mid-interval", "at output times"])
def test_kill9_then_resume_is_bitwise(sphsw, uninterrupted, tmp_path, every):
    out = tmp_path / "run.nc"
    cmd, checkpoint = killed_run(sphsw, out, every)
    with netCDF4.Dataset(checkpoint) as ds:
        assert ds.getncattr("completed") == 0
        day = float(ds["particles"]["time"][-1]) / 86400
        assert 0 < day < 6
    p = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert not checkpoint.exists(), "a finished run removes its checkpoint"
    assert sorted(q.name for q in tmp_path.iterdir()) == ["run.nc"]  # no partial of the killed write either
    with netCDF4.Dataset(out) as ds:
        assert ds.getncattr("completed") == 1
        # It did resume, not start again; the path is portable (issue 37):
        # the file name of a path outside the source tree, as restart_from.
        assert ds.getncattr("resumed_from") == checkpoint.name
    status, text = bitwise(uninterrupted, out)
    assert status == 0, text


def test_resume_refuses_other_options(sphsw, good_run, tmp_path):
    out = tmp_path / "run.nc"
    cmd, checkpoint = killed_run(sphsw, out, "0.25")
    before = checkpoint.read_bytes()
    other = [c if c != "6" else "7" for c in cmd]  # --days 7
    p = subprocess.run(other + ["--resume"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "was made with other options (days=6 there, days=7 here)" in lines[0], p.stderr
    assert checkpoint.read_bytes() == before and not out.exists()
    # Issue 37, defect 3: the identity held options to 6 digits, so a
    # --cfl 0.4000001 run resumed a --cfl 0.4 checkpoint.
    p = subprocess.run(cmd + ["--cfl", "0.4000001", "--resume"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "(cfl=0.40000000000000002 there, cfl=0.40000010000000003 here)" in p.stderr, p.stderr
    assert checkpoint.read_bytes() == before and not out.exists()
    bad = tmp_path / "not_a_checkpoint.nc"
    shutil.copy(good_run, bad)
    shutil.copy(good_run, out.with_name("plain.nc.checkpoint"))  # a run file, but no checkpoint's
    p = subprocess.run([sphsw] + ["run", "--case", "W2", "--particles", "642", "--days", "0.05", "-q", "--resume",
                                  "--out", str(tmp_path / "plain.nc")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "is not a checkpoint of sphsw run" in p.stderr, p.stderr


def test_resume_without_a_checkpoint_starts_the_run(sphsw, uninterrupted, tmp_path):
    out = tmp_path / "run.nc"
    p = subprocess.run([sphsw] + BASE + ["--checkpoint-every", "1", "--resume", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert sorted(q.name for q in tmp_path.iterdir()) == ["run.nc"]
    status, text = bitwise(uninterrupted, out)
    assert status == 0, text


def test_a_restart_never_overwrites_its_input(sphsw, tmp_path):
    """Issue 37, defect 1: `--restart run.nc --out run.nc` replaced the file's
    days with the new ones alone, exit 0. Refused, by name, by another spelling
    of the path and through a link, the input unchanged."""
    first = tmp_path / "run.nc"
    subprocess.run([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "0.5", "-q", "--out", str(first)],
                   check=True, timeout=300)
    before = first.read_bytes()
    link = tmp_path / "link.nc"
    link.symlink_to(first)
    for out in (str(first), str(tmp_path / "." / "run.nc"), str(link)):
        p = subprocess.run([sphsw, "run", "--restart", str(first), "--days", "1", "-q", "--out", out],
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 2, (out, p.stderr)
        assert "a restart never overwrites its input" in p.stderr and len(p.stderr.strip().splitlines()) == 1
        assert first.read_bytes() == before
    other = tmp_path / "continued.nc"
    p = subprocess.run([sphsw, "run", "--restart", str(first), "--days", "1", "-q", "--out", str(other)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0 and other.exists(), p.stderr
