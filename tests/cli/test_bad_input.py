"""Every bad input of sphsw run, sphsw reference and sphsw-spectral (issue
13: defects 1, 2, 3, 5, 6, 7, and every numeric option's NaN, inf,
negative, huge and wrong-type values), as a table: each probe must exit with
its status and one line on stderr naming the problem, and must leave the
output directory as it found it: a good file already at --out stays byte
for byte, and no other file (no OUT.partial.<pid>) appears.

Run: /usr/bin/python3 -m pytest -p no:cacheprovider tests/cli (after the build)."""
import os
import pathlib
import re
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

RUN = ["run", "--case", "W2", "--particles", "642", "--days", "0.05", "-q"]
SPECTRAL = ["run", "--case", "W2", "--truncation", "10", "--days", "0.4", "-q"]
REFERENCE = ["reference", "--case", "W2"]

NOT_FINITE = "must be a finite number"
NOT_A_NUMBER = "is not a number"

# sphsw run's numeric options: (option, {bad value: message}). Negative and
# huge values fall outside each option's range (solver/run/run_settings.cpp).
RANGE = r"must (lie in|be >=)"
TABLE_OPTIONS = ["particles", "eta", "viscosity", "viscosity-beta", "contact-radius", "contact-strength", "diffusion", "cfl",
                 "skin", "diagnostics-every", "rebalance-every", "days", "checkpoint-every", "jitter",
                 "jitter-seed", "remap-every", "remap-degree"]
# Numeric options with rows of their own below (a case-dependent range, a list).
OWN_ROWS = ["alpha", "output-days"]
BAD = {"nan": NOT_FINITE, "inf": NOT_FINITE, "-inf": NOT_FINITE, "-5": RANGE, "1e300": RANGE,
       "abc": NOT_A_NUMBER, "1.5x": NOT_A_NUMBER, "1e400": "out of the range of a double"}
RUN_ROWS = [(f"run --{o} {v}", [f"--{o}={v}"], 2, f"--{o}.*{m}" if m != RANGE else f"--{o} {m}")
            for o in TABLE_OPTIONS for v, m in BAD.items()]
RUN_ROWS += [("run --particles 2.5", ["--particles=2.5"], 2, "--particles must be a whole number"),
             ("run --diagnostics-every 0", ["--diagnostics-every=0"], 2, "--diagnostics-every must lie in"),
             ("run --cfl 0", ["--cfl=0"], 2, r"--cfl must lie in \(0, 2\]"),
             # two neighbours moved 0.4 spacings each towards the other can still not meet
             ("run --jitter 0.5", ["--jitter=0.5"], 2, r"--jitter must lie in \[0, 0.4\]"),
             ("run --jitter-seed 1.5", ["--jitter-seed=1.5"], 2, "--jitter-seed must be a whole number"),
             ("run --variant nosuch", ["--variant=nosuch"], 2, "case W2 has no variant 'nosuch' \\(variants: 'alpha=0'"),
             ("run --remap-degree 4", ["--remap-degree=4"], 2, r"--remap-degree must lie in \[1, 3\]"),
             ("run --remap-interpolation cubic", ["--remap-interpolation=cubic"], 2, "remap interpolation"),
             ("run --output-reconstruction cubic", ["--output-reconstruction=cubic"], 2, "output reconstruction"),
             ("run --scheme papr", ["--scheme=papr"], 2, r"--scheme: no scheme 'papr' \(remapped \| paper \| summation\)"),
             # the catalog's diffusion of GAL perturbed with a scheme that has no place for it: the catalog
             # named, and the way out; the same given on the command line, the Simulation's refusal
             ("run GAL perturbed --depth summation", ["--case=GAL", "--perturbed", "--depth=summation",
                                                      "--gradient=corrected"], 2,
              r"the catalog \(.*gal.toml\) sets diffusion = 100000 for GAL perturbed=1, which needs --depth "
              r"continuity and --gradient least-squares; give --diffusion 0"),
             ("run --diffusion 1e5 --depth summation", ["--diffusion=1e5", "--depth=summation"], 2,
              r"--diffusion needs --depth continuity and --gradient least-squares"),
             ("run --diffusion 1e5 W1", ["--case=W1", "--diffusion=1e5"], 2,
              "case W1 is advection only: --diffusion acts on the momentum and depth equations")]
