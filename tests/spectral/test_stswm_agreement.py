"""The project's spectral model against NCAR STSWM, the model behind the
test set's published T213 references, both run at STSWM's settings
(tests/spectral/stswm/README.md): semi-implicit leapfrog, no time filter,
del^4 hyperdiffusion 8e12 m^4/s, T213, W5 at dt 360 s to day 5 and W6 at
dt 180 s to day 7.

Why: the stored T213 references (Lawson RK4) and STSWM's differ by
6.5e-4 in l2 of the free surface at W5 day 5, more than the SPH errors
they are used to judge. This test keeps proven that the two models solve
the same equations with the same settings, so that difference belongs to
the time schemes (docs/measurements/spectral_verification.md).

Measured (sphsw-spectral on this repository's build, the norms of
validate.metrics.norms on the 1-degree grid):

| case, day | l2(h + hs) | l2(wind) |
|---|---|---|
| W5, 5 | 4.95e-5 | 9.1e-6 |
| W6, 7 | 7.0e-7 | 4.0e-6 |

Bounds: twice the measured figure. Each is far below the 6.5e-4 the test
exists to tell apart (a time-scheme difference), so a failure means the
two models no longer solve the same problem: a change of physics,
constants, initial state or dissipation. W5's residual 5e-5 sits
mostly around the cone (55 % of the squared difference within 15 x 20
degrees of it; the largest, 10.6 m, just east of it): the cone's kink
makes the projection of the topography term sensitive to how each model
evaluates it; W6, with no mountain, agrees to 7e-7.
"""
import os
import pathlib
import subprocess
import sys

import netCDF4
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "validate"))  # the package sphsw_validate
from sphsw_validate.files import grid  # noqa: E402
from sphsw_validate.metrics import norms  # noqa: E402

DATA = pathlib.Path(__file__).with_name("stswm")
SPECTRAL = os.environ.get("SPHSW_SPECTRAL", str(ROOT / "build" / "reference" / "spectral" / "sphsw-spectral"))

# case, STSWM file, dt [s], day, bound on l2(h + hs), bound on l2(wind)
CASES = [("W5", "stswm_case5_T213_day5_1deg.nc", 360, 5, 1.0e-4, 2.0e-5),
         ("W6", "stswm_case6_T213_day7_1deg.nc", 180, 7, 1.4e-6, 8.0e-6)]


def run_at_stswm_settings(case, dt, day, out):
    cmd = [SPECTRAL, "run", "--quiet", "--threads", "1", "--case", case, "--truncation", "213",
           "--scheme", "si-leapfrog", "--dt", str(dt), "--hyperdiffusion", "8e12", "--asselin", "0",
           "--days", str(day), "--output-days", str(day), "--out", str(out)]
    subprocess.run(cmd, check=True)


@pytest.mark.parametrize("case,name,dt,day,bound_h,bound_wind", CASES)
def test_the_spectral_model_is_stswm_at_its_settings(tmp_path, case, name, dt, day, bound_h, bound_wind):
    if not pathlib.Path(SPECTRAL).is_file():
        pytest.fail(f"no sphsw-spectral at {SPECTRAL}: build first (tests/build.sh)")
    out = tmp_path / f"{case}.nc"
    run_at_stswm_settings(case, dt, day, out)
    with netCDF4.Dataset(out) as ours, netCDF4.Dataset(DATA / name) as theirs:
        # The same 1-degree cell centres (printed to different last digits).
        assert np.allclose(ours["lat"][:], theirs["lat"][:], atol=1e-9)
        assert np.allclose(ours["lon"][:], theirs["lon"][:], atol=1e-9)
        assert float(ours["time"][-1]) == day * 86400.0
        lat, lon = grid.one_degree()
        assert np.allclose(ours["lat"][:], lat) and np.allclose(ours["lon"][:], lon)
        area = grid.exact_cell_areas(grid.regular_bounds(len(lat), -90, 90), grid.regular_bounds(len(lon), 0, 360),
                                     6371220.0)
        surface = ours["h"][-1] + (ours["hs"][:] if "hs" in ours.variables else 0.0)
        h = norms.scalar(surface, theirs["h_surface"][:], area)
        wind = norms.vector(ours["u"][-1], ours["v"][-1], theirs["u"][:], theirs["v"][:], area)
    print(f"{case} day {day}: l2(h + hs) {h['l2']:.3e}, l2(wind) {wind['l2']:.3e}")
    assert h["l2"] <= bound_h, h
    assert wind["l2"] <= bound_wind, wind
