"""reference/spectral/reference_error.py: the error estimate of a stored
spectral reference predicts its real error.

A small ladder of W5 (T31, T42, T63 at dt 600 s; T42 at 300 and 150 s; two
days, del^4 1e15 m^4/s) stands in for a stored reference's: the estimate
of the T42 field is checked against its actual difference from a far
better run of the same problem (T106 at dt 150 s). Measured when this
test was written: the estimate is 1.2 to 2.1 times the actual error in l1
and l2 of h + hs, wind and zeta at both days (the sum of the truncation and
time parts is an upper estimate where they partly cancel), and 0.9 to 2.1
times in linf (the orders come from l2, so the linf parts are scaled by
them, not by their own). Bounds: at least the actual error in l1 and l2
(else the estimate would understate the reference's uncertainty) and 0.8
of it in linf, at most 2.5 times it (else it would be useless).
"""
import os
import pathlib
import subprocess
import sys

import netCDF4
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validate"))  # the package sphsw_validate
from sphsw_validate.metrics import norms  # noqa: E402

SCRIPT = ROOT / "reference" / "spectral" / "reference_error.py"
SPECTRAL = os.environ.get("SPHSW_SPECTRAL", str(ROOT / "build" / "reference" / "spectral" / "sphsw-spectral"))
RUNS = {"coarser": (31, 600), "reference": (42, 600), "finer": (63, 600), "half_dt": (42, 300),
        "quarter_dt": (42, 150), "truth": (106, 150)}


@pytest.fixture(scope="module")
def ladder(tmp_path_factory):
    if not pathlib.Path(SPECTRAL).is_file():
        pytest.fail(f"no sphsw-spectral at {SPECTRAL}: build first (tests/build.sh)")
    work = tmp_path_factory.mktemp("ladder")
    paths = {}
    for role, (T, dt) in RUNS.items():
        paths[role] = work / f"W5_T{T}_dt{dt}.nc"
        subprocess.run([SPECTRAL, "run", "--quiet", "--threads", "1", "--scheme", "rk4", "--case", "W5",
                        "--truncation", str(T), "--dt", str(dt), "--days", "2", "--output-days", "1,2",
                        "--hyperdiffusion", "1e15", "--out", str(paths[role])], check=True)
    return work, paths


def attach(paths, out, roles=("coarser", "finer", "half_dt", "quarter_dt")):
    return subprocess.run([sys.executable, str(SCRIPT), "attach", str(paths["reference"]),
                           "--truncations", str(paths[roles[0]]), str(paths[roles[1]]),
                           "--time-steps", str(paths[roles[2]]), str(paths[roles[3]]), "--out", str(out)],
                          capture_output=True, text=True)


def actual_errors(reference, truth, k):
    with netCDF4.Dataset(reference) as a, netCDF4.Dataset(truth) as b:
        area = np.asarray(a["cell_area"][:])
        return {"h": norms.scalar(a["h"][k] + a["hs"][:], b["h"][k] + b["hs"][:], area),
                "wind": norms.vector(a["u"][k], a["v"][k], b["u"][k], b["v"][k], area),
                "zeta": norms.scalar(a["zeta"][k], b["zeta"][k], area)}


def test_the_estimate_brackets_the_actual_error(ladder):
    work, paths = ladder
    out = work / "with_estimate.nc"
    r = attach(paths, out)
    assert r.returncode == 0, r.stderr
    with netCDF4.Dataset(out) as f, netCDF4.Dataset(paths["reference"]) as original:
        g = f["error_estimate"]
        assert list(g["days"][:]) == [1.0, 2.0]
        # The reference's own fields are unchanged.
        for v in ("h", "u", "v", "zeta"):
            assert np.array_equal(f[v][:], original[v][:])
        for k in range(2):
            actual = actual_errors(paths["reference"], paths["truth"], k)
            for q, by_norm in actual.items():
                for n, err in by_norm.items():
                    ratio = float(g[f"{q}_{n}"][k]) / err
                    low = 0.8 if n == "linf" else 1.0
                    assert low <= ratio <= 2.5, (k + 1, q, n, ratio)
            # RK4: the observed time order near 4 (3.5-3.9 measured).
            assert 3.0 < float(g["h_time_order"][k]) < 4.5


def test_the_input_is_never_overwritten_by_a_failed_attach(ladder):
    work, paths = ladder
    before = paths["reference"].read_bytes()
    # The rungs in the wrong roles: the "finer" run is coarser than the reference.
    r = attach(paths, paths["reference"], roles=("finer", "coarser", "half_dt", "quarter_dt"))
    assert r.returncode == 2 and "the coarser rung must be truncation below T42" in r.stderr
    assert paths["reference"].read_bytes() == before
    assert not list(work.glob(".*.tmp"))


def test_a_ladder_of_another_problem_is_refused(ladder, tmp_path):
    work, paths = ladder
    other = tmp_path / "W5_T63_other_dissipation.nc"
    subprocess.run([SPECTRAL, "run", "--quiet", "--threads", "1", "--scheme", "rk4", "--case", "W5",
                    "--truncation", "63", "--dt", "600", "--days", "2", "--output-days", "1,2",
                    "--hyperdiffusion", "2e15", "--out", str(other)], check=True)
    r = attach({**paths, "finer": other}, tmp_path / "out.nc")
    assert r.returncode == 2 and "dissipation_coefficient" in r.stderr and "not the same problem" in r.stderr
