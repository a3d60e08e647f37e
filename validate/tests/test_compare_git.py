"""End to end: `validate compare` on a throwaway git repository.

The repository holds this validate/ package (the ruler), a one-case catalog,
a one-run tier and a fake solver: a Python script that the repository's
CMakeLists "builds" by copying it (with its catalog directory), that prints
its catalog as `sphsw cases --json` does, and that writes run files of the
file contract whose depth error is a constant of the script. Commits change that
constant (better, worse, by round-off, not at all) or the solver's options,
and the comparisons go through everything a real one does: worktrees per
commit, cmake, the campaign's command line, scoring, classes, exit status,
reuse. About 40 s on one core (mostly Python start-ups); needs git and cmake.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.skipif(not shutil.which("git") or not shutil.which("cmake"),
                                reason="needs git and cmake")

FAKE_SOLVER = r'''#!/usr/bin/python3
"""A fake sphsw: `run` and `reference` write files of the file contract;
`cases --json` prints the catalog as the real one does (docs/user/cases.md); a
run applies the catalog's [solver] settings itself, refusing unknown ones."""
import argparse, datetime, json, os, sys, tomllib
from pathlib import Path
import numpy as np, netCDF4

ERROR = 1.0e-3          # the depth error of this "scheme"
OPTIONS = []            # options this version knows, besides the common ones
CATALOG = os.environ.get("SPHSW_CATALOG_DIR") or "@CMAKE_SOURCE_DIR@/cases"

def catalog():
    out = []
    for f in sorted(Path(CATALOG).glob("*.toml")):
        c = tomllib.loads(f.read_text())
        out.append({"id": c["id"], "title": c["title"], "source": c["source"], "file": str(f),
                    "reference": c["reference"]["kind"], "available": True, "reason": "",
                    "physics": c["physics"], "parameters": {}, "days": c["run"]["days"],
                    "output_days": c["run"]["output_days"], "ladder": c["resolution"]["ladder"],
                    "variants": [dict(v, slug=f"alpha{v['alpha']:.4g}", perturbed=False,
                                      days=c["run"]["days"], output_days=c["run"]["output_days"],
                                      reference=c["reference"]["kind"]) for v in c["variants"]],
                    "thresholds": {}, "solver": c.get("solver", {}), "spectral": None})
    return out

if sys.argv[1:3] == ["cases", "--json"]:
    print(json.dumps(catalog()))
    sys.exit(0)
p = argparse.ArgumentParser()
p.add_argument("command")
p.add_argument("-q", action="store_true")
p.add_argument("--case"); p.add_argument("--alpha", type=float, default=0.0)
p.add_argument("--particles", type=int, default=642); p.add_argument("--days", type=float)
p.add_argument("--output-days"); p.add_argument("--out")
for o in OPTIONS:
    p.add_argument(o)
a = p.parse_args()      # an unknown option: exit 2 with a usage error, as CLI11 does
if a.command == "run":
    for k in next(c for c in catalog() if c["id"] == a.case)["solver"]:
        if "--" + k.replace("_", "-") not in OPTIONS:
            sys.exit(f"sphsw: error: unknown option --{k.replace('_', '-')} "
                     f"(catalog [solver] {k})")
days = [float(x) for x in a.output_days.split(",")]
nlat, nlon = 180, 360
lat_b = np.linspace(-90, 90, nlat + 1); lon_b = np.linspace(0, 360, nlon + 1)
lat = 0.5 * (lat_b[1:] + lat_b[:-1]); lon = 0.5 * (lon_b[1:] + lon_b[:-1])
area = 6.37122e6 ** 2 * np.outer(np.sin(np.radians(lat_b[1:])) - np.sin(np.radians(lat_b[:-1])),
                                  np.diff(np.radians(lon_b)))
