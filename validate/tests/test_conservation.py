import numpy as np
import pytest

from sphsw_validate.metrics import conservation
from sphsw_validate.errors import ValidationError
from sphsw_validate.files.fields import Group
from tests import synthetic as syn

# Drifts are formed by one subtraction and one division of O(1) numbers:
# they are exact to ~1e-16 absolute; 1e-13 absolute leaves room.
ATOL = 1e-13


def group(d):
    return Group("diagnostics", variables=d, attrs={"steps": d["time"].size - 1})


def test_drift_of_a_synthetic_series():
    d = syn.diagnostics(nsteps=101, days=5.0, mass=7.0, energy=3.0, enstrophy=2.0)
    s = d["time"] / d["time"][-1]                 # 0 .. 1
    d["mass"] = 7.0 * (1 + 1e-6 * s)              # linear: final = max = 1e-6
    d["energy"] = 3.0 * (1 - 1e-4 * np.sin(np.pi * s))  # returns: final 0, max 1e-4 at mid-run
    d["enstrophy"] = 2.0 * (1 - 2e-3 * s ** 2)    # final -2e-3
    out = conservation.summarise(group(d))
    assert out["mass"]["final"] == pytest.approx(1e-6, abs=ATOL)
    assert out["mass"]["max_abs"] == pytest.approx(1e-6, abs=ATOL)
    assert out["energy"]["final"] == pytest.approx(0.0, abs=ATOL)
    assert out["energy"]["max_abs"] == pytest.approx(1e-4, abs=ATOL)
    assert out["enstrophy"]["final"] == pytest.approx(-2e-3, abs=ATOL)
    assert out["enstrophy"]["max_abs"] == pytest.approx(2e-3, abs=ATOL)
    assert len(out["mass"]["series"]) == 101 and out["mass"]["series"][0] == 0.0
    assert out["time_days"][-1] == pytest.approx(5.0) and out["first_days"] == 0.0


def test_angular_momentum_drift_is_of_the_magnitude():
    d = syn.diagnostics(nsteps=3, lvec=(3.0, 4.0, 0.0))   # |L| = 5
    # Rotate L without changing |L| (drift 0), then grow it to |L| = 5.5 (drift 0.1).
    d["angular_momentum_x"] = np.array([3.0, 0.0, 3.3])
    d["angular_momentum_y"] = np.array([4.0, 0.0, 4.4])
    d["angular_momentum_z"] = np.array([0.0, 5.0, 0.0])
    out = conservation.summarise(group(d))
    assert out["angular_momentum"]["series"] == pytest.approx([0.0, 0.0, 0.1], abs=ATOL)


def test_nan_in_series_gives_nan_drift():
    d = syn.diagnostics()
    d["mass"][4] = np.nan
    out = conservation.summarise(group(d))
    assert np.isnan(out["mass"]["max_abs"])


def test_missing_diagnostic_variable_fails():
    d = syn.diagnostics()
    del d["enstrophy"]
    with pytest.raises(ValidationError, match="lacks enstrophy"):
        conservation.summarise(group(d))


def test_zero_initial_value_fails():
    with pytest.raises(ValidationError, match="initial value is zero"):
        conservation.drift(np.array([0.0, 1.0]))
