"""A run that blows up (issue 13): it stops at the first step that fails the
stability check (a non-finite state, h <= 0, a particle off the sphere, or
the step's Courant number beyond twice --cfl), prints the step, day,
particle and quantity in one line, writes the last state that passed the
check to OUT.last-good.nc (a run file with completed = 0 that --restart
continues), leaves --out alone and exits 3.

Two honest ways to blow this solver up, both in the catalog's option space:
GAL perturbed at 642 particles with the summation scheme (docs/design/solver.md)
and no viscosity, eta 0.8 and CFL 2 grows NaN before day 1 (also used by
tests/mpi/test_cases_rank_counts.sh; inviscid, --diffusion 0, as before the
catalog gave the variant Galewsky's diffusion, which the summation depth
cannot carry); a
contact repulsion 100 times the pressure force at CFL 2 throws particles at
many times the signal speed the step was chosen for, in its first step."""
import re
import shutil
import subprocess

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

LINE = re.compile(r"^sphsw: unstable: step (\d+), day ([0-9.e+-]+): particle (\d+): (.+?) = (\S+) \((.+)\); "
                  r"the last good state \(step (\d+), day ([0-9.e+-]+)\) is in (\S+) \(--restart \S+ --cfl C with C "
                  r"below [0-9.e+-]+ continues it; the same options blow up again at the same step\); "
                  r"nothing written to (\S+)$")

# The summation scheme without its viscosity: the default scheme stops at the
# Courant check on the same run (its velocities grow faster than they turn NaN).
SUMMATION_SCHEME = ["--depth", "summation", "--gradient", "corrected", "--remap-every", "0",
                    "--output-reconstruction", "shepard"]

CASES = {
    "GAL no viscosity (NaN)": (["--case", "GAL", "--perturbed", "--particles", "642", "--cfl", "2", "--viscosity", "0",
                                "--eta", "0.8", "--days", "6", "--diffusion", "0", *SUMMATION_SCHEME], "must be finite"),
    "contact repulsion (Courant)": (["--case", "W2", "--particles", "642", "--contact-radius", "1.6",
                                     "--contact-strength", "100", "--cfl", "2", "--days", "1"],
                                    r"must stay below 2 x --cfl 2"),
}


def blow_up(sphsw, args, out):
    p = subprocess.run([sphsw, "run"] + args + ["-q", "--out", str(out)], capture_output=True, text=True,
                       timeout=300)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 3, p.stderr
    assert len(lines) == 1, p.stderr
    m = LINE.match(lines[0])
    assert m, lines[0]
    return m


@pytest.mark.parametrize("name", list(CASES))
def test_blow_up_stops_with_the_last_good_state(sphsw, good_run, tmp_path, name):
    args, rule = CASES[name]
    out = tmp_path / "run.nc"
    m = blow_up(sphsw, args, out)
    step, day, particle, quantity, value, why, good_step, good_day, last_good, nothing = m.groups()
    assert re.search(rule, why), why
    assert int(good_step) < int(step) and float(good_day) < float(day)
    assert last_good == f"{out}.last-good.nc" and nothing == str(out)
    assert not out.exists()
    assert sorted(q.name for q in tmp_path.iterdir()) == ["run.nc.last-good.nc"]  # no partial either
    with netCDF4.Dataset(last_good) as ds:
        assert ds.getncattr("completed") == 0
        assert "blew up at step " + step in ds.getncattr("incomplete")
        t = ds["particles"]["time"][:]
        # The last particle time is the last good state (the restart's), and
        # the grid fields have the same times.
        assert t[-1] == pytest.approx(float(good_day) * 86400, rel=1e-6)
        assert np.array_equal(ds["time"][:], t)
        assert np.all(np.isfinite(ds["particles"]["h"][-1, :])) and np.all(ds["particles"]["h"][-1, :] > 0)
        assert np.all(np.isfinite(ds["h"][:]))
        diag_t = ds["diagnostics"]["time"][:]
        assert diag_t[-1] == t[-1]  # no diagnostics after the last good state
    # --restart continues the last good state: the same steps again, so the
    # same blow-up, bitwise (same step, particle, quantity and value).
    again = blow_up(sphsw, ["--restart", last_good, "--days", args[args.index("--days") + 1]],
                    tmp_path / "again.nc")
    assert again.groups()[:6] == (step, day, particle, quantity, value, why)


def test_blow_up_keeps_a_good_file_at_out(sphsw, good_run, tmp_path):
    out = tmp_path / "run.nc"
    shutil.copy(good_run, out)
    before = out.read_bytes()
    blow_up(sphsw, CASES["contact repulsion (Courant)"][0], out)
    assert out.read_bytes() == before
    assert sorted(q.name for q in tmp_path.iterdir()) == ["run.nc", "run.nc.last-good.nc"]


@pytest.mark.parametrize("args", [
    # The same repulsion strength over 0.8 spacings acts on no pair of the
    # quasi-uniform initial set (nearest neighbours at >= 0.9 spacings).
    ["--case", "W2", "--contact-radius", "0.8", "--contact-strength", "100", "--days", "1"],
    # W5 at the largest CFL with the summation scheme and its viscosity: the
    # Courant number grows up to 1.65 x within a step (measured), below the
    # limit of 2 x.
    ["--case", "W5", "--cfl", "2", "--days", "12", "--viscosity", "1", *SUMMATION_SCHEME],
    # The default scheme near its limit: W5 at CFL 1 runs 12 days (measured);
    # at CFL 1.5 it is unstable by step 4 (Courant number 6.0), which the
    # check reports.
    ["--case", "W5", "--cfl", "1", "--days", "12"],
], ids=["contact 0.8 spacings", "W5 cfl 2 summation scheme", "W5 cfl 1"])
def test_stable_run_is_not_flagged(sphsw, tmp_path, args):
    """The controls: runs near the limits complete, with no last good file."""
    out = tmp_path / "run.nc"
    p = subprocess.run([sphsw, "run", "--particles", "642"] + args + ["-q", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert out.exists() and not (tmp_path / "run.nc.last-good.nc").exists()
