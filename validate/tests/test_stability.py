import numpy as np

from sphsw_validate.files import fields
from sphsw_validate.metrics import stability
from tests import synthetic as syn


def read(tmp_path, name="r.nc", days=(0, 1, 2, 3, 4, 5), fl=None, attrs=None, diag="default"):
    fl = syn.constant_fields(len(days)) if fl is None else fl
    diag = syn.diagnostics(days=days[-1]) if diag == "default" else diag
    return fields.read(syn.write(tmp_path / name, days, fl, attrs=attrs or syn.run_attrs(),
                                 diag=diag))


def test_healthy_run_is_stable(tmp_path):
    s = stability.assess(read(tmp_path))
    assert s["stable"] and s["finished"] is True and s["finite"] and s["reasons"] == []


def test_unfinished_by_run_days(tmp_path):
    s = stability.assess(read(tmp_path, days=(0, 1, 2)))   # run_days = 5
    assert not s["stable"] and s["finished"] is False


def test_completed_attribute_wins(tmp_path):
    s = stability.assess(read(tmp_path, attrs=syn.run_attrs(completed=0)))
    assert s["finished"] is False and not s["stable"]


def test_finished_against_reference_when_no_attributes(tmp_path):
    attrs = syn.run_attrs()
    del attrs["run_days"]
    run = read(tmp_path, days=(0, 1, 2), attrs=attrs)
    ref = fields.read(syn.write(tmp_path / "ref.nc", [0, 1, 2, 3, 4, 5], syn.constant_fields(6)))
    assert stability.assess(run, ref)["finished"] is False
    assert stability.assess(run)["finished"] is None     # unknown, reported, not a failure
    assert stability.assess(run)["stable"]


def test_nan_in_run_only_or_reference_only_fails(tmp_path):
    fl = syn.constant_fields(6)
    fl["u"][5, 0, 0] = np.nan
    bad_run = read(tmp_path, "bad.nc", fl=fl)
    good_run = read(tmp_path, "good.nc")
    ref = fields.read(syn.write(tmp_path / "ref.nc", range(6), syn.constant_fields(6)))
    fl = syn.constant_fields(6)
    fl["h"][2, 1, 1] = np.inf
    bad_ref = fields.read(syn.write(tmp_path / "badref.nc", range(6), fl))
    for s in (stability.assess(bad_run, ref), stability.assess(good_run, bad_ref)):
        assert not s["stable"] and not s["finite"]
        assert any("NaN/Inf" in r for r in s["reasons"])


def test_nan_in_particles_only_fails(tmp_path):
    import netCDF4
    run = read(tmp_path)
    with netCDF4.Dataset(run.path, "a") as ds:
        ds["particles"]["h"][0, 3] = np.nan
    s = stability.assess(fields.read(run.path))
    assert not s["stable"] and "particles/h" in s["reasons"][0]


def test_non_positive_depth_fails_but_not_for_tracers(tmp_path):
    d = syn.diagnostics()
    d["h_min"][-1] = -1.0
    s = stability.assess(read(tmp_path, "neg.nc", diag=d))
    assert not s["stable"] and "h_min" in s["reasons"][0]
    w1 = stability.assess(read(tmp_path, "w1.nc", diag=d, attrs=syn.run_attrs(case="W1")))
    assert w1["stable"] and w1["h_lower_bound"] is None


def test_blow_up_fails(tmp_path):
    d = syn.diagnostics()
    d["h_max"][-1] = 2 * 1100.0   # doubled from the initial 1100: over 1.5x
    s = stability.assess(read(tmp_path, diag=d))
    assert not s["stable"] and "exceeds" in s["reasons"][0]
    d["h_max"][-1] = 1.2 * 1100.0  # 20 % growth: large, but not a blow-up
    assert stability.assess(read(tmp_path, "ok.nc", diag=d))["stable"]


def test_finished_by_the_solvers_days_attribute(tmp_path):
    # The solver's run command writes the requested length as global `days`.
    attrs = syn.run_attrs(days=5.0)
    del attrs["run_days"]
    assert stability.assess(read(tmp_path, "a.nc", attrs=attrs))["finished"] is True
    assert stability.assess(read(tmp_path, "b.nc", days=(0, 1), attrs=attrs))["finished"] is False
