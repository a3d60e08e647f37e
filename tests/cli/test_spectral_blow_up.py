"""A spectral run that blows up (issue 37, defect 6), as sphsw run's
(tests/cli/test_blow_up.py): it stops at the first step whose state fails
the stability check (a non-finite coefficient; at an output a non-finite
value or a depth <= 0), prints the step, day and quantity in one line,
writes the outputs so far and the last state that passed to
OUT.last-good.nc (completed = 0, the attribute incomplete saying why),
leaves --out alone and exits 3. Before, W5 at T42 with --dt 21600 (30
times its default step of 720 s, Lawson RK4) exited 0 with all-NaN fields,
completed = 1 and NaN drifts.

Two blow-ups (measured): the issue's, NaN at step 3 with only the initial
state good; and the semi-implicit leapfrog at --dt 7200 (its default step
at T42 is 4320 s, which runs the 15 days), whose depth on the output grid
is negative at day 4, after three outputs and a grid check at step 40."""
import re
import shutil
import subprocess

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

LINE = re.compile(r"^sphsw-spectral: unstable: step (\d+), day ([0-9.e+-]+): (.+?) = (\S+) \((.+)\); "
                  r"the last good state \(step (\d+), day ([0-9.e+-]+)\) is in (\S+); nothing written to (\S+)$")
BLOW_UPS = {
    "rk4 dt 21600 (NaN)": (["--dt", "21600"], "must be finite", [0]),
    "leapfrog dt 7200 (depth)": (["--scheme", "si-leapfrog", "--dt", "7200", "--output-days", "1,2,3,4,5"],
                                 "must be > 0", [1, 2, 3, 10 / 3]),
}


@pytest.mark.parametrize("name", list(BLOW_UPS))
def test_blow_up_stops_with_the_last_good_state(spectral, good_run, tmp_path, name):
    extra, expected_rule, expected_days = BLOW_UPS[name]
    out = tmp_path / "w5.nc"
    shutil.copy(good_run, out)  # a good file at --out stays as it was
    before = out.read_bytes()
    p = subprocess.run([spectral, "run", "--case", "W5", "-T", "42", "-q"] + extra + ["--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 3, p.stderr
    assert len(lines) == 1, p.stderr
    m = LINE.match(lines[0])
    assert m, lines[0]
    step, day, quantity, value, rule, good_step, good_day, last_good, nothing = m.groups()
    assert rule == expected_rule, lines[0]
    assert int(good_step) < int(step) and float(good_day) < float(day)
    assert last_good == f"{out}.last-good.nc" and nothing == str(out)
    assert out.read_bytes() == before
    assert sorted(q.name for q in tmp_path.iterdir()) == ["w5.nc", "w5.nc.last-good.nc"]  # no partial
    with netCDF4.Dataset(last_good) as ds:
        assert ds.getncattr("completed") == 0
        assert "blew up at step " + step in ds.getncattr("incomplete")
        assert ds.getncattr("steps") == int(good_step)
        t = ds["time"][:]
        # the outputs before the blow-up, then the last good state: whole
        # steps of dt, to round-off in days (1e-12)
        assert list(t / 86400) == pytest.approx(expected_days, rel=1e-12)
        # the line prints the day with %.6g: rounded to 6 significant digits,
        # a relative error of at most 5e-6
        assert t[-1] == pytest.approx(float(good_day) * 86400, rel=5e-6, abs=1e-9)
        for name in ("h", "u", "v", "zeta"):
            assert np.all(np.isfinite(ds[name][:])), name
        assert np.all(ds["h"][:] > 0)
        for drift in ("mass_drift", "energy_drift", "potential_enstrophy_drift"):
            assert np.isfinite(ds.getncattr(drift)), drift


def test_stable_run_is_not_flagged(spectral, tmp_path):
    """The control: W5 at T42 with its default step (1800 s) runs its 15 days."""
    out = tmp_path / "w5.nc"
    p = subprocess.run([spectral, "run", "--case", "W5", "-T", "42", "-q", "--out", str(out)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""
    assert sorted(q.name for q in tmp_path.iterdir()) == ["w5.nc"]
    with netCDF4.Dataset(out) as ds:
        assert ds.getncattr("completed") == 1
        assert np.all(np.isfinite(ds["h"][:]))
