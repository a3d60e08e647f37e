"""End to end: the campaign runner on two tiny cases, its report, and the
norms of metrics.json against an independent recomputation from the files.

Needs the solver (build/solver/sphsw; .ci/run and tests/run_all.sh build it
first); skipped with a message if it is not built. About 20-40 s.
"""

from __future__ import annotations

import csv
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

from sphsw_validate.campaign import catalog, plan, run_status  # noqa: E402
from sphsw_validate.campaign.planned_run import Run, variant_slug  # noqa: E402
from sphsw_validate.metrics import verdict  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SPHSW = ROOT / "build" / "solver" / "sphsw"

pytestmark = pytest.mark.skipif(not SPHSW.exists(),
                                reason=f"{SPHSW} not built (bash tests/build.sh builds it)")

TINY_TIER = """
[tiers.tiny]
description = "two tiny cases for the end-to-end test"
variants = "first"
ladder = [642]
days = 0.2
spectral = []
schemes = ["paper"]
"""


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("campaign")
    tiers = tmp / "tiers.toml"
    tiers.write_text(TINY_TIER)
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny", "--tiers", str(tiers),
           "--cases", "W2,LSB", "--jobs", "1", "--out", str(tmp / "runs"),
           "--report-dir", str(tmp / "reports"), "--campaign-id", "test", "--no-spectral"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    return tmp, p, cmd


def test_report_and_metrics_exist_and_agree(smoke):
    tmp, p, _ = smoke
    rep = tmp / "reports" / "test"
    for name in ("metrics.json", "metrics.csv", "index.md", "index.html", "map_W2.png",
                 "map_LSB.png", "conservation.png", "speed_error.png"):
        assert (rep / name).is_file(), name
    for png in rep.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    m = json.loads((rep / "metrics.json").read_text())
    assert {r["case"] for r in m["runs"]} == {"W2", "LSB"}
    # the default's two runs judged, the paper scheme's two beside them measured
    assert m["overall"] == {"status": "PASS", "run_counts": {"PASS": 2}, "failing_cases": [],
                            "measured_run_counts": {"PASS": 2}}
    assert "Overall: **PASS**" in (rep / "index.md").read_text()
    assert all(r["status"] == "PASS" and r["resolution"] == "N642" for r in m["runs"])
    md = (rep / "index.md").read_text()
    html = (rep / "index.html").read_text()
    # every run's l2(h) as printed in the report is metrics.json's
    for r in m["runs"]:
        cell = f"{r['l2_h']:.3e}"
        series = "SPH paper" if r["scheme"] else "SPH remapped"
        assert re.search(rf"\| {r['case']} \| {re.escape(r['variant'])} \| {series} \| N642 \|.*{cell}", md)
        assert cell in html
    for s in m["cases"]:
        if s["status"] != "SKIP":
            assert f"| {s['case']} | **{s['status']}** |" in md
    # the CSV has one row per run with the same numbers
    rows = list(csv.DictReader(open(rep / "metrics.csv")))
    assert len(rows) == len(m["runs"])
    for row, r in zip(rows, m["runs"]):
        assert row["case"] == r["case"] and float(row["l2_h"]) == r["l2_h"]
        assert row["status"] == r["status"]
    assert m["campaign"]["commit"] in md and "Provenance" in md
    assert "data:image/png;base64," in html  # self-contained
    assert "PASS:" in p.stdout and "W2" in p.stdout and "report:" in p.stdout


def test_the_paper_scheme_runs_beside_the_default_measured_not_judged(smoke):
    """Issue 34: the tier's `schemes` runs `sphsw run --scheme paper` in its own
    folders, scored, in the speed plot as its own series, never judged."""
    tmp, _, _ = smoke
    rep = tmp / "reports" / "test"
    m = json.loads((rep / "metrics.json").read_text())
    paper = [r for r in m["runs"] if r["scheme"] == "paper"]
    default = [r for r in m["runs"] if r["scheme"] is None]
    assert len(paper) == len(default) == 2
    for r in paper:
        assert r["judged"] is False and r["status"] == "PASS" and r["l2_h"] > 0
        assert "--scheme paper" in r["command"] and Path(r["run_folder"]).parent.name == "paper"
        assert r["provenance"]["scheme"] == "paper" and r["thresholds"] == {}
        with netCDF4.Dataset(rep / r["run_file"]) as d:
            assert d.getncattr("scheme") == "paper" and int(d.getncattr("remap_every")) == 0
    for r in default:
        assert r["judged"] is True and "--scheme" not in r["command"]
        assert r["provenance"]["scheme"] == "remapped"
    from sphsw_validate.report import figures
    series = {k for p in figures.speed_points(m["runs"]).values() for k in p["methods"]}
    assert series == {"SPH remapped", "SPH paper"}
    md = (rep / "index.md").read_text()
    assert "## Schemes" in md and "| W2 | alpha=0 | paper | N642 |" in md
    assert "PASS (measured)" in md and "not a purely Lagrangian" in md