ALPHA = r"alpha must lie in \[0, pi\] for W2"
RUN_ROWS += [(f"run --alpha {v}", [f"--alpha={v}"], 2, m) for v, m in
             {"nan": NOT_FINITE, "inf": NOT_FINITE, "-5": ALPHA, "1e300": ALPHA, "abc": NOT_A_NUMBER}.items()]
RUN_ROWS += [(f"run --output-days {v}", [f"--output-days={v}"], 2, m) for v, m in
             {"nan": NOT_A_NUMBER, "inf": NOT_A_NUMBER, "-5": r"must lie in \(0, --days\]",
              "1e300": r"must lie in \(0, --days\]", "abc": NOT_A_NUMBER, "0.01,x": NOT_A_NUMBER}.items()]
# Defect 5: a particle count the machine cannot hold is refused up front,
# with the estimate, not a bad_alloc after minutes.
RUN_ROWS += [("run --particles 1e9 (memory)", ["--particles=1000000000"], 2,
              r"--particles 1000000000 needs about [0-9.]+ GB of memory.*more than the [0-9.]+ GB available")]

# Issue 37, defect 13: a step so small that the run cannot finish (--cfl
# 1e-300 ran for ever without output) is refused before the first step: an
# estimated step count above the limit of 1e10 (solver/run/run_driver.hpp).
# At 642 particles and --cfl 1e-12 the first step is a few 1e-9 s, some 1e12
# steps to day 0.05; a small --cfl whose run can finish is not refused (the
# control below: test_small_cfl_still_runs).
STEPS = r"--cfl {} gives a first time step of \S+ s: about \S+ steps to day 0.05, more than the limit of 1e\+10 steps"
RUN_ROWS += [(f"run --cfl {v} (steps)", [f"--cfl={v}"], 2, STEPS.format(v)) for v in ["1e-300", "1e-12"]]

# sphsw-spectral: its own checks exit 2; CLI11's (--truncation, --threads
# ranges and every wrong type) exit with CLI11's code, non-zero (None here).
SPECTRAL_ROWS = [(f"spectral --{o} {v}", [f"--{o}={v}"], 2, f"--{o} must be a finite number")
                 for o in ["days", "dt", "hyperdiffusion", "diffusion", "asselin", "filter-alpha"]
                 for v in ["nan", "inf", "-5"]]
SPECTRAL_ROWS += [(f"spectral --{o} {v}", [f"--{o}={v}"], 2, f"--{o} must be a finite number")
                  for o, v in [("days", "1e300"), ("dt", "1e300"), ("asselin", "2"), ("filter-alpha", "2")]]
SPECTRAL_ROWS += [("spectral --alpha nan", ["--alpha=nan"], 2, ALPHA),
                  ("spectral --output-days nan", ["--output-days=nan"], 2, "output-days must be a finite number"),
                  ("spectral --truncation 0", ["--truncation=0"], None, "--truncation"),
                  ("spectral --threads 0", ["--threads=0"], None, "--threads"),
                  ("spectral --days abc", ["--days=abc"], None, "--days"),
                  ("spectral --dt abc", ["--dt=abc"], None, "--dt")]

REFERENCE_ROWS = [(f"reference --alpha {v}", [f"--alpha={v}"], 2, ALPHA) for v in ["nan", "inf", "-5", "1e300"]]
REFERENCE_ROWS += [(f"reference --output-days {v}", [f"--output-days={v}"], 2, m)
                   for v, m in {"nan": NOT_A_NUMBER, "-5": "must be >= 0", "abc": NOT_A_NUMBER}.items()]


def run_probe(cmd, tmp_path, good_run, out_name="out.nc", timeout=120):
    """Runs cmd (a list; "OUT" is --out's path) with a good file at OUT."""
    out = tmp_path / out_name
    shutil.copy(good_run, out)
    before = out.read_bytes()
    files_before = sorted(p.name for p in tmp_path.iterdir())
    p = subprocess.run([c.replace("OUT", str(out)) for c in cmd], capture_output=True, text=True, timeout=timeout)
    return p, out, before, files_before


