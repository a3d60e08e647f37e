"""Fuzzing the validation side's file reading (issue 37, defects 9 and E).

Seeded byte flips and truncations of a run file, a checkpoint and a
reference file, each read by `validate score` (its main(), in a driver
process, so that a crash of the reader would kill the driver and fail the
test) and, for the run file and a stored reference, by a campaign on the
fake solver. Asserted: exit 2 or an ERROR row, never a crash (a signal),
never a hang, and never a PASS of a corrupt file whose data changed. Two
ways of holding the files:

  recorded   as a campaign keeps them: run.json beside run.nc with its sha256,
             SHA256SUMS beside the stored reference (files/integrity.py);
             any change of their bytes is refused before HDF5 reads them;
  bare       no digest anywhere: HDF5 itself reads the damaged bytes (the
             isolation of files/isolated.py); a flip inside a variable's data
             cannot be seen in a netCDF file without checksums, so here a
             changed value that still scores is counted, not refused.

The checkpoint is never a PASS (checkpoint_of: not a finished run). Prints
the counts. Bounded: a fixed count, each reader with a timeout.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from . import synthetic as syn

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"
SEED = 37
FLIPS, TRUNCATIONS = 10, 3           # per input and way of holding it
CAMPAIGN_RUNS, CAMPAIGN_REFS = 2, 2

DRIVER = r'''
import json, sys, contextlib, io
from sphsw_validate.__main__ import main
for line in sys.stdin:
    run, ref = json.loads(line)
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        rc = main(["score", run, "--reference", ref])
    print(json.dumps([rc, out.getvalue()]), flush=True)
'''


def fields(days, err):
    th, _ = syn.lat_lon_mesh(3.0)
    shape = (len(days),) + th.shape
    return {"h": np.broadcast_to(1000 + 200 * np.cos(th) ** 2 * (1 + err * np.sin(th)),
                                 shape).copy(),
            "u": np.broadcast_to(20 * np.cos(th), shape).copy(), "v": np.zeros(shape)}


def make_inputs(tmp: Path) -> dict[str, tuple[Path, Path]]:
    """{kind: (file to damage, the other file of its score)}."""
    days = [0.5, 1.0]
    ref = tmp / "ref" / "W2_ref.nc"
    ref.parent.mkdir()
    syn.write(ref, days, fields(days, 0.0), attrs={"case": "W2", "alpha": 0.0,
                                                   "method": "spectral"}, degrees=3.0)
    run = tmp / "run" / "run.nc"
    run.parent.mkdir()
    attrs = syn.run_attrs(case="W2", alpha=0.0, resolution="N642", run_days=1.0, completed=1)
    syn.write(run, days, fields(days, 1e-3), attrs=attrs, degrees=3.0,
              diag=syn.diagnostics(days=1.0, h_min=1000, h_max=1200))
    ck = tmp / "ck" / "run.nc.checkpoint"
    ck.parent.mkdir()
    syn.write(ck, days[:1], fields(days[:1], 1e-3), degrees=3.0,
              attrs={**attrs, "completed": 0, "checkpoint_of": "case W2\nparticles 642"},
              diag=syn.diagnostics(days=0.5, h_min=1000, h_max=1200))
    return {"run": (run, ref), "checkpoint": (ck, ref), "reference": (ref, run)}


def mutations(data: bytes, rng: random.Random):
    n = len(data)
    for k in range(FLIPS):
        # half in the first 8 KiB (superblock, object headers, B-trees), half anywhere
        pos = rng.randrange(min(n, 8192)) if k % 2 == 0 else rng.randrange(n)
        b = bytearray(data)
        b[pos] ^= rng.randrange(1, 256)
        yield f"flip@{pos}", bytes(b)
    for _ in range(TRUNCATIONS):
        cut = rng.randrange(1, n)
        yield f"truncate@{cut}", data[:cut]


def record(path: Path, held: str) -> None:
    """Write (recorded) or remove (bare) the digest kept beside path."""
    from sphsw_validate.files import integrity
    for f in (path.parent / "run.json", path.parent / "SHA256SUMS"):
        f.unlink(missing_ok=True)
    if held == "bare":
        return
    sha = integrity.sha256_file(path)
    if path.name == "run.nc":
        (path.parent / "run.json").write_text(json.dumps({"run_file_sha256": sha}))
    else:
        (path.parent / "SHA256SUMS").write_text(f"{sha}  {path.name}\n")


def score_all(jobs: list[tuple[str, str]], timeout: float) -> list[tuple[int, str]]:
    p = subprocess.Popen([sys.executable, "-c", DRIVER], cwd=ROOT, stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                         env={**os.environ, "SPHSW_VALIDATE_READ_TIMEOUT": "20"})
    try:
        out, _ = p.communicate("".join(json.dumps(j) + "\n" for j in jobs), timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        raise AssertionError("validate score hung on a damaged file")
    assert p.returncode == 0, f"the driver died (signal {-p.returncode}): a reader crashed"
    return [tuple(json.loads(line)) for line in out.splitlines()]


SCORED = ("l1_h", "l2_h", "linf_h", "l2_wind", "mass_drift", "energy_drift", "time_days")


def figures(text: str) -> dict:
    r = json.loads(text)
    return {k: r.get(k) for k in SCORED}


def test_fuzz_validate_score_and_campaign(tmp_path):
    t0 = time.monotonic()
    rng = random.Random(SEED)
    inputs = make_inputs(tmp_path)
    counts = {"inputs": 0, "exit 2": 0, "exit 0/1 intact": 0, "exit 1 changed": 0,
              "bare: scored with changed data": 0, "ERROR rows": 0, "campaign PASS intact": 0,
              "crashes": 0}
    for held in ("recorded", "bare"):
        for kind, (path, other) in inputs.items():
            original = path.read_bytes()
            record(path, held)
            record(other, "recorded" if held == "recorded" and other.name == "run.nc" else "bare")
            base = score_all([(str(inputs[kind][0] if kind != "reference" else other),
                               str(path if kind == "reference" else other))], 60)[0]
            assert base[0] in (0, 1), base
            good = figures(base[1])
            jobs, names = [], []
            for name, data in mutations(original, rng):
                damaged = path.with_name(f"{path.stem}.{len(jobs)}{path.suffix}") \
                    if path.name != "run.nc" else path.parent.parent / f"m{len(jobs)}" / "run.nc"
                damaged.parent.mkdir(exist_ok=True)
                damaged.write_bytes(data)
                if held == "recorded":
                    if damaged.name == "run.nc":
                        shutil.copy(path.parent / "run.json", damaged.parent / "run.json")
                    else:
                        sha = (path.parent / "SHA256SUMS").read_text().split()[0]
                        with open(damaged.parent / "SHA256SUMS", "a") as f:
                            f.write(f"{sha}  {damaged.name}\n")
                pair = (str(damaged), str(other)) if kind != "reference" else (str(other), str(damaged))
                jobs.append(pair)
                names.append(name)
            for name, (rc, out) in zip(names, score_all(jobs, 300)):
                counts["inputs"] += 1
                assert rc in (0, 1, 2), (kind, held, name, rc)
                if rc == 2:
                    counts["exit 2"] += 1
                    continue
                assert not (kind == "checkpoint" and rc == 0), f"a checkpoint PASSed ({name})"
                same = figures(out) == good
                if same:
                    counts["exit 0/1 intact"] += 1
                elif rc == 1:
                    counts["exit 1 changed"] += 1
                else:
                    assert held == "bare", f"{kind} {name}: PASS with changed data, digest recorded"
                    counts["bare: scored with changed data"] += 1
            record(path, "recorded")
    campaign_counts(tmp_path, rng, counts)
    took = time.monotonic() - t0
    print("\nfuzz (seed %d): %s; %.0f s" % (SEED, ", ".join(f"{k} {v}" for k, v in counts.items()),
                                            took))
    assert counts["crashes"] == 0
    assert counts["inputs"] == 2 * 3 * (FLIPS + TRUNCATIONS) + CAMPAIGN_RUNS + CAMPAIGN_REFS


TIER = """
[tiers.tiny]
description = "fuzz"
variants = "first"
ladder = [642]
spectral = []
"""


def campaign(tmp: Path, out: Path, *args) -> tuple[int, dict | None]:
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny",
           "--tiers", str(tmp / "tiers.toml"), "--sphsw", str(FAKE), "--no-spectral",
           "--out", str(out), "--report-dir", str(tmp / "reports"), "--runs-key", "k",
           "--campaign-id", "fuzz", "--no-report", "--cases", "W2", *args]
    try:
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120,
                           env={**os.environ, "SPHSW_VALIDATE_READ_TIMEOUT": "20"})
    except subprocess.TimeoutExpired:
        raise AssertionError("a campaign hung on a damaged file")
    assert p.returncode >= 0, f"the campaign died by signal {-p.returncode}"
    mp = tmp / "reports" / "fuzz" / "metrics.json"
    return p.returncode, json.loads(mp.read_text()) if mp.exists() else None


def campaign_counts(tmp: Path, rng: random.Random, counts: dict) -> None:
    """A campaign reusing a damaged run file (its report is rewritten, one ERROR
    row), and one scoring against a damaged stored reference without a digest."""
    (tmp / "tiers.toml").write_text(TIER)
    good = tmp / "good-runs"
    rc, m = campaign(tmp, good)
    assert rc == 0, m
    run = good / "k" / "W2" / "alpha0" / "N642_1d" / "run.nc"
    data = run.read_bytes()
    for k in range(CAMPAIGN_RUNS):
        out = tmp / f"runs{k}"
        shutil.copytree(good, out)
        pos = rng.randrange(min(len(data), 8192))
        b = bytearray(data)
        b[pos] ^= rng.randrange(1, 256)
        (out / "k" / "W2" / "alpha0" / "N642_1d" / "run.nc").write_bytes(bytes(b))
        (tmp / "reports" / "fuzz" / "metrics.json").unlink()
        rc, m = campaign(tmp, out)
        counts["inputs"] += 1
        assert m is not None, "the campaign left no report"
        (row,) = m["runs"]
        assert rc == 1 and row["status"] == "ERROR", row
        counts["ERROR rows"] += 1
    # a stored reference (catalog kind spectral), damaged, no SHA256SUMS
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import fake_sphsw
    entry = json.loads(json.dumps(fake_sphsw.CATALOG[0]))
    entry["reference"] = "spectral"
    for v in entry["variants"]:
        v["reference"] = "spectral"
    cases = tmp / "cases"
    cases.mkdir()
    (cases / "catalog.json").write_text(json.dumps([entry]))
    refs = tmp / "refs"
    refs.mkdir()
    days = [1.0]
    ref = refs / "W2.nc"
    th, _ = syn.lat_lon_mesh()
    shape = (1,) + th.shape
    syn.write(ref, days, {"h": np.broadcast_to(1000 + 200 * np.cos(th) ** 2, shape).copy(),
                          "u": np.broadcast_to(20 * np.cos(th), shape).copy(),
                          "v": np.zeros(shape)},
              attrs={"case": "W2", "alpha": 0.0, "method": "spectral"})
    clean = ref.read_bytes()
    rc, m = campaign(tmp, tmp / "ref-runs", "--cases-dir", str(cases), "--reference-dir", str(refs))
    assert m is not None
    good_row = m["runs"][0]
    for k in range(CAMPAIGN_REFS):
        pos = rng.randrange(min(len(clean), 8192))
        b = bytearray(clean)
        b[pos] ^= rng.randrange(1, 256)
        ref.write_bytes(bytes(b))
        rc, m = campaign(tmp, tmp / "ref-runs", "--cases-dir", str(cases), "--reference-dir",
                         str(refs))
        counts["inputs"] += 1
        assert m is not None
        (row,) = m["runs"]
        if row["status"] == "ERROR":
            counts["ERROR rows"] += 1
        else:
            assert {k: row[k] for k in ("l2_h", "linf_h")} == \
                {k: good_row[k] for k in ("l2_h", "linf_h")}, "a damaged reference scored other figures"
            counts["campaign PASS intact"] += 1
    ref.write_bytes(clean)
