"""sphsw reference --points (the exact solution and the topography at any
points, a cell list) and sphsw-spectral run --coefficients (issue 33): what
they write, that the 1-degree files they write beside are unchanged, and bad
input as one line and exit 2."""
import pathlib
import subprocess

import netCDF4
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def points_file(path, lat, lon):
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("n", len(lat))
        ds.createDimension("m", len(lon))
        ds.createVariable("lat", "f8", ("n",))[:] = lat
        ds.createVariable("lon", "f8", ("m",))[:] = lon
    return path


def run(cmd):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=300)


def test_points_at_the_cell_centres_are_the_one_degree_file(sphsw, tmp_path):
    """The exact solution at the 1-degree cell centres given as points is the 1-degree
    file's, bitwise (the same formulas at the same points), and that file is the stored
    reference's, bitwise (the 1-degree mode is unchanged)."""
    grid_file = tmp_path / "grid.nc"
    p = run([sphsw, "reference", "--case", "W2", "--alpha", "0.05", "-o", grid_file])
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(grid_file) as g, netCDF4.Dataset(ROOT / "reference/analytic/W2_alpha0.05.nc") as s:
        for k in ("h", "u", "v", "zeta", "time", "lat", "lon", "cell_area"):
            assert np.array_equal(g[k][:], s[k][:]), k
        lat, lon = g["lat"][:], g["lon"][:]
        la, lo = np.meshgrid(lat, lon, indexing="ij")
        pts = points_file(tmp_path / "pts.nc", la.ravel(), lo.ravel())
        out = tmp_path / "out.nc"
        p = run([sphsw, "reference", "--case", "W2", "--alpha", "0.05", "--points", pts, "-o", out])
        assert p.returncode == 0, p.stderr
        with netCDF4.Dataset(out) as c:
            assert c.dimensions["cell"].size == la.size and "coordinates" in c["h"].ncattrs()
            for k in ("h", "u", "v", "zeta"):
                assert np.array_equal(c[k][:], g[k][:].reshape(c[k].shape)), k
            assert np.array_equal(c["days"][:], g["days"][:])


def test_pole_points_have_their_meridians_wind(sphsw, tmp_path):
    """W2 with alpha = pi/2 blows across the poles: at a pole point the wind's east and
    north are those of its meridian, so the same wind vector reads rotated at lon 0 and
    lon 90 (u at 90 = -v at 0 ... by the meridians' bases), with the same speed."""
    pts = points_file(tmp_path / "p.nc", [90.0, 90.0], [0.0, 90.0])
    out = tmp_path / "o.nc"
    p = run([sphsw, "reference", "--case", "W2", "--alpha", "1.5707963267948966", "--points", pts,
             "--output-days", "0", "-o", out])
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(out) as c:
        u, v = c["u"][0], c["v"][0]
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(v))
    speed = np.hypot(u, v)
    assert speed[0] > 1.0 and abs(speed[0] - speed[1]) <= 1e-12 * speed[0]
    # east(lon 90) = -north(lon 0) at the north pole, north(lon 90) = east(lon 0) . (-1)... :
    # with east(l) = (-sin l, cos l, 0), north(l) = (-cos l, -sin l, 0) at the pole
    assert abs(u[1] - v[0]) <= 1e-12 * speed[0] and abs(v[1] + u[0]) <= 1e-12 * speed[0]


def test_topography_alone_for_a_case_without_an_exact_solution(sphsw, tmp_path):
    pts = points_file(tmp_path / "p.nc", [30.0, 0.0], [270.0, 0.0])   # the cone's centre
    out = tmp_path / "o.nc"
    p = run([sphsw, "reference", "--case", "W5", "--points", pts, "-o", out])
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(out) as c:
        assert set(c.variables) >= {"hs", "lat", "lon"} and "h" not in c.variables
        assert abs(c["hs"][0] - 2000.0) <= 1e-9 and c["hs"][1] == 0.0
        assert c.getncattr("method") == "topography"


def test_bad_points_input_is_one_line_and_exit_2(sphsw, tmp_path):
    out = tmp_path / "o.nc"
    cases = [(["--case", "W6", "--points", points_file(tmp_path / "a.nc", [0.0], [0.0])],
              "no analytic solution and no topography"),
             (["--case", "W2", "--points", points_file(tmp_path / "b.nc", [95.0], [0.0])],
              "not a finite latitude in [-90, 90]"),
             (["--case", "W2", "--points", points_file(tmp_path / "c.nc", [0.0, 1.0], [0.0])],
              "lat has 2 values, lon 1"),
             (["--case", "W2", "--points", tmp_path / "missing.nc"], "cannot open points file"),
             (["--case", "W5", "--points", points_file(tmp_path / "d.nc", [0.0], [0.0]),
               "--output-days", "1"], "--output-days does not apply")]
    for args, message in cases:
        p = run([sphsw, "reference", *args, "-o", out])
        assert p.returncode == 2 and message in p.stderr and p.stderr.count("\n") == 1, (args, p.stderr)
        assert not out.exists() and not list(tmp_path.glob("o.nc.partial*"))


def test_spectral_coefficients_leave_the_fields_unchanged(spectral, tmp_path):
    """--coefficients adds the group and changes no value of the 1-degree fields."""
    plain, coef = tmp_path / "plain.nc", tmp_path / "coef.nc"
    for out, extra in ((plain, []), (coef, ["--coefficients"])):
        p = run([spectral, "run", "--case", "W5", "-T", "21", "--days", "1", "-q", "--out", out, *extra])
        assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(plain) as a, netCDF4.Dataset(coef) as b:
        for k in ("h", "u", "v", "zeta", "hs", "time"):
            assert np.array_equal(a[k][:], b[k][:]), k
        assert "coefficients" not in a.groups
        g = b.groups["coefficients"]
        assert g.dimensions["coefficient"].size == 22 * 23 // 2
        assert g.dimensions["coefficient_wind"].size == 23 * 24 // 2
        assert g["surface_height"].shape == (1, 253, 2) and g["wind_x"].shape == (1, 276, 2)
        assert np.array_equal(g["time"][:], b["time"][:])
