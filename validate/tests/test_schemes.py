"""Scheme presets as campaign methods (issue 34, item 2): a tier's `schemes`
(tiers.toml) runs sphsw's named presets (the seed paper's purely Lagrangian
`paper`) beside its default, measured and not judged: planned in folders
of their own with --scheme on the command line, never in the default's
ladder; a blow-up (exit status 3) is reported with its day, step and why
and fails nothing; a solver without --scheme leaves them "not available";
the report shows each scheme as a series of its own. On the fake solver
(fake_sphsw.py) and synthetic rows: no build needed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sphsw_validate.campaign import execute, plan, tables
from sphsw_validate.campaign.command import without_unknown_schemes
from sphsw_validate.compare import classify
from sphsw_validate.compare.command import not_available_note
from sphsw_validate.compare.sides import Side
from sphsw_validate.errors import ValidationError
from sphsw_validate.history.points import run_points
from sphsw_validate.metrics import verdict
from sphsw_validate.report import campaign_report, figures

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"

VARIANT = {"name": "alpha=0", "slug": "alpha0", "alpha": 0.0, "days": 5.0,
           "output_days": [1.0, 5.0], "reference": "analytic"}


def entry(cid="X", spectral=True):
    return {"id": cid, "available": True, "ladder": [642, 2562, 10242],
            "variants": [dict(VARIANT)], "thresholds": {"particles": 2562, "l2_h": 1e-3,
                                                         "order": 2},
            "spectral": {"scheme": "rk4"} if spectral else None, "physics": {}}


TIER = {"variants": "first", "ladder": "catalog", "days": "catalog", "spectral": [42, 85],
        "schemes": ["paper"], "days_by_particles": {"10242": 1}}


def test_plan_runs_each_scheme_over_the_defaults_ladder_in_its_own_folders(tmp_path):
    runs, skipped = plan.plan([entry()], TIER, tmp_path, None, True)
    default = [r for r in runs if r.method == "sph" and r.scheme is None]
    paper = [r for r in runs if r.scheme == "paper"]
    assert [(r.n, r.days) for r in paper] == [(r.n, r.days) for r in default] \
        == [(642, 5.0), (2562, 5.0), (10242, 1.0)]
    assert [r.output_days for r in paper] == [r.output_days for r in default]
    # the default's folders as before (its runs are reused); the scheme's apart
    assert [r.folder for r in default] == [tmp_path / "X" / "alpha0" / f for f in
                                           ("N642_5d", "N2562_5d", "N10242_1d")]
    assert [r.folder for r in paper] == [tmp_path / "X" / "alpha0" / "paper" / f for f in
                                         ("N642_5d", "N2562_5d", "N10242_1d")]
    assert all(r.reference_folder == tmp_path / "X" / "alpha0" for r in paper)
    assert {r.n for r in runs if r.method == "spectral"} == {42, 85}
    assert not skipped
    assert paper[0].label == "X alpha=0 N642 paper 5d" and default[0].label == "X alpha=0 N642 5d"
    # --scheme on the command line of the scheme's runs only, so the default's
    # command (and its run digest) is that of the runs made before the presets
    runner = execute.Runner(FAKE, None, 1, False, lambda s: None)
    cmd = runner.command(paper[1], paper[1].run_file)
    assert cmd[cmd.index("--scheme") + 1] == "paper"
    assert "--scheme" not in runner.command(default[1], default[1].run_file)
    assert runner.run_digest(paper[1], cmd, FAKE)[0] != \
        runner.run_digest(default[1], runner.command(default[1], default[1].run_file), FAKE)[0]
    # a scheme's runs are measured: no catalog threshold, no expected failure
    from sphsw_validate.campaign import run_status
    assert run_status.thresholds_for(default[1]) == ({"l2_h": 1e-3}, None)
    limits, why = run_status.thresholds_for(paper[1])
    assert limits == {} and "measured, not judged" in why


def test_a_case_may_leave_a_scheme_out_with_its_reason(tmp_path):
    tier = {**TIER, "case": {"X": {"skip_schemes": {"paper": "forced: no summation depth"}}}}
    runs, skipped = plan.plan([entry(), entry("Y")], tier, tmp_path, None, False)
    assert {(r.case, r.scheme) for r in runs} == {("X", None), ("Y", None), ("Y", "paper")}
    assert skipped == [{"case": "X", "scheme": "paper", "reason": "the paper scheme is left out "
                        "of this case: forced: no summation depth"}]
    # a left-out scheme is no SKIP row of its case
    assert verdict.case_summary([], [], skipped) == []
    for bad in ("paper", ["Paper"], ["paper", "paper"]):
        with pytest.raises(ValidationError, match="schemes"):
            plan.plan([entry()], {**TIER, "schemes": bad}, tmp_path, None, False)


def test_a_case_may_leave_a_scheme_out_of_some_variants(tmp_path):
    """GAL perturbed's catalog diffusion has no term in the paper scheme: the
    full tier leaves paper out of that variant only."""
    c = entry()
    c["variants"] = [dict(VARIANT), {**VARIANT, "name": "perturbed", "slug": "perturbed1", "perturbed": True}]
    why = "its catalog diffusion has no term in the summation depth"
    tier = {**TIER, "variants": "all",
            "case": {"X": {"skip_schemes": {"paper": {"variants": ["perturbed"], "why": why}}}}}
    runs, skipped = plan.plan([c], tier, tmp_path, None, False)
    paper = {r.variant["name"] for r in runs if r.scheme == "paper"}
    assert paper == {"alpha=0"}
    assert {r.variant["name"] for r in runs if r.scheme is None} == {"alpha=0", "perturbed"}
    assert skipped == [{"case": "X", "scheme": "paper", "variant": "perturbed",
                        "reason": f"the paper scheme is left out of variant perturbed: {why}"}]
    with pytest.raises(ValidationError, match="needs variants"):
        plan.plan([c], {**tier, "case": {"X": {"skip_schemes": {"paper": {"why": why}}}}}, tmp_path, None, False)


def row(scheme, n, l2, method="sph", status="PASS", days=5.0, core=1.0, **kw):
    res = f"N{n}" if method == "sph" else f"T{n}"
    per = [{"time_days": d, "l1_h": l2, "l2_h": l2, "linf_h": l2, "l2_wind": l2}
           for d in (1.0, days)] if l2 is not None else None
    return {"case": "X", "variant": "alpha=0", "method": method, "scheme": scheme,
            "judged": scheme is None, "resolution": res, "n": n, "days": days,
            "per_time": per, "l2_h": l2, "core_seconds": core, "status": status,
            "time_days": days if l2 is not None else None, "reasons": [], "notes": [],
            "verdict": "PASS" if l2 is not None else "FAIL",
            "expected_order": 2.0 if method == "sph" else None, "saturates": None,
            "group": None, "provenance": {"scheme": scheme or "remapped"} if method == "sph"
            else {}, **kw}


BLOW_UP = {"step": 2210, "day": 8.31, "why": "particle 17: depth h = -3 (must be > 0)",
           "last_good_file": "run.nc.last-good.nc", "last_good_day": 8.3,
           "incomplete": "the run blew up at step 2210, day 8.31: particle 17: depth h = -3 "
                         "(must be > 0); this is the last state that passed the stability check"}


def rows_of_three_series():
    return [row(None, 642, 4e-3), row(None, 2562, 1e-3), row(None, 10242, 2.5e-4),
            # the paper scheme: order 0.4, then a blow-up at the top rung
            row("paper", 642, 4e-2), row("paper", 2562, 3e-2),
            row("paper", 10242, None, status="FAIL", blow_up=BLOW_UP,
                reasons=["unstable: blew up at day 8.31 (step 2210): particle 17: depth h = -3 "
                         "(must be > 0)"]),
            row(None, 42, 3e-3, method="spectral"), row(None, 85, 4e-4, method="spectral")]


def test_ladders_never_mix_schemes_and_a_schemes_ladder_is_measured_not_judged():
    conv = tables.convergence_tables(rows_of_three_series())
    by = {(t["method"], t["scheme"]): t for t in conv}
    assert set(by) == {("sph", None), ("sph", "paper"), ("spectral", None)}
    default, paper = by[("sph", None)], by[("sph", "paper")]
    assert [x["resolution"] for x in default["tables"]["l2_h"]["rows"]] == ["N642", "N2562", "N10242"]
    assert [x["resolution"] for x in paper["tables"]["l2_h"]["rows"]] == ["N642", "N2562"]
    assert default["judged"] is True and default["pass"] is True
    # order 0.4 against the catalog's 2: not converging, shown, not counted
    assert paper["judged"] is False and paper["pass"] is True
    assert paper["verdict"] == "not converging"
    assert paper["series"] == "SPH paper" and default["series"] == "SPH remapped"
    assert paper["missing"] == ["N10242: blew up at day 8.31 (step 2210): particle 17: depth h = -3 "
                                "(must be > 0)"]
    text = campaign_report.convergence_text(paper)
    assert text.startswith("measured, not judged (paper scheme") and "N10242: blew up at day 8.31" in text
    # the case and the campaign pass: the blow-up and the order are the scheme's, measured
    rows = rows_of_three_series()
    cases = verdict.case_summary(rows, conv, [])
    (case,) = cases
    assert case["status"] == "PASS" and case["counts"] == {"PASS": 5}
    assert case["measured_counts"] == {"PASS": 2, "FAIL": 1}
    assert any("paper N10242: unstable: blew up at day 8.31 (step 2210)" in x for x in case["measured"])
    assert any(x.startswith("paper ladder, day 5: l2_h: not converging") for x in case["measured"])
    o = verdict.overall(cases, rows)
    assert o["status"] == "PASS" and o["run_counts"] == {"PASS": 5}
    assert o["measured_run_counts"] == {"FAIL": 1, "PASS": 2}
    # the headline (and the maps) are the default's
    assert verdict.headline_run(rows)["scheme"] is None
    # a judged run's FAIL still fails
    bad = [dict(r, status="FAIL") if r["scheme"] is None and r["n"] == 642 else r for r in rows]
    assert verdict.case_summary(bad, conv, [])[0]["status"] == "FAIL"
    # and a measured run that failed to run (not a blow-up) is an ERROR like any other
    err = [dict(r, status="ERROR", per_time=None) if r["scheme"] == "paper" and r["n"] == 642
           else r for r in rows]
    assert verdict.case_summary(err, conv, [])[0]["status"] == "ERROR"


def test_a_measured_groups_verdicts_are_shown_not_counted():
    # a case of a measured scheme's runs only (a hard-tier group of the paper
    # scheme): nothing judged, nothing failed; its blow-up is shown, not counted
    only = [r for r in rows_of_three_series() if r["scheme"] == "paper"]
    (case,) = verdict.case_summary(only, [], [])
    assert case["status"] == "PASS" and case["counts"] == {} and case["headline"] is None
    assert case["measured_counts"] == {"PASS": 2, "FAIL": 1}
    assert verdict.case_summary([dict(only[0], status="ERROR")], [], [])[0]["status"] == "ERROR"
    cases = [{"case": "X", "status": "PASS"}]
    groups = [{"id": "G-paper", "judged": False, "verdicts": [{"kind": "survived", "met": False}]}]
    assert verdict.overall(cases, [], groups)["status"] == "PASS"
    groups[0]["judged"] = True
    assert verdict.overall(cases, [], groups)["status"] == "FAIL"


def test_the_speed_plot_has_three_series(tmp_path):
    points = figures.speed_points(rows_of_three_series())
    series = points["X"]["methods"]
    assert set(series) == {"SPH remapped", "SPH paper", "spectral"}
    assert sorted(x[2] for x in series["SPH paper"]) == ["N2562", "N642"]   # the blow-up: no point
    assert figures.speed_figure(points, tmp_path) == "speed_error.png"


def tier_file(tmp: Path) -> Path:
    f = tmp / "tiers.toml"
    f.write_text('[tiers.tiny]\ndescription = "the fake solver\'s cases, and the paper scheme"\n'
                 'variants = "first"\nladder = [642]\nspectral = []\nschemes = ["paper"]\n')
    return f


def fake_campaign(tmp: Path, *args, env=None):
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny",
           "--tiers", str(tier_file(tmp)), "--sphsw", str(FAKE), "--no-spectral",
           "--out", str(tmp / "runs"), "--report-dir", str(tmp / "reports"),
           "--campaign-id", "t", *args]
    return subprocess.run(cmd, cwd=ROOT, env={**os.environ, **(env or {})},
                          capture_output=True, text=True, timeout=300)


def test_a_blow_up_of_a_measured_scheme_is_reported_with_its_day_and_fails_nothing(tmp_path):
    p = fake_campaign(tmp_path, env={"FAKE_SPHSW": "W2=paper:unstable"})
    assert p.returncode == 0, p.stdout + p.stderr
    m = json.loads((tmp_path / "reports" / "t" / "metrics.json").read_text())
    by = {(r["case"], r["scheme"]): r for r in m["runs"]}
    assert set(by) == {("W2", None), ("W2", "paper"), ("W3", None), ("W3", "paper")}
    blown = by[("W2", "paper")]
    assert blown["status"] == "FAIL" and blown["judged"] is False
    assert blown["blow_up"]["day"] == 0.5 and blown["blow_up"]["step"] == 7
    assert blown["blow_up"]["why"] == "particle 3: depth h = -3 (must be > 0)"
    assert blown["blow_up"]["incomplete"].startswith("the run blew up at step 7, day 0.5")
    assert blown["blow_up"]["last_good_day"] == pytest.approx(0.43)
    assert blown["run_folder"].endswith("W2/alpha0/paper/N642_1d")
    # the catalog's expected failure (W3) is the default's: the paper run just passes
    assert by[("W3", "paper")]["status"] == "PASS" and by[("W3", None)]["status"] == "PASS"
    assert m["overall"]["status"] == "PASS" and m["overall"]["run_counts"] == {"PASS": 2}
    assert m["overall"]["measured_run_counts"] == {"FAIL": 1, "PASS": 1}
    assert [c["status"] for c in m["cases"]] == ["PASS", "PASS"]
    assert "W2 alpha=0 N642 paper: FAIL: unstable: blew up at day 0.5 (step 7)" in p.stdout
    md = (tmp_path / "reports" / "t" / "index.md").read_text()
    html = (tmp_path / "reports" / "t" / "index.html").read_text()
    for text in (md, html):
        assert "blew up at day 0.5 (step 7): particle 3: depth h = -3 (must be &gt; 0)" in text \
            or "blew up at day 0.5 (step 7): particle 3: depth h = -3 (must be > 0)" in text
        assert "this is the last state that passed the stability check" in text
        assert "SPH paper" in text and "FAIL (measured)" in text
        assert "not a purely Lagrangian" in text and "every 10 steps" in text
    # the blow-up is the scheme's result for these inputs: reused, not run again
    p = fake_campaign(tmp_path, env={"FAKE_SPHSW": "W2=paper:unstable"})
    assert p.returncode == 0 and "  run   " not in p.stdout, p.stdout
    m2 = json.loads((tmp_path / "reports" / "t" / "metrics.json").read_text())
    again = next(r for r in m2["runs"] if r["scheme"] == "paper" and r["case"] == "W2")
    assert again["reused"] and again["blow_up"]["day"] == 0.5


def test_a_solver_without_scheme_leaves_the_schemes_runs_not_available(tmp_path):
    p = fake_campaign(tmp_path, env={"FAKE_SPHSW_OLD": "1"})
    assert p.returncode == 0, p.stdout + p.stderr
    m = json.loads((tmp_path / "reports" / "t" / "metrics.json").read_text())
    assert {r["scheme"] for r in m["runs"]} == {None} and m["overall"]["status"] == "PASS"
    gone = [s for s in m["skipped"] if s.get("scheme")]
    assert [(s["case"], s["n"]) for s in gone] == [("W2", 642), ("W3", 642)]
    assert all("has no --scheme" in s["reason"] for s in gone)
    assert any("not available" in n for n in m["campaign"]["notes"])
    assert "not available" in (tmp_path / "reports" / "t" / "index.md").read_text()
    assert [c["status"] for c in m["cases"]] == ["PASS", "PASS"]     # no SKIP rows for them
    # validate compare: HEAD's paper runs are new, "not available in BASE"
    head_rows = [row(None, 642, 1e-3), row("paper", 642, 2e-2)]
    base_rows = [row(None, 642, 1e-3)]
    comparison = classify.compare(base_rows, head_rows)
    cls = {rc.key: rc for rc in comparison.runs}
    assert set(cls) == {("X", "alpha=0", "sph", "N642", "5"),
                        ("X", "alpha=0", "sph paper", "N642", "5")}
    new = cls[("X", "alpha=0", "sph paper", "N642", "5")]
    assert new.cls == "new" and cls[("X", "alpha=0", "sph", "N642", "5")].cls == "roundoff"
    base = Side("base", "old", "revision", metrics={"skipped": [dict(gone[0], case="X")]})
    head = Side("head", "new", "revision", metrics={"skipped": []})
    note = not_available_note(new, base, head)
    assert note.startswith("not available in BASE:") and "has no --scheme" in note
    assert comparison.exit_status == 0
    # and a history point of a scheme's run is its own
    at = dict(commit="", key="k", tier="t", measured="", machine="", source="s")
    assert run_points(head_rows[1], None, at)[0].figure == "X alpha=0 N642 paper 5d l2_h"
    assert run_points(head_rows[0], None, at)[0].figure == "X alpha=0 N642 5d l2_h"


def test_without_unknown_schemes_asks_the_solver_once():
    runs, _ = plan.plan([entry()], {**TIER, "ladder": [642]}, Path("/r"), None, False)
    asked = []

    def takes(program, option):
        asked.append(option)
        return True
    assert without_unknown_schemes(runs, [], FAKE, takes) == (runs, [], None)
    assert asked == ["--scheme"]
    kept, skipped, note = without_unknown_schemes(runs, [], FAKE, lambda p, o: False)
    assert [r.scheme for r in kept] == [None] and len(skipped) == 1 and "has no --scheme" in note
