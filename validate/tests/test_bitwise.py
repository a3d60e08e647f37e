"""`python3 -m sphsw_validate bitwise` (validate/sphsw_validate/compare/bitwise.py) on small netCDF-4
files made here: root variables, a 'particles' group along 'time' and a
'diagnostics' group along 'step'.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

ROOT = Path(__file__).resolve().parents[2]
STEPS_PER_DAY = 4


def make(path: Path, days=(0.0, 1.0, 2.0, 3.0), attrs=None, tweak=None) -> Path:
    """A small run file with output at `days` and diagnostics every quarter
    day from the first to the last of them. Values depend only on the time,
    so a file over a subset of the days is the same run at those times."""
    days = np.asarray(days, dtype=np.float64)
    steps = np.arange(days[0] * STEPS_PER_DAY, days[-1] * STEPS_PER_DAY + 1) / STEPS_PER_DAY
    n_lat, n_p = 3, 5
    with netCDF4.Dataset(path, "w", format="NETCDF4") as d:
        d.setncatts({"title": "test run", "start_utc": "2024-01-01T00:00:00Z", "ranks": 1})
        if attrs:
            d.setncatts(attrs)
        d.createDimension("time", None)
        d.createDimension("lat", n_lat)
        d.createVariable("time", "f8", ("time",))[:] = days * 86400.0
        lat = d.createVariable("lat", "f8", ("lat",))
        lat[:] = [-30.0, 0.0, 30.0]
        lat.units = "degrees_north"
        d.createVariable("h", "f8", ("time", "lat"))[:] = days[:, None] * 10.0 + lat[:][None, :]
        d.createVariable("dt", "f8", ())[...] = 600.0
        area = d.createVariable("area", "f4", ("lat",), fill_value=np.float32(-1.0))
        area[:] = [np.nan, 1.0, np.nan]      # NaNs of the same bits are equal

        p = d.createGroup("particles")
        p.history = "particles"
        p.createDimension("time", None)
        p.createDimension("particle", n_p)
        p.createVariable("time", "f8", ("time",))[:] = days * 86400.0
        p.createVariable("id", "i8", ("time", "particle"))[:] = np.tile(np.arange(n_p), (len(days), 1))
        p.createVariable("x", "f8", ("time", "particle"))[:] = (
            np.sin(days[:, None] + np.arange(n_p)[None, :]))

        g = d.createGroup("diagnostics")
        g.createDimension("step", None)
        g.createVariable("time", "f8", ("step",))[:] = steps * 86400.0
        g.createVariable("mass", "f8", ("step",))[:] = 1.0 + 1e-15 * steps
        g.createVariable("wall_seconds", "f8", ("step",))[:] = np.random.default_rng().random(len(steps))
        if tweak:
            tweak(d)
    return path


def flip_bit(group: str, name: str, index):
    def tweak(d):
        d.set_auto_mask(False)
        v = d[group].variables[name] if group else d.variables[name]
        a = np.array(v[...])
        k = int(np.ravel_multi_index(index, a.shape)) if a.ndim else 0
        a.reshape(-1).view(np.uint8)[k * a.dtype.itemsize] ^= np.uint8(1)   # lowest bit (little-endian)
        v[...] = a
    return tweak


def compare(a, b, *args):
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "bitwise", str(a), str(b), *args],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    return p.returncode, p.stdout, p.stderr


SKIP = ("--skip-variable", "diagnostics/wall_seconds")


def test_identical_files_are_equal(tmp_path):
    a = make(tmp_path / "a.nc")
    rc, out, err = compare(a, a)
    assert rc == 0, out + err
    assert "DIFFERENT" not in out
    for v in ("time", "h", "dt", "area", "particles/x", "particles/id", "diagnostics/mass"):
        assert any(line.split()[:2] == [v, "same"] for line in out.splitlines()), (v, out)
    assert "summary:" in out.splitlines()[-1]


def test_timing_differs_unless_skipped(tmp_path):
    a, b = make(tmp_path / "a.nc"), make(tmp_path / "b.nc")
    rc, out, _ = compare(a, b)
    assert rc == 1
    assert [l for l in out.splitlines() if "DIFFERENT" in l and "wall_seconds" in l]
    rc, out, err = compare(a, b, *SKIP)
    assert rc == 0, out + err
    assert "diagnostics/wall_seconds" in out and "skipped" in out


@pytest.mark.parametrize("group,name,index", [("particles", "x", (2, 3)), ("", "h", (0, 1)),
                                              ("diagnostics", "mass", (5,)), ("", "dt", ()),
                                              ("particles", "id", (1, 0))])
def test_one_bit_flipped_is_different(tmp_path, group, name, index):
    a = make(tmp_path / "a.nc")
    b = make(tmp_path / "b.nc", tweak=flip_bit(group, name, index))
    rc, out, err = compare(a, b, *SKIP)
    assert rc == 1, out + err
    path = f"{group}/{name}" if group else name
    line = next(l for l in out.splitlines() if l.split()[0] == path)
    assert "DIFFERENT (1 values differ, max abs diff" in line, line
    assert sum("DIFFERENT" in l for l in out.splitlines()) == 2   # the line and the summary


def test_nan_with_other_bits_is_different(tmp_path):
    def other_nan(d):
        d.set_auto_mask(False)
        a = np.array(d.variables["area"][...])
        a.view(np.uint32)[0] ^= np.uint32(1)     # still a NaN, another payload
        assert np.isnan(a[0])
        d.variables["area"][...] = a
    a = make(tmp_path / "a.nc")
    b = make(tmp_path / "b.nc", tweak=other_nan)
    rc, out, _ = compare(a, b, *SKIP)
    assert rc == 1
    assert "area" in next(l for l in out.splitlines() if "DIFFERENT (" in l)


def test_different_attributes_only_are_equal(tmp_path):
    def var_attr(d):
        d["particles"].variables["x"].units = "m"
        d["particles"].history = "other"
    a = make(tmp_path / "a.nc")
    b = make(tmp_path / "b.nc", attrs={"start_utc": "2025-06-01T12:00:00Z", "host": "other"},
             tweak=var_attr)
    rc, out, err = compare(a, b, *SKIP)
    assert rc == 0, out + err
    assert "start_utc" in out and "host" in out and "history" in out   # printed as information
    rc, out, _ = compare(a, b, *SKIP, "--ignore-attributes")
    assert rc == 0 and "start_utc" not in out


def test_type_and_shape_differences(tmp_path):
    a = make(tmp_path / "a.nc")
    b = make(tmp_path / "b.nc", days=(0.0, 1.0, 2.0))
    rc, out, _ = compare(a, b, *SKIP)
    assert rc == 1 and "shape" in out

    def extra(d):
        d.createVariable("extra", "i4", ())[...] = 1
    c = make(tmp_path / "c.nc", tweak=extra)
    rc, out, _ = compare(a, c, *SKIP)
    assert rc == 1 and "only in B" in out


def test_times_of_b_subset(tmp_path):
    a = make(tmp_path / "a.nc", days=(0.0, 1.0, 2.0, 3.0))
    b = make(tmp_path / "b.nc", days=(2.0, 3.0))        # a restart from day 2
    rc, out, _ = compare(a, b, *SKIP)
    assert rc == 1                                       # different lengths without the option
    rc, out, err = compare(a, b, *SKIP, "--times-of-b")
    assert rc == 0, out + err
    assert "2 common 'time' levels" in out and "5 common 'step' levels" in out

    # a value at a common time (day 3, index 1 of B) differs
    c = make(tmp_path / "c.nc", days=(2.0, 3.0), tweak=flip_bit("particles", "x", (1, 4)))
    rc, out, _ = compare(a, c, *SKIP, "--times-of-b")
    assert rc == 1
    assert "DIFFERENT (1 values differ" in next(l for l in out.splitlines()
                                                 if l.startswith("particles/x "))
    c = make(tmp_path / "d.nc", days=(2.0, 3.0), tweak=flip_bit("diagnostics", "mass", (0,)))
    rc, out, _ = compare(a, c, *SKIP, "--times-of-b")
    assert rc == 1 and "diagnostics/mass" in out


def test_times_of_b_not_in_a_is_different(tmp_path):
    a = make(tmp_path / "a.nc", days=(0.0, 1.0, 2.0))
    b = make(tmp_path / "b.nc", days=(2.0, 3.0))
    rc, out, _ = compare(a, b, *SKIP, "--times-of-b")
    assert rc == 1 and "time levels of B not in A" in out


def test_bad_input(tmp_path):
    a = make(tmp_path / "a.nc")
    rc, out, err = compare(a, tmp_path / "missing.nc")
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "missing.nc" in err
    text = tmp_path / "text.nc"
    text.write_text("not netCDF\n")
    rc, out, err = compare(text, a)
    assert rc == 2 and out == "" and len(err.strip().splitlines()) == 1


def test_compare_files_api(tmp_path):
    """What validate compare calls: the timers are left out by default."""
    from sphsw_validate.compare import bitwise
    a, b = make(tmp_path / "a.nc"), make(tmp_path / "b.nc")
    assert bitwise.compare_files(a, b).equal
    c = bitwise.compare_files(a, b, skip=())
    assert not c.equal and c.differences() and "diagnostics/wall_seconds" in c.differences()[0]
    d = make(tmp_path / "d.nc", tweak=flip_bit("particles", "x", (0, 0)))
    c = bitwise.compare_files(a, d)
    assert not c.equal and [x.split(":")[0] for x in c.differences()] == ["particles/x"]
