"""Scoring any model's output (issue 14, item 2): files without cell_area or
bounds, on Gaussian or other regular grids, with other variable names and
time units, remapped conservatively to the reference's 1-degree grid
(validate/sphsw_validate/files/remap.py)."""

from __future__ import annotations

import json
from pathlib import Path
import shutil
import subprocess

import netCDF4
import numpy as np
import pytest

from sphsw_validate.files import fields, grid, remap
from sphsw_validate.__main__ import main
from tests import synthetic as syn

DAYS = [0.0, 1.0, 2.0]


def smooth(th, la):
    """A smooth, asymmetric state (no symmetry hides a flipped or shifted axis)."""
    h = 1000 + 200 * np.cos(th) ** 2 + 50 * np.sin(th) + 30 * np.cos(th) * np.sin(la)
    u = 20 * np.cos(th) + 5 * np.sin(th) * np.cos(la)
    v = 5 * np.cos(th) * np.cos(la)
    return h, u, v


def one_degree_fields(n, scale=1.0):
    th, la = syn.lat_lon_mesh()
    h, u, v = smooth(th, la)
    return {"h": np.stack([h * scale ** k for k in range(n)]),
            "u": np.stack([u] * n), "v": np.stack([v] * n)}


@pytest.fixture
def ref(tmp_path):
    return syn.write(tmp_path / "ref.nc", DAYS, one_degree_fields(len(DAYS)),
                     attrs={"method": "analytic"})


@pytest.fixture
def run(tmp_path):
    return syn.write(tmp_path / "run.nc", DAYS, one_degree_fields(len(DAYS), 1.001),
                     attrs=syn.run_attrs(run_days=DAYS[-1]),
                     diag=syn.diagnostics(days=DAYS[-1], h_min=900, h_max=1400))


def cli(capsys, *args):
    code = main(["score", *map(str, args)])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out else None), err


def strip(src, dst, drop):
    """A copy of src without the variables in drop (nor their attributes' references)."""
    with netCDF4.Dataset(src) as a, netCDF4.Dataset(dst, "w") as b:
        b.setncatts({k: a.getncattr(k) for k in a.ncattrs()})
        for d, dim in a.dimensions.items():
            b.createDimension(d, len(dim))
        for name, var in a.variables.items():
            if name in drop:
                continue
            w = b.createVariable(name, var.dtype, var.dimensions)
            w.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k != "bounds"})
            w[...] = var[...]
        for gname, g in a.groups.items():
            h = b.createGroup(gname)
            h.setncatts({k: g.getncattr(k) for k in g.ncattrs()})
            for d, dim in g.dimensions.items():
                h.createDimension(d, len(dim))
            for name, var in g.variables.items():
                h.createVariable(name, var.dtype, var.dimensions)[...] = var[...]
    return dst


NORMS = ("l1_h", "l2_h", "linf_h", "l1_wind", "l2_wind", "linf_wind")


def test_no_cell_area_nor_bounds_scores_the_same(tmp_path, capsys, run, ref):
    """The areas recomputed from the centres are the exact ones: the same score to 1e-10
    (they are in fact the same numbers; 1e-10 is the brief's bound)."""
    bare = strip(run, tmp_path / "bare.nc", {"cell_area", "lat_bnds", "lon_bnds", "days"})
    code_a, a, _ = cli(capsys, run, "--reference", ref)
    code_b, b, _ = cli(capsys, bare, "--reference", ref)
    assert code_a == code_b == 0
    assert a["l2_h"] > 1e-4   # a real error, not a vacuous zero
    for k in NORMS:
        assert abs(a[k] - b[k]) <= 1e-10 * abs(a[k]), k
    assert all("remapped" not in n for n in b["notes"])


def block_means(f, k=2):
    """Exact area-weighted means of k x k blocks of 1-degree cells (independent of remap.py)."""
    _, _, lat_b, lon_b = syn.coords()
    w = grid.exact_cell_areas(lat_b, lon_b, 1.0)
    nlat, nlon = f.shape[-2] // k, f.shape[-1] // k
    fw = (f * w).reshape(f.shape[:-2] + (nlat, k, nlon, k)).sum(axis=(-3, -1))
    return fw / w.reshape(nlat, k, nlon, k).sum(axis=(1, 3))


