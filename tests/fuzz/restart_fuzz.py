"""A corrupt restart file or checkpoint fails, never crashes (issue 37, 9).

A bounded-time fuzz of `sphsw run --restart FILE` and of `--resume` from a
checkpoint: a small run file and a checkpoint (W2, N = 642, a few seconds
to make), a fixed, seeded set of single-byte flips (bytes of the
first 4 KiB, where HDF5 keeps the superblock and the root group's object
headers, then random offsets over the whole file) and truncations at
several lengths. Each corrupted copy is run with a timeout; the run must
exit 0 (the flip hit a data byte and the file still reads: the result must
then be a sane run file), 2 (bad input: one line naming the file) or the
documented 3 or 4 (the corrupted state blew up, or its output failed the
reconstruction check), and never die by a signal, time out or exit with
another status. Prints the counts; exits 1 on any crash.

    python3 tests/fuzz/restart_fuzz.py build/solver/sphsw [WORKDIR]
"""
import concurrent.futures
import os
import pathlib
import random
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import netCDF4

SEED = 37          # the number: a fixed set of inputs, the same every run
# About 0.4 s a run, two at a time: about 110 inputs in a minute or so.
HEAD_BYTES = 4096  # the superblock and the first object headers
HEAD_STRIDE = {"run file": 128, "checkpoint": 128}
RANDOM_FLIPS = {"run file": 20, "checkpoint": 10}  # over the whole file
TRUNCATIONS = {"run file": [0, 8, 100, 1000, 4096, 0.25, 0.5, 0.9, 0.999],
               "checkpoint": [48, 2048, 0.5, 0.999]}  # bytes, or fractions of the size
# s per run: a good restart of this file takes well under 1 s; a file that
# sends libhdf5 into an endless loop is given up by the solver after 20 s
# (solver/output/isolated_read.hpp), exit 2.
TIMEOUT = 45
ACCEPTED = {0, 2, 3, 4}
BASE = ["--case", "W2", "--particles", "642"]


def run(cmd, cwd):
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, cwd=cwd)
        return p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        return "timeout", ""


def sane(path):
    """A completed run file whose particle and grid depths are finite and positive."""
    try:
        with netCDF4.Dataset(path) as ds:
            h = np.asarray(ds["particles"]["h"][-1, :])
            g = np.asarray(ds["h"][-1])
            return ds.getncattr("completed") == 1 and np.all(np.isfinite(h)) and np.all(h > 0) and \
                np.all(np.isfinite(g))
    except Exception as e:  # noqa: BLE001 - any failure to read is not sane
        print("   not sane:", e)
        return False


def inputs(label, size, rng):
    """(kind, value): flips at offsets, truncations at lengths."""
    out = [("flip", o) for o in range(0, min(HEAD_BYTES, size), HEAD_STRIDE[label])]
    out += [("flip", rng.randrange(size)) for _ in range(RANDOM_FLIPS[label])]
    out += [("truncate", t if isinstance(t, int) else int(t * size)) for t in TRUNCATIONS[label]]
    return out


def corrupt(good, path, kind, value, rng):
    data = bytearray(good.read_bytes())
    if kind == "flip":
        data[value] ^= 1 << rng.randrange(8) if value % 2 else 0xFF  # one bit, or the whole byte
    else:
        del data[value:]
    path.write_bytes(bytes(data))


def main():
    sphsw = os.path.abspath(sys.argv[1])
    work = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="restart_fuzz_"))
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    started = time.time()
    # The run file: one output at day 0.02.
    good = work / "good.nc"
    subprocess.run([sphsw, "run", *BASE, "--days", "0.02", "-q", "--out", str(good)], check=True, timeout=120)
    # A checkpoint (the state at day 0.05 of a 1-day run): taken from the
    # run killed as soon as it exists; --resume of the same command reads it.
    cdir = work / "cp"
    cdir.mkdir()
    resume_cmd = [sphsw, "run", *BASE, "--days", "1", "--output-days", "1", "--checkpoint-every", "0.05", "-q",
                  "--out", "run.nc"]
    proc = subprocess.Popen(resume_cmd, cwd=cdir)
    checkpoint = cdir / "run.nc.checkpoint"
    deadline = time.time() + 120
    while not checkpoint.exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    proc.kill()
    proc.wait()
    if not checkpoint.exists():
        print("could not make a checkpoint (the run ended first)")
        return 1
    good_checkpoint = work / "good.checkpoint"
    shutil.copy(checkpoint, good_checkpoint)
    checkpoint.unlink()

    rng = random.Random(SEED)
    jobs = []  # (label, kind, value, directory, command, output), made in a fixed order
    for label, original in (("run file", good), ("checkpoint", good_checkpoint)):
        for kind, value in inputs(label, original.stat().st_size, rng):
            d = work / f"case{len(jobs)}"
            d.mkdir()
            if label == "run file":
                corrupt(original, d / "bad.nc", kind, value, rng)
                cmd = [sphsw, "run", "--restart", "bad.nc", "--days", "0.03", "-q", "--out", "out.nc"]
                out = d / "out.nc"
            else:
                corrupt(original, d / "run.nc.checkpoint", kind, value, rng)
                cmd = resume_cmd + ["--resume"]  # the checkpoint's own command
                out = d / "run.nc"
            jobs.append((label, kind, value, d, cmd, out))
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda j: run(j[4], j[3]), jobs))
    counts = {"inputs": len(jobs), "exit 0": 0, "exit 2": 0, "exit 3/4": 0, "other": 0, "crashes": 0}
    failures = []
    for (label, kind, value, d, cmd, out), (status, err) in zip(jobs, results):
        what = f"{label} {kind} {value}: {status} {err.strip()[-300:]}"
        if status == "timeout" or (isinstance(status, int) and status < 0):
            counts["crashes"] += 1
            failures.append(what)
        elif status == 0:
            counts["exit 0"] += 1
            if not sane(out):
                counts["other"] += 1
                failures.append(what + " (exit 0, but the result is not sane)")
        elif status == 2:
            counts["exit 2"] += 1
            if len(err.strip().splitlines()) != 1:
                counts["other"] += 1
                failures.append(what + " (not one line)")
        elif status in ACCEPTED:
            counts["exit 3/4"] += 1
        else:
            counts["other"] += 1
            failures.append(what)
        shutil.rmtree(d)
    print(", ".join(f"{k}: {v}" for k, v in counts.items()) + f" ({time.time() - started:.0f} s)")
    for f in failures:
        print("  ", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
