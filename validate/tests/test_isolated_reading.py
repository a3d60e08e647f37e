"""Corrupt files that stop the HDF5 library (issue 37, defect 9).

A single flipped byte in a netCDF-4 file's metadata can make libhdf5 abort
or segfault: `validate score` died with the signal, and a campaign scoring
such a file died and left its previous PASS report in place. The files are
now read in a child process (files/isolated.py): the signal becomes
"FILE is corrupt or unreadable", exit 2 from `validate score` and one
ERROR row in a campaign, whose report is rewritten.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sphsw_validate.errors import ValidationError
from sphsw_validate.files import isolated

from . import synthetic as syn

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"


def test_a_signal_in_the_reader_is_a_validation_error(tmp_path):
    with pytest.raises(ValidationError, match=r"an input file is corrupt or unreadable: reading "
                                              r"it stopped the HDF5 library with SIGABRT"):
        isolated.call(os.abort, files=[])
    f = tmp_path / "x.nc"
    f.write_bytes(b"not netCDF")
    with pytest.raises(ValidationError, match="x.nc is corrupt or unreadable"):
        isolated.call(lambda: os.kill(os.getpid(), signal.SIGSEGV), files=[f])
    with pytest.raises(ValidationError, match="no answer in 0.5 s"):
        isolated.call(lambda: __import__("time").sleep(30), timeout=0.5)
    with pytest.raises(ValidationError, match="^bad input$"):
        isolated.call(lambda: (_ for _ in ()).throw(ValidationError("bad input")))
    assert isolated.call(lambda a, b=0: a + b, 2, b=3) == 5


def w2_file(path: Path, err: float, run: bool) -> Path:
    th, _ = syn.lat_lon_mesh()
    shape = (1,) + th.shape
    fl = {"h": np.broadcast_to(1000 + 200 * np.cos(th) ** 2 * (1 + err * np.sin(th)),
                               shape).copy(),
          "u": np.broadcast_to(20 * np.cos(th), shape).copy(), "v": np.zeros(shape)}
    if run:
        syn.write(path, [1.0], fl, attrs=syn.run_attrs(case="W2", alpha=0.0, resolution="N642",
                                                      run_days=1.0, completed=1),
                  diag=syn.diagnostics(days=1.0, h_min=1000, h_max=1200))
    else:
        syn.write(path, [1.0], fl, attrs={"case": "W2", "alpha": 0.0, "method": "spectral"})
    return path


def fresh_w2_file(path: Path, err: float, run: bool) -> Path:
    """w2_file written by a fresh interpreter: the HDF5 layout of a file written
    after other files in this process can differ, and the flip below is of the
    fresh layout."""
    subprocess.run([sys.executable, "-c", "import sys; from pathlib import Path; "
                    "from tests.test_isolated_reading import w2_file; "
                    f"w2_file(Path(sys.argv[1]), {err!r}, {run!r})", str(path)],
                   cwd=Path(__file__).resolve().parents[1], check=True, timeout=120)
    return path


def killing_flip(path: Path, out: Path, first=(6449, 198)) -> Path:
    """A copy of path with one byte flipped such that reading it kills the HDF5
    library by a signal (seeded search; the first candidate is one found so)."""
    data = path.read_bytes()
    rng = random.Random(1)
    candidates = [first] + [(rng.randrange(len(data)), rng.randrange(1, 256)) for _ in range(600)]
    for pos, x in candidates:
        if pos >= len(data):
            continue
        b = bytearray(data)
        b[pos] ^= x
        out.write_bytes(bytes(b))
        why = isolated.probe(out, 20)
        if why and "SIG" in why:
            return out
    pytest.skip("no single-byte flip of this HDF5 build's file kills its reader")


def test_validate_score_of_a_file_that_kills_hdf5_is_exit_2(tmp_path):
    run = fresh_w2_file(tmp_path / "run.nc", 1e-3, run=True)
    ref = fresh_w2_file(tmp_path / "ref.nc", 0.0, run=False)
    bad = killing_flip(run, tmp_path / "bad.nc")
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(bad), "--reference",
                        str(ref)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    # before issue 37: returncode -11 / -6 (the signal), nothing on stderr of validate's
    assert p.returncode == 2, (p.returncode, p.stderr[-500:])
    assert p.stdout == ""
    line = [x for x in p.stderr.splitlines() if x.startswith("validate: ")]
    assert line and f"{bad} is corrupt or unreadable" in line[0] and "SIG" in line[0], p.stderr
    # the intact file still scores
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(run), "--reference",
                        str(ref)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and json.loads(p.stdout)["verdict"] == "PASS", p.stderr


TIER = """
[tiers.tiny]
description = "one run"
variants = "first"
ladder = [642]
spectral = []
"""


def test_campaign_scoring_a_file_that_kills_hdf5_rewrites_its_report(tmp_path):
    """A stored reference (no SHA256SUMS) damaged so that HDF5 dies reading it:
    the campaign survives, its one run is an ERROR saying which file is corrupt,
    and the earlier PASS report is replaced (before: the campaign died by the
    signal and the PASS report stayed)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import fake_sphsw
    entry = json.loads(json.dumps(fake_sphsw.CATALOG[0]))
    entry["reference"] = "spectral"
    for v in entry["variants"]:
        v["reference"] = "spectral"
    cases, refs = tmp_path / "cases", tmp_path / "refs"
    cases.mkdir()
    refs.mkdir()
    (cases / "catalog.json").write_text(json.dumps([entry]))
    ref = fresh_w2_file(refs / "W2.nc", 0.0, run=False)
    (tmp_path / "tiers.toml").write_text(TIER)
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny", "--tiers",
           str(tmp_path / "tiers.toml"), "--sphsw", str(FAKE), "--no-spectral", "--out",
           str(tmp_path / "runs"), "--report-dir", str(tmp_path / "reports"), "--campaign-id",
           "c", "--cases-dir", str(cases), "--reference-dir", str(refs)]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    metrics = tmp_path / "reports" / "c" / "metrics.json"
    assert json.loads(metrics.read_text())["overall"]["status"] == "PASS"
    bad = killing_flip(ref, tmp_path / "flipped.nc")
    os.replace(bad, ref)
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 1, (p.returncode, p.stdout + p.stderr)
    m = json.loads(metrics.read_text())
    (row,) = m["runs"]
    assert m["overall"]["status"] == "FAIL" and row["status"] == "ERROR"
    assert any(f"{ref} is corrupt or unreadable" in x for x in row["reasons"]), row["reasons"]
    assert "ERROR" in (tmp_path / "reports" / "c" / "index.md").read_text()
