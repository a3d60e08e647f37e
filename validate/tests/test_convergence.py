import math

import pytest

from sphsw_validate.metrics import convergence
from sphsw_validate.errors import ValidationError

# Errors made exactly as C dx^p: orders come out to rounding of a few
# logs (~1e-14); 1e-10 leaves room.
TOL = 1e-10

PARTICLE_LADDER = [2562, 10242, 40962, 163842]   # icosahedral-like N ~ 4x per step


def test_parse_resolution():
    assert convergence.parse_resolution("N10242") == ("particles", 10242)
    assert convergence.parse_resolution("T42") == ("spectral", 42)
    for bad in ("42", "X42", "N", "T0", "analytic"):
        with pytest.raises(ValidationError):
            convergence.parse_resolution(bad)


def test_known_order_particles():
    # e = C N^(-p/2), i.e. C dx^p with dx = N^(-1/2): second order, p = 2.
    entries = [(f"N{n}", 3.0 * n ** -1.0) for n in PARTICLE_LADDER]
    t = convergence.table(entries[::-1], "l2_h")     # given in any order
    assert [r["n"] for r in t["rows"]] == PARTICLE_LADDER
    assert t["rows"][0]["order"] is None
    for r in t["rows"][1:]:
        assert r["order"] == pytest.approx(2.0, abs=TOL)
    # The neighbour formula of the brief: log(e1/e2) / log(sqrt(N2/N1)).
    e1, e2 = entries[0][1], entries[1][1]
    assert t["rows"][1]["order"] == pytest.approx(
        math.log(e1 / e2) / math.log(math.sqrt(PARTICLE_LADDER[1] / PARTICLE_LADDER[0])), abs=TOL)
    assert t["least_squares_order"] == pytest.approx(2.0, abs=TOL)
    assert t["pass"] and t["kind"] == "particles"


def test_known_order_spectral():
    entries = [(f"T{t}", 1e-2 * t ** -4.0) for t in (21, 42, 85, 170)]
    t = convergence.table(entries)
    assert all(r["order"] == pytest.approx(4.0, abs=TOL) for r in t["rows"][1:])
    assert t["least_squares_order"] == pytest.approx(4.0, abs=TOL)
    assert t["pass"]


def test_least_squares_order_with_noise():
    # Error C dx^2 times factors 1.1, 0.9, 1.1, 0.9: neighbour orders vary,
    # the least-squares slope over the ladder is recovered to ~0.1.
    noise = [1.1, 0.9, 1.1, 0.9]
    entries = [(f"N{n}", k / n) for n, k in zip(PARTICLE_LADDER, noise)]
    t = convergence.table(entries)
    assert abs(t["least_squares_order"] - 2.0) < 0.15
    assert t["pass"]


@pytest.mark.parametrize("errors, why", [
    ([1e-2, float("nan"), 1e-4], "NaN"),
    ([1e-4, 1e-3, 1e-2], "diverging"),
    ([1e-2, 0.0, 1e-6], "zero error"),
    ([1.0, 1e-9, 1e-18], "implausibly high"),
])
def test_nan_or_implausible_order_fails(errors, why):
    t = convergence.table(zip(("N2562", "N10242", "N40962"), errors))
    assert not t["pass"], why
    assert t["reasons"]


def test_bad_ladders_are_errors():
    with pytest.raises(ValidationError, match="at least 2"):
        convergence.table([("N2562", 1.0)])
    with pytest.raises(ValidationError, match="mixes"):
        convergence.table([("N2562", 1.0), ("T42", 0.1)])
    with pytest.raises(ValidationError, match="repeated"):
        convergence.table([("N2562", 1.0), ("N2562", 0.1)])


def test_roundoff_is_said_not_turned_into_an_order():
    """Issue 14: the spectral model on W2 is exact to rounding (7e-15): the verdict is
    'round-off', with no order computed from rounding noise."""
    t = convergence.table(zip(("T42", "T63", "T85"), (7.1e-15, 3.2e-15, 9.0e-15)), "l2_h")
    assert t["verdict"] == "round-off" and t["pass"] and t["least_squares_order"] is None
    assert all(r["order"] is None for r in t["rows"])
    # a coarse rung above round-off and finer ones at it: no order either
    t = convergence.table(zip(("T21", "T42", "T85"), (3e-9, 7e-15, 4e-15)), "l2_h")
    assert t["verdict"] == "round-off" and t["pass"]


@pytest.mark.parametrize("errors, expected, verdict", [
    ((1.61e-3, 3.87e-4, 9.65e-5), 2.0, "pass"),      # W2, docs/measurements/accuracy.md: order 2.03
    # W3 pi/3 saturating, order 0.38: below half the expected 2 (issue 32: "not converging")
    ((1.00e-2, 6.56e-3, 5.90e-3), 2.0, "not converging"),
    ((1.0e-2, 1.0e-2 * 0.5, 1.0e-2 * 0.25), 2.0, "FAIL"),   # first order: converging, below 2 - 0.5
    ((1.00e-2, 6.56e-3, 5.90e-3), None, "measured"),  # 0.38 >= 0.3: shown, not judged
    ((6.0e-3, 6.2e-3, 6.3e-3), None, "not converging"),     # -0.06: the error does not fall
    ((1.11e-3, 1.07e-3, 0.99e-3), None, "not converging"),  # issue 32: W5 spectral T42-T85, 0.16
])
def test_expected_order_from_the_catalog(errors, expected, verdict):
    t = convergence.table(zip(("N2562", "N10242", "N40962"), errors), "l2_h", expected)
    assert t["verdict"] == verdict, t
    assert t["pass"] == (verdict not in ("FAIL", "not converging"))
    assert t["expected_order"] == expected


