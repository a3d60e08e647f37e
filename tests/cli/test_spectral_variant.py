"""sphsw-spectral runs a catalog variant of other case parameters (W2's
"u0 doubled") when named with --variant, as sphsw run and sphsw reference
do: the full tier schedules the spectral model for every variant of a case
with a [spectral] table, and before --variant existed those runs stopped
with a usage error."""
import json
import subprocess

import netCDF4

from conftest import ROOT

DOUBLED_REFERENCE = ROOT / "reference" / "analytic" / "W2_alpha0_u0_doubled.nc"


def spectral_w2(spectral, out, *extra):
    subprocess.run([spectral, "run", "-q", "--case", "W2", *extra, "--truncation", "42", "--days", "1",
                    "--out", str(out)], check=True, timeout=300)


def l2_h(path, reference):
    p = subprocess.run([str(ROOT / "validate" / "sphsw-validate"), "score", str(path), "--reference", str(reference),
                        "--time-days", "1"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode in (0, 1), p.stderr
    return json.loads(p.stdout)["l2_h"]


def test_the_variant_runs_its_parameters(spectral, tmp_path):
    doubled, standard = tmp_path / "doubled.nc", tmp_path / "standard.nc"
    spectral_w2(spectral, doubled, "--variant", "u0 doubled")
    spectral_w2(spectral, standard)
    with netCDF4.Dataset(doubled) as d, netCDF4.Dataset(standard) as s, netCDF4.Dataset(DOUBLED_REFERENCE) as r:
        assert d.getncattr("variant") == "u0 doubled"
        assert "variant" not in s.ncattrs()
        assert d.getncattr("u0") == r.getncattr("u0") == 2 * s.getncattr("u0")
    # W2 is a steady state the spectral model represents exactly (h is of
    # degree 2 in sin(lat), the stream function of degree 1): the stored
    # T42 runs of the campaign score 5.6e-15 at day 5, so 1e-10 leaves four
    # orders for round-off growth and still fails any other flow.
    assert l2_h(doubled, DOUBLED_REFERENCE) < 1e-10
    # What the model ran when it ignored the variant, the catalog's standard
    # W2, is far from that reference (validate score refuses the pair, the
    # variants differing): its depth differs by more than 1 % somewhere, so
    # the bound above tells the two flows apart.
    with netCDF4.Dataset(standard) as s, netCDF4.Dataset(DOUBLED_REFERENCE) as r:
        days = list(r.variables["time"][:] / 86400.0)
        h_ref = r.variables["h"][days.index(1.0)]
        h_standard = s.variables["h"][-1]
        assert abs(h_standard - h_ref).max() > 1e-2 * abs(h_ref).max()


def test_an_unknown_variant_is_bad_input(spectral, tmp_path):
    out = tmp_path / "x.nc"
    p = subprocess.run([spectral, "run", "--case", "W2", "--variant", "no such", "--truncation", "21", "--days", "1",
                        "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2
    assert "has no variant 'no such'" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert not out.exists()
