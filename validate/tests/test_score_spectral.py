"""A spectral reference synthesised exactly at any model's points from the
coefficients it stores (sphsw-spectral run --coefficients; issue 33 item 1),
the fallback remap's measured error when it stores none, and heights given
as a free surface or a depth (item 2). Needs sphsw and sphsw-spectral built
(small T42 runs of a few seconds)."""

from __future__ import annotations

import json
import subprocess

import netCDF4
import numpy as np
import pytest

from sphsw_validate import locations
from sphsw_validate.__main__ import main
from sphsw_validate.files import fields, grid, solver, spectral

SPECTRAL = locations.program("sphsw-spectral")
pytestmark = pytest.mark.skipif(not (SPECTRAL.is_file() and locations.program("sphsw").is_file()),
                                reason="needs sphsw and sphsw-spectral built (bash tests/build.sh)")

# The synthesis in numpy (validate/sphsw_validate/files/spectral.py) and libsharp's (the
# file's own 1-degree fields: spin-1 synthesis of the wind) are two routes to
# the same numbers; they agree to ~5e-15 of each field's largest value. The
# brief's bound, 1e-12, is far above that and far below any mistake of
# convention (a sign, a phase, a longitude origin: O(1)).
SYNTHESIS_TOL = 1e-12


def cli(capsys, *args):
    code = main(["score", *map(str, args)])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out else None), err


@pytest.fixture(scope="module")
def w5(tmp_path_factory):
    path = tmp_path_factory.mktemp("w5") / "W5_T42.nc"
    subprocess.run([str(SPECTRAL), "run", "--case", "W5", "-T", "42", "--days", "1", "--coefficients",
                    "-q", "--out", str(path)], check=True, timeout=300)
    return path


def test_synthesis_reproduces_the_files_own_fields(w5):
    f = fields.read(w5)
    c = spectral.of(f)
    lat, lon = f.points
    got = c.at([0], lat.ravel(), lon.ravel())
    for key, stored in (("surface", f.fields["h"][0] + f.hs), ("u", f.fields["u"][0]),
                        ("v", f.fields["v"][0]), ("zeta", f.fields["zeta"][0])):
        err = np.max(np.abs(got[key][0].reshape(stored.shape) - stored)) / np.max(np.abs(stored))
        assert err <= SYNTHESIS_TOL, (key, err)
    # the control: the synthesis with the longitude origin half a cell off is seen
    off = c.at([0], lat.ravel(), lon.ravel() + 0.5)["surface"][0].reshape(f.hs.shape)
    assert np.max(np.abs(off - f.fields["h"][0] - f.hs)) / np.max(f.fields["h"][0] + f.hs) > 1e-4


def gaussian_model(path, w5, with_depth=False, names=None):
    """The reference synthesised on a T42 Gaussian grid, stored north to south from
    longitude -180: the free surface (standard_name geopotential_height), or its depth
    and the case's hs (sphsw reference --points); u, v, zeta."""
    f = fields.read(w5)
    c = spectral.of(f)
    lat = grid.gaussian_latitudes(64)[::-1]
    lon = -180.0 + 360.0 / 128 * np.arange(128)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    got = c.at([0], la.ravel(), lo.ravel())
    hs = solver.topography({"case": "W5"}, la.ravel(), lo.ravel())
    with netCDF4.Dataset(path, "w") as ds:
        for n, size in (("time", 1), ("lat", 64), ("lon", 128)):
            ds.createDimension(n, size)
        ds.createVariable("time", "f8", ("time",))[:] = [1.0]
        ds["time"].units = "days since 2000-01-01"
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds["lat"].units = "degrees_north"
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        ds["lon"].units = "degrees_east"
        out = {"u": got["u"], "v": got["v"], "zeta": got["zeta"]}
        if with_depth:
            out["depth"] = got["surface"] - hs[None, :]
            ds.createVariable("topo", "f8", ("lat", "lon"))[:] = hs.reshape(la.shape)
            ds["topo"].standard_name = "surface_altitude"
        else:
            out["surf"] = got["surface"]
        for k, v in out.items():
            var = ds.createVariable(k, "f8", ("time", "lat", "lon"))
            var[:] = v.reshape((1,) + la.shape)
        if not with_depth:
            ds["surf"].standard_name = "geopotential_height"
            ds["surf"].units = "m"
    return path


def test_gaussian_grid_synthesised_scores_zero(tmp_path, capsys, w5):
    path = gaussian_model(tmp_path / "g.nc", w5)
    code, s, err = cli(capsys, path, "--reference", w5, "--var", "surface=surf")
    assert code == 0, err
    assert s["reference_evaluation"].startswith("spectral synthesis")
    assert s["height_measure"] == "h+hs"
    for k in ("l2_h", "linf_h", "l2_wind", "l2_zeta"):
        assert s[k] <= SYNTHESIS_TOL, (k, s[k])
    assert s["interpolation_error_l2_h"] == 0.0
    # found by its standard name without --var
    code, s2, err = cli(capsys, path, "--reference", w5)
    assert code == 0 and s2["l2_h"] == s["l2_h"]


