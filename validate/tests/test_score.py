"""End to end: `python3 -m sphsw_validate score` on synthetic run and reference files."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sphsw_validate.files import reference
from sphsw_validate.__main__ import main
from sphsw_validate.errors import ValidationError
from tests import synthetic as syn

PROJECT_ROOT = Path(__file__).resolve().parents[2]
DAYS = [0, 1, 2, 3, 4, 5]
REQUIRED = ("l1_h", "l2_h", "linf_h", "l1_wind", "l2_wind", "linf_wind",
            "mass_drift", "energy_drift", "enstrophy_drift", "wall_seconds",
            "per_time", "verdict", "provenance")
# Norms of hemisphere perturbations are ratios of exact area sums (see
# test_norms): exact to rounding, 1e-12 relative.
RTOL = 1e-12


def w2_like(ntime):
    """A smooth zonal state: h = 1000 + 200 cos^2(lat), u = 20 cos(lat), v = 0."""
    th, _ = syn.lat_lon_mesh()
    h = np.broadcast_to(1000 + 200 * np.cos(th) ** 2, (ntime,) + th.shape).copy()
    u = np.broadcast_to(20 * np.cos(th), h.shape).copy()
    return {"h": h, "u": u, "v": np.zeros_like(h)}


def northern(shape):
    th, _ = syn.lat_lon_mesh()
    return np.broadcast_to(th > 0, shape)


def cli(capsys, *args):
    code = main(["score", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def ref(tmp_path):
    return syn.write(tmp_path / "ref.nc", DAYS, w2_like(len(DAYS)),
                     attrs={"method": "analytic"})


def run_file(tmp_path, fl=None, days=DAYS, name="run.nc", **attrs):
    fl = w2_like(len(days)) if fl is None else fl
    diag = syn.diagnostics(days=days[-1], h_min=1000, h_max=1200)
    return syn.write(tmp_path / name, days, fl, attrs=syn.run_attrs(**attrs), diag=diag)


def test_identical_files_score_zero(tmp_path, capsys, ref):
    code, out, err = cli(capsys, run_file(tmp_path), "--reference", ref)
    assert code == 0 and err == ""
    r = json.loads(out)
    for key in REQUIRED:
        assert key in r
    for key in ("l1_h", "l2_h", "linf_h", "l1_wind", "l2_wind", "linf_wind"):
        assert r[key] == 0.0
    assert r["l1_zeta"] is None            # the reference has no zeta
    assert r["mass_drift"] == 0.0 and r["energy_drift"] == 0.0
    assert r["verdict"] == "PASS" and r["reasons"] == []
    assert r["time_days"] == 5.0 and len(r["per_time"]) == len(DAYS)
    assert r["wall_seconds"] == 12.5 and r["core_seconds"] == 25.0 and r["steps"] == 10
    assert r["provenance"]["git_commit"] == "abc123"
    assert r["height_measure"] == "h"


def test_hand_computable_error_at_the_last_time(tmp_path, capsys, ref):
    fl = w2_like(len(DAYS))
    n = northern(fl["h"][-1].shape)
    ref_h = fl["h"][-1].copy()
    fl["h"][-1] = np.where(n, 2 * ref_h, ref_h)        # |h - hT| = hT on the north
    fl["u"][-1] = np.where(n, -fl["u"][-1], fl["u"][-1])  # |v - vT| = 2 |vT| on the north
    r = json.loads(cli(capsys, run_file(tmp_path, fl), "--reference", ref)[1])
    # With hT = 1000 + 200 cos^2: l1 = I_N[hT] / I[hT] = 1/2 by symmetry,
    # l2 = sqrt(I_N[hT^2] / I[hT^2]) = sqrt(1/2), linf = max hT / max hT = 1.
    assert r["l1_h"] == pytest.approx(0.5, rel=RTOL)
    assert r["l2_h"] == pytest.approx(np.sqrt(0.5), rel=RTOL)
    assert r["linf_h"] == pytest.approx(1.0, rel=RTOL)
    # Wind: 2 |vT| on the north: l1 = 1, l2 = sqrt(2), linf = 2.
    assert r["l1_wind"] == pytest.approx(1.0, rel=RTOL)
    assert r["l2_wind"] == pytest.approx(np.sqrt(2.0), rel=RTOL)
    assert r["linf_wind"] == pytest.approx(2.0, rel=RTOL)
    assert r["per_time"][0]["l1_h"] == 0.0
    r0 = json.loads(cli(capsys, run_file(tmp_path, fl), "--reference", ref, "--time-days", 0)[1])
    assert r0["l1_h"] == 0.0 and len(r0["per_time"]) == 1


def test_zeta_and_topography(tmp_path, capsys):
    fl = w2_like(2)
    th, _ = syn.lat_lon_mesh()
    fl["zeta"] = np.broadcast_to(1e-5 * np.sin(th), fl["h"].shape).copy()
    hs = 100.0 * np.cos(th) ** 2
    ref = syn.write(tmp_path / "ref.nc", [0, 5], fl, hs=hs)
    run = dict(fl, zeta=2 * fl["zeta"])
    r = json.loads(cli(capsys, syn.write(tmp_path / "run.nc", [0, 5], run, hs=hs,
                                         attrs=syn.run_attrs(), diag=syn.diagnostics()),
                       "--reference", ref)[1])
    assert r["l1_zeta"] == pytest.approx(1.0, rel=RTOL) and r["l1_h"] == 0.0
    assert r["height_measure"] == "h+hs"
    # A run that gives a depth and no topography is scored depth against the
    # reference's depth (nothing added that the file does not have), and says so.
    no_hs = syn.write(tmp_path / "nohs.nc", [0, 5], dict(fl, h=fl["h"] * 1.01),
                      attrs=syn.run_attrs(), diag=syn.diagnostics())
    code, out, err = cli(capsys, no_hs, "--reference", ref)
    r = json.loads(out)
    assert code == 0 and r["height_measure"] == "h"
    assert r["l1_h"] == pytest.approx(0.01, rel=1e-12)   # 1 % of the depth, not of h + hs
    assert any("gives a depth and no topography" in n for n in r["notes"])
    # A topography in the run only cannot be compared.
    no_ref_hs = syn.write(tmp_path / "nohsref.nc", [0, 5], fl)
    run_hs = syn.write(tmp_path / "runhs.nc", [0, 5], fl, hs=hs, attrs=syn.run_attrs(),
                       diag=syn.diagnostics())
    code, out, err = cli(capsys, run_hs, "--reference", no_ref_hs)
    assert code == 2 and out == "" and "topography" in err


def test_nan_in_run_fails_loudly(tmp_path, capsys, ref):
    fl = w2_like(len(DAYS))
    fl["h"][3, 90, 180] = np.nan
    code, out, err = cli(capsys, run_file(tmp_path, fl), "--reference", ref, "--time-days", 3)
    r = json.loads(out)                   # strict JSON: NaN became null
    assert code == 1 and r["verdict"] == "FAIL"
    assert r["l1_h"] is None and r["linf_h"] is None
    assert any("NaN/Inf" in x and "h: 1 non-finite" in x for x in r["reasons"])


def test_nan_in_reference_only_fails(tmp_path, capsys):
    fl = w2_like(len(DAYS))
    fl["v"][5, 0, 0] = np.nan
    ref = syn.write(tmp_path / "ref.nc", DAYS, fl)
    code, out, _ = cli(capsys, run_file(tmp_path), "--reference", ref)
    r = json.loads(out)
    assert code == 1 and r["verdict"] == "FAIL" and r["l1_wind"] is None
    assert any(str(ref) in x for x in r["reasons"])


def test_run_time_missing_from_reference_is_an_error(tmp_path, capsys):
    ref = syn.write(tmp_path / "ref.nc", [0, 1, 2], w2_like(3))
    code, out, err = cli(capsys, run_file(tmp_path), "--reference", ref)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "no output at day 3" in err


def test_missing_variable_and_missing_file(tmp_path, capsys, ref):
    fl = w2_like(len(DAYS))
    del fl["v"]
    code, out, err = cli(capsys, run_file(tmp_path, fl), "--reference", ref)
    assert code == 2 and out == "" and "no variable 'v'" in err
    code, out, err = cli(capsys, run_file(tmp_path), "--reference", tmp_path / "nope.nc")
    assert code == 2 and out == "" and "no such file" in err and err.count("\n") == 1


def test_unfinished_and_no_diagnostics(tmp_path, capsys, ref):
    r = json.loads(cli(capsys, run_file(tmp_path, w2_like(3), days=[0, 1, 2]),
                       "--reference", ref)[1])
    assert r["verdict"] == "FAIL" and "did not finish" in r["reasons"][0]
    no_diag = syn.write(tmp_path / "nd.nc", DAYS, w2_like(6), attrs=syn.run_attrs())
    r = json.loads(cli(capsys, no_diag, "--reference", ref)[1])
    assert r["verdict"] == "FAIL" and r["mass_drift"] is None
    spectral = syn.write(tmp_path / "sp.nc", DAYS, w2_like(6),
                         attrs=syn.run_attrs(method="spectral", resolution="T42"))
    r = json.loads(cli(capsys, spectral, "--reference", ref)[1])
    assert r["verdict"] == "PASS" and r["notes"]


def test_reference_lookup(tmp_path, capsys):
    data = tmp_path / "reference" / "data"
    data.mkdir(parents=True)
    syn.write(data / "W2.nc", DAYS, w2_like(6), attrs={"alpha": 0.0})
    syn.write(data / "W2_alpha0.05.nc", DAYS, w2_like(6), attrs={"alpha": 0.05})
    w5 = syn.write(data / "W5_T213.nc", DAYS, w2_like(6), attrs={"case": "W5", "method": "spectral"})
    syn.write(data / "W2_alpha0.05_sph.nc", DAYS, w2_like(6), attrs={"alpha": 0.05, "method": "sph"})
    root = tmp_path / "reference"
    assert reference.find({"case": "W2", "alpha": 0.05}, root) == data / "W2_alpha0.05.nc"
    assert reference.find({"case": "W2", "alpha": 0.0}, root) == data / "W2.nc"
    assert reference.find({"case": "w5", "alpha": 0.0}, root) == w5
    with pytest.raises(ValidationError, match="no reference for W2 alpha=0.7"):
        reference.find({"case": "W2", "alpha": 0.7}, root)
    with pytest.raises(ValidationError, match="no reference for W6"):
        reference.find({"case": "W6"}, root)
    # Alpha only in the file name: matched to the printed precision (4 decimals).
    import netCDF4
    odd = syn.write(data / "W2_alpha1.5208.nc", DAYS, w2_like(6))
    with netCDF4.Dataset(odd, "a") as ds:
        ds.delncattr("alpha")
    assert reference.find({"case": "W2", "alpha": np.pi / 2 - 0.05}, root) == odd
    # Two matches: ambiguous, unless the run's times pick one.
    syn.write(data / "W2_alpha0.05_days10.nc", [0, 10], w2_like(2), attrs={"alpha": 0.05})
    with pytest.raises(ValidationError, match="several references"):
        reference.find({"case": "W2", "alpha": 0.05}, root)
    assert reference.find({"case": "W2", "alpha": 0.05}, root, run_days=[10.0]) == \
        data / "W2_alpha0.05_days10.nc"
    # Through the CLI, with --reference-dir.
    run = run_file(tmp_path, alpha=0.0)
    code, out, _ = cli(capsys, run, "--reference-dir", root)
    assert code == 0 and json.loads(out)["reference"] == str(data / "W2.nc")


def test_convergence_command(tmp_path, capsys, ref):
    paths = []
    for n in (2562, 10242, 40962):
        fl = w2_like(len(DAYS))
        fl["h"] += 1e5 / n          # error ~ 1/N = dx^2: second order
        paths.append(run_file(tmp_path, fl, name=f"N{n}.nc", resolution=f"N{n}"))
    code = main(["convergence", *map(str, paths), "--reference", str(ref)])
    t = json.loads(capsys.readouterr()[0])
    assert code == 0 and t["pass"] and t["case"] == "W2"
    # Constant offsets c/N give l2 = (c/N) / rms(hT) exactly: order 2 to rounding.
    assert t["least_squares_order"] == pytest.approx(2.0, abs=1e-9)


def test_real_command_line_from_project_root(tmp_path, ref):
    """The command the README gives, as a separate process."""
    ok = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(run_file(tmp_path)),
                         "--reference", str(ref)], cwd=PROJECT_ROOT, capture_output=True, text=True)
    assert ok.returncode == 0 and json.loads(ok.stdout)["verdict"] == "PASS"
    bad = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(tmp_path / "absent.nc")],
                         cwd=PROJECT_ROOT, capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip().count("\n") == 0 and "no such file" in bad.stderr
    help_ = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", "--help"],
                           cwd=PROJECT_ROOT, capture_output=True, text=True)
    assert help_.returncode == 0 and "--reference" in help_.stdout


@pytest.mark.parametrize("run_attrs, ref_attrs, message", [
    ({"case": "W2"}, {"case": "W3"}, "is case W2, its reference"),
    ({"case": "W2", "alpha": 0.05}, {"case": "W2", "alpha": 0.0}, "alpha=0.05, its reference"),
    ({"case": "W2", "alpha": 1.5707963267948966}, {"case": "W2"}, "alpha=1.57"),
    ({"case": "GAL", "perturbed": 1}, {"case": "GAL", "perturbed": 0}, "perturbed=1"),
])
def test_run_of_another_case_or_variant_is_bad_input(tmp_path, capsys, run_attrs, ref_attrs,
                                                     message):
    """Issue 13, defect 8: a W2 run against a W3 reference (or another alpha) is exit 2,
    one line naming both, nothing on stdout; the files are left as they were."""
    ref = syn.write(tmp_path / "ref.nc", DAYS, w2_like(len(DAYS)),
                    attrs={"method": "analytic", "alpha": 0.0, **ref_attrs})
    run = run_file(tmp_path, **run_attrs)
    before = {p: p.read_bytes() for p in (ref, run)}
    code, out, err = cli(capsys, run, "--reference", ref)
    assert code == 2 and out == "", (code, out, err)
    assert err.startswith("validate: ") and message in err and err.count("\n") == 1, err
    assert {p: p.read_bytes() for p in (ref, run)} == before


def test_same_case_and_variant_scores(tmp_path, capsys, ref):
    code, out, _ = cli(capsys, run_file(tmp_path, alpha=1e-12), "--reference", ref)
    assert code == 0 and json.loads(out)["l2_h"] == 0.0