def test_a_ladder_the_catalog_expects_to_saturate_passes_and_says_why():
    t = convergence.table(zip(("N2562", "N10242", "N40962"), (6.0e-3, 6.2e-3, 6.3e-3)), "l2_h", None,
                          saturates="the reference's dissipation differs")
    assert t["verdict"] == "saturates" and t["pass"]
    assert "the reference's dissipation differs" in t["reasons"][-1]


def test_rungs_at_reference_accuracy_enter_no_order():
    # Second order down to N10242; N40962's 6e-5 is within the floor 7e-5
    # (twice the reference's error): the order is the coarse pair's, 2.0
    # (to 1e-3: the icosahedral counts are not exactly 4x apart).
    entries = [("N2562", 4e-4, 7e-5), ("N10242", 1e-4, 7e-5), ("N40962", 6e-5, 7e-5)]
    t = convergence.table(entries, "l2_h", 2.0)
    assert [r["at_reference_accuracy"] for r in t["rows"]] == [False, False, True]
    assert t["rows"][2]["order"] is None
    assert abs(t["least_squares_order"] - 2.0) < 1e-3
    assert t["verdict"] == "pass" and any("above the floor only (N40962" in r for r in t["reasons"])
    # Without the floor the saturating rung drags the order down to 1.37.
    t = convergence.table([e[:2] for e in entries], "l2_h", 2.0)
    assert t["least_squares_order"] < 1.4 and t["verdict"] == "FAIL"


def test_a_ladder_all_at_reference_accuracy_has_no_order():
    entries = [("T42", 2e-5, 3e-5), ("T63", 1.9e-5, 3e-5), ("T85", 1.8e-5, 3e-5)]
    t = convergence.table(entries, "l2_h")
    assert t["verdict"] == "at reference accuracy" and t["pass"] and t["least_squares_order"] is None


# Issue 33, item 3: any model's ladder, its spacing from its grids.

def test_grid_spacing_is_the_side_of_the_mean_cell():
    """sqrt(sum(A) / n): for a global grid sqrt(4 pi a^2 / n) (the exact areas sum to the
    sphere to ~1e-15), so the 4-, 2- and 1-degree grids are 2x apart to rounding."""
    from sphsw_validate.constants import RADIUS
    from sphsw_validate.files import grid
    dx = []
    for d in (4.0, 2.0, 1.0):
        nlat, nlon = int(180 / d), int(360 / d)
        area = grid.exact_cell_areas(grid.regular_bounds(nlat, -90, 90),
                                     grid.regular_bounds(nlon, 0, 360), RADIUS)
        dx.append(convergence.grid_spacing(area))
        assert dx[-1] == pytest.approx(math.sqrt(4 * math.pi * RADIUS ** 2 / area.size) / 1e3,
                                       rel=1e-12)
    assert dx[0] / dx[1] == pytest.approx(2.0, rel=1e-12)
    assert dx[1] / dx[2] == pytest.approx(2.0, rel=1e-12)
    with pytest.raises(ValidationError):
        convergence.grid_spacing([1.0, 0.0])


def test_any_label_with_the_grids_spacing():
    """Labels are names ('C48', 'C96', 'C192'); the order comes from the spacings given,
    e = C dx^3: 3.0 to rounding."""
    sp = {"C48": (13824, 200.0), "C96": (55296, 100.0), "C192": (221184, 50.0)}
    entries = [(k, 1e-9 * dx ** 3) for k, (_, dx) in sp.items()]
    t = convergence.table(entries[::-1], "l2_h", spacings=sp)
    assert t["kind"] == "grid" and [r["resolution"] for r in t["rows"]] == ["C48", "C96", "C192"]
    assert [r["n"] for r in t["rows"]] == [13824, 55296, 221184]
    assert t["least_squares_order"] == pytest.approx(3.0, abs=TOL)
    with pytest.raises(ValidationError, match="repeated grid spacing"):
        convergence.table([("a", 1.0), ("b", 0.5)], spacings={"a": (10, 1.0), "b": (10, 1.0)})


def test_spacing_from_the_grids_or_the_labels():
    rungs = [("4deg", 4050, 445.0), ("2deg", 16200, 222.5), ("R2B4", 20480, 199.0)]
    assert convergence.spacings(rungs) == {"4deg": (4050, 445.0), "2deg": (16200, 222.5),
                                           "R2B4": (20480, 199.0)}
    # one common output grid (sphsw, sphsw-spectral, STSWM write 1 degree): the labels
    one = [("T42", 64800, 89.0), ("T85", 64800, 89.0)]
    assert convergence.spacings(one) is None
    with pytest.raises(ValidationError, match="does not say their resolution"):
        convergence.spacings([("2deg", 64800, 89.0), ("1deg", 64800, 89.0)])
    with pytest.raises(ValidationError, match="--spacing label"):
        convergence.spacings(rungs, "label")
    assert convergence.spacings(one, "grid") == {"T42": (64800, 89.0), "T85": (64800, 89.0)}
