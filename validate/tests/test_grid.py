import numpy as np
import pytest

from sphsw_validate.files import grid
from sphsw_validate.metrics import norms
from sphsw_validate.constants import RADIUS
from sphsw_validate.errors import ValidationError
from tests.synthetic import coords, writer_cell_area

SPHERE = 4 * np.pi * RADIUS ** 2


def one_degree_areas():
    _, _, lat_b, lon_b = coords(1.0)
    return grid.exact_cell_areas(lat_b, lon_b, RADIUS), lat_b


def test_one_degree_centres():
    lat, lon = grid.one_degree()
    assert lat.size == 180 and lon.size == 360
    assert lat[0] == -89.5 and lat[-1] == 89.5 and lon[0] == 0.5 and lon[-1] == 359.5


def test_sum_of_exact_areas_is_the_sphere():
    area, _ = one_degree_areas()
    # The band areas telescope exactly; what is left is the rounding of
    # 64 800 terms summed pairwise (~1e-15 relative), so 1e-12 is safe.
    assert abs(area.sum() - SPHERE) / SPHERE < 1e-12


def test_areas_agree_with_writer_formula():
    area, lat_b = one_degree_areas()
    _, _, _, lon_b = coords(1.0)
    writer = writer_cell_area(lat_b, lon_b)
    # The writer's difference of sines cancels next to the poles (~1e-12
    # relative at most); the fields reader accepts 1e-10.
    assert np.max(np.abs(writer - area) / area) < 1e-10


def test_integral_of_sin2_with_exact_cell_means():
    area, lat_b = one_degree_areas()
    s = np.sin(np.radians(lat_b))
    # Exact cell mean of sin^2(lat) over a band: (s_n^3 - s_s^3) / (3 (s_n - s_s)).
    mean = (s[1:] ** 3 - s[:-1] ** 3) / (3 * (s[1:] - s[:-1]))
    q = np.repeat(mean[:, None], 360, axis=1)
    exact = SPHERE / 3  # integral of sin^2 over the sphere = (4 pi a^2) / 3
    # Exact cell means make the sum exact up to rounding (~1e-15).
    assert abs(norms.integral(q, area) - exact) / exact < 1e-12


def test_integral_of_sin2_sampled_at_centres():
    area, _ = one_degree_areas()
    lat, _ = grid.one_degree()
    q = np.repeat(np.sin(np.radians(lat))[:, None] ** 2, 360, axis=1)
    exact = SPHERE / 3
    # Midpoint sampling: the error of a band is (dth^2 / 24) of the second
    # derivative of sin^2 cos in th, i.e. relative O(dth^2) ~ 3e-4 * O(1);
    # 1e-3 bounds it, and a wrong weighting (e.g. uniform) is off by > 10 %.
    assert abs(norms.integral(q, area) - exact) / exact < 1e-3
    uniform = q.mean() * SPHERE
    assert abs(uniform - exact) / exact > 0.1


def test_rejects_shifted_or_odd_grid():
    lat, lon = grid.one_degree()
    grid.check_global_regular(lat, lon, "ok")
    with pytest.raises(ValidationError, match="lat is not"):
        grid.check_global_regular(lat + 0.5, lon, "f.nc")
    with pytest.raises(ValidationError, match="twice as many"):
        grid.check_global_regular(lat[:-1], lon, "f.nc")
