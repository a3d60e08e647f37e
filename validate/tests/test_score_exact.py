"""Scoring any model's output exactly, on its own grid, with its units and
calendar (issue 33, items 1, 2, 4): exact solutions written as another
model would write them (netCDF4, xarray), on 2- and 4-degree grids, a T42
Gaussian grid, a grid with pole points and an unstructured cell list, scored
with `validate score --case` (the exact solution at the file's points, no
reference file) and through the stored analytic reference. Each test has a
control that fails when the feature it checks is broken.

Needs the solver (sphsw reference --points): skipped without a build."""

from __future__ import annotations

import json

import netCDF4
import numpy as np
import pytest

from sphsw_validate import locations
from sphsw_validate.__main__ import main
from sphsw_validate.constants import RADIUS
from sphsw_validate.files import fields, grid, solver

pytestmark = pytest.mark.skipif(not locations.program("sphsw").is_file(),
                                reason="needs the solver built (bash tests/build.sh)")

# Exact values written and read back: the score of an exact solution is
# round-off, ~1e-16; the target is 1e-10 where the reference is
# analytic, far below any real mistake (a flipped latitude, a day's shift, a
# unit: > 1e-3, the controls below).
EXACT_TOL = 1e-10

W2 = {"case": "W2", "alpha": 0.05}
W1 = {"case": "W1", "alpha": 0.0}


def cli(capsys, *args):
    code = main(["score", *map(str, args)])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out else None), err


def regular(d):
    return grid.regular_centres(int(round(180 / d)), -90, 90), grid.regular_centres(int(round(360 / d)), 0, 360)


def geometry(kind):
    """(lat, lon) 1-d axes of a grid, or (lat, lon, area) of a cell list."""
    if kind == "2deg":
        return regular(2.0)
    if kind == "4deg":
        return regular(4.0)
    if kind == "T42":
        return grid.gaussian_latitudes(64), 360.0 / 128 * np.arange(128)
    if kind == "poles":
        return np.linspace(-90.0, 90.0, 91), 2.0 * np.arange(180)
    if kind == "cells":
        lat, lon = regular(3.0)
        la, lo = np.meshgrid(lat, lon, indexing="ij")
        area = grid.exact_cell_areas(grid.regular_bounds(lat.size, -90, 90),
                                     grid.regular_bounds(lon.size, 0, 360), RADIUS)
        order = np.random.default_rng(1).permutation(la.size)   # no grid order left
        return la.ravel()[order], lo.ravel()[order] - 180.0, area.ravel()[order]
    raise ValueError(kind)


def write_model(path, kind, case, days, scale=None, drop=(), flip=True, units=None,
                time_units="days since 2000-01-01", lat_as_written=None):
    """The case's exact solution on a grid (stored north to south, longitudes from
    -180 when flip) or a cell list (CF auxiliary coordinates, cell_measures area),
    as another model writes it. scale: {name: factor} (e.g. km); units: their units."""
    g = geometry(kind)
    if len(g) == 3:
        lat, lon, area = g
        pts_lat, pts_lon = lat, lon
    else:
        lat, lon = g
        if flip:
            lat, lon = lat[::-1], np.where(lon >= 180.0, lon - 360.0, lon)
        pts_lat, pts_lon = np.meshgrid(lat, lon, indexing="ij")
    got = solver.at_points(case, pts_lat, pts_lon, days)
    shape = np.shape(pts_lat)
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", len(days))
        t = ds.createVariable("time", "f8", ("time",))
        t.units = time_units
        t[:] = days
        if len(g) == 3:
            ds.createDimension("ncells", lat.size)
            dims = ("ncells",)
            for name, values, u in (("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")):
                v = ds.createVariable(name, "f8", dims)
                v.units = u
                v[:] = values
            a = ds.createVariable("areaCell", "f8", dims)
            a.units = "m2"
            a[:] = area
        else:
            ds.createDimension("latitude", lat.size)
            ds.createDimension("longitude", lon.size)
            dims = ("latitude", "longitude")
            v = ds.createVariable("latitude", "f8", ("latitude",))
            v.units = "degrees_north"
            v[:] = lat if lat_as_written is None else lat_as_written
            v = ds.createVariable("longitude", "f8", ("longitude",))
            v.units = "degrees_east"
            v[:] = lon
        for name in ("h", "u", "v"):
            if name in drop:
                continue
            var = ds.createVariable(name, "f8", ("time", *dims))
            var.units = (units or {}).get(name, {"h": "m"}.get(name, "m s-1"))
            if len(g) == 3:
                var.cell_measures = "area: areaCell"
            var[:] = got[name].reshape((len(days),) + shape) * (scale or {}).get(name, 1.0)
    return path


