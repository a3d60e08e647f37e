"""The uncertainty beside each norm (validate/sphsw_validate/metrics/uncertainty.py): the
reference's own error from its group error_estimate, zero for an analytic
reference, unknown (None, with a note) for a spectral one without it, and
the at-reference-accuracy flag at twice the combined uncertainty."""

import json

import netCDF4
import numpy as np

from sphsw_validate.__main__ import main
from tests import synthetic as syn
from tests.test_score import DAYS, northern, run_file, w2_like


def score(capsys, run, ref):
    code = main(["score", str(run), "--reference", str(ref)])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def spectral_reference(path, estimate_l2_h=None):
    """A W2-like spectral reference; with an error_estimate group (every norm
    of every quantity 'estimate_l2_h' times its position, to tell them apart)."""
    syn.write(path, DAYS, w2_like(len(DAYS)), attrs={"method": "spectral", "resolution": "T85"})
    if estimate_l2_h is not None:
        with netCDF4.Dataset(path, "a") as f:
            g = f.createGroup("error_estimate")
            g.createDimension("time", len(DAYS))
            g.createVariable("days", "f8", ("time",))[:] = DAYS
            for k, key in enumerate(f"{q}_{n}" for q in ("h", "wind", "zeta") for n in ("l1", "l2", "linf")):
                g.createVariable(key, "f8", ("time",))[:] = estimate_l2_h * (k + 1) * (1 + np.arange(len(DAYS)))
    return path


def perturbed_run(tmp_path, relative):
    """A run whose h differs from the reference by 'relative' on the northern
    hemisphere at the last day: l2(h) = relative * sqrt(north share)."""
    fl = w2_like(len(DAYS))
    n = northern(fl["h"][-1].shape)
    fl["h"][-1] = np.where(n, (1 + relative) * fl["h"][-1], fl["h"][-1])
    return run_file(tmp_path, fl)


def test_analytic_reference_has_no_error_and_any_error_is_above_it(tmp_path, capsys):
    ref = syn.write(tmp_path / "ref.nc", DAYS, w2_like(len(DAYS)), attrs={"method": "analytic"})
    r = score(capsys, perturbed_run(tmp_path, 1e-6), ref)
    assert r["reference_error_l2_h"] == 0.0 and r["interpolation_error_l2_h"] == 0.0
    assert r["uncertainty_l2_h"] == 0.0
    assert r["l2_h"] > 0 and r["at_reference_accuracy_h"] is False


def test_the_reference_estimate_at_the_scored_day_is_reported_and_flags_the_run(tmp_path, capsys):
    # Estimated l2(h) error of the reference at day 5 (the sixth day): 1e-6 * 2 * 6.
    ref = spectral_reference(tmp_path / "ref.nc", estimate_l2_h=1e-6)
    expected = 1e-6 * 2 * 6
    close = score(capsys, perturbed_run(tmp_path, 1e-5), ref)   # l2 ~ 0.75e-5 < 2 * 1.2e-5
    assert np.isclose(close["reference_error_l2_h"], expected, rtol=1e-12)
    assert np.isclose(close["uncertainty_l2_h"], expected, rtol=1e-12)
    assert close["l2_h"] < 2 * expected and close["at_reference_accuracy_h"] is True
    far = score(capsys, perturbed_run(tmp_path, 1e-4), ref)     # l2 ~ 0.75e-4 > 2 * 1.2e-5
    assert far["l2_h"] > 2 * expected and far["at_reference_accuracy_h"] is False
    # per_time carries the estimate of each day: day 0 is the first row.
    assert np.isclose(far["per_time"][0]["reference_error_l2_h"], 1e-6 * 2 * 1, rtol=1e-12)


def test_a_spectral_reference_without_an_estimate_says_so(tmp_path, capsys):
    ref = spectral_reference(tmp_path / "ref.nc")
    r = score(capsys, perturbed_run(tmp_path, 1e-5), ref)
    assert r["reference_error_l2_h"] is None and r["uncertainty_l2_h"] is None
    assert r["at_reference_accuracy_h"] is None
    assert any("carries no error estimate" in n for n in r["notes"])
    assert r["verdict"] == "PASS"  # validity is not accuracy