exact = 3000.0 + 100.0 * np.cos(np.radians(lat))[:, None] * np.ones((1, nlon))
err = 0.0 if a.command == "reference" else ERROR
with netCDF4.Dataset(a.out, "w") as d:
    for n, s in (("time", len(days)), ("lat", nlat), ("lon", nlon)):
        d.createDimension(n, s)
    d.createVariable("time", "f8", ("time",))[:] = np.array(days) * 86400.0
    d["time"].units = "seconds since 0000-01-01 00:00:00"
    d.createVariable("lat", "f8", ("lat",))[:] = lat
    d.createVariable("lon", "f8", ("lon",))[:] = lon
    d.createVariable("cell_area", "f8", ("lat", "lon"))[:] = area
    wave = np.sin(np.radians(lon))[None, :] * np.cos(np.radians(lat))[:, None]
    d.createVariable("h", "f8", ("time", "lat", "lon"))[:] = [exact * (1 + err * wave)] * len(days)
    d.createVariable("u", "f8", ("time", "lat", "lon"))[:] = [10.0 + 0 * exact] * len(days)
    d.createVariable("v", "f8", ("time", "lat", "lon"))[:] = [err * exact] * len(days)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    d.setncatts({"case": a.case, "alpha": a.alpha, "start_utc": now,
                 "method": "analytic" if a.command == "reference" else "sph",
                 "resolution": "analytic" if a.command == "reference" else f"N{a.particles}"})
    if a.command == "run":
        d.setncatts({"completed": 1, "run_days": a.days, "ranks": 1, "wall_seconds": 0.5,
                     "core_seconds": 0.5, "git_commit": "fake"})
        g = d.createGroup("diagnostics")
        g.createDimension("step", 5)
        t = np.linspace(0, a.days * 86400.0, 5)
        g.createVariable("time", "f8", ("step",))[:] = t
        for k, v in (("mass", 1.0), ("energy", 2.0), ("enstrophy", 3.0),
                     ("angular_momentum_x", 0.0), ("angular_momentum_y", 0.0),
                     ("angular_momentum_z", 4.0)):
            g.createVariable(k, "f8", ("step",))[:] = v * (1 - err * t / 86400.0)
        g.createVariable("h_min", "f8", ("step",))[:] = 2900.0
        g.createVariable("h_max", "f8", ("step",))[:] = 3100.0
        g.createVariable("wall_seconds", "f8", ("step",))[:] = np.random.random(5)
        g.steps = 4
