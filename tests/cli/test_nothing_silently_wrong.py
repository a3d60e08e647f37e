"""Nothing silently wrong in `sphsw run` (issue 37, defects 10-13): the
free-space check is made before the run and asks about the file's real
size; a write that finds no room keeps the computed run; every file has
strictly increasing times; an output whose grid depth is no reconstruction
of the particles is refused (exit 4); a restart state with a radial
velocity is refused; the last good state's hint works; the command line is
recorded shell-quoted; resumed_from is portable; stale partials of the
checkpoint and the last good state are removed."""
import os
import shlex
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ROOT

netCDF4 = pytest.importorskip("netCDF4")

SUMMATION_SCHEME = ["--depth", "summation", "--gradient", "corrected", "--remap-every", "0",
                    "--output-reconstruction", "shepard"]
# GAL (unperturbed: it has an exact solution to score against) blown up by
# NaN at step 20 (the summation scheme without viscosity, eta 0.8, CFL 2,
# as tests/cli/test_blow_up.py); with one output at day 0.3 and diagnostics
# only at output times, its last good state is that output.
GAL_NAN = ["--case", "GAL", "--particles", "642", "--cfl", "2", "--viscosity", "0", "--eta", "0.8",
           "--days", "6", *SUMMATION_SCHEME]


def sphsw_run(sphsw, args, cwd=None, timeout=300, env=None):
    return subprocess.run([sphsw, "run"] + args, capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env)


def strictly_increasing(path):
    with netCDF4.Dataset(path) as ds:
        for t in (ds["time"][:], ds["particles"]["time"][:], ds["diagnostics"]["time"][:]):
            assert np.all(np.diff(np.asarray(t)) > 0), (path, t)


def score(path):
    return subprocess.run([sys.executable, "-m", "validate", "score", str(path), "--case", "GAL"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


@pytest.fixture
def tmpfs(tmp_path):
    """tmpfs(size) mounts a tmpfs of that size (needs root; else the test is skipped)."""
    mounts = []

    def mount(size):
        mnt = tmp_path / f"disk{len(mounts)}"
        mnt.mkdir()
        m = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)], capture_output=True)
        if m.returncode != 0:
            pytest.skip("cannot mount a tmpfs here: " + m.stderr.decode().strip())
        mounts.append(mnt)
        return mnt
    yield mount
    for mnt in mounts:
        subprocess.run(["umount", str(mnt)], check=False)


# Defect 10: the free-space check asked the file's uncompressed size plus
# 10 % and 1 MiB (W2, N = 642, one output: 4.15 MB for a 1.48 MB file) and
# only after the run. A 3 MiB disk holds the file (the estimate is 2.4 MB:
# run_file_size.hpp; it was refused, exit 2, after the run).
def test_free_space_asks_about_the_real_size(sphsw, tmpfs):
    disk = tmpfs("3m")
    p = sphsw_run(sphsw, ["--case", "W2", "--particles", "642", "--days", "0.05", "-q", "--out", str(disk / "a.nc")])
    assert p.returncode == 0, p.stderr
    size = (disk / "a.nc").stat().st_size
    assert 1.0e6 < size < 2.0e6  # measured 1.48 MB: the disk's 3 MiB are ample


# ... and before the run: a run of 100 days on a 1 MiB disk is refused at
# once (0.4 s; it was 5.9 s of computing, then the refusal), with the bytes
# needed and available.
def test_free_space_checked_before_the_run(sphsw, tmpfs):
    disk = tmpfs("1m")
    started = time.time()
    p = sphsw_run(sphsw, ["--case", "W2", "--particles", "642", "--days", "100", "-q", "--out", str(disk / "a.nc")],
                  timeout=60)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sphsw: error: cannot run: the file needs about "), p.stderr
    assert "MB free (no space left on device)" in lines[0]
    # 100 days take about 6 s at N = 642; the refusal comes from the
    # estimate, before the set-up (well under 3 s even on a loaded machine).
    assert time.time() - started < 3, p.stderr
    assert list(disk.iterdir()) == []


# ... and a disk filled by others during the run keeps the computed run:
# the file is written to $TMPDIR instead and the line says where.
def test_full_disk_at_the_end_keeps_the_run(sphsw, tmpfs, tmp_path):
    disk = tmpfs("4m")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, TMPDIR=str(elsewhere))
    proc = subprocess.Popen([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "300", "--output-days",
                             "300", "-q", "--out", str(disk / "a.nc")], stderr=subprocess.PIPE, text=True, env=env)
    time.sleep(1.0)  # past the up-front check (0.4 s); the run takes about 15 s
    assert proc.poll() is None, "the run ended before the disk was filled"
    filler = disk / "filler"
    with open(filler, "wb") as f:
        try:
            f.write(b"\0" * (4 << 20))
        except OSError:
            pass  # full
    err = proc.communicate(timeout=300)[1]
    assert proc.returncode == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "no space left on device" in lines[0], err
    kept = elsewhere / "a.nc"
    assert f"the run file is at {kept} instead (move it to {disk / 'a.nc'})" in lines[0], err
    with netCDF4.Dataset(kept) as ds:
        assert ds.getncattr("completed") == 1 and ds["time"][-1] == 300 * 86400
    assert sorted(q.name for q in disk.iterdir()) == ["filler"]