@pytest.mark.parametrize("kind", ["2deg", "4deg", "T42", "poles", "cells"])
@pytest.mark.parametrize("case, days", [(W2, [5.0]), (W1, [3.0])])
def test_exact_solution_on_any_grid_scores_zero(tmp_path, capsys, kind, case, days):
    path = write_model(tmp_path / "model.nc", kind, case, days)
    args = ["--case", case["case"], "--alpha", case["alpha"]]
    code, s, err = cli(capsys, path, *args)
    assert code == 0, err
    assert s["reference_evaluation"].startswith("exact solution"), s["reference_evaluation"]
    print(f"{case['case']} {kind}: l2_h {s['l2_h']:.3g} l2_wind {s['l2_wind']:.3g} grid {s['grid']}")
    for k in ("l1_h", "l2_h", "linf_h", "l2_wind", "linf_wind"):
        assert s[k] <= EXACT_TOL, (k, s[k])
    assert s["interpolation_error_l2_h"] == 0.0 and s["reference_error_l2_h"] == 0.0
    assert s["valid"] is True and s["verdict"] == "PASS"


def test_control_a_misread_grid_is_seen(tmp_path, capsys):
    """The same file with its latitudes written south to north over data stored north
    to south: the score must see it (W2 alpha 0.05 is not symmetric about the equator)."""
    lat, _ = geometry("2deg")
    path = write_model(tmp_path / "bad.nc", "2deg", W2, [5.0], lat_as_written=lat)
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0, err
    assert s["l2_wind"] > 1e-2


def test_stored_analytic_reference_is_evaluated_at_the_points(tmp_path, capsys):
    """Without --case, a file naming its case is scored through the stored analytic
    reference (reference/analytic/W2_alpha0.05.nc): the exact solution of its case at
    the file's points, checked against the stored file first, not a remap."""
    path = write_model(tmp_path / "model.nc", "2deg", W2, [5.0])
    with netCDF4.Dataset(path, "a") as ds:
        ds.setncatts({"case": "W2", "alpha": 0.05})
    code, s, err = cli(capsys, path, "--reference-dir", locations.reference_dir())
    assert code == 0, err
    assert s["reference_evaluation"].startswith("exact solution") and s["l2_h"] <= EXACT_TOL


def test_gaussian_weights_are_the_quadrature(tmp_path, capsys):
    """h = h_exact (1 + eps sin(lat)) on the T42 Gaussian grid: the score's l2 is
    eps sqrt(I[h^2 sin^2] / I[h^2]). W2's h is a polynomial of degree 2 in the
    Cartesian coordinates, so the integrands are of degree 6: the 64-point Gauss
    quadrature and an independent 12 x 24 one are both exact, and agree to round-off
    (1e-12). Equal weights per row instead (the control) change l2 by ~10 %."""
    eps = 1e-3
    path = write_model(tmp_path / "model.nc", "T42", W2, [5.0])
    with netCDF4.Dataset(path, "a") as ds:
        lat = ds["latitude"][:]
        ds["h"][:] = ds["h"][:] * (1 + eps * np.sin(np.radians(lat)))[None, :, None]
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0, err
    x, w = np.polynomial.legendre.leggauss(12)
    la, lo = np.meshgrid(np.degrees(np.arcsin(x)), 15.0 * np.arange(24), indexing="ij")
    h = solver.at_points(W2, la, lo, [5.0])["h"][0].reshape(la.shape)
    wt = np.broadcast_to(w[:, None], la.shape)
    want = eps * np.sqrt(np.sum(wt * h ** 2 * np.sin(np.radians(la)) ** 2) / np.sum(wt * h ** 2))
    assert abs(s["l2_h"] - want) <= 1e-12 * want, (s["l2_h"], want)
    equal = eps * np.sqrt(np.sum(h ** 2 * np.sin(np.radians(la)) ** 2) / np.sum(h ** 2))
    assert abs(equal - want) > 0.05 * want   # the control: other weights are seen


def test_pole_rows_are_half_cells(tmp_path):
    path = write_model(tmp_path / "model.nc", "poles", W2, [5.0])
    f = fields.read(path)
    assert f.grid == "regular with pole points 91x180"
    # the cap from the pole to 89 degrees, 2 pi a^2 (1 - cos 1 deg), written without
    # the cancellation of 1 - cos (which alone errs by ~1e-12)
    cap = 2 * np.pi * RADIUS ** 2 * 2 * np.sin(np.radians(0.5)) ** 2
    assert abs(f.area[0].sum() - cap) <= 1e-12 * cap and abs(f.area[-1].sum() - cap) <= 1e-12 * cap
    assert abs(f.area.sum() - 4 * np.pi * RADIUS ** 2) <= 1e-12 * 4 * np.pi * RADIUS ** 2


def test_cell_list_is_weighted_by_its_areas(tmp_path):
    path = write_model(tmp_path / "model.nc", "cells", W2, [5.0])
    f = fields.read(path)
    assert f.cells and f.grid == "cell list 7200" and f.area.shape == (7200,)
    _, _, area = geometry("cells")
    assert np.array_equal(f.area, area)