'''

CMAKE = """cmake_minimum_required(VERSION 3.16)
project(fake NONE)
configure_file(solver/sphsw.py ${CMAKE_BINARY_DIR}/solver/sphsw @ONLY)
add_custom_target(sphsw ALL)
"""

CASE = """id = "W2"
title = "fake"
source = "test"
[physics]
momentum = true
coriolis = true
topography = false
[[variants]]
name = "alpha=0"
alpha = 0.0
[run]
days = 1
output_days = [1]
[reference]
kind = "analytic"
[resolution]
ladder = [642]
"""

TIERS = """[tiers.smoke]
description = "one fake run"
variants = "first"
ladder = "smallest"
days = "first-output"
spectral = []
"""


def sh(cwd, *cmd):
    return subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def commit(repo: Path, message: str, solver: str | None = None, case: str | None = None) -> str:
    if solver is not None:
        (repo / "solver" / "sphsw.py").write_text(solver)
        (repo / "solver" / "sphsw.py").chmod(0o755)
    if case is not None:
        (repo / "cases" / "w2.toml").write_text(case)
    sh(repo, "git", "add", "-A")
    sh(repo, "git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", message)
    return sh(repo, "git", "rev-parse", "HEAD")


@pytest.fixture(scope="module")
def repo(tmp_path_factory):
    r = tmp_path_factory.mktemp("repo")
    shutil.copytree(ROOT / "validate", r / "validate",
                    ignore=shutil.ignore_patterns("__pycache__", "tests", "*.pyc"))
    (r / "validate" / "sphsw_validate" / "tiers.toml").write_text(TIERS)
    (r / "cases").mkdir()
    (r / "solver").mkdir()
    (r / "CMakeLists.txt").write_text(CMAKE)
    (r / ".gitignore").write_text("/build*/\n__pycache__/\n")
    sh(r, "git", "init", "-q")
    revs = {"v1": commit(r, "v1: error 1e-3", FAKE_SOLVER, CASE)}
    revs["better"] = commit(r, "error halved", FAKE_SOLVER.replace("ERROR = 1.0e-3",
                                                                  "ERROR = 0.5e-3"))
    revs["comment"] = commit(r, "a comment only", (r / "solver" / "sphsw.py").read_text()
                             + "# nothing changes\n")
    revs["roundoff"] = commit(r, "error by one ulp", FAKE_SOLVER.replace(
        "ERROR = 1.0e-3", "ERROR = 0.5e-3 * (1 + 3e-16)"))
    new_option = FAKE_SOLVER.replace("ERROR = 1.0e-3", "ERROR = 0.5e-3").replace(
        'OPTIONS = []', 'OPTIONS = ["--new-option"]')
    revs["option"] = commit(r, "solver option, used by the catalog", new_option,
                            CASE + "[solver]\nnew_option = 2\n")
    revs["reads_ladder_otherwise"] = commit(
        r, "an older catalog reader: another ladder",
        FAKE_SOLVER.replace('"ladder": c["resolution"]["ladder"]', '"ladder": [2562]'))
    (r / "CMakeLists.txt").write_text(CMAKE.replace("project(fake NONE)", "project(fake NONE"))
    revs["broken"] = commit(r, "a CMakeLists that does not configure")
    (r / "CMakeLists.txt").write_text(CMAKE)
    revs["fixed"] = commit(r, "fixed again")
    return r, revs


def compare(repo, *args, env=None):
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "compare", *args, "--quiet",
                        "--jobs", "1"], cwd=repo, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "PYTHONPATH": str(repo / "validate"), **(env or {})})
    return p.returncode, p.stdout, p.stderr


def run_json(repo, *args):
    out = repo.parent / "c.json"      # outside: an untracked file would make '.' dirty
    rc, stdout, err = compare(repo, *args, "--json", str(out))
    assert rc != 2, stdout + err
    return rc, json.loads(out.read_text()), stdout


def test_improved_then_nothing_is_rerun(repo):
    r, revs = repo
    rc, res, out = run_json(r, revs["v1"], revs["better"])
    assert rc == 0, out
    [run] = res["runs"]
    assert run["class"] == "improved" and run["case"] == "W2" and run["resolution"] == "N642"
    assert run["head"]["l2_h"] == pytest.approx(run["base"]["l2_h"] / 2, rel=1e-6)
    assert {c["metric"] for c in run["changes"]} >= {"l2_h", "l2_wind", "energy_drift"}
    assert res["runs"][0]["base"]["git_commit"] == "fake"
    assert res["base"]["commit"] == revs["v1"] and res["head"]["commit"] == revs["better"]
    assert not res["base"]["build"]["reused"]
    # each commit has its own worktree and build folder, in the cache
    for rev in ("v1", "better"):
        assert (r / "build" / "compare" / revs[rev][:12] / "src" / "solver" / "sphsw.py").exists()
    # a second comparison of the pair builds and runs nothing
    rc, res, _ = run_json(r, revs["v1"], revs["better"])
    assert rc == 0 and res["runs"][0]["class"] == "improved"
    assert res["base"]["build"]["reused"] and res["head"]["build"]["reused"]
    assert res["timing"]["runs_made"] == {"base": 0, "head": 0}


def test_repeat_gives_a_noise_band_and_is_kept(repo):
    r, revs = repo
    rc, res, _ = run_json(r, revs["v1"], revs["better"], "--repeat", "2")
    speed = res["runs"][0]["speed"]
    assert rc == 0 and len(speed["base"]) == 2 and len(speed["head"]) == 2
    assert speed["band"] is not None and speed["flag"] is None   # the fake's timings are equal
    assert res["timing"]["runs_made"] == {"base": 0, "head": 0}   # the first repeat: reused
    assert len(res["base"]["repeats"]) == 1
    rc, res, _ = run_json(r, revs["v1"], revs["better"], "--repeat", "2")
    assert json.loads(Path(res["base"]["repeats"][0]).read_text())["runs"][0]["reused"]


def test_reverse_is_a_regression(repo):
    r, revs = repo
    rc, res, out = run_json(r, revs["better"], revs["v1"])
    assert rc == 1 and res["runs"][0]["class"] == "regressed"
    assert res["overall"]["exit_status"] == 1 and "FAIL" in out


def test_identical_and_roundoff(repo):
    r, revs = repo
    rc, res, _ = run_json(r, revs["better"], revs["comment"])
    assert rc == 0 and res["runs"][0]["class"] == "identical"
    rc, res, _ = run_json(r, revs["better"], revs["roundoff"])
    assert rc == 0 and res["runs"][0]["class"] == "roundoff", res["runs"][0]


def test_option_base_lacks_is_failed(repo):
    r, revs = repo
    rc, res, _ = run_json(r, revs["better"], revs["option"])
    [run] = res["runs"]
    assert rc == 1 and run["class"] == "failed"
    assert run["base"]["status"] == "ERROR" and run["head"]["status"] == "PASS"
    assert any("--new-option" in n for n in run["notes"]), run["notes"]


def test_a_side_that_does_not_build_fails_every_run(repo):
    r, revs = repo
    rc, res, out = run_json(r, revs["better"], revs["broken"])
    [run] = res["runs"]
    assert rc == 1 and run["class"] == "failed"
    assert res["head"]["error"].startswith(f"build of {revs['broken'][:12]} failed")
    assert any(n.startswith("HEAD: build of") for n in run["notes"])


def test_heads_reading_of_the_catalog_plans_both_sides(repo):
    """BASE's solver reads the catalog otherwise (its `cases --json` gives another
    ladder): the runs are still those HEAD's solver plans, so they match."""
    r, revs = repo
    rc, res, _ = run_json(r, revs["reads_ladder_otherwise"], revs["better"])
    assert rc == 0 and [(x["resolution"], x["class"]) for x in res["runs"]] == [
        ("N642", "improved")]


def test_stored_baseline_against_a_revision(repo):
    r, revs = repo
    rc, res, _ = run_json(r, revs["v1"], revs["better"])
    baseline = r.parent / "v1-metrics.json"      # kept apart from the cache
    shutil.copyfile(res["base"]["metrics"], baseline)
    baseline = str(baseline)
    rc, res, out = run_json(r, baseline, revs["comment"])
    assert rc == 0 and res["base"]["kind"] == "baseline"
    assert res["runs"][0]["class"] == "improved"
    rc, res, out = run_json(r, baseline, revs["v1"])
    assert rc == 0 and res["runs"][0]["class"] == "identical"   # its run files are kept


def test_working_tree_and_dirty_checks(repo):
    r, revs = repo
    sh(r, "git", "checkout", "-q", revs["better"])
    try:
        solver = r / "solver" / "sphsw.py"
        solver.write_text(solver.read_text().replace("ERROR = 0.5e-3", "ERROR = 2e-3"))
        rc, out, err = compare(r, revs["v1"], "HEAD")
        assert rc == 2 and "uncommitted changes (solver/sphsw.py)" in err and out == ""
        rc, res, _ = run_json(r, revs["v1"], ".")
        assert rc == 1 and res["head"]["kind"] == "tree"
        assert res["head"]["state"].startswith(revs["better"][:12] + "-dirty-")
        assert res["runs"][0]["class"] == "regressed"
        # only documentation changed: HEAD is what is built
        sh(r, "git", "checkout", "-q", "--", "solver/sphsw.py")
        (r / "NOTES.md").write_text("notes\n")
        sh(r, "git", "add", "NOTES.md")
        rc, res, _ = run_json(r, revs["v1"], "HEAD")
        assert rc == 0 and res["runs"][0]["class"] == "improved"
        rc, res, _ = run_json(r, revs["v1"], ".")       # the same: its commit
        assert rc == 0 and res["head"]["kind"] == "revision"
        assert res["head"]["state"] == revs["better"][:12]
    finally:
        sh(r, "git", "reset", "-q", "--hard")
        sh(r, "git", "clean", "-qfd", "-e", "build")
        sh(r, "git", "checkout", "-q", revs["fixed"])


def test_bad_input(repo):
    r, revs = repo
    rc, out, err = compare(r, revs["v1"], "no-such-branch")
    assert rc == 2 and "unknown revision 'no-such-branch'" in err
    rc, out, err = compare(r, revs["v1"], revs["better"], "--cases", "W7")
    assert rc == 2 and "unknown case(s) W7" in err
    rc, out, err = compare(r, revs["v1"], revs["better"], "--tier", "huge")
    assert rc == 2 and "unknown tier 'huge'" in err


def test_a_branch_named_like_a_folder_is_refused(repo):
    """Issue 37, defect 8: `docs` is a branch and a folder of the checkout. It was
    read as the folder, i.e. the working tree (HEAD against itself, exit 0); now
    the ambiguity is exit 2 asking for ./docs or refs/heads/docs, and
    refs/heads/docs is the branch."""
    r, revs = repo
    sh(r, "git", "branch", "-f", "docs", revs["v1"])
    (r / "docs").mkdir(exist_ok=True)
    (r / "docs" / "notes.md").write_text("notes\n")     # docs/ changes nothing built
    try:
        rc, out, err = compare(r, "docs", revs["better"])
        assert rc == 2 and out == "", out + err
        assert "'docs' is both a git revision" in err and "./docs" in err \
            and "refs/heads/docs" in err, err
        rc, res, _ = run_json(r, "refs/heads/docs", revs["better"])
        assert rc == 0 and res["base"]["commit"] == revs["v1"]
        assert res["runs"][0]["class"] == "improved"
    finally:
        shutil.rmtree(r / "docs")
        sh(r, "git", "branch", "-D", "docs")


def test_baselines_with_no_run_in_common_are_not_a_pass(repo):
    """Issue 37, defect 8: two stored baselines that share no run (other
    resolutions) compared nothing and said PASS; now exit 2 with the reason."""
    r, revs = repo
    rc, res, _ = run_json(r, revs["v1"], revs["better"])
    m = json.loads(Path(res["base"]["metrics"]).read_text())
    a, b = r.parent / "a-metrics.json", r.parent / "b-metrics.json"
    a.write_text(json.dumps(m))
    for row in m["runs"]:
        row["resolution"], row["n"] = "N2562", 2562
    b.write_text(json.dumps(m))
    rc, out, err = compare(r, str(a), str(b))
    assert rc == 2, out + err
    assert "no run in common: nothing was compared" in out, out
    assert "removed" in out and "new" in out
