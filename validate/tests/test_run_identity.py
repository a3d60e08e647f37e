"""A campaign reuses a run by content, not by name (issue 37, defect 2).

A run is reused only when its run digest (the sha256 of the program's
content, the case as the solver reads it, every word of its command line)
is the one its folder's run.json records, and the run.nc there is the file
the run wrote (its sha256); an analytic reference is a file per digest of
its own inputs; a run with nothing scored is an ERROR, never a PASS. Each
test is one case the rule tells apart, on the fake solver (fake_sphsw.py).
Before issue 37 each of them reused the old run (or reference) and said
PASS with the old figure.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import netCDF4
import pytest

from sphsw_validate.campaign import run_groups
from sphsw_validate.campaign.planned_run import days_csv, exact

ROOT = Path(__file__).resolve().parents[2]
FAKE = Path(__file__).resolve().parent / "fake_sphsw.py"

TIER = """
[tiers.tiny]
description = "the fake solver's cases"
variants = "first"
ladder = [642]
spectral = []
"""


def campaign(tmp: Path, *args, sphsw: Path = FAKE, env=None, tier=TIER):
    (tmp / "tiers.toml").write_text(tier)
    cmd = [sys.executable, "-m", "sphsw_validate", "campaign", "--tier", "tiny",
           "--tiers", str(tmp / "tiers.toml"), "--sphsw", str(sphsw), "--no-spectral",
           "--out", str(tmp / "runs"), "--report-dir", str(tmp / "reports"),
           "--runs-key", "key", "--campaign-id", "c", "--no-report", *args]
    p = subprocess.run(cmd, cwd=ROOT, env={**os.environ, **(env or {})}, capture_output=True,
                       text=True, timeout=300)
    m = None
    mp = tmp / "reports" / "c" / "metrics.json"
    if mp.exists():
        m = json.loads(mp.read_text())
    return p, m


def rows(m: dict) -> dict:
    return {r["case"]: r for r in m["runs"]}


def folder(tmp: Path, case="W2") -> Path:
    return tmp / "runs" / "key" / case / "alpha0" / "N642_1d"


def fake_build(where: Path, error: str) -> Path:
    """A copy of the fake solver whose depth error is `error`: another build."""
    where.parent.mkdir(parents=True, exist_ok=True)
    text = FAKE.read_text().replace('os.environ.get("FAKE_SPHSW_ERROR", "1e-3")',
                                    f'os.environ.get("FAKE_SPHSW_ERROR", "{error}")')
    where.write_text(text)
    where.chmod(0o755)
    return where


def test_two_builds_at_one_path_are_two_runs(tmp_path):
    """Two dirty trees (one runs folder key) built different programs: the second
    campaign reruns; the first build's folder is kept aside, and comes back
    (reused, nothing run) when that build is back. The same content at another
    path is the same run."""
    prog = tmp_path / "bin" / "sphsw"
    fake_build(prog, "1e-3")
    p, m1 = campaign(tmp_path, "--cases", "W2", sphsw=prog)
    assert p.returncode == 0, p.stdout + p.stderr
    (r1,) = m1["runs"]
    assert not r1["reused"] and r1["status"] == "PASS" and r1["run_digest"]
    with netCDF4.Dataset(folder(tmp_path) / "run.nc") as d:
        assert d.getncattr("run_digest") == r1["run_digest"]

    fake_build(prog, "2e-3")                       # the other tree's build, same path
    p, m2 = campaign(tmp_path, "--cases", "W2", sphsw=prog)
    assert p.returncode == 0, p.stdout + p.stderr
    (r2,) = m2["runs"]
    assert not r2["reused"], "a run of another build was reused"
    assert r2["run_digest"] != r1["run_digest"]
    assert r2["l2_h"] == pytest.approx(2 * r1["l2_h"], rel=1e-3)
    aside = folder(tmp_path).with_name(f"N642_1d@{r1['run_digest'][:12]}")
    assert (aside / "run.nc").exists(), "the first build's run was overwritten"

    fake_build(prog, "1e-3")                       # back to the first build
    p, m3 = campaign(tmp_path, "--cases", "W2", sphsw=prog)
    (r3,) = m3["runs"]
    assert r3["reused"] and r3["run_digest"] == r1["run_digest"] and r3["l2_h"] == r1["l2_h"]
    assert "kept" in p.stdout and not aside.exists()

    other = fake_build(tmp_path / "elsewhere" / "sphsw", "1e-3")   # same content
    p, m4 = campaign(tmp_path, "--cases", "W2", sphsw=other)
    (r4,) = m4["runs"]
    assert r4["reused"] and r4["run_digest"] == r1["run_digest"]


def write_catalog(folder: Path, eta: float = 1.0, output_days=(1.0,), reference="analytic"):
    """A catalog.json for the fake solver (its `cases --json` with --catalog DIR)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import fake_sphsw
    entry = json.loads(json.dumps(fake_sphsw.CATALOG[0]))
    entry["solver"] = {"eta": eta}
    entry["output_days"] = list(output_days)
    entry["reference"] = reference
    for v in entry["variants"]:
        v["output_days"] = list(output_days)
        v["reference"] = reference
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "catalog.json").write_text(json.dumps([entry]))


