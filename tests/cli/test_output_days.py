"""The output days of every program's file (issue 37, defects 7 and 11): the
list given is taken in order and without repeats, with one note on stderr
saying so (before, sphsw-spectral --output-days 0.4,0.4,0.8 and sphsw
reference --output-days 1,1,0 wrote repeated or unsorted times, which
validate score refuses), so that every file the tools write is one
`validate score` reads; and a run ends at --days with its state there an
output, whatever --output-days says (before, sphsw-spectral --days 0.8
--output-days 0.4 stopped at day 0.4 and marked the short file completed;
sphsw run always did so)."""
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOTE = r"^{}: note: --output-days {} taken as {} \(sorted, repeats removed\)$"


def days_of(path):
    with netCDF4.Dataset(path) as ds:
        return list(np.asarray(ds["time"][:]) / 86400.0), {k: ds.getncattr(k) for k in ds.ncattrs()}


def scored(path, *args):
    """validate score's exit status: 0 or 1 is a verdict; 2 a file it refuses."""
    p = subprocess.run([str(ROOT / "validate" / "sphsw-validate"), "score", str(path), *args], capture_output=True, text=True,
                       cwd=ROOT, timeout=300)
    assert p.returncode in (0, 1), p.stderr
    return p


CASES = {
    # (program, arguments before --out, days written, the note's "given" and "taken")
    "spectral repeated": ("spectral", ["run", "--case", "W2", "-T", "10", "--days", "0.8",
                                       "--output-days", "0.4,0.4,0.8"], [0.4, 0.8], "0.4,0.4,0.8", "0.4,0.8"),
    "spectral unsorted": ("spectral", ["run", "--case", "W2", "-T", "10", "--days", "0.8",
                                       "--output-days", "0.8,0.4"], [0.4, 0.8], "0.8,0.4", "0.4,0.8"),
    "reference": ("sphsw", ["reference", "--case", "W2", "--output-days", "1,1,0"], [0, 1], "1,1,0", "0,1"),
    "run": ("sphsw", ["run", "--case", "W2", "--particles", "642", "--days", "0.05",
                      "--output-days", "0.05,0.02,0.02"], [0.02, 0.05], "0.05,0.02,0.02", "0.02,0.05"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_output_days_are_made_increasing_and_said_so(sphsw, spectral, tmp_path, name):
    program, args, expected, given, taken = CASES[name]
    out = tmp_path / "out.nc"
    exe = {"sphsw": sphsw, "spectral": spectral}[program]
    p = subprocess.run([exe] + args + ["-q"] * (program == "spectral" or args[0] == "run") + ["--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    tag = "sphsw-spectral" if program == "spectral" else "sphsw"
    assert re.match(NOTE.format(tag, given, taken), p.stderr.strip()), p.stderr
    days, attrs = days_of(out)
    assert days == pytest.approx(expected, abs=1e-12)  # days from seconds: round-off of one division
    scored(out, "--case", "W2")


def test_spectral_runs_to_days_past_the_last_output_day(spectral, tmp_path):
    out = tmp_path / "w2.nc"
    p = subprocess.run([spectral, "run", "--case", "W2", "-T", "10", "--days", "0.8", "--output-days", "0.4", "-q",
                        "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stderr == ""  # appending the end is the rule, as sphsw run's: no note
    days, attrs = days_of(out)
    assert days == pytest.approx([0.4, 0.8], abs=1e-12)
    assert attrs["run_days"] == 0.8 and attrs["completed"] == 1
    assert attrs["steps"] * attrs["dt"] == pytest.approx(0.8 * 86400, rel=1e-12)  # whole steps to --days
    scored(out, "--case", "W2")


def test_sphsw_run_does_the_same(sphsw, tmp_path):
    """The rule the spectral model now follows: sphsw run ends at --days."""
    out = tmp_path / "w2.nc"
    p = subprocess.run([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "0.05", "--output-days",
                        "0.02", "-q", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    days, attrs = days_of(out)
    assert days == pytest.approx([0.02, 0.05], abs=1e-12)
    assert attrs["run_days"] == pytest.approx(0.05, abs=1e-12)