def test_surface_and_depth_plus_hs_give_the_same_figure(tmp_path, capsys, w5):
    surf = gaussian_model(tmp_path / "s.nc", w5)
    depth = gaussian_model(tmp_path / "d.nc", w5, with_depth=True)
    with netCDF4.Dataset(surf, "a") as ds:    # a real error, so the figures are not zero
        ds["surf"][:] = ds["surf"][:] + 1.0
    with netCDF4.Dataset(depth, "a") as ds:
        ds["depth"][:] = ds["depth"][:] + 1.0
    code, a, err = cli(capsys, surf, "--reference", w5, "--var", "surface=surf")
    assert code == 0, err
    code, b, err = cli(capsys, depth, "--reference", w5, "--var", "h=depth,hs=topo,u=u,v=v")
    assert code == 0, err
    assert a["height_measure"] == b["height_measure"] == "h+hs"
    assert a["l2_h"] > 1e-5 and abs(a["l2_h"] - b["l2_h"]) <= 1e-12 * a["l2_h"]
    # the depth alone: scored against the reference's depth (the case's hs at the
    # points from sphsw), nothing added; its figure is the depth's, not the surface's
    code, c, err = cli(capsys, depth, "--reference", w5, "--var", "h=depth")
    assert code == 0, err
    assert c["height_measure"] == "h" and c["l2_h"] > a["l2_h"]
    assert any("not read" in n for n in c["notes"]) and any("depth and no topography" in n
                                                           for n in c["notes"])
    # a surface by its standard name named as a depth is refused
    code, d, err = cli(capsys, surf, "--reference", w5, "--var", "h=surf")
    assert code == 2 and "give --var surface=surf" in err


def test_fallback_remap_measures_its_own_error(tmp_path, capsys, w5):
    """The reference without its coefficients: a 2-degree model of the exact
    (synthesised) values is remapped, and the remap's measured error (the reference
    interpolated to the model's points and remapped back) is the model's whole
    error, to the bicubic interpolation's O(dx^4) (measured agreement ~1e-4
    relative; 2 % allows for the cone's kink in h, and is far below the figure
    itself, which a wrong measure, None or 0, would miss)."""
    bare = tmp_path / "bare.nc"
    with netCDF4.Dataset(w5) as a, netCDF4.Dataset(bare, "w") as b:
        b.setncatts({k: a.getncattr(k) for k in a.ncattrs()})
        for d, dim in a.dimensions.items():
            b.createDimension(d, len(dim))
        for n, v in a.variables.items():
            w = b.createVariable(n, v.dtype, v.dimensions)
            w.setncatts({k: v.getncattr(k) for k in v.ncattrs()})
            w[...] = v[...]
    c = spectral.of(fields.read(w5))
    lat = grid.regular_centres(90, -90, 90)
    lon = grid.regular_centres(180, 0, 360)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    got = c.at([0], la.ravel(), lo.ravel())
    path = tmp_path / "two.nc"
    with netCDF4.Dataset(path, "w") as ds:
        for n, size in (("time", 1), ("lat", 90), ("lon", 180)):
            ds.createDimension(n, size)
        ds.createVariable("time", "f8", ("time",))[:] = [86400.0]
        ds["time"].units = "seconds"
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        for k, v in (("surface", got["surface"]), ("u", got["u"]), ("v", got["v"])):
            ds.createVariable(k, "f8", ("time", "lat", "lon"))[:] = v.reshape((1,) + la.shape)
    code, s, err = cli(capsys, path, "--reference", bare, "--var", "surface=surface")
    assert code == 0, err
    assert s["reference_evaluation"].startswith("run remapped")
    for q in ("h", "wind"):
        got_e, measured = s[f"l2_{q}"], s[f"interpolation_error_l2_{q}"]
        print(f"fallback 2 degrees: l2_{q} {got_e:.4g}, measured interpolation error {measured:.4g}")
        assert got_e > 1e-4 and abs(got_e - measured) <= 0.02 * got_e, (q, got_e, measured)


def _has_coefficients(path) -> bool:
    with netCDF4.Dataset(path) as d:
        return "coefficients" in d.groups


STORED = sorted(p.name for p in (locations.ROOT / "reference" / "data").glob("*.nc")
                if _has_coefficients(p))


@pytest.mark.parametrize("name", STORED)
def test_every_stored_reference_synthesises_its_own_fields(name):
    """Each stored reference that carries coefficients (W5, W6, GAL: issue 33
    item 1) gives back its own 1-degree fields at every stored day, to the
    bound above: the coefficients are those of the fields beside them."""
    f = fields.read(locations.ROOT / "reference" / "data" / name)
    c = spectral.of(f)
    lat, lon = f.points
    steps = list(range(len(f.days)))
    got = c.at(steps, lat.ravel(), lon.ravel())
    hs = f.hs if f.hs is not None else 0.0
    for k in steps:
        for key, stored in (("surface", f.fields["h"][k] + hs), ("u", f.fields["u"][k]),
                            ("v", f.fields["v"][k]), ("zeta", f.fields["zeta"][k])):
            err = np.max(np.abs(got[key][k].reshape(stored.shape) - stored)) / np.max(np.abs(stored))
            assert err <= SYNTHESIS_TOL, (name, f.days[k], key, err)


def test_the_stored_references_carry_coefficients():
    # W5, W6 and GAL perturbed: every spectral reference a case judges by
    assert {"W5_T213.nc", "W6_T213.nc", "GAL_perturbed1_T256.nc"} <= set(STORED), STORED
