"""`validate report --models MODELS.toml` (issue 33, item 3): other models'
scores beside a campaign's sphsw and spectral rows, in the campaign report's
style (its CSS, sorting script, convergence tables and figures), rendered in
headless Chromium. Synthetic files only: on the reference's 1-degree grid
(scored at the same points, no solver needed), a campaign's metrics.json
made by the campaign's own convergence step.

The screenshot is kept as a test artifact: build/test-artifacts/models_report.png.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sphsw_validate.__main__ import main
from sphsw_validate.campaign import tables
from tests import synthetic as syn
from tests.test_convergence_any_model import DAY, reference_with_error, runs_on_its_grid
from tests.test_report import CHROMIUM, Page, check_resolves, render_in_chromium

REF_ERROR = 1e-5


def campaign_row(method, resolution, n, l2, core, ref):
    per = {"time_days": DAY, "l1_h": 0.8 * l2, "l2_h": l2, "linf_h": 3 * l2, "l2_wind": 2 * l2,
           "uncertainty_l2_h": REF_ERROR, "uncertainty_l1_h": REF_ERROR,
           "uncertainty_linf_h": REF_ERROR, "uncertainty_l2_wind": REF_ERROR}
    return {"case": "W2", "variant": "default", "variant_parameters": {"alpha": 0.0},
            "method": method, "resolution": resolution, "n": n, "days": DAY,
            "time_days": DAY, "per_time": [per], "core_seconds": core, "verdict": "PASS",
            "status": "PASS", "reference": ref, **{k: v for k, v in per.items()
                                                  if k != "time_days"}}


def metrics(path, ref):
    rows = [campaign_row("sph", "N2562", 2562, 4e-3, 3.0, ref),
            campaign_row("sph", "N10242", 10242, 1e-3, 15.0, ref),
            campaign_row("spectral", "T42", 42, 2e-4, 1.0, ref)]
    m = {"campaign": {"id": "standard-synthetic", "commit": "c" * 40, "tier": "standard"},
         "runs": rows, "convergence": tables.convergence_tables(rows)}
    path.write_text(json.dumps(m))
    return path


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("models")
    ref, values = reference_with_error(tmp / "ref.nc", REF_ERROR)
    runs = runs_on_its_grid(tmp, values, ("T42", "T85"), (8e-4, 2e-4))
    other = runs_on_its_grid(tmp, values, ("R2B4",), (5e-4,))[0]
    # a score saved from validate score, reported as it is
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(other),
                        "--reference", str(ref)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    (tmp / "other.json").write_text(p.stdout)
    (tmp / "campaign").mkdir()
    metrics(tmp / "campaign" / "metrics.json", "../ref.nc")
    manifest = tmp / "models.toml"
    manifest.write_text(f"""
campaign = "campaign/metrics.json"
title = "Two models beside sphsw"

[[model]]
name = "ModelA"
reference = "ref.nc"
case = "W2"

  [[model.run]]
  file = "{runs[0].name}"
  resolution = "T42"
  core_seconds = 2.0

  [[model.run]]
  file = "{runs[1].name}"
  resolution = "T85"
  core_seconds = 9.0

[[model]]
name = "ModelB"
case = "W2"

  [[model.run]]
  score = "other.json"
  resolution = "R2B4"
  core_seconds = 4.0
