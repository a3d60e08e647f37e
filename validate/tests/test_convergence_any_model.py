"""`validate convergence` for any model's ladder (issue 33, item 3): the
options of `validate score` (--case, --reference, --var, time), any
resolution label, the spacing from each file's own grid (the side of its
mean cell, sqrt(4 pi a^2 / points)), the floor of each rung from its
reference's own error.

The ladder tests write the case's exact solution with xarray on 4-, 2- and
1-degree grids and need the solver (sphsw reference --points); the floor's
test is synthetic."""

from __future__ import annotations

import json
import math

import netCDF4
import numpy as np
import pytest

from sphsw_validate import locations
from sphsw_validate.__main__ import main
from sphsw_validate.constants import RADIUS
from sphsw_validate.files import grid, solver
from tests import synthetic as syn

needs_solver = pytest.mark.skipif(not locations.program("sphsw").is_file(),
                                  reason="needs the solver built (bash tests/build.sh)")

W2 = {"case": "W2", "alpha": 0.05}
DAY = 5.0
LADDER = (4.0, 2.0, 1.0)


def cli(capsys, *args):
    code = main(["convergence", *map(str, args)])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out else None), err


def axes(d):
    return (grid.regular_centres(int(round(180 / d)), -90, 90),
            grid.regular_centres(int(round(360 / d)), 0, 360))


def mean_spacing_km(d):
    lat, lon = axes(d)
    return math.sqrt(4 * math.pi * RADIUS ** 2 / (lat.size * lon.size)) / 1e3


@pytest.fixture(scope="module")
def exact():
    """W2's exact h, u, v at day 5 on each grid of the ladder."""
    out = {}
    for d in LADDER:
        lat, lon = axes(d)
        la, lo = np.meshgrid(lat, lon, indexing="ij")
        got = solver.at_points(W2, la, lo, [DAY])
        out[d] = {k: got[k].reshape((1,) + la.shape) for k in ("h", "u", "v")}
    return out


def write_with_xarray(path, d, values, c, power):
    """The exact state plus c dx^power f(lat, lon) on h (dx the grid's mean spacing
    in km), written as xarray writes it: datetime64 time (xarray's own encoding),
    CF coordinate units, no bounds, no cell_area, the label as an attribute."""
    xr = pytest.importorskip("xarray")
    lat, lon = axes(d)
    th, la = np.meshgrid(np.radians(lat), np.radians(lon), indexing="ij")
    f = 0.5 + np.cos(th) * (1 + np.sin(th)) * np.cos(la - 0.3)   # smooth, asymmetric
    h = values["h"] + c * mean_spacing_km(d) ** power * f[None]
    dims = ("time", "lat", "lon")
    ds = xr.Dataset(
        {"h": (dims, h, {"units": "m"}), "u": (dims, values["u"], {"units": "m s-1"}),
         "v": (dims, values["v"], {"units": "m s-1"})},
        coords={"time": np.array(["2000-01-06"], dtype="datetime64[ns]"),   # day 5
                "lat": ("lat", lat, {"units": "degrees_north"}),
                "lon": ("lon", lon, {"units": "degrees_east"})},
        attrs={"resolution": f"{d:g}deg", "source": "a model written by xarray"})
    ds.to_netcdf(path)
    return path


def ladder(tmp_path, exact, c, power):
    return [write_with_xarray(tmp_path / f"model_{d:g}deg.nc", d, exact[d], c, power)
            for d in LADDER]


# The perturbation's amplitude, c dx^p: 0.03 m at 1 degree (dx = 88.6 km) for
# p = 2, i.e. l2(h) ~ 1e-5 of W2's 3 km depth, far above round-off (1e-12).
C2 = 0.03 / 88.6 ** 2


@needs_solver
def test_a_second_order_perturbation_gives_order_two(tmp_path, capsys, exact):
    """h + c dx^2 f on the 4/2/1-degree ladder: the error is c dx^2 ||f|| / ||h||,
    each norm by its grid's own quadrature. The quadratures of f^2 and h^2 differ
    between the grids by O(dx^2) of smooth fields (the midpoint rule in latitude,
    at most ~1e-3 at 4 degrees), which moves the order by at most ~1e-3 (measured:
    2.00001): 2.0 +- 0.05, the figure asked, holds with a wide margin and fails any
    other order; a first-order perturbation (the control) gives 1.0 and fails the
    expected order 2."""
    files = ladder(tmp_path, exact, C2, 2)
    code, t, err = cli(capsys, *files, "--case", "W2", "--alpha", 0.05, "--expected-order", 2)
    assert code == 0, err
    with capsys.disabled():
        print(f"\nladder l2_h: {[r['error'] for r in t['rows']]}, orders "
              f"{[r['order'] for r in t['rows']]}, least squares {t['least_squares_order']}")
    assert t["kind"] == "grid" and t["spacing_from"].startswith("grid")
    assert [r["resolution"] for r in t["rows"]] == ["4deg", "2deg", "1deg"]
    assert [r["n"] for r in t["rows"]] == [4050, 16200, 64800]
    for r, d in zip(t["rows"], LADDER):
        assert r["spacing"] == pytest.approx(mean_spacing_km(d), rel=1e-12)
        assert r["floor"] == 0.0 and not r["at_reference_accuracy"]   # exact reference
    assert abs(t["least_squares_order"] - 2.0) <= 0.05
    assert all(abs(r["order"] - 2.0) <= 0.05 for r in t["rows"][1:])
    assert t["verdict"] == "pass" and t["time_days"] == DAY
    assert all(x["reference_evaluation"].startswith("exact solution") for x in t["runs"])

    files = ladder(tmp_path, exact, C2 * 88.6, 1)      # the control: first order
    code, t, err = cli(capsys, *files, "--case", "W2", "--alpha", 0.05, "--expected-order", 2)
    assert code == 1 and abs(t["least_squares_order"] - 1.0) <= 0.05 and t["verdict"] == "FAIL"