# Defect 11: the last good state at an output time was written twice (times
# [25920, 25920]: `validate score` refused it, "time is not strictly
# increasing", exit 2); so were checkpoints at output times.
def test_last_good_at_an_output_time_has_increasing_times(sphsw, tmp_path):
    out = tmp_path / "run.nc"
    p = sphsw_run(sphsw, GAL_NAN + ["--output-days", "0.3,6", "--diagnostics-every", "1000", "-q", "--out", str(out)])
    assert p.returncode == 3, p.stderr
    last_good = tmp_path / "run.nc.last-good.nc"
    with netCDF4.Dataset(last_good) as ds:
        assert list(ds["time"][:]) == [0.3 * 86400]  # the output, once
    strictly_increasing(last_good)
    s = score(last_good)
    assert s.returncode in (0, 1), s.stderr  # scored, valid or not, not refused
    # --restart reads it (the state at day 0.3 is already doomed: with a
    # smaller --cfl it blows up two steps on, and that last good state too
    # has its times once each).
    p = sphsw_run(sphsw, ["--restart", str(last_good), "--cfl", "0.4", "--days", "0.35", "-q", "--out",
                          str(tmp_path / "again.nc")])
    assert p.returncode in (0, 3), p.stderr
    strictly_increasing(tmp_path / ("again.nc" if p.returncode == 0 else "again.nc.last-good.nc"))


def test_checkpoint_at_an_output_time_has_increasing_times(sphsw, tmp_path):
    # Checkpoints every 0.5 days with outputs every 0.5 days: each
    # checkpoint's state is an output; the run is killed after the second.
    out = tmp_path / "run.nc"
    cmd = [sphsw, "run", "--case", "W2", "--particles", "642", "--days", "400", "--output-days", "0.5,1,1.5,400",
           "--checkpoint-every", "0.5", "-q", "--out", str(out)]
    proc = subprocess.Popen(cmd)
    checkpoint = tmp_path / "run.nc.checkpoint"
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if checkpoint.exists():
            with netCDF4.Dataset(checkpoint) as ds:
                if len(ds["time"]) >= 3:
                    break
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    with netCDF4.Dataset(checkpoint) as ds:
        # (a checkpoint at day 2 may have come before the kill: [0.5, 1, 1.5, 2])
        assert list(np.asarray(ds["time"][:3]) / 86400) == [0.5, 1, 1.5]
    strictly_increasing(checkpoint)


# Defect 12: W2 with --eta 0.8 wrote grid h from -2169 to 5390 m (particles
# 1099 to 3140 m) with exit 0; now exit 4, one line, nothing written.
@pytest.mark.parametrize("args", [["--case", "W2", "--eta", "0.8", "--days", "1"],
                                  ["--case", "W1", "--eta", "0.8", "--days", "3"]], ids=["W2", "W1"])
def test_nonsense_reconstruction_refused(sphsw, tmp_path, args):
    out = tmp_path / "run.nc"
    p = sphsw_run(sphsw, args + ["--particles", "642", "-q", "--out", str(out)])
    assert p.returncode == 4, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sphsw: output reconstruction failed: the output at day "), p.stderr
    assert "is not a reconstruction of the particles" in lines[0] and "give a larger --eta" in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_good_reconstruction_passes(sphsw, tmp_path):
    """The control: the same runs at the catalog's settings are written."""
    for case in ("W2", "W1"):
        out = tmp_path / f"{case}.nc"
        p = sphsw_run(sphsw, ["--case", case, "--particles", "642", "--days", "3", "-q", "--out", str(out)])
        assert p.returncode == 0, p.stderr


# Defect 13: a radial velocity in the restart state was silently dropped.
def test_radial_velocity_refused(sphsw, good_run, tmp_path):
    bad = tmp_path / "radial.nc"
    bad.write_bytes(good_run.read_bytes())
    with netCDF4.Dataset(bad, "a") as ds:
        p = ds["particles"]
        x, y, z = (np.asarray(p[c][-1, :]) for c in "xyz")
        r = np.sqrt(x * x + y * y + z * z)
        u = np.asarray(p["u"][-1, :])
        u[5] += 1e-3 * x[5] / r[5]  # 1 mm/s outward: 1e-5 of the particle's speed, far beyond round-off
        p["u"][-1, :] = u
    p = sphsw_run(sphsw, ["--restart", str(bad), "--days", "0.1", "-q", "--out", str(tmp_path / "o.nc")])
    assert p.returncode == 2, p.stderr
    assert "particle 5 has radial velocity u . X / |X| [m/s] = " in p.stderr and "tangent" in p.stderr
    # The control: the unmodified file's radial parts are round-off.
    p = sphsw_run(sphsw, ["--restart", str(good_run), "--days", "0.1", "-q", "--out", str(tmp_path / "ok.nc")])
    assert p.returncode == 0, p.stderr


