"""validate compare's classes and exit status on synthetic metrics rows
(classify.py), and the command line on stored baselines (two metrics.json
files: no build, no run)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sphsw_validate.compare import classify
from sphsw_validate.compare.classify import Tolerance
from tests import synthetic

ROOT = Path(__file__).resolve().parents[2]
TOL = Tolerance(1e-6, 1e-12)


def row(case="W2", method="sph", resolution="N2562", days=1.0, status="PASS", l2=1e-3,
        energy=-1e-6, mass=1e-16, core=10.0, **extra):
    """A campaign row (the keys compare reads), norms at one output day."""
    norms = {"l1_h": 0.8 * l2, "l2_h": l2, "linf_h": 3 * l2, "l1_wind": 2 * l2,
             "l2_wind": 2.5 * l2, "linf_wind": 7 * l2, "l1_zeta": None, "l2_zeta": None,
             "linf_zeta": None}
    r = {"case": case, "variant": "alpha=0", "method": method, "resolution": resolution,
         "days": days, "status": status,
         "verdict": {"PASS": "PASS", "XPASS": "PASS", "FAIL": "FAIL", "XFAIL": "FAIL"}.get(status),
         "time_days": days, "per_time": [{"time_days": days, **norms}], **norms,
         "mass_drift": mass, "max_abs_mass_drift": abs(mass), "energy_drift": energy,
         "max_abs_energy_drift": abs(energy), "enstrophy_drift": 2 * energy,
         "max_abs_enstrophy_drift": abs(2 * energy), "angular_momentum_drift": 1e-9,
         "max_abs_angular_momentum_drift": 1e-9, "core_seconds": core, "reasons": [],
         "notes": []}
    r.update(extra)
    if status in ("ERROR", "NOREF"):
        for k in list(norms) + [k for k in r if k.endswith("_drift")]:
            r[k] = None
        r["per_time"] = None
    return r


def one(b, h, same=None, tol=TOL):
    fn = None if same is None else (lambda x, y: (same, None))
    return classify.classify(b, h, tol, fn)


def test_identical_files_win_over_metrics():
    rc = one(row(), row(l2=2e-3), same=True)
    assert rc.cls == "identical"


def test_roundoff_within_the_relative_tolerance():
    rc = one(row(l2=1e-3), row(l2=1e-3 * (1 + 1e-8)), same=False)
    assert rc.cls == "roundoff" and not rc.changes
    assert rc.largest is not None and abs(rc.largest.relative) == pytest.approx(1e-8, rel=1e-3)


def test_just_outside_the_tolerance_is_a_change():
    b, h = row(), row()
    h["l2_h"] = h["per_time"][0]["l2_h"] = b["l2_h"] * (1 + 1e-5)
    rc = one(b, h, same=False)
    assert rc.cls == "regressed"
    assert [c.metric for c in rc.changes] == ["l2_h"]
    rc = one(row(l2=1e-3), row(l2=1e-3 * (1 - 1e-5)), same=False)
    assert rc.cls == "improved"


def test_absolute_floor_for_roundoff_sized_metrics():
    # the SPH mass drift is round-off itself: 1e-16 -> 5e-16 is no change
    rc = one(row(mass=1e-16), row(mass=5e-16), same=False)
    assert rc.cls == "roundoff"
    rc = one(row(mass=1e-16), row(mass=5e-11), same=False)
    assert rc.cls == "regressed" and rc.changes[0].metric == "mass_drift"


def test_improved_and_regressed_on_norms_and_drifts():
    assert one(row(l2=1e-3), row(l2=5e-4), same=False).cls == "improved"
    assert one(row(l2=1e-3), row(l2=2e-3), same=False).cls == "regressed"
    assert one(row(energy=-1e-6), row(energy=-2e-6), same=False).cls == "regressed"
    assert one(row(energy=-1e-6), row(energy=5e-7), same=False).cls == "improved"


def test_any_metric_worse_is_a_regression_even_if_others_improve():
    rc = one(row(l2=1e-3, energy=-1e-6), row(l2=5e-4, energy=-3e-6), same=False)
    assert rc.cls == "regressed"
    assert {c.direction for c in rc.changes} == {"better", "worse"}
    assert any(n.startswith("mixed:") for n in rc.notes)
    # and the other way round too: a mixed change is looked at either way
    assert one(row(l2=5e-4, energy=-3e-6), row(l2=1e-3, energy=-1e-6), same=False).cls == \
        "regressed"


def test_status_changes():
    rc = one(row(status="PASS"), row(status="FAIL", l2=5e-4, reasons=["threshold: x"]),
             same=False)
    assert rc.cls == "regressed" and any("PASS -> FAIL" in n for n in rc.notes)
    assert one(row(status="FAIL"), row(status="PASS", l2=2e-3), same=False).cls == "improved"
    assert one(row(status="XPASS"), row(status="XFAIL"), same=False).cls == "regressed"


def test_failed_when_a_side_did_not_run_or_was_not_scored():
    rc = one(row(), row(status="ERROR", reasons=["failed to run: exit status 109: "
                                                 "error: --new-option not known"]), same=None)
    assert rc.cls == "failed" and "new-option" in rc.notes[0]
    assert one(row(status="NOREF"), row(), same=False).cls == "failed"
    assert one(row(status="ERROR"), row(status="ERROR")).cls == "failed"
    # not scored on either side, but the same values: identical says more
    assert one(row(status="NOREF"), row(status="NOREF"), same=True).cls == "identical"


def test_new_and_removed():
    assert classify.classify(None, row(), TOL).cls == "new"
    assert classify.classify(row(), None, TOL).cls == "removed"


def test_norms_compared_at_every_common_output_day():
    b, h = row(days=2.0), row(days=2.0)
    b["per_time"] = [{"time_days": 1.0, **{k: 1e-3 for k in classify.NORM_KEYS}},
                     dict(b["per_time"][0])]
    h["per_time"] = [{"time_days": 1.0, **{k: 1e-3 for k in classify.NORM_KEYS}},
                     dict(h["per_time"][0])]
    h["per_time"][0]["linf_wind"] = 5e-3      # worse at day 1 only
    rc = one(b, h, same=False)
    assert rc.cls == "regressed"
    assert [(c.metric, c.day) for c in rc.changes] == [("linf_wind", 1.0)]


def test_catalog_tolerance_widens_a_case_or_a_resolution():
    differ = lambda x, y: (False, None)  # noqa: E731
    b, h = row(case="GAL", l2=1e-3), row(case="GAL", l2=1.0001e-3)
    assert classify.compare([b], [h], TOL, differ).runs[0].cls == "regressed"
    cat = {"GAL": {"compare": {"roundoff_relative": 1e-3}}}
    rc = classify.compare([b], [h], TOL, differ, cat).runs[0]
    assert rc.cls == "roundoff" and rc.tolerance == Tolerance(1e-3, TOL.absolute)
    cat = {"GAL": {"compare": {"N10242": {"roundoff_relative": 1e-3}}}}
    assert classify.compare([b], [h], TOL, differ, cat).runs[0].cls == "regressed"
    b10, h10 = row(case="GAL", resolution="N10242"), row(case="GAL", resolution="N10242",
                                                           l2=1.0001e-3)
    assert classify.compare([b10], [h10], TOL, differ, cat).runs[0].cls == "roundoff"


def test_the_catalog_entries_parse():
    """W5 and W6 widen their N10242 runs (measured in docs/user/compare.md)."""
    from sphsw_validate.compare.ruler import read_catalog
    from sphsw_validate.locations import ROOT
    cat = read_catalog(ROOT)
    t = classify.Tolerance()
    assert classify.tolerance_for("W6", "N10242", cat, t).relative > 1e-2
    assert classify.tolerance_for("W5", "N10242", cat, t).relative > t.relative
    assert classify.tolerance_for("W5", "N2562", cat, t) == t
    assert classify.tolerance_for("W2", "N10242", cat, t) == t


def test_exit_status_and_order():
    base = [row(case="W1"), row(case="W2"), row(case="W3"), row(case="W5"), row(case="W6")]
    head = [row(case="W1"), row(case="W2", l2=5e-4), row(case="W3", l2=1e-3 * (1 + 1e-9)),
            row(case="LSB"), row(case="W6")]
    same = lambda b, h: (b["case"] in ("W1", "W6"), None)  # noqa: E731
    c = classify.compare(base, head, TOL, same)
    assert {r.case: r.cls for r in c.runs} == {"W1": "identical", "W2": "improved",
                                                "W3": "roundoff", "LSB": "new", "W5": "removed",
                                                "W6": "identical"}
    assert c.exit_status == 0
    assert [r.cls for r in c.runs] == ["improved", "new", "removed", "roundoff", "identical",
                                       "identical"]
    head[0] = row(case="W1", status="ERROR")
    c = classify.compare(base, head, TOL, lambda b, h: (False, None))
    assert c.exit_status == 1 and c.runs[0].cls == "failed"
    c = classify.compare(base, [row(case="W1", l2=2e-3)], TOL)
    assert c.exit_status == 1 and c.runs[0].cls == "regressed"


def test_speed_band():
    s = classify.Speed([10.0], [13.0])
    assert s.ratio == pytest.approx(1.3) and s.band is None and s.flag is None
    s = classify.Speed([10.0, 10.5, 9.8], [13.0, 12.9, 13.4])
    assert s.flag == "slower" and s.band[0] > 1
    s = classify.Speed([10.0, 10.5, 9.8], [8.0, 8.2, 7.9])
    assert s.flag == "faster" and s.band[1] < 1
    s = classify.Speed([10.0, 12.0, 9.0], [11.0, 9.5, 10.2])
    assert s.flag is None and s.band[0] < 1 < s.band[1]


def test_speed_from_repeats():
    base = [row(core=10.0)]
    head = [row(core=12.0)]
    c = classify.compare(base, head, TOL, None, None, [[row(core=10.2)], [row(core=9.9)]],
                         [[row(core=12.5)], [row(core=11.8)]])
    s = c.runs[0].speed
    assert s.base == [10.0, 10.2, 9.9] and s.head == [12.0, 12.5, 11.8] and s.flag == "slower"
    assert c.total_core_seconds()["ratio"] == pytest.approx(12.0 / 10.0)


# ---------------------------------------------------------------- run files

def run_file(path, h_offset=0.0, start="2026-01-01T00:00:00Z", wall=1.0):
    f = synthetic.constant_fields(1, value=1000.0 + h_offset)
    d = synthetic.diagnostics(nsteps=5, days=1.0)
    d["wall_seconds"] = np.linspace(0, wall, 5)
    return synthetic.write(path, [1.0], f, synthetic.run_attrs(start_utc=start), diag=d)


def test_same_files_on_run_files(tmp_path):
    from sphsw_validate.compare.identical import same_files
    a = run_file(tmp_path / "a.nc")
    b = run_file(tmp_path / "b.nc", start="2026-02-02T00:00:00Z", wall=7.0)  # timers aside
    c = run_file(tmp_path / "c.nc", h_offset=1e-12)
    ra = {"run_file": str(a), "provenance": {"start_utc": "2026-01-01T00:00:00Z"}}
    rb = {"run_file": str(b), "provenance": {"start_utc": "2026-02-02T00:00:00Z"}}
    rc = {"run_file": str(c), "provenance": {"start_utc": "2026-01-01T00:00:00Z"}}
    assert same_files(ra, rb) == (True, None)
    same, note = same_files(ra, rc)
    assert same is False and note.startswith("values differ in h")
    # a file replaced by a later run is not the one scored: cannot tell
    stale = dict(rb, provenance={"start_utc": "2025-12-31T00:00:00Z"})
    same, note = same_files(ra, stale)
    assert same is None and "rewritten" in note
    same, note = same_files(ra, {"run_file": str(tmp_path / "gone.nc")})
    assert same is None and "gone" in note


# ---------------------------------------------------------------- CLI on baselines

def metrics_file(path: Path, rows: list[dict], tier="smoke", commit="a" * 40) -> Path:
    m = {"campaign": {"id": path.stem, "tier": tier, "commit": commit, "commit_key": commit[:12],
                      "dirty": False, "end_utc": "2026-01-01T00:00:00Z",
                      "machine": {"host": "test", "cpu": "cpu", "cores": 2, "system": "Linux"}},
         "cases": [], "convergence": [], "runs": rows}
    path.write_text(json.dumps(m))
    return path


def cli(*args, cwd=ROOT):
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "compare", *map(str, args), "--quiet"],
                       cwd=cwd, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def test_cli_on_stored_baselines(tmp_path):
    base = metrics_file(tmp_path / "base.json", [row(case="W2"), row(case="W5", l2=4e-3),
                                                 row(case="W6")])
    better = metrics_file(tmp_path / "better.json", [row(case="W2"), row(case="W5", l2=2e-3),
                                                     row(case="W6")], commit="b" * 40)
    rc, out, err = cli(base, better, "--json", tmp_path / "c.json", "--markdown",
                       tmp_path / "c.md", "--report-dir", tmp_path / "rep")
    assert rc == 0, out + err
    res = json.loads((tmp_path / "c.json").read_text())
    assert set(res) >= {"base", "head", "runs", "overall"}
    assert res["base"]["commit"] == "a" * 40 and res["head"]["commit"] == "b" * 40
    assert res["overall"]["exit_status"] == 0 and res["overall"]["counts"] == {
        "improved": 1, "roundoff": 2}   # no run files: equal metrics are at best roundoff
    first = res["runs"][0]
    assert set(first) >= {"case", "variant", "method", "resolution", "days", "class", "base",
                          "head", "core_seconds_ratio"}
    assert first["case"] == "W5" and first["class"] == "improved"
    assert first["base"]["l2_h"] == 4e-3 and first["head"]["l2_h"] == 2e-3
    assert out.splitlines()[4].split()[0] == "improved"    # changed runs first in the table
    md = (tmp_path / "c.md").read_text()
    assert "PASS" in md and "| **improved** | W5 alpha=0 sph N2562 1d |" in md
    assert "4.000e-03 | 2.000e-03 | 0.5 |" in md
    for f in ("index.html", "index.md", "compare.json", "overview.png", "run_00.png"):
        assert (tmp_path / "rep" / f).is_file(), f
    assert (tmp_path / "rep" / "run_00.png").read_bytes()[:4] == b"\x89PNG"
    # index.html links its compare.json (issue 33, item 3), and every link resolves
    links = re.findall(r'href="([^"]+)"', (tmp_path / "rep" / "index.html").read_text())
    assert "compare.json" in links and "index.md" in links
    assert all((tmp_path / "rep" / h).is_file() for h in links), links
    assert json.loads((tmp_path / "rep" / "compare.json").read_text()) == res

    rc, out, err = cli(better, base)
    assert rc == 1 and "regressed" in out and "FAIL" in out.splitlines()[-2]
    rc, out, _ = cli(base, better, "--cases", "W2,W6")
    assert rc == 0 and "W5" not in out


def test_cli_failed_new_removed(tmp_path):
    base = metrics_file(tmp_path / "base.json", [row(case="W2"), row(case="W1")])
    head = metrics_file(tmp_path / "head.json", [row(case="W2", status="ERROR",
                                                     reasons=["failed to run: boom"]),
                                                 row(case="LSB")])
    rc, out, _ = cli(base, head, "--json", tmp_path / "c.json")
    assert rc == 1
    res = json.loads((tmp_path / "c.json").read_text())
    assert {r["case"]: r["class"] for r in res["runs"]} == {"W2": "failed", "LSB": "new",
                                                             "W1": "removed"}


def test_cli_bad_input(tmp_path):
    base = metrics_file(tmp_path / "base.json", [row(case="W2")])
    rc, out, err = cli(base, "no-such-revision-xyz")
    assert rc == 2 and out == "" and "unknown revision 'no-such-revision-xyz'" in err
    assert len(err.strip().splitlines()) == 1
    rc, out, err = cli(base, base, "--cases", "W2,W99")
    assert rc == 2 and "unknown case(s) W99" in err
    (tmp_path / "junk.json").write_text("{}")
    rc, _, err = cli(base, tmp_path / "junk.json")
    assert rc == 2 and "not a campaign's metrics.json" in err
    rc, _, err = cli(base, base, "--repeat", "0")
    assert rc == 2 and "--repeat" in err