def test_catalog_edit_is_another_run(tmp_path):
    """A catalog (--cases-dir) whose [solver] eta changed gives the run made with
    the new eta, not the old run's l2(h)."""
    cases = tmp_path / "cases"
    write_catalog(cases, eta=1.0)
    p, m1 = campaign(tmp_path, "--cases-dir", str(cases))
    assert p.returncode == 0, p.stdout + p.stderr
    write_catalog(cases, eta=1.5)
    p, m2 = campaign(tmp_path, "--cases-dir", str(cases))
    assert p.returncode == 0, p.stdout + p.stderr
    r1, r2 = rows(m1)["W2"], rows(m2)["W2"]
    assert not r2["reused"] and r2["run_digest"] != r1["run_digest"]
    assert r2["l2_h"] == pytest.approx(1.5 * r1["l2_h"], rel=1e-3)
    # a catalog of the same content elsewhere: the same run
    copy = tmp_path / "cases-copy"
    shutil.copytree(cases, copy)
    p, m3 = campaign(tmp_path, "--cases-dir", str(copy))
    assert rows(m3)["W2"]["reused"] and rows(m3)["W2"]["l2_h"] == r2["l2_h"]


def test_output_days_change_remakes_the_reference_and_scores(tmp_path):
    """The catalog's output days change: the analytic reference is made anew for
    them (its file is named by its inputs' digest), so the run is scored at
    every day; before, the old reference was reused, the run was NOREF and the
    campaign said PASS with nothing scored."""
    cases = tmp_path / "cases"
    write_catalog(cases, output_days=(1.0,))
    p, m1 = campaign(tmp_path, "--cases-dir", str(cases))
    assert p.returncode == 0, p.stdout + p.stderr
    write_catalog(cases, output_days=(0.5, 1.0))
    p, m2 = campaign(tmp_path, "--cases-dir", str(cases))
    assert p.returncode == 0, p.stdout + p.stderr
    r = rows(m2)["W2"]
    assert r["status"] == "PASS" and [t["time_days"] for t in r["per_time"]] == [0.5, 1.0]
    refs = sorted(folder(tmp_path).parent.glob("reference_1d-*.nc"))
    assert len(refs) == 2 and r["reference_sha256"]


def test_a_changed_reference_file_is_remade(tmp_path):
    """The analytic reference file changed after it was made (another sha256 than
    its .json records): remade before scoring, not read."""
    p, m1 = campaign(tmp_path, "--cases", "W2")
    (ref,) = folder(tmp_path).parent.glob("reference_1d-*.nc")
    with netCDF4.Dataset(ref, "a") as d:
        d["h"][0, 0, 0] = d["h"][0, 0, 0] + 500.0
    p, m2 = campaign(tmp_path, "--cases", "W2")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "remake" in p.stdout
    assert rows(m2)["W2"]["l2_h"] == rows(m1)["W2"]["l2_h"]
    assert rows(m2)["W2"]["reference_sha256"] == rows(m1)["W2"]["reference_sha256"]


