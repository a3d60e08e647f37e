"""A tier of run groups (the hard tier: campaign/run_groups.py,
metrics/group_verdicts.py) and the report's diagnostics sections
(report/diagnostics.py: the particle disorder over time, the remap count,
W6's wave), end to end on one small real run: W6 at N = 642 for half a
day against its group's own T42 spectral run, with a jittered second
group. Then the data taken away: the sections must say it is missing,
never draw from nothing.

Needs the solver and the spectral model (bash tests/build.sh builds both);
skipped with a message if they are not built. About 20-40 s.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

netCDF4 = pytest.importorskip("netCDF4")

from sphsw_validate.metrics import group_verdicts  # noqa: E402
from sphsw_validate.campaign import run_groups  # noqa: E402
from sphsw_validate.errors import ValidationError  # noqa: E402
from tests import synthetic as syn  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SPHSW = ROOT / "build" / "solver" / "sphsw"
SPECTRAL = ROOT / "build" / "reference" / "spectral" / "sphsw-spectral"
built = pytest.mark.skipif(not (SPHSW.exists() and SPECTRAL.exists()),
                           reason=f"{SPHSW} or {SPECTRAL} not built (bash tests/build.sh)")

GROUP_TIER = """
[tiers.groups]
description = "one small W6 group against its own spectral run, and a jittered one"

[[tiers.groups.groups]]
id = "W6-short"
about = "W6 for half a day"
case = "W6"
days = 0.5
output_days = [0.25, 0.5]
particles = [642]
spectral = [42]
reference = "T42"
wave_phase = true
verdicts = [
  { kind = "survived" },
  # half a day at N = 642 against T42: 3e-3 (measured 1.1e-3 at N = 642
  # day 1 in the smoke tier against T213); far below the wave's own size
  { kind = "bounded", measure = "l2_h", upper = 1.0e-2 },
  # a bound no run can meet: the rule must say NOT MET with the figure
  { kind = "bounded", measure = "energy_drift", upper = 0.0 },
  { kind = "bounded", measure = "spacing_min_over_mean", lower = 0.3 },
]