def test_polygon_areas_of_the_octahedron():
    """The 8 faces of the octahedron, each an eighth of the sphere (to round-off)."""
    lat = np.array([[0, 0, 90.0], [0, 0, -90.0]] * 4)
    lon = np.array([[0, 90, 0], [0, 90, 0], [90, 180, 0], [90, 180, 0],
                    [180, 270, 0], [180, 270, 0], [270, 360, 0], [270, 360, 0]], float)
    a = grid.polygon_areas(lat, lon, 1.0)
    assert np.allclose(a, 4 * np.pi / 8, rtol=1e-14, atol=0)


def test_a_cell_list_without_areas_is_bad_input(tmp_path, capsys):
    path = write_model(tmp_path / "model.nc", "cells", W2, [5.0])
    with netCDF4.Dataset(path, "a") as ds:
        ds.renameVariable("areaCell", "something")
        for n in ("h", "u", "v"):
            ds[n].delncattr("cell_measures")
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 2 and s is None and "needs its cell areas" in err and err.count("\n") == 1


def test_units_are_converted_and_refused(tmp_path, capsys):
    """Depth in km and wind in km/h give the exact score; wind in m s-2 is refused."""
    path = write_model(tmp_path / "km.nc", "2deg", W2, [5.0], scale={"h": 1e-3, "u": 3.6, "v": 3.6},
                       units={"h": "km", "u": "km h-1", "v": "km/h"})
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0, err
    assert s["l2_h"] <= EXACT_TOL and s["l2_wind"] <= EXACT_TOL
    assert any("'km' converted to m" in n for n in s["notes"])
    with netCDF4.Dataset(path, "a") as ds:
        ds["h"].units = "m"          # the control: km read as m
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0 and s["l2_h"] > 0.99
    with netCDF4.Dataset(path, "a") as ds:
        ds["u"].units = "m s-2"
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 2 and s is None and "cannot be converted to m/s" in err and err.count("\n") == 1


def test_xarray_default_time_encoding_reads_the_right_days(tmp_path, capsys):
    """W1 at days 1..5 written by xarray with its default encoding ('days since
    2000-01-02', the first date): read at days 1..5 from the contract's start, not a
    day early; --start-date moves the start (the control: a day early is seen)."""
    xr = pytest.importorskip("xarray")
    days = [1.0, 2.0, 3.0, 4.0, 5.0]
    lat, lon = regular(2.0)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    got = solver.at_points(W1, la, lo, days)
    time = np.datetime64("2000-01-01") + np.array([np.timedelta64(int(d), "D") for d in days])
    ds = xr.Dataset({k: (("time", "lat", "lon"), got[k].reshape((5,) + la.shape)) for k in ("h", "u", "v")},
                    coords={"time": time, "lat": ("lat", lat, {"units": "degrees_north"}),
                            "lon": ("lon", lon, {"units": "degrees_east"})})
    path = tmp_path / "w1.nc"
    ds.to_netcdf(path)
    with netCDF4.Dataset(path) as d:
        assert d["time"].units.startswith("days since 2000-01-02")   # xarray's own choice
    code, s, err = cli(capsys, path, "--case", "W1")
    assert code == 0, err
    assert [r["time_days"] for r in s["per_time"]] == days
    assert max(r["l2_h"] for r in s["per_time"]) <= EXACT_TOL
    code, s, err = cli(capsys, path, "--case", "W1", "--start-date", "2000-01-02")
    assert code == 0 and [r["time_days"] for r in s["per_time"]] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert s["l2_h"] > 1e-2


def test_height_only_is_valid_and_says_what_is_not_computed(tmp_path, capsys):
    path = write_model(tmp_path / "h.nc", "4deg", W2, [5.0], drop=("u", "v"))
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0, err
    assert s["valid"] is True and s["l2_h"] <= EXACT_TOL and s["l2_wind"] is None
    assert {"l1_wind", "l2_wind", "linf_wind"} <= set(s["norms_not_computed"])


def test_verdict_words_are_kept_apart(tmp_path, capsys):
    """valid, within the catalog's threshold (W2: l2_h <= 2e-5 at day 5) and at
    reference accuracy are three keys; a 1e-4 error is valid and over the threshold."""
    path = write_model(tmp_path / "m.nc", "2deg", W2, [5.0], scale={"h": 1.0001})
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert code == 0, err
    assert s["verdict"] == "PASS" and s["valid"] is True
    assert s["within_catalog_threshold"] is False and s["catalog_thresholds"] == {"l2_h": 2e-05}
    assert s["at_reference_accuracy"] is False
    path = write_model(tmp_path / "m1.nc", "2deg", W2, [1.0])
    code, s, err = cli(capsys, path, "--case", "W2", "--alpha", 0.05)
    assert s["within_catalog_threshold"] is None and "day 5" in s["catalog_thresholds_note"]
