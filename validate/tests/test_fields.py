import numpy as np
import pytest

from sphsw_validate.files import fields
from sphsw_validate.errors import ValidationError
from tests import synthetic as syn


def test_reads_a_field_file(tmp_path):
    hs = np.zeros((180, 360))
    p = syn.write(tmp_path / "f.nc", [0, 1, 2], syn.constant_fields(3), hs=hs,
                  diag=syn.diagnostics())
    f = fields.read(p)
    assert f.fields["h"].shape == (3, 180, 360)
    assert list(f.days) == [0, 1, 2]
    assert f.hs.shape == (180, 360)
    assert f.case == "W2" and f.attrs["alpha"] == 0.0
    assert f.diagnostics is not None and f.diagnostics.attrs["steps"] == 10
    assert "particles" in f.groups
    assert f.nonfinite == []


def test_missing_file_fails_loudly(tmp_path):
    with pytest.raises(ValidationError, match="no such file"):
        fields.read(tmp_path / "absent.nc")


def test_not_netcdf_fails_loudly(tmp_path):
    p = tmp_path / "junk.nc"
    p.write_text("not netcdf\n")
    with pytest.raises(ValidationError, match="not a readable netCDF"):
        fields.read(p)


def test_missing_variable_fails_loudly(tmp_path):
    fl = syn.constant_fields(1)
    del fl["u"]
    f = fields.read(syn.write(tmp_path / "f.nc", [0], fl))
    with pytest.raises(ValidationError, match="no variable 'u'"):
        f.require("u")


def test_no_cell_area_or_bounds_gives_the_exact_areas_and_no_lat_fails(tmp_path):
    """Issue 14: another model's file has no cell_area: the areas are the exact
    ones of the regular grid's cells (grid.py), bitwise those of a contract file."""
    import netCDF4
    p = tmp_path / "f.nc"
    with netCDF4.Dataset(p, "w") as ds:
        ds.createDimension("time", 1)
        ds.createDimension("lat", 180)
        ds.createDimension("lon", 360)
        ds.createVariable("time", "f8", ("time",))[:] = 0
        ds.createVariable("lat", "f8", ("lat",))[:] = np.arange(180) - 89.5
        ds.createVariable("lon", "f8", ("lon",))[:] = np.arange(360) + 0.5
        ds.createVariable("h", "f8", ("time", "lat", "lon"))[:] = 1.0
    f = fields.read(p)
    g = fields.read(syn.write(tmp_path / "g.nc", [0], syn.constant_fields(1)))
    assert np.array_equal(f.area, g.area) and f.grid == "regular 180x360"
    with netCDF4.Dataset(p, "w") as ds:
        ds.createDimension("lat", 180)
        ds.createVariable("time", "f8", ())
    with pytest.raises(ValidationError, match="no variable 'lat'"):
        fields.read(p)


def test_wrong_cell_area_fails(tmp_path):
    _, _, lat_b, lon_b = syn.coords()
    wrong = syn.writer_cell_area(lat_b, lon_b, radius=6.371e6)  # another Earth radius
    with pytest.raises(ValidationError, match="cell_area differs"):
        fields.read(syn.write(tmp_path / "f.nc", [0], syn.constant_fields(1), cell_area=wrong))


def test_north_to_south_and_shifted_longitudes_read_as_the_contract(tmp_path):
    """A file stored north to south from -180 (as many models write) reads as the
    same fields south to north from 0; a latitude axis out of order fails."""
    import netCDF4
    lat, lon, _, _ = syn.coords()
    th, la = syn.lat_lon_mesh()
    h = (1000 + 50 * np.sin(th) + 10 * np.cos(la) * np.cos(th))[None]
    ref = fields.read(syn.write(tmp_path / "a.nc", [0], {"h": h}))
    p = tmp_path / "b.nc"
    roll = np.r_[180:360, 0:180]
    with netCDF4.Dataset(p, "w") as ds:
        ds.createDimension("time", 1)
        ds.createDimension("latitude", 180)
        ds.createDimension("longitude", 360)
        ds.createVariable("time", "f8", ("time",))[:] = 0
        ds.createVariable("latitude", "f8", ("latitude",))[:] = lat[::-1]
        ds.createVariable("longitude", "f8", ("longitude",))[:] = np.where(lon[roll] >= 180,
                                                                           lon[roll] - 360,
                                                                           lon[roll])
        ds.createVariable("h", "f8", ("time", "latitude", "longitude"))[:] = h[:, ::-1][..., roll]
    f = fields.read(p)
    assert np.array_equal(f.lat, ref.lat) and np.array_equal(f.lon, ref.lon)
    assert np.array_equal(f.fields["h"], ref.fields["h"])
    assert np.allclose(f.area, ref.area, rtol=1e-13, atol=0)
    bad = lat.copy()
    bad[[3, 4]] = bad[[4, 3]]
    with pytest.raises(ValidationError, match="lat must be strictly monotonic"):
        fields.read(syn.write(tmp_path / "c.nc", [0], syn.constant_fields(1), lat=bad))


