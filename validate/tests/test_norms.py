import numpy as np
import pytest

from sphsw_validate.files import grid
from sphsw_validate.metrics import norms
from sphsw_validate.constants import RADIUS
from sphsw_validate.errors import ValidationError
from tests.synthetic import coords

# The hand-computed values below are ratios of sums of exact cell areas
# over whole hemispheres; they hold to rounding (~1e-15 relative), so
# 1e-12 relative is the tolerance.
RTOL = 1e-12


@pytest.fixture(scope="module")
def area():
    _, _, lat_b, lon_b = coords(1.0)
    return grid.exact_cell_areas(lat_b, lon_b, RADIUS)


def north(area):
    lat, _ = grid.one_degree()
    return np.repeat((lat > 0)[:, None], 360, axis=1)


def test_constant_fields_have_zero_error(area):
    h = np.full(area.shape, 5960.0)
    assert norms.scalar(h, h, area) == {"l1": 0.0, "l2": 0.0, "linf": 0.0}
    u, v = np.full(area.shape, 3.0), np.full(area.shape, -4.0)
    assert norms.vector(u, v, u, v, area) == {"l1": 0.0, "l2": 0.0, "linf": 0.0}


def test_hand_computable_scalar(area):
    # hT = 1 everywhere; h = 3 on the northern hemisphere, 1 elsewhere.
    # |h - hT| = 2 on half the sphere: l1 = 2 (S/2) / S = 1,
    # l2 = sqrt(4 (S/2) / S) = sqrt(2), linf = 2 / 1 = 2.
    h_ref = np.ones(area.shape)
    h = np.where(north(area), 3.0, 1.0)
    e = norms.scalar(h, h_ref, area)
    assert e["l1"] == pytest.approx(1.0, rel=RTOL)
    assert e["l2"] == pytest.approx(np.sqrt(2.0), rel=RTOL)
    assert e["linf"] == pytest.approx(2.0, rel=RTOL)


def test_hand_computable_scalar_is_area_weighted(area):
    # Error 1 in the polar caps |lat| > 60 only: their area is
    # 2 * 2 pi a^2 (1 - sin 60) = S (1 - sqrt(3)/2), so l1 = 1 - sqrt(3)/2.
    lat, _ = grid.one_degree()
    caps = np.repeat((np.abs(lat) > 60)[:, None], 360, axis=1)
    e = norms.scalar(np.where(caps, 2.0, 1.0), np.ones(area.shape), area)
    assert e["l1"] == pytest.approx(1 - np.sqrt(3) / 2, rel=RTOL)
    assert e["l2"] == pytest.approx(np.sqrt(1 - np.sqrt(3) / 2), rel=RTOL)


def test_hand_computable_wind(area):
    # vT = (3, 4), |vT| = 5; v - vT = (3, 4) on the north, 0 elsewhere:
    # l1 = 5 (S/2) / (5 S) = 1/2, l2 = sqrt(25 (S/2) / (25 S)) = sqrt(1/2),
    # linf = 5 / 5 = 1.
    n = north(area)
    u_ref, v_ref = np.full(area.shape, 3.0), np.full(area.shape, 4.0)
    u, v = np.where(n, 6.0, 3.0), np.where(n, 8.0, 4.0)
    e = norms.vector(u, v, u_ref, v_ref, area)
    assert e["l1"] == pytest.approx(0.5, rel=RTOL)
    assert e["l2"] == pytest.approx(np.sqrt(0.5), rel=RTOL)
    assert e["linf"] == pytest.approx(1.0, rel=RTOL)


def test_wind_is_a_vector_difference(area):
    # A rotation of the wind by 180 degrees keeps |v| but the vector error
    # is 2 |vT|: l1 = l2 = linf = 2 (a component-wise magnitude test would say 0).
    u_ref, v_ref = np.full(area.shape, 3.0), np.full(area.shape, 4.0)
    e = norms.vector(-u_ref, -v_ref, u_ref, v_ref, area)
    assert e == pytest.approx({"l1": 2.0, "l2": 2.0, "linf": 2.0}, rel=RTOL)


@pytest.mark.parametrize("where", ["run", "reference"])
def test_nan_in_either_field_is_never_skipped(area, where):
    h = np.ones(area.shape)
    bad = h.copy()
    bad[10, 20] = np.nan
    e = norms.scalar(bad, h, area) if where == "run" else norms.scalar(h, bad, area)
    assert all(np.isnan(x) for x in e.values())


def test_zero_reference_is_an_error(area):
    with pytest.raises(ValidationError, match="identically zero"):
        norms.scalar(np.ones(area.shape), np.zeros(area.shape), area)


def test_shape_mismatch_is_an_error(area):
    with pytest.raises(ValidationError, match="does not match"):
        norms.integral(np.ones((10, 10)), area)