def test_rerun_skips_finished_runs(smoke):
    tmp, _, cmd = smoke
    before = {f: f.stat().st_mtime_ns for f in (tmp / "runs").rglob("run.nc")}
    p = subprocess.run(cmd + ["--no-report"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert "(reused)" in p.stdout and "  run   " not in p.stdout
    assert {f: f.stat().st_mtime_ns for f in (tmp / "runs").rglob("run.nc")} == before


def _recompute(run_path, ref_path, day):
    """Williamson's normalised norms from the raw files, without validate's readers."""
    with netCDF4.Dataset(run_path) as a, netCDF4.Dataset(ref_path) as b:
        lat_b = np.radians(np.asarray(a["lat_bnds"][:], float))
        lon_b = np.radians(np.asarray(a["lon_bnds"][:], float))
        area = 6.37122e6 ** 2 * np.outer(np.sin(lat_b[:, 1]) - np.sin(lat_b[:, 0]),
                                         lon_b[:, 1] - lon_b[:, 0])
        i = int(np.argmin(np.abs(a["time"][:] / 86400.0 - day)))
        j = int(np.argmin(np.abs(b["time"][:] / 86400.0 - day)))

        def get(d, name, k):
            x = np.asarray(d[name][k], float)
            return x

        hs_a = np.asarray(a["hs"][:], float) if "hs" in a.variables else 0.0
        hs_b = np.asarray(b["hs"][:], float) if "hs" in b.variables else 0.0
        h, ht = get(a, "h", i) + hs_a, get(b, "h", j) + hs_b
        du = get(a, "u", i) - get(b, "u", j)
        dv = get(a, "v", i) - get(b, "v", j)
        vt = np.hypot(get(b, "u", j), get(b, "v", j))
        dvec = np.hypot(du, dv)

        def integral(q):
            return float(np.sum(q * area))
        return {
            "l1_h": integral(np.abs(h - ht)) / integral(np.abs(ht)),
            "l2_h": math.sqrt(integral((h - ht) ** 2) / integral(ht ** 2)),
            "linf_h": float(np.max(np.abs(h - ht)) / np.max(np.abs(ht))),
            "l1_wind": integral(dvec) / integral(vt),
            "l2_wind": math.sqrt(integral(dvec ** 2) / integral(vt ** 2)),
            "linf_wind": float(np.max(dvec) / np.max(vt)),
        }


def test_metrics_norms_agree_with_independent_recomputation(smoke):
    tmp, _, _ = smoke
    rep = tmp / "reports" / "test"
    m = json.loads((rep / "metrics.json").read_text())
    checked = 0
    for r in m["runs"]:
        for p in r["per_time"]:
            # paths in metrics.json are relative to its folder (docs/user/file_contract.md)
            want = _recompute(rep / r["run_file"], rep / r["reference"], p["time_days"])
            for k, v in want.items():
                assert p[k] == pytest.approx(v, rel=1e-10, abs=0), (r["case"], k)
                checked += 1
        for k in ("l1_h", "l2_h", "linf_h", "l2_wind"):
            assert r[k] == r["per_time"][-1][k]
    assert checked >= 12


def test_tiers_file_plans_every_available_case():
    entries = catalog.load(SPHSW)
    tiers = plan.load_tiers()
    assert {"smoke", "standard", "full"} <= set(tiers)
    runs, skipped = plan.plan(entries, tiers["smoke"], Path("/nonexistent"), None, False)
    avail = {c["id"] for c in entries if c["available"]}
    assert {r.case for r in runs} == avail
    assert {s["case"] for s in skipped if not s.get("scheme")} == {c["id"] for c in entries} - avail
    # the paper scheme beside the default on every case but the forced W4
    # (sphsw refuses a summation depth with a depth source), which says why
    assert [(s["case"], s["scheme"]) for s in skipped if s.get("scheme")] == [("W4", "paper")]
    assert {r.case for r in runs if r.scheme == "paper"} == avail - {"W4"}
    for r in runs:   # smallest rung, first output day
        c = catalog.entry(entries, r.case)
        assert r.n == c["ladder"][0]
        assert r.days == c["variants"][0]["output_days"][0]
        variant_folder = r.folder.parent.parent if r.scheme else r.folder.parent
        assert variant_folder.name == c["variants"][0]["slug"]
        assert r.folder.parent.name == r.scheme or not r.scheme

    # the same folder names from a solver whose catalog JSON has no slug yet
    for c in entries:
        for v in c["variants"]:
            assert variant_slug({k: x for k, x in v.items() if k != "slug"}) == v["slug"]
    std, _ = plan.plan(entries, tiers["standard"], Path("/nonexistent"), None, False)
    for cid in avail:
        assert len({r.n for r in std if r.case == cid}) == 3
        # the paper scheme's ladder is the default's, rung for rung and day for day
        if cid != "W4":
            assert sorted((r.n, r.days) for r in std if r.case == cid and r.scheme == "paper") \
                == sorted((r.n, r.days) for r in std if r.case == cid and r.method == "sph"
                          and r.scheme is None)
    # the spectral model as a second method exactly where the catalog says it runs
    with_spectral, _ = plan.plan(entries, tiers["smoke"], Path("/nonexistent"), None, True)
    assert {r.case for r in with_spectral if r.method == "spectral"} == \
        {c["id"] for c in entries if c["available"] and c["spectral"]} == {"W2", "W5", "W6", "GAL", "LSB"}


def test_catalog_is_the_solvers_reading():
    entries = catalog.load(SPHSW)
    w1, gal = catalog.entry(entries, "w1"), catalog.entry(entries, "GAL")
    assert w1["solver"] == {"eta": 1.0} and w1["physics"]["momentum"] is False
    # the forcing switch, data for the verdict's note (validate/sphsw_validate/campaign/run_status.py)
    assert {c["id"] for c in entries if c["physics"]["forcing"]} == {"W4"}
    assert [v["days"] for v in gal["variants"]] == [5, 6]
    assert gal["variants"][1]["output_days"] == [4, 5, 6] and gal["variants"][1]["perturbed"] is True
    assert gal["spectral"] == {"dissipation": "diffusion", "coefficient": 1e5, "scheme": "si-leapfrog"}
    # issue 32: the unperturbed jet's spectral runs are inviscid, W5's use RK4
    assert gal["variants"][0]["spectral"]["dissipation"] == "none" and "spectral" not in gal["variants"][1]
    assert catalog.entry(entries, "W5")["spectral"]["scheme"] == "rk4" and gal["saturates"] == {}
    assert catalog.entry(entries, "W7")["available"] is False
    with pytest.raises(Exception, match="unknown case"):
        catalog.entry(entries, "W99")
    with pytest.raises(Exception, match="failed"):
        catalog.load(SPHSW, "/nonexistent")


def test_runs_give_no_solver_settings_the_solver_applies_them(tmp_path):
    """The catalog's [solver] table (W1's eta) is applied once, by the solver:
    the campaign's command does not pass it, and the run file records it."""
    from sphsw_validate.campaign import execute
    entries = catalog.load(SPHSW)
    runs, _ = plan.plan(entries, {"variants": "first", "ladder": [642], "days": 0.05},
                        tmp_path, ["W1"], False)
    runner = execute.Runner(SPHSW, None, 1, False, lambda s: None)
    assert "--eta" not in runner.command(runs[0], runs[0].run_file)
    assert runner.run(runs[0])["exit_status"] == 0
    with netCDF4.Dataset(runs[0].run_file) as d:
        assert float(d.getncattr("eta")) == 1.0
        assert d.getncattr("catalog_solver_settings") == "eta = 1.000000"
        assert int(d.getncattr("completed")) == 1 and float(d.getncattr("run_days")) == 0.05


def _variant(days=5):
    return {"name": "default", "slug": "default", "days": days, "output_days": [days],
            "reference": "analytic"}


def test_expected_failure_and_thresholds():
    c = {"id": "X", "thresholds": {"particles": 642, "l2_h": 1e-3, "expected_failure": "why"}}
    v = _variant()
    r = Run("X", v, "sph", 642, 5.0, [5.0], Path("/x"), "analytic", c)
    assert run_status.thresholds_for(r) == ({"l2_h": 1e-3}, None)
    assert run_status.expected_failure(r) == "why"
    r2 = Run("X", v, "sph", 2562, 5.0, [5.0], Path("/x"), "analytic", c)
    assert run_status.thresholds_for(r2)[1] == "thresholds at N642"
    r3 = Run("X", v, "sph", 642, 2.0, [2.0], Path("/x"), "analytic", c)
    assert run_status.thresholds_for(r3)[1] == "thresholds at day 5"
    # a variant marked judged = false (GAL perturbed): the case's limits are not its own
    unjudged = dict(v, judged=False)
    assert run_status.thresholds_for(Run("X", unjudged, "sph", 642, 5.0, [5.0], Path("/x"), "analytic", c))[1] \
        == "the catalog's thresholds do not judge this variant"
    row = {"status": "FAIL", "notes": []}
    assert run_status.finish_status(row, "why")["status"] == "XFAIL"
    row = {"status": "ERROR", "notes": []}
    assert run_status.finish_status(row, "why")["status"] == "ERROR"   # a crash is ERROR, always (issue 13)
    row = {"status": "PASS", "notes": [], "thresholds": {}}
    assert run_status.finish_status(row, "why")["status"] == "PASS"   # thresholds n/a
    row = {"status": "PASS", "notes": [], "thresholds": {"l2_h": 1e-3}}
    assert run_status.finish_status(row, "why")["status"] == "XPASS"


def test_overall_is_fail_exactly_when_a_case_fails_or_errs():
    runs = [{"status": "PASS"}, {"status": "XFAIL"}, {"status": "PASS"}]
    cases = [{"case": "A", "status": "PASS"}, {"case": "B", "status": "XFAIL"},
             {"case": "C", "status": "SKIP"}]
    assert verdict.overall(cases, runs) == {"status": "PASS", "failing_cases": [],
                                            "run_counts": {"PASS": 2, "XFAIL": 1}}
    for bad in ("FAIL", "ERROR"):
        o = verdict.overall(cases + [{"case": "D", "status": bad}], runs)
        assert o["status"] == "FAIL" and o["failing_cases"] == ["D"]


def test_progress_lines_count_runs_and_give_an_eta(smoke):
    """Issue 14: a line per finished run, `[k/n] STATUS ... ETA ...`."""
    _, p, _ = smoke
    lines = [x for x in p.stdout.splitlines() if re.match(r"\s+\[\d+/\d+\] ", x)]
    assert [re.match(r"\s+\[(\d+)/(\d+)\]", x).groups() for x in lines] == \
        [(str(k), "4") for k in range(1, 5)], p.stdout
    assert all(re.search(r"ETA (\?|\d+s|\d+m\d\ds|\d+h\d\dm)$", x) for x in lines), lines
    assert lines[-1].endswith("ETA 0s")


def test_long_runs_checkpoint_and_resume():
    """A run of 40962 particles for 10 days or more checkpoints ten times and
    resumes from its checkpoint when the campaign is run again; shorter runs
    and spectral runs do not checkpoint."""
    from types import SimpleNamespace
    from sphsw_validate.campaign import execute
    long_run = SimpleNamespace(method="sph", n=40962, days=14.0)
    assert execute.checkpoint_args(long_run) == ["--checkpoint-every", "1.4", "--resume"]
    assert execute.checkpoint_args(SimpleNamespace(method="sph", n=10242, days=15.0)) == []
    assert execute.checkpoint_args(SimpleNamespace(method="spectral", n=213, days=15.0)) == []


def test_a_forced_case_row_says_its_drifts_are_no_conservation_measure(monkeypatch, tmp_path):
    """The note comes from the catalog's physics.forcing, not from a case list."""
    scored = {**{k: 0.0 for k in verdict.SCORED_KEYS}, "verdict": "PASS", "reasons": [], "notes": []}
    monkeypatch.setattr(run_status.score, "score", lambda run, ref: dict(scored))
    monkeypatch.setattr(run_status.reference, "_header", lambda path: (None, [1.0]))

    class Runner:
        ranks = 1

        def analytic_reference(self, r):
            return tmp_path / "reference.nc"

    for forcing in (True, False):
        r = Run("ANY", {"name": "v", "days": 1.0}, "sph", 642, 1.0, [1.0], tmp_path, "analytic",
                     {"physics": {"forcing": forcing}, "thresholds": {}})
        row = run_status.score_run(r, {"exit_status": 0}, Runner(), tmp_path)
        assert row["status"] == "PASS", row["reasons"]
        assert row.get("forced", False) is forcing
        assert any("not a conservation measure" in n for n in row["notes"]) is forcing