""")
    out = tmp / "report"
    code = main(["report", "--models", str(manifest), "--out", str(out)])
    assert code == 0
    return tmp, out


def test_the_models_rows_beside_the_campaigns(made):
    tmp, out = made
    for f in ("index.html", "index.md", "scores.json", "models.toml", "speed_error.png",
              "convergence.png"):
        assert (out / f).is_file(), f
    s = json.loads((out / "scores.json").read_text())
    (case,) = s["cases"]
    assert case["case"] == "W2" and case["notes"] == []     # the campaign's reference is ref.nc
    got = {(x["model"], x["resolution"]): x for x in case["lines"]}
    assert set(got) == {("sphsw (SPH)", "N2562"), ("sphsw (SPH)", "N10242"),
                        ("sphsw-spectral", "T42"), ("ModelA", "T42"), ("ModelA", "T85"),
                        ("ModelB", "R2B4")}
    # h (1 + eps) on the reference's points: l2(h) = eps to rounding (1e-12 relative)
    for key, eps in ((("ModelA", "T42"), 8e-4), (("ModelA", "T85"), 2e-4),
                     (("ModelB", "R2B4"), 5e-4)):
        assert abs(got[key]["l2_h"] - eps) <= 1e-12 * eps, key
        assert got[key]["floor"] == pytest.approx(2 * REF_ERROR, rel=1e-12)
        assert got[key]["reference"] == "ref.nc"
    assert got[("ModelA", "T85")]["core_seconds"] == 9.0
    assert got[("sphsw (SPH)", "N10242")]["l2_h"] == 1e-3      # as the metrics.json has it
    # ModelA's ladder T42 -> T85 on one grid: the labels' spacing, order log 4 / log(85/42)
    (conv,) = [t for t in s["convergence"] if t["method"] == "ModelA"]
    assert conv["spacing_from"].startswith("label")
    assert conv["tables"]["l2_h"]["least_squares_order"] == pytest.approx(
        np.log(4) / np.log(85 / 42), rel=1e-9)
    assert s["campaign_convergence"] and s["campaign_convergence"][0]["method"] == "sph"
    html = (out / "index.html").read_text()
    assert "ModelA" in html and "ModelB" in html and "sphsw-spectral" in html
    assert "campaign.css" not in html and "border-collapse" in html   # the campaign's CSS, inline
    md = (out / "index.md").read_text()
    assert "| 5 | **ModelA** | T42 | " in md and "| 5 | sphsw (SPH) | N10242 | " in md


def test_every_image_and_link_resolves(made):
    _, out = made
    page = Page()
    page.feed((out / "index.html").read_text())
    check_resolves(out, page)
    assert {"scores.json", "models.toml", "index.md", "#case-W2", "#speed"} <= set(page.links)


def test_another_reference_is_said(made, tmp_path):
    """The campaign's rows scored against another file than the models': the table
    says they are not like with like."""
    tmp, _ = made
    other_ref, _ = reference_with_error(tmp_path / "ref2.nc", 2 * REF_ERROR)
    m = metrics(tmp_path / "metrics.json", str(other_ref))
    out = tmp_path / "report"
    assert main(["report", "--models", str(tmp / "models.toml"), "--campaign", str(m),
                 "--out", str(out)]) == 0
    (case,) = json.loads((out / "scores.json").read_text())["cases"]
    assert any("another file: not like with like" in n for n in case["notes"])


@pytest.mark.parametrize("text, why", [
    ("[[model]]\nname = 'A'\n[[model.run]]\nfile = 'a.nc'\nscore = 'a.json'\n", "one of them"),
    ("[[model]]\nname = 'A'\ncolour = 'red'\n[[model.run]]\nfile = 'a.nc'\n", "unknown key"),
    ("title = 'x'\n", "no [[model]] table"),
    ("[[model]]\nname = 'A'\n[[model.run]]\nfile = 'missing.nc'\ncase = 'W2'\n"
     "reference = 'missing_ref.nc'\n", "missing"),
])
def test_a_bad_manifest_is_bad_input(tmp_path, capsys, text, why):
    (tmp_path / "m.toml").write_text(text)
    code = main(["report", "--models", str(tmp_path / "m.toml"), "--out", str(tmp_path / "r")])
    _, err = capsys.readouterr()
    assert code == 2 and why in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "r").exists()


def test_report_options_go_together(tmp_path, capsys):
    assert main(["report", "--campaign", "x.json"]) == 2
    assert "--campaign and --out go with --models" in capsys.readouterr().err
    assert main(["report", "m.json", "--models", "m.toml"]) == 2
    assert "not both" in capsys.readouterr().err


@pytest.mark.skipif(not CHROMIUM, reason="needs chromium (tests/install_dependencies.sh)")
def test_renders_in_headless_chromium(made, tmp_path):
    """As the campaign report's test: the page renders, the screenshot is not blank (a
    few per cent of its pixels far from white), the sorting script ran."""
    _, out = made
    dom = render_in_chromium(out, "models_report.png", tmp_path)
    assert "ModelA" in dom and 'title="sort"' in dom, "the page or its sorting script"