def assert_refused(p, status, message, out, before, files_before, tmp_path):
    lines = p.stderr.strip().splitlines()
    if status is None:
        assert p.returncode not in (0, 3), p.stderr
    else:
        assert p.returncode == status, f"exit {p.returncode}, stderr: {p.stderr}"
    assert len(lines) >= 1 and re.search(message, lines[0]), f"stderr: {p.stderr}"
    if status is not None:
        assert len(lines) == 1, f"more than one line: {p.stderr}"
    assert out.read_bytes() == before, "the good file at --out changed"
    assert sorted(q.name for q in tmp_path.iterdir()) == files_before, "files appeared or vanished"


def test_every_numeric_option_is_in_the_table(sphsw):
    """A new numeric option of sphsw run gets its NaN/inf/negative/huge/wrong-type rows: the table is checked
    against --help, so an option added without them fails here."""
    helptext = subprocess.run([sphsw, "run", "--help"], capture_output=True, text=True, check=True).stdout
    numeric = set(re.findall(r"--([a-z-]+) (?:FLOAT|INT|DAYS)\b", helptext))
    assert numeric, "no numeric options found in sphsw run --help"
    assert numeric - set(TABLE_OPTIONS) - set(OWN_ROWS) == set()


@pytest.mark.parametrize("name,extra,status,message", RUN_ROWS, ids=[r[0] for r in RUN_ROWS])
def test_run_numbers(sphsw, good_run, tmp_path, name, extra, status, message):
    option = extra[0].split("=")[0]
    base = list(RUN)
    for k in (option,):  # the probed option replaces the base's value
        if k in base:
            i = base.index(k)
            del base[i:i + 2]
    p, out, before, files = run_probe([sphsw] + base + extra + ["--out", "OUT"], tmp_path, good_run)
    assert_refused(p, status, message, out, before, files, tmp_path)


@pytest.mark.parametrize("name,extra,status,message", SPECTRAL_ROWS, ids=[r[0] for r in SPECTRAL_ROWS])
def test_spectral_numbers(spectral, good_run, tmp_path, name, extra, status, message):
    option = extra[0].split("=")[0]
    base = list(SPECTRAL)
    if option in base:
        i = base.index(option)
        del base[i:i + 2]
    p, out, before, files = run_probe([spectral] + base + extra + ["--out", "OUT"], tmp_path, good_run)
    assert_refused(p, status, message, out, before, files, tmp_path)


@pytest.mark.parametrize("name,extra,status,message", REFERENCE_ROWS, ids=[r[0] for r in REFERENCE_ROWS])
def test_reference_numbers(sphsw, good_run, tmp_path, name, extra, status, message):
    p, out, before, files = run_probe([sphsw] + REFERENCE + extra + ["--out", "OUT"], tmp_path, good_run)
    assert_refused(p, status, message, out, before, files, tmp_path)