def test_no_reference_is_an_error_not_a_pass(tmp_path):
    """A run with nothing scored (no stored reference covers it) is an ERROR row
    with the reason, and the campaign exits 1; it was NOREF and PASS."""
    cases = tmp_path / "cases"
    write_catalog(cases, reference="spectral")
    (tmp_path / "refs").mkdir()
    p, m = campaign(tmp_path, "--cases-dir", str(cases), "--reference-dir", str(tmp_path / "refs"))
    assert p.returncode == 1, p.stdout + p.stderr
    r = rows(m)["W2"]
    assert r["status"] == "ERROR" and r["l2_h"] is None
    assert any(x.startswith("not scored: no reference for W2") for x in r["reasons"]), r["reasons"]
    assert m["overall"]["status"] == "FAIL" and m["cases"][0]["status"] == "ERROR"


GROUP_TIER = """
[tiers.tiny]
description = "one run group"
[[tiers.tiny.groups]]
id = "g"
case = "W2"
particles = [642]
options = {{ cfl = {cfl} }}
verdicts = [{{ kind = "survived" }}]
"""


def test_option_digits_are_another_run(tmp_path):
    """--cfl 0.4 and --cfl 0.4000001 are two runs: the command carries every digit
    (it said `--cfl 0.4` for both, and reused the first run)."""
    p, m1 = campaign(tmp_path, tier=GROUP_TIER.format(cfl="0.4"))
    assert p.returncode == 0, p.stdout + p.stderr
    p, m2 = campaign(tmp_path, tier=GROUP_TIER.format(cfl="0.4000001"))
    assert p.returncode == 0, p.stdout + p.stderr
    (r1,), (r2,) = m1["runs"], m2["runs"]
    assert "--cfl 0.4 " in r1["command"] and "--cfl 0.4000001 " in r2["command"]
    assert not r2["reused"] and r2["run_digest"] != r1["run_digest"] and r2["l2_h"] != r1["l2_h"]
    assert run_groups.option_args({"cfl": 0.4000001}) == ["--cfl", "0.4000001"]
    assert exact(0.1 + 0.2) == "0.30000000000000004" and exact(0.5) == "0.5"
    assert days_csv([1.0, 2.0000000001]) == "1,2.0000000001"


def test_a_run_file_changed_on_disk_is_an_error(tmp_path):
    """run.nc is not the file its run wrote (another sha256 than run.json's): an
    ERROR row saying so, not a score of whatever is there; --force reruns it."""
    p, m1 = campaign(tmp_path, "--cases", "W2")
    run = folder(tmp_path) / "run.nc"
    with netCDF4.Dataset(run, "a") as d:
        d["h"][0, 0, 0] = d["h"][0, 0, 0] + 1.0
    p, m2 = campaign(tmp_path, "--cases", "W2")
    assert p.returncode == 1, p.stdout + p.stderr
    r = rows(m2)["W2"]
    assert r["status"] == "ERROR" and "is not the file its run wrote" in " ".join(r["reasons"])
    # validate score sees it too (run.json beside it records the sha256)
    s = subprocess.run([sys.executable, "-m", "sphsw_validate", "score", str(run), "--reference",
                        str(next(folder(tmp_path).parent.glob("reference_1d-*.nc")))],
                       cwd=ROOT, capture_output=True, text=True)
    assert s.returncode == 2 and "corrupt or changed since it was written" in s.stderr, s.stderr
    p, m3 = campaign(tmp_path, "--cases", "W2", "--force")
    assert p.returncode == 0 and rows(m3)["W2"]["l2_h"] == rows(m1)["W2"]["l2_h"]


def test_an_undigested_folder_is_kept_aside_and_rerun(tmp_path):
    """A folder of a campaign before issue 37 (run.json without run_digest) is not
    reused and not overwritten: moved to N642_1d@undigested, the run made anew."""
    p, m1 = campaign(tmp_path, "--cases", "W2")
    rec = json.loads((folder(tmp_path) / "run.json").read_text())
    del rec["run_digest"]
    (folder(tmp_path) / "run.json").write_text(json.dumps(rec))
    p, m2 = campaign(tmp_path, "--cases", "W2")
    assert p.returncode == 0, p.stdout + p.stderr
    assert not rows(m2)["W2"]["reused"]
    assert (folder(tmp_path).with_name("N642_1d@undigested") / "run.nc").exists()