@needs_solver
def test_the_exact_ladder_claims_no_order(tmp_path, capsys, exact):
    """The exact solution on each grid: errors of rounding (~1e-16) against an exact
    reference, whose floor is 0. The existing rule says "round-off" (no rung above
    1e-12, so no order), the verdict of an exact method against an exact reference
    (the spectral model on W2); "at reference accuracy" is the same verdict against
    a reference with an error of its own (the next test)."""
    files = ladder(tmp_path, exact, 0.0, 2)
    code, t, err = cli(capsys, *files, "--case", "W2", "--alpha", 0.05, "--labels",
                       "C1,C2,C3")
    assert code == 0, err
    assert [r["resolution"] for r in t["rows"]] == ["C1", "C2", "C3"]   # any label, a name
    assert all(r["error"] <= 1e-12 for r in t["rows"])
    assert t["verdict"] == "round-off" and t["least_squares_order"] is None
    assert all(r["order"] is None for r in t["rows"]) and t["pass"]


def reference_with_error(path, error):
    """A 1-degree reference (method spectral) whose own l2 error estimate is `error`."""
    th, la = syn.lat_lon_mesh()
    h = 3000 + 300 * np.cos(th) ** 2 + 40 * np.sin(th) * np.cos(la)
    u, v = 20 * np.cos(th) + 0 * la, 2 * np.cos(th) * np.sin(la)
    syn.write(path, [DAY], {"h": h[None], "u": u[None], "v": v[None]},
              attrs={"case": "W2", "alpha": 0.0, "method": "spectral", "resolution": "T213"})
    with netCDF4.Dataset(path, "a") as ds:
        g = ds.createGroup("error_estimate")
        g.createDimension("time", 1)
        g.createVariable("days", "f8", ("time",))[:] = [DAY]
        for q in ("h", "wind", "zeta"):
            for n in ("l1", "l2", "linf"):
                g.createVariable(f"{q}_{n}", "f8", ("time",))[:] = [error]
    return path, {"h": h, "u": u, "v": v}


def runs_on_its_grid(tmp_path, ref_fields, labels, eps):
    """Runs on the reference's grid with h (1 + eps): l2(h) = eps exactly."""
    out = []
    for label, e in zip(labels, eps):
        f = {k: v[None] for k, v in ref_fields.items()}
        f["h"] = f["h"] * (1 + e)
        out.append(syn.write(tmp_path / f"run_{label}.nc", [DAY], f,
                             attrs={"case": "W2", "alpha": 0.0, "method": "spectral",
                                    "resolution": label}))
    return out


def test_rungs_within_the_references_own_error_are_at_reference_accuracy(tmp_path, capsys):
    """The reference's own l2 error 1e-5, so the floor 2e-5 (twice it): a ladder
    whose errors all lie below it is "at reference accuracy", no order claimed; one
    with two rungs above it gets the order of those two only (log 4 / log(85/42),
    to rounding) and says the third was at the floor. The runs share the
    reference's 1-degree grid, so the spacing is the labels' (T: 1/T)."""
    ref, values = reference_with_error(tmp_path / "ref.nc", 1e-5)
    labels = ("T42", "T85", "T170")
    runs = runs_on_its_grid(tmp_path, values, labels, (1.6e-5, 1.3e-5, 1.1e-5))
    code, t, err = cli(capsys, *runs, "--reference", ref)
    assert code == 0, err
    assert t["spacing_from"].startswith("label") and t["kind"] == "spectral"
    assert [r["floor"] for r in t["rows"]] == [pytest.approx(2e-5, rel=1e-12)] * 3
    assert all(r["at_reference_accuracy"] for r in t["rows"])
    assert t["verdict"] == "at reference accuracy" and t["least_squares_order"] is None

    runs = runs_on_its_grid(tmp_path, values, labels, (4e-4, 1e-4, 1.5e-5))
    code, t, err = cli(capsys, *runs, "--reference", ref)
    assert code == 0, err
    assert [r["at_reference_accuracy"] for r in t["rows"]] == [False, False, True]
    assert t["least_squares_order"] == pytest.approx(math.log(4) / math.log(85 / 42), rel=1e-9)
    assert any("above the floor only (T170" in r for r in t["reasons"])


def test_one_common_grid_needs_resolution_labels(tmp_path, capsys):
    """Files all on one grid say nothing of their resolution by it: labels that are not
    N<particles> or T<truncation> are bad input (exit 2, one line)."""
    ref, values = reference_with_error(tmp_path / "ref.nc", 1e-5)
    runs = runs_on_its_grid(tmp_path, values, ("T42", "T85"), (4e-4, 1e-4))
    code, t, err = cli(capsys, *runs, "--reference", ref, "--labels", "2deg,1deg")
    assert code == 2 and t is None and "does not say their resolution" in err
    assert len(err.strip().splitlines()) == 1
    code, t, err = cli(capsys, *runs, "--reference", ref, "--labels", "T42")
    assert code == 2 and "--labels gives 1 label(s) for 2 file(s)" in err