# The hint of the last good state: "usable with --restart" was no help
# (the same options blow up at the same step, any other was refused). It
# now names the option that may change, and that restart runs.
def test_last_good_hint_is_truthful(sphsw, tmp_path):
    out = tmp_path / "run.nc"
    # --diffusion 0: the perturbed variant's catalog diffusion needs the continuity depth
    p = sphsw_run(sphsw, GAL_NAN + ["--perturbed", "--diffusion", "0", "-q", "--out", str(out)])
    assert p.returncode == 3, p.stderr
    last_good = f"{out}.last-good.nc"
    assert f"(--restart {last_good} --cfl C with C below 2 continues it; the same options blow up again" in p.stderr
    p = sphsw_run(sphsw, ["--restart", last_good, "--cfl", "0.4", "--days", "0.2", "-q", "--out",
                          str(tmp_path / "smaller.nc")])
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(tmp_path / "smaller.nc") as ds:
        assert ds.getncattr("cfl") == 0.4
    p = sphsw_run(sphsw, ["--restart", last_good, "--cfl", "3", "--days", "6", "-q", "--out", str(tmp_path / "x.nc")])
    assert p.returncode == 2 and "(but for a smaller --cfl)" in p.stderr, p.stderr


def test_cfl_of_a_completed_file_is_kept(sphsw, good_run, tmp_path):
    """Only a last good state may change --cfl: a restart of any other file
    is the unsplit run and keeps every option."""
    p = sphsw_run(sphsw, ["--restart", str(good_run), "--cfl", "0.2", "--days", "0.1", "-q", "--out",
                          str(tmp_path / "x.nc")])
    assert p.returncode == 2 and "--cfl differs from the restart file's value" in p.stderr, p.stderr


# command_line and history: shell-quoted, so that they run the same command.
def test_command_line_is_shell_quoted(sphsw, tmp_path):
    out = tmp_path / "run.nc"
    p = sphsw_run(sphsw, ["--case", "W2", "--variant", "u0 doubled", "--particles", "642", "--days", "0.05", "-q",
                          "--out", "run.nc"], cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(out) as ds:
        line, history, end = ds.getncattr("command_line"), ds.getncattr("history"), ds.getncattr("end_utc")
        variant = ds.getncattr("variant")
    words = shlex.split(line)
    assert words[1:] == ["run", "--case", "W2", "--variant", "u0 doubled", "--particles", "642", "--days", "0.05",
                         "-q", "--out", "run.nc"]
    assert history == end + " " + line
    # Run again from the attribute: the same variant.
    again = tmp_path / "again"
    again.mkdir()
    p = subprocess.run([sphsw] + words[1:], cwd=again, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(again / "run.nc") as ds:
        assert ds.getncattr("variant") == variant


# resumed_from: a portable path (as restart_from and command_line), not
# the machine's absolute path.
def test_resumed_from_is_portable(sphsw, tmp_path):
    cmd = [sphsw, "run", "--case", "W2", "--particles", "642", "--days", "3", "--output-days", "3",
           "--checkpoint-every", "1", "-q", "--out", str(tmp_path / "r.nc")]
    proc = subprocess.Popen(cmd)
    checkpoint = tmp_path / "r.nc.checkpoint"
    deadline = time.time() + 120
    while not checkpoint.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.002)
    proc.kill()
    proc.wait()
    if not checkpoint.exists():
        pytest.skip("the run ended before its checkpoint could be caught")
    p = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(tmp_path / "r.nc") as ds:
        assert ds.getncattr("resumed_from") == "r.nc.checkpoint"  # was str(checkpoint), absolute
        assert str(tmp_path) not in ds.getncattr("command_line")


# Partials of the checkpoint and of the last good state left by dead
# processes are removed by the next run of the same output; a live
# process's, and other outputs', are kept.
def test_stale_checkpoint_and_last_good_partials_removed(sphsw, tmp_path):
    dead = subprocess.Popen(["true"])
    dead.wait()
    names = {"run.nc.checkpoint.partial.%d": True, "run.nc.last-good.nc.partial.%d": True}
    stale = [tmp_path / (n % dead.pid) for n in names]
    live = [tmp_path / (n % os.getpid()) for n in names]
    other = tmp_path / f"other.nc.checkpoint.partial.{dead.pid}"
    for f in stale + live + [other]:
        f.write_text("partial")
    p = sphsw_run(sphsw, ["--case", "W2", "--particles", "642", "--days", "0.05", "-q", "--out",
                          str(tmp_path / "run.nc")])
    assert p.returncode == 0, p.stderr
    assert sorted(q.name for q in tmp_path.iterdir()) == sorted(["run.nc", other.name] + [f.name for f in live])