# Defect 1: an existing FIFO, device (through a symbolic link: the test must
# not risk /dev/null itself) or directory at --out is refused and kept.
@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
@pytest.mark.parametrize("program", ["run", "reference", "spectral"])
def test_non_regular_out(sphsw, spectral, tmp_path, kind, program):
    target = tmp_path / "p.nc"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "device":
        target.symlink_to("/dev/null")
    else:
        target.mkdir()
    cmd = {"run": [sphsw] + RUN, "reference": [sphsw] + REFERENCE, "spectral": [spectral] + SPECTRAL}[program]
    p = subprocess.run(cmd + ["--out", str(target)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    expect = {"fifo": "exists and is a FIFO", "device": "exists and is a character device",
              "directory": "is a directory"}[kind]
    assert re.search(expect, p.stderr) and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert [q.name for q in tmp_path.iterdir()] == ["p.nc"]
    if kind == "fifo":
        assert target.is_fifo()
    elif kind == "device":
        assert target.is_symlink() and os.path.realpath(target) == "/dev/null"
        assert pathlib.Path("/dev/null").is_char_device()
    else:
        assert target.is_dir()


@pytest.fixture
def tiny_disk(tmp_path):
    """A 200 KiB tmpfs (needs root); skipped where mounting is not allowed."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", str(mnt)], capture_output=True)
    if m.returncode != 0:
        pytest.skip("cannot mount a tmpfs here: " + m.stderr.decode().strip())
    yield mnt
    subprocess.run(["umount", str(mnt)], check=False)


# Defect 2: a full disk is one clear line and exit 2, not a crash in HDF5 at
# exit (139), and nothing is left on the full disk.
@pytest.mark.parametrize("program", ["run", "reference", "spectral"])
def test_full_disk(sphsw, spectral, tiny_disk, program):
    cmd = {"run": [sphsw] + RUN, "reference": [sphsw] + REFERENCE, "spectral": [spectral] + SPECTRAL}[program]
    p = subprocess.run(cmd + ["--out", str(tiny_disk / "x.nc")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "no space left on device" in lines[0], p.stderr
    assert list(tiny_disk.iterdir()) == []


# Defect 3: a later run removes stale partials of its own output (a process
# killed by SIGKILL cannot), keeps those of live processes and of others.
def test_stale_partials_removed(sphsw, tmp_path):
    dead = subprocess.Popen(["true"])
    dead.wait()
    out = tmp_path / "run.nc"
    stale = tmp_path / f"run.nc.partial.{dead.pid}"
    live = tmp_path / f"run.nc.partial.{os.getpid()}"
    other = tmp_path / f"other.nc.partial.{dead.pid}"
    for f in (stale, live, other):
        f.write_text("partial")
    p = subprocess.run([sphsw] + RUN + ["--out", str(out)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert sorted(q.name for q in tmp_path.iterdir()) == sorted(["run.nc", live.name, other.name])


# Defect 3: SIGTERM or SIGINT ends a run by that signal and leaves nothing at
# --out and no partial (the write's temporary is removed by the handler,
# tests/solver/test_atomic_output.cpp; here the signal comes mid-run).
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_leaves_nothing(sphsw, good_run, tmp_path, sig):
    out = tmp_path / "out.nc"
    shutil.copy(good_run, out)
    before = out.read_bytes()
    # 2000 days: about two minutes at N = 642 on 2026's code, so the signal
    # comes mid-run (20 days ended within the 1.5 s once the step got
    # faster, and the test then failed on a run that had finished).
    proc = subprocess.Popen([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "2000", "-q",
                             "--out", str(out)], stderr=subprocess.PIPE)
    time.sleep(1.5)
    assert proc.poll() is None, "the run ended before the signal: not a mid-run signal"
    proc.send_signal(sig)
    proc.wait(timeout=60)
    assert proc.returncode == -sig
    assert out.read_bytes() == before
    assert [q.name for q in tmp_path.iterdir()] == ["out.nc"]


def corrupt(good_run, path, variable, particle, value):
    shutil.copy(good_run, path)
    with netCDF4.Dataset(path, "a") as ds:
        v = ds["particles"][variable]
        last = v[-1, :]
        last[particle] = value(last[particle])
        v[-1, :] = last


# Defect 7: --restart checks the particle state it loads.
RESTART_ROWS = [
    ("negative mass", "m", 3, lambda m: -m, r"particle 3 has mass m = -[0-9.e+-]+ \(must be > 0\)"),
    ("zero mass", "m", 4, lambda m: 0.0, r"particle 4 has mass m = 0 \(must be > 0\)"),
    ("nan depth", "h", 5, lambda h: np.nan, r"particle 5 has depth h = nan \(must be finite\)"),
    ("negative depth", "h", 6, lambda h: -1.0, r"particle 6 has depth h = -1 \(must be > 0\)"),
    ("nan position", "x", 7, lambda x: np.nan, r"particle 7 has position x = nan \(must be finite\)"),
    ("inf velocity", "u", 8, lambda u: np.inf, r"particle 8 has velocity u = inf \(must be finite\)"),
    ("off the sphere", "x", 9, lambda x: x * 1.001 + 1.0, r"particle 9 has \|X\| - a \[m\] = [0-9.e+-]+ \(must be 0"),
]


@pytest.mark.parametrize("name,variable,particle,value,message", RESTART_ROWS, ids=[r[0] for r in RESTART_ROWS])
def test_restart_state_checked(sphsw, good_run, tmp_path, name, variable, particle, value, message):
    bad = tmp_path / "bad.nc"
    corrupt(good_run, bad, variable, particle, value)
    p, out, before, files = run_probe([sphsw, "run", "--restart", str(bad), "--days", "0.1", "-q", "--out", "OUT"],
                                      tmp_path, good_run)
    assert_refused(p, 2, "cannot restart from .*bad.nc.*: " + message, out, before, files, tmp_path)


def test_restart_missing_file(sphsw, good_run, tmp_path):
    p, out, before, files = run_probe([sphsw, "run", "--restart", str(tmp_path / "none.nc"), "--days", "0.1",
                                       "--out", "OUT"], tmp_path, good_run)
    assert_refused(p, 2, "cannot restart from .*none.nc.*No such file", out, before, files, tmp_path)


def test_restart_keeps_its_scheme(sphsw, good_run, tmp_path):
    """A restart continues the run of its file: another --scheme is refused
    (the good run's is the default, remapped)."""
    assert netCDF4.Dataset(good_run).getncattr("scheme") == "remapped"
    p, out, before, files = run_probe([sphsw, "run", "--restart", str(good_run), "--scheme", "paper", "--days",
                                       "0.1", "-q", "--out", "OUT"], tmp_path, good_run)
    assert_refused(p, 2, "--scheme paper differs from the restart file's scheme remapped", out, before, files,
                   tmp_path)


def test_scheme_is_recorded_with_its_departures(sphsw, tmp_path):
    """The run file names the preset and the options given that depart from it."""
    out = tmp_path / "paper.nc"
    assert subprocess.run([sphsw] + RUN + ["--scheme", "paper", "--eta", "1.25", "--out", str(out)],
                          timeout=120).returncode == 0
    f = netCDF4.Dataset(out)
    assert f.getncattr("scheme") == "paper"
    assert f.getncattr("scheme_departures") == "eta=1.25"
    assert f.getncattr("depth_equation") == "summation" and f.getncattr("remap_every") == 0


def test_good_input_still_runs(sphsw, good_run, tmp_path):
    """The control: the base commands of the table succeed, so every refusal
    above is the probed value's."""
    out = tmp_path / "ok.nc"
    assert subprocess.run([sphsw] + RUN + ["--out", str(out)], timeout=120).returncode == 0
    assert netCDF4.Dataset(out).getncattr("completed") == 1
    restart = tmp_path / "restarted.nc"
    assert subprocess.run([sphsw, "run", "--restart", str(good_run), "--days", "0.1", "-q", "--out", str(restart)],
                          timeout=120).returncode == 0


def test_small_cfl_still_runs(sphsw, tmp_path):
    """The control of the step limit: a small --cfl whose steps can finish runs (0.01 days at --cfl 0.001,
    about 200 steps at 642 particles)."""
    out = tmp_path / "small_cfl.nc"
    p = subprocess.run([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "0.01", "--cfl", "0.001", "-q",
                        "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert netCDF4.Dataset(out).getncattr("completed") == 1


def address_space_limit(gigabytes):
    """A preexec_fn: the child's address space (ulimit -v) limited."""
    import resource
    limit = int(gigabytes * 1e9)
    return lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def test_spectral_truncation_beyond_memory(spectral, good_run, tmp_path):
    """Issue 37, defect 13: a truncation the process cannot hold is refused up front with the estimate (about
    4 GB at T2000: reference/spectral/memory_estimate.hpp), exit 2, one line, instead of a bare std::bad_alloc.
    The address-space limit of 1.5 GB stands in for a small machine; T10 runs under the same limit (the control)."""
    out = tmp_path / "out.nc"
    shutil.copy(good_run, out)
    before = out.read_bytes()
    files = sorted(q.name for q in tmp_path.iterdir())
    base = [a for a in SPECTRAL if a not in ("--truncation", "10")]  # SPECTRAL's own truncation replaced
    cmd = [spectral] + base + ["-T", "2000", "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, preexec_fn=address_space_limit(1.5))
    assert_refused(p, 2, r"--truncation 2000 needs about [0-9.]+ GB of memory .*more than the [0-9.]+ GB available",
                   out, before, files, tmp_path)
    small = tmp_path / "small.nc"
    p = subprocess.run([spectral] + SPECTRAL + ["--out", str(small)], capture_output=True, text=True,
                       timeout=120, preexec_fn=address_space_limit(1.5))
    assert p.returncode == 0, p.stderr