@pytest.mark.skipif(not shutil.which("cdo"), reason="needs cdo (tests/install_dependencies.sh)")
def test_cdo_remapcon_to_two_degrees_scores_within_the_remaps_error(tmp_path, capsys, ref):
    """A copy of the reference remapped with cdo remapcon to 2 degrees, scored against the
    1-degree reference. Its error is only the remap's: each 1-degree cell gets the mean over
    the 2-degree cell it lies in (the target cells nest exactly in the source's, and our
    remap back to 1 degree gives each fine cell its coarse cell's value), so l2 equals the
    l2 of (2x2 block mean - field), computed here independently of both programs. cdo and
    the exact integral agree to ~1e-15 relative in each cell value (double precision sums of
    four terms); 1e-10 absolute on an l2 of ~1e-3 allows for that with room and is far below
    any wrong weight (a half-cell shift changes l2 by ~1e-3)."""
    src = tmp_path / "cf.nc"
    lat, lon, lat_b, lon_b = syn.coords()
    f = one_degree_fields(len(DAYS))
    with netCDF4.Dataset(src, "w") as ds:
        for n, s in (("time", None), ("lat", 180), ("lon", 360), ("bnds", 2)):
            ds.createDimension(n, s)
        ds.createVariable("time", "f8", ("time",))[:] = DAYS
        ds["time"].units = "days since 2000-01-01"
        for name, c, b, units in (("lat", lat, lat_b, "degrees_north"),
                                  ("lon", lon, lon_b, "degrees_east")):
            ds.createVariable(name, "f8", (name,))[:] = c
            ds[name].units, ds[name].bounds = units, f"{name}_bnds"
            ds.createVariable(f"{name}_bnds", "f8", (name, "bnds"))[:] = np.c_[b[:-1], b[1:]]
        for k in ("h", "u", "v"):
            ds.createVariable(k, "f8", ("time", "lat", "lon"))[:] = f[k]
        ds.setncatts({"case": "W2", "alpha": 0.0})
    out = tmp_path / "two.nc"
    p = subprocess.run(["cdo", "-s", "remapcon,r180x90", str(src), str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    code, s, err = cli(capsys, out, "--reference", ref)
    assert code == 0, err
    assert any("remapped" in n and "90x180" in n for n in s["notes"]), s["notes"]
    th, _ = syn.lat_lon_mesh()
    for t, row in zip(DAYS, s["per_time"]):
        i = DAYS.index(t)
        back = np.repeat(np.repeat(block_means(f["h"][i]), 2, axis=0), 2, axis=1)
        w = grid.exact_cell_areas(*syn.coords()[2:], 1.0)
        want = np.sqrt(np.sum((back - f["h"][i]) ** 2 * w) / np.sum(f["h"][i] ** 2 * w))
        assert abs(row["l2_h"] - want) <= 1e-10, (row["l2_h"], want)
        assert 1e-4 < want < 1e-2   # the 2-degree remap's error is there and first order


def write_external(path, nlat):
    """Another model's output: Gaussian grid stored north to south from longitude -180,
    variables named otherwise, no cell_area, no bounds, time in days since a date, a
    singleton level dimension."""
    lat = grid.gaussian_latitudes(nlat)[::-1]
    lon = -180.0 + 360.0 / (2 * nlat) * np.arange(2 * nlat)
    th, la = np.meshgrid(np.radians(lat), np.radians(lon), indexing="ij")
    h, u, v = smooth(th, la)
    with netCDF4.Dataset(path, "w") as ds:
        for n, s in (("t", len(DAYS)), ("lev", 1), ("latitude", nlat), ("longitude", 2 * nlat)):
            ds.createDimension(n, s)
        ds.createVariable("time", "f8", ("t",))[:] = DAYS
        ds["time"].units = "days since 1990-01-01 00:00:00"
        ds.createVariable("latitude", "f4", ("latitude",))[:] = lat
        ds["latitude"].units = "degrees_north"
        ds.createVariable("longitude", "f8", ("longitude",))[:] = lon
        ds["longitude"].units = "degrees_east"
        for name, val in (("height", h), ("ucomp", u), ("vcomp", v)):
            ds.createVariable(name, "f8", ("t", "lev", "latitude", "longitude"))[:] = (
                np.broadcast_to(val, (len(DAYS), 1) + val.shape))
    return path, th, la


def test_external_model_on_a_gaussian_grid(tmp_path, capsys, ref):
    """The same smooth state on a T42-like Gaussian grid (64 x 128), scored against the
    1-degree reference. The remapped value of a target cell is a convex combination of the
    source values of the cells it overlaps, so its error is at most the largest difference
    between the field at the target centre and at those source centres: |grad h| times
    their distance, < |grad h|max (dx_src + dx_dst / 2) / |h|min. For this h, |dh/dth| <=
    250 m/rad, (1/cos th)|dh/dla| <= 30 m/rad, dx_src = 2.8 deg, dx_dst = 1 deg (in each
    direction): linf(h) < (250 + 30) * radians(2.8 + 0.5) / 1000 = 1.6e-2. The error is
    also far from zero (first order), and the grid mistakes this would hide (a flipped
    latitude, a 180-degree shift) give linf(h) = 0.08 and 0.049 (measured)."""
    path, _, _ = write_external(tmp_path / "model.nc", 64)
    code, s, err = cli(capsys, path, "--reference", ref, "--var", "h=height,u=ucomp,v=vcomp",
                       "--start-date", "1990-01-01")
    assert code == 0, err
    assert s["per_time"][-1]["time_days"] == 2.0 and len(s["per_time"]) == 3
    assert any("Gaussian 64x128 grid remapped" in n for n in s["notes"]), s["notes"]
    assert any("no 'case' attribute: case and variant not checked" in n for n in s["notes"])
    assert 1e-4 < s["linf_h"] < 1.6e-2, s["linf_h"]
    assert 1e-5 < s["l2_h"] < s["linf_h"]
    # the grid's areas: Gaussian cells have exactly the quadrature weights as areas
    f = fields.read(path, {"h": "height", "u": "ucomp", "v": "vcomp"}, start_date="1990-01-01")
    _, w = np.polynomial.legendre.leggauss(64)
    assert np.allclose(f.area.sum(axis=1) / (2 * np.pi * syn.RADIUS ** 2), w, rtol=1e-12,
                       atol=0)
    # a wrong name is bad input naming the option
    code, s, err = cli(capsys, path, "--reference", ref, "--var", "h=hgt", "--start-date", "1990-01-01")
    assert code == 2 and s is None and "no variable 'hgt' (--var h=hgt)" in err
    code, s, err = cli(capsys, path, "--reference", ref, "--var", "q=height")
    assert code == 2 and "is not KEY=NAME" in err


def test_file_without_time_takes_time_days(tmp_path, capsys, ref):
    """A file of one state and no time coordinate (as STSWM's dumps) is at --time-days."""
    lat, lon, _, _ = syn.coords()
    th, la = syn.lat_lon_mesh()
    h, u, v = smooth(th, la)
    p = tmp_path / "one.nc"
    with netCDF4.Dataset(p, "w") as ds:
        ds.createDimension("lat", 180)
        ds.createDimension("lon", 360)
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        for name, val in (("h_depth", h), ("u", u), ("v", v)):
            ds.createVariable(name, "f8", ("lat", "lon"))[:] = val
    code, s, err = cli(capsys, p, "--reference", ref, "--var", "h=h_depth", "--time-days", "1")
    assert code == 0, err
    assert s["time_days"] == 1.0 and s["l2_h"] == 0.0 and s["l2_wind"] == 0.0
    code, s, err = cli(capsys, p, "--reference", ref, "--var", "h=h_depth")
    assert code == 2 and "no time coordinate; give --time-days" in err


def test_remap_conserves_keeps_constants_and_nests():
    """The remap's properties (remap.py): a constant stays, the global integral is
    conserved to rounding, 1 -> 2 degrees is the exact 2x2 block mean, identical grids
    give the identity, and a grid starting at -180 is the same as one from 0."""
    _, _, lat1, lon1 = syn.coords(1.0)
    _, _, lat2, lon2 = syn.coords(2.0)
    th, la = syn.lat_lon_mesh()
    h, _, _ = smooth(th, la)
    r = remap.Remap(lat1, lon1, lat2, lon2)
    assert np.allclose(r(np.full(h.shape, 7.0)), 7.0, rtol=1e-14, atol=0)
    a1 = grid.exact_cell_areas(lat1, lon1, 1.0)
    a2 = grid.exact_cell_areas(lat2, lon2, 1.0)
    assert abs(np.sum(r(h) * a2) - np.sum(h * a1)) <= 1e-13 * np.sum(h * a1)
    assert np.allclose(r(h), block_means(h), rtol=1e-13, atol=0)
    assert np.allclose(remap.Remap(lat1, lon1, lat1, lon1)(h), h, rtol=1e-14, atol=0)
    shifted = remap.Remap(lat1, lon1 - 180.0, lat1, lon1)(np.roll(h, 180, axis=1))
    assert np.allclose(shifted, h, rtol=1e-14, atol=0)
    g = grid.gaussian_bounds(64)
    assert g[0] == -90.0 and g[-1] == 90.0 and np.all(np.diff(g) > 0)
    lat_g = grid.gaussian_latitudes(64)
    assert np.all((g[:-1] < lat_g) & (lat_g < g[1:]))


STSWM_W5 = Path(__file__).resolve().parents[2] / "tests" / "spectral" / "stswm" / "stswm_case5_T213_day5_1deg.nc"
W5_T213 = Path(__file__).resolve().parents[2] / "reference" / "data" / "W5_T213.nc"


@pytest.mark.skipif(not (STSWM_W5.is_file() and W5_T213.is_file()), reason="needs the STSWM and W5 files")
def test_stswm_surface_or_depth_plus_hs_give_one_figure(capsys):
    """NCAR STSWM's W5 T213 (h_surface = h_depth + hs) against the stored T213: the
    free surface named as such and the depth with its hs are the same figure (to the
    rounding of the sum, 1e-12); the surface named as a depth adds nothing (issue 33:
    it used to add the mountain a second time), and says the file's hs was not read."""
    base = ("--reference", W5_T213, "--time-days", 5)
    code, a, err = cli(capsys, STSWM_W5, *base, "--var", "surface=h_surface")
    assert code == 0, err
    code, b, err = cli(capsys, STSWM_W5, *base, "--var", "h=h_depth,hs=hs")
    assert code == 0, err
    assert a["height_measure"] == b["height_measure"] == "h+hs"
    assert 1e-5 < a["l2_h"] < 1e-3 and abs(a["l2_h"] - b["l2_h"]) <= 1e-12 * a["l2_h"]
    code, c, err = cli(capsys, STSWM_W5, *base, "--var", "h=h_surface")
    assert code == 0 and c["height_measure"] == "h"
    assert any("topography variable is not read" in n for n in c["notes"])