[[tiers.groups.groups]]
id = "W6-short-jitter"
about = "the same, jittered"
case = "W6"
days = 0.5
output_days = [0.25, 0.5]
particles = [642]
options = { jitter = 0.2 }
spectral = [42]
reference = "T42"
verdicts = [{ kind = "survived" }]
"""


@pytest.fixture(scope="module")
def groups(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("groups")
    (tmp / "tiers.toml").write_text(GROUP_TIER)
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "groups", "--tiers",
           str(tmp / "tiers.toml"), "--jobs", "1", "--out", str(tmp / "runs"),
           "--report-dir", str(tmp / "reports"), "--campaign-id", "test"]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    rep = tmp / "reports" / "test"
    assert (rep / "metrics.json").exists(), p.stdout + p.stderr
    return tmp, p, rep, json.loads((rep / "metrics.json").read_text())


@built
def test_group_runs_are_scored_against_the_groups_spectral_run(groups):
    _, p, _, m = groups
    sph = [r for r in m["runs"] if r["method"] == "sph"]
    spectral = [r for r in m["runs"] if r["method"] == "spectral"]
    # the two groups share one T42 run (same case, variant, days, output days)
    assert len(sph) == 2 and len(spectral) == 1, [r["resolution"] for r in m["runs"]]
    for r in sph:
        assert r["reference"].endswith("T42_0.5d/run.nc"), r["reference"]
        assert [t["time_days"] for t in r["per_time"]] == [0.25, 0.5]
    jit = next(r for r in sph if r["group"] == "W6-short-jitter")
    assert "--jitter" in jit["command"] and jit["extra_args"] == ["--jitter", "0.2"]
    # the unmeetable rule fails the campaign, and the summary says which
    assert p.returncode == 1
    assert m["overall"]["unmet_verdicts"] == ["W6-short: bounded"]
    assert "NOT MET" in p.stdout


@built
def test_verdicts_state_their_figures(groups):
    _, _, _, m = groups
    g = next(g for g in m["groups"] if g["id"] == "W6-short")
    survived, l2, energy, spacing = g["verdicts"]
    assert survived["met"] is True and "ran 0.5 d in" in survived["figures"][0]
    assert l2["met"] is True and l2["figures"][0].startswith("N642: max ")
    run = next(r for r in m["runs"] if r["group"] == "W6-short" and r["method"] == "sph")
    assert math.isclose(l2["values"]["N642"], max(t["l2_h"] for t in run["per_time"]))
    assert energy["met"] is False and "out of bounds from day" in energy["figures"][0]
    assert spacing["met"] is True and spacing["figures"][0].startswith("N642: min ")


@built
def test_report_has_the_disorder_remap_and_wave_sections(groups):
    _, _, rep, m = groups
    md = (rep / "index.md").read_text()
    html = (rep / "index.html").read_text()
    for title in ("## Verdicts", "### W6-short", "## Particle disorder", "### W6 disorder",
                  "## W6 wave"):
        assert title in md, title
    for anchor in ('id="verdicts"', 'id="disorder"', 'id="wave"', 'alt="W6 disorder"',
                   'alt="W6 wave"'):
        assert anchor in html, anchor
    for png in ("disorder_W6.png", "wave_W6.png"):
        assert (rep / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    # the remap row of each SPH run is its run file's count
    for r in (r for r in m["runs"] if r["method"] == "sph"):
        with netCDF4.Dataset(rep / r["run_file"]) as d:
            remaps, steps, every = (int(d.getncattr(k)) for k in ("remaps", "steps", "remap_every"))
        assert remaps > 0 and remaps == steps // every, (remaps, steps, every)
        label = "N642 0.5 d" if r["group"] == "W6-short" else "N642 jitter 0.2 0.5 d"
        row = f"| W6 | default | {label} | {steps} | {every} | {remaps} | {steps / remaps:.1f} |"
        assert row in md, row
    # the wave over half a day: both models start from the same analytic
    # state, so the amplitude ratio is 1 to within the models' difference
    # over 0.5 days (5 %), and the crest lies within 2 degrees of the
    # analytic motion (6.1 degrees a day; the shallow-water wave is ~8 %
    # slower, 0.5 degrees in half a day)
    w6 = [line for line in md.splitlines() if line.startswith("| 0.5 |")]
    assert len(w6) == 2, w6
    for line in w6:
        cells = [c.strip() for c in line.strip("|").split("|")]
        crest, ratio = float(cells[1]), float(cells[4])
        assert abs(crest - 0.5 * 12.20) < 2.0 and abs(ratio - 1) < 0.05, line


@built
def test_missing_diagnostics_are_said_not_drawn(groups, tmp_path):
    """A run file without the disorder measures: no disorder figure, a note."""
    _, _, rep, m = groups
    copy = tmp_path / "rep"
    shutil.copytree(rep.parent.parent, copy / "base", symlinks=True)
    new_rep = copy / "base" / "reports" / "test"
    for r in (r for r in m["runs"] if r["method"] == "sph"):
        f = new_rep / r["run_file"]
        src = netCDF4.Dataset(f)
        days = np.asarray(src["time"][:], float) / 86400.0
        fields = {k: np.asarray(src[k][:]) for k in ("h", "u", "v")}
        attrs = {k: src.getncattr(k) for k in src.ncattrs()}
        src.close()
        f.unlink()
        # the same fields, the diagnostics without the disorder measures
        syn.write(f, days, fields, attrs=attrs, diag=syn.diagnostics(days=0.5))
    for png in new_rep.glob("*.png"):
        png.unlink()
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "report", str(new_rep / "metrics.json")],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    md = (new_rep / "index.md").read_text()
    assert not (new_rep / "disorder_W6.png").exists()
    assert "No SPH run file with disorder diagnostics." in md
    assert md.count("the run file has no disorder diagnostics") == 2


def row(n, per_time=None, status="PASS", reasons=(), drift=None, run_file="none.nc"):
    return {"n": n, "resolution": f"N{n}", "days": 5.0, "status": status, "steps": 10,
            "reasons": list(reasons), "per_time": per_time, "drift_series": drift,
            "stability": {"stable": status == "PASS", "reasons": list(reasons)},
            "run_file": run_file, "group": "g", "method": "sph"}


def per_time(*values):
    return [{"time_days": float(d + 1), "l2_h": v} for d, v in enumerate(values)]


def test_converged_is_the_observed_order_in_the_spacing():
    # errors falling by 4 from rung to rung: the spacing sqrt(4 pi / N) shrinks
    # by sqrt(2562 / 642) = 1.998 and sqrt(10242 / 2562) = 1.9994, so the
    # orders are log 4 over their logs, 2.003 and 2.001
    rows = [row(642, per_time(1e-3, 4e-3)), row(2562, per_time(2e-4, 1e-3)),
            row(10242, per_time(5e-5, 2.5e-4))]
    v = group_verdicts._converged({"measure": "l2_h", "min_order": 1.9}, rows)
    expected = [math.log(4) / math.log(math.sqrt(2562 / 642)),
                math.log(4) / math.log(math.sqrt(10242 / 2562))]
    assert v["met"] is True and np.allclose(v["orders"], expected, rtol=1e-12)
    v = group_verdicts._converged({"measure": "l2_h", "min_order": 2.1}, rows)
    assert v["met"] is False
    # an earlier day: the first output
    v = group_verdicts._converged({"measure": "l2_h", "min_order": 1.0, "day": 1.0}, rows[:2])
    assert math.isclose(v["orders"][0], math.log(1e-3 / 2e-4) / math.log(math.sqrt(2562 / 642)))


def test_bounded_names_the_worst_value_and_the_first_day_out():
    v = group_verdicts._bounded({"measure": "l2_h", "upper": 1e-3},
                                [row(2562, per_time(1e-4, 2e-3, 5e-3))])
    assert v["met"] is False
    assert v["figures"] == ["N2562: max 0.005 at day 3; out of bounds from day 2"]
    v = group_verdicts._bounded({"measure": "energy_drift", "upper": 1e-3},
                                [row(2562, drift={"time_days": [0, 1], "energy": [0, -5e-4]})])
    assert v["met"] is True and v["values"]["N2562"] == 5e-4
    # no such measure in the run: not met, and said so
    v = group_verdicts._bounded({"measure": "kernel_sum_rms", "upper": 1.0}, [row(2562)])
    assert v["met"] is False and "data missing" in v["figures"][0]


def test_survived_fails_on_the_stability_stop():
    ok = row(642)
    stopped = row(2562, status="FAIL", reasons=["unstable: exit status 3: step 4, Courant 6.0"])
    v = group_verdicts._survived({}, [ok, stopped])
    assert v["met"] is False and "did not survive (unstable" in v["figures"][1]


def test_a_group_plan_checks_its_data():
    entries = [{"id": "W2", "available": True, "spectral": {}, "ladder": [642],
                "variants": [{"name": "alpha=0", "slug": "alpha0", "alpha": 0.0, "days": 5,
                              "output_days": [1, 5], "reference": "analytic"}]}]

    def plan(**g):
        return run_groups.plan(entries, {"groups": [{"id": "g", "case": "W2", **g}]},
                               Path("/r"), None, True)

    runs, _ = plan(particles=[642, 2562], options={"jitter": 0.2, "particle-set": "fibonacci"})
    assert [r.extra_args for r in runs] == [["--jitter", "0.2", "--particle-set", "fibonacci"]] * 2
    assert runs[0].folder == Path("/r/W2/alpha0/g/N642_5d") and runs[0].output_days == [1, 5]
    with pytest.raises(ValidationError, match="no variant 'nosuch'"):
        plan(variant="nosuch", particles=[642])
    with pytest.raises(ValidationError, match="last output day 4 is not the run length 5"):
        plan(particles=[642], output_days=[1, 4])
    with pytest.raises(ValidationError, match="neither 'catalog' nor a truncation"):
        plan(particles=[642], reference="T85")
    runs, skipped = run_groups.plan(entries, {"groups": [{"id": "g", "case": "W2",
                                                          "particles": [642, 163842],
                                                          "cost": "hours"}]},
                                    Path("/r"), None, True, max_particles=40962)
    assert [r.n for r in runs] == [642]
    assert skipped == [{"case": "W2", "group": "g", "n": 163842,
                        "reason": "N163842 left out by --max-particles 40962 (hours)"}]
