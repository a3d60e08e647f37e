"""validate wave-phase: the crest, speed and amplitude of a wavenumber-4 wave,
on synthetic files whose wave moves at a known speed."""
import json
import math

import netCDF4
import numpy as np
import pytest

from sphsw_validate.metrics import wave_phase
from sphsw_validate.__main__ import main

DAYS = [1.0, 3.0, 7.0, 10.0, 14.0]


def write_wave(path, speed_deg_per_day, amplitude=600.0, growth=0.0, shift_deg=0.0):
    """h = 8000 + A(t) cos^4(lat) cos(4 (lon - c t - shift)) on the 1-degree grid,
    A(t) = amplitude (1 + growth t)."""
    lat = -89.5 + np.arange(180.0)
    lon = 0.5 + np.arange(360.0)
    th, la = np.meshgrid(np.radians(lat), np.radians(lon), indexing="ij")
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", len(DAYS))
        ds.createDimension("lat", 180)
        ds.createDimension("lon", 360)
        ds.createVariable("time", "f8", ("time",))[:] = DAYS
        ds["time"].units = "days since 2000-01-01 00:00:00"
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds["lat"].units = "degrees_north"
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        ds["lon"].units = "degrees_east"
        h = ds.createVariable("h", "f8", ("time", "lat", "lon"))
        for k, d in enumerate(DAYS):
            crest = math.radians(speed_deg_per_day * d + shift_deg)
            h[k] = 8000 + amplitude * (1 + growth * d) * np.cos(th) ** 4 * np.cos(4 * (la - crest))
    return str(path)


def test_speed_and_crest_of_a_wave_moving_at_a_known_speed(tmp_path):
    # 11.3 deg/day: the T213 model's W6 speed. The crest moves 45 degrees in 4 days,
    # more than half the 90-degree period between outputs 3 and 7: the branch must come
    # from the analytic motion, not from unwrapping neighbouring outputs.
    f = write_wave(tmp_path / "w.nc", 11.3)
    m = wave_phase.measure(f)
    # The projection of an exact cos(4 lambda) on the 1-degree grid is exact to
    # round-off (the grid's longitudes are a full period set).
    assert m["speed_deg_per_day"] == pytest.approx(11.3, abs=1e-9)
    for row, d in zip(m["times"], DAYS):
        assert row["crest_deg"] == pytest.approx(11.3 * d, abs=1e-9)


def test_phase_error_and_amplitude_ratio_against_a_reference(tmp_path, capsys):
    ref = write_wave(tmp_path / "ref.nc", 11.3)
    # 2 degrees behind and damped by 1 % a day: the measures a destroyed wave shows.
    run = write_wave(tmp_path / "run.nc", 11.3, growth=-0.01, shift_deg=-2.0)
    assert main(["wave-phase", run, "--reference", ref]) == 0
    m = json.loads(capsys.readouterr().out)
    for row, d in zip(m["times"], DAYS):
        assert row["phase_error_deg"] == pytest.approx(-2.0, abs=1e-9)
        assert row["amplitude_ratio"] == pytest.approx(1 - 0.01 * d, rel=1e-9)
    assert m["reference_speed_deg_per_day"] == pytest.approx(11.3, abs=1e-9)


def test_the_analytic_speed_is_williamsons():
    # nu = (R (3 + R) omega - 2 Omega) / ((1 + R)(2 + R)), R = 4, omega = 7.848e-6 1/s.
    assert math.degrees(wave_phase.ANALYTIC_SPEED) * 86400 == pytest.approx(12.195, abs=1e-3)


def test_refuses_another_case(tmp_path, capsys):
    f = write_wave(tmp_path / "w2.nc", 11.3)
    with netCDF4.Dataset(f, "a") as ds:
        ds.case = "W2"
    assert main(["wave-phase", f]) == 2
    assert "W6" in capsys.readouterr().err