def test_grid_mismatch_fails(tmp_path):
    a = fields.read(syn.write(tmp_path / "a.nc", [0], syn.constant_fields(1)))
    b = fields.read(syn.write(tmp_path / "b.nc", [0], syn.constant_fields(1, degrees=2.0),
                              degrees=2.0))
    with pytest.raises(ValidationError, match="grid mismatch"):
        fields.same_grid(a, b)


def test_nan_is_recorded_in_fields_and_groups(tmp_path):
    fl = syn.constant_fields(2)
    fl["h"][1, 3, 4] = np.nan
    d = syn.diagnostics()
    d["energy"][5] = np.inf
    f = fields.read(syn.write(tmp_path / "f.nc", [0, 1], fl, diag=d))
    assert any(n.startswith("h: 1 non-finite value, first at day 1") for n in f.nonfinite)
    assert any(n.startswith("diagnostics/energy") for n in f.nonfinite)


def test_days_inconsistent_with_time_fails(tmp_path):
    import netCDF4
    p = syn.write(tmp_path / "f.nc", [0, 1], syn.constant_fields(2))
    with netCDF4.Dataset(p, "a") as ds:
        ds["days"][:] = [0, 2]
    with pytest.raises(ValidationError, match="days is not time"):
        fields.read(p)


@pytest.mark.parametrize("units, factor, start", [("days since 2000-01-01", 86400.0, None),
                                                  ("hours since 1979-01-01 00:00:00", 3600.0,
                                                   "1979-01-01"),
                                                  ("minutes", 60.0, None), ("s", 1.0, None)])
def test_time_in_other_cf_units(tmp_path, units, factor, start):
    """CF units '<unit> since <date>' are dates, counted from the case's start (the
    contract's 2000-01-01, or --start-date); units without a date are since the start."""
    import netCDF4
    p = syn.write(tmp_path / "f.nc", [0, 1], syn.constant_fields(2), write_days=False)
    with netCDF4.Dataset(p, "a") as ds:
        ds["time"].units = units
        ds["time"][:] = [0.0, 86400.0 / factor]
    assert np.allclose(fields.read(p, start_date=start).days, [0.0, 1.0], rtol=1e-15, atol=0)


def test_time_in_unknown_units_fails(tmp_path):
    import netCDF4
    p = syn.write(tmp_path / "f.nc", [0, 1], syn.constant_fields(2))
    with netCDF4.Dataset(p, "a") as ds:
        ds["time"].units = "fortnights since 2000-01-01"
    with pytest.raises(ValidationError, match="time units"):
        fields.read(p)


def test_large_group_variables_are_scanned_not_kept(tmp_path, monkeypatch):
    import netCDF4
    p = syn.write(tmp_path / "f.nc", [0, 1], syn.constant_fields(2), diag=syn.diagnostics())
    with netCDF4.Dataset(p, "a") as ds:
        ds["particles"]["h"][1, 5] = np.nan
    monkeypatch.setattr(fields, "KEEP_MAX_VALUES", 5)   # particles (2 x 12) count as large
    f = fields.read(p)
    assert "h" not in f.groups["particles"].variables
    assert "mass" in f.diagnostics.variables          # diagnostics are always kept
    assert any(n.startswith("particles/h: 1 non-finite value, first at index 1")
               for n in f.nonfinite)
