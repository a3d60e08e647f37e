"""`python3 -m sphsw_validate history`: the figures of campaigns (metrics.json) and
comparisons (compare.json) kept under folders, against commit. On small
synthetic files in temporary folders; the commit dates from a throwaway git
repository.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from sphsw_validate.__main__ import main
from sphsw_validate.history import points

ROOT = Path(__file__).resolve().parents[2]
OLD, NEW = "1" * 40, "2" * 40     # commits git does not know: ordered by when measured


def campaign(commit: str, start: str, wall: float, l2: float, tier="smoke", cid=None,
             status="PASS", dirty=False) -> dict:
    key = commit[:12] + ("-dirty" if dirty else "")
    runs = [{"case": "W2", "variant": "alpha=0", "method": "sph", "resolution": "N642",
             "n": 642, "days": 1.0, "group": None, "status": status, "l2_h": l2,
             "core_seconds": 1.5},
            {"case": "W5", "variant": "default", "method": "sph", "resolution": "N642",
             "n": 642, "days": 5.0, "group": None, "status": "ERROR", "l2_h": None,
             "core_seconds": None}]
    return {"campaign": {"id": cid or f"{tier}-{key}", "tier": tier, "commit": commit,
                         "commit_key": key, "dirty": dirty, "start_utc": start,
                         "end_utc": start, "wall_seconds": wall, "jobs": 2,
                         "machine": {"host": "box", "cpu": "CPU X", "cores": 4}},
            "overall": {"status": "FAIL", "run_counts": {status: 1, "ERROR": 1}},
            "cases": [], "convergence": [], "runs": runs, "groups": [], "skipped": []}


def comparison(base: str, head: str) -> dict:
    side = {"status": "PASS", "l2_h": 2e-3, "core_seconds": 3.0}
    return {"base": {"spec": "main", "kind": "revision", "commit": base, "state": base[:12]},
            "head": {"spec": ".", "kind": "tree", "commit": head,
                     "state": head[:12] + "-dirty-abcd1234"},
            "tier": "smoke", "cases": ["W2"], "repeat": 1,
            "runs": [{"case": "W2", "variant": "alpha=0", "method": "sph",
                      "resolution": "N642", "days": 1.0, "class": "roundoff",
                      "base": side, "head": {**side, "core_seconds": 2.4}}],
            "overall": {"counts": {"roundoff": 1}, "core_seconds": {"ratio": 0.8}},
            "machine": {"host": "box", "cpu": "CPU X", "cores": 4},
            "timing": {"start_utc": "2026-12-03T10:00:00Z"}}


def keep(folder: Path, name: str, data: dict, file="metrics.json") -> Path:
    (folder / name).mkdir(parents=True, exist_ok=True)
    path = folder / name / file
    path.write_text(json.dumps(data))
    return path


@pytest.fixture
def reports(tmp_path):
    """Two smoke campaigns, the newer one in the folder that sorts first."""
    r = tmp_path / "reports"
    keep(r, "b-old", campaign(OLD, "2026-12-01T10:00:00Z", 8.0, 1.0e-3))
    keep(r, "a-new", campaign(NEW, "2026-12-02T10:00:00Z", 6.0, 1.1e-3))
    return r


def history(capsys, *args) -> tuple[int, str, str]:
    rc = main(["history", *map(str, args)])
    out, err = capsys.readouterr()
    return rc, out, err


def table_rows(out: str, figure: str) -> list[list[str]]:
    """The rows (cells split on 2+ spaces) of one figure's table."""
    block = out.split("\n\n")
    lines = next(b for b in block if b.splitlines()[0] == figure).splitlines()
    return [[c for c in line.strip().split("  ") if c.strip()] for line in lines[2:]]


def test_a_figure_against_commit_in_the_order_measured(capsys, reports):
    rc, out, err = history(capsys, reports, "--figure", "smoke wall_seconds")
    assert rc == 0 and err == ""
    rows = table_rows(out, "smoke wall_seconds")
    assert [r[0] for r in rows] == [OLD[:12], NEW[:12]]          # not the folders' order
    assert [r[3].strip() for r in rows] == ["8", "6"]
    assert rows[1][4].strip() == "x0.75"                          # against the point before
    assert "box: CPU X, 4 cores, 2 at a time" in out
    assert out.splitlines()[0] == "smoke wall_seconds"           # only the figure chosen


def test_every_kind_of_figure_of_a_campaign(capsys, reports):
    rc, out, _ = history(capsys, reports, "--list")
    assert rc == 0
    names = [line.split("  ")[0] for line in out.splitlines()[1:]]
    assert names == ["smoke core_seconds", "smoke runs", "smoke runs ERROR", "smoke runs PASS",
                     "smoke wall_seconds", "W2 alpha=0 N642 1d core_seconds",
                     "W2 alpha=0 N642 1d l2_h"]                   # W5 was not scored: no point
    rc, out, _ = history(capsys, reports, "--figure", "smoke runs*")
    assert table_rows(out, "smoke runs PASS")[0][3].strip() == "1"
    assert table_rows(out, "smoke runs")[0][3].strip() == "2"


def test_globs_choose_case_insensitively_and_a_typo_is_exit_2(capsys, reports):
    rc, out, _ = history(capsys, reports, "--figure", "w2*L2_H", "--figure", "smoke core*")
    assert rc == 0
    assert [b.splitlines()[0] for b in out.strip().split("\n\n")] == [
        "smoke core_seconds", "W2 alpha=0 N642 1d l2_h"]
    rc, out, err = history(capsys, reports, "--figure", "W9*")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "--figure 'W9*' matches no figure" in err


def test_csv_keeps_full_precision(capsys, reports):
    rc, out, _ = history(capsys, reports, "--csv", "--figure", "*l2_h")
    assert rc == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [(r["commit"], float(r["value"])) for r in rows] == [(OLD, 1.0e-3), (NEW, 1.1e-3)]
    assert rows[0]["tier"] == "smoke" and rows[0]["committed"] == ""   # git does not know it
    assert rows[1]["source"] == "a-new"


def test_plot_writes_a_png_and_refuses_too_many_figures(capsys, reports, tmp_path):
    png = tmp_path / "h.png"
    rc, out, _ = history(capsys, reports, "--figure", "*l2_h", "--figure", "smoke wall*",
                         "--plot", png)
    assert rc == 0 and out.rstrip().endswith(f"plot: {png}")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000
    for k in range(20):   # more figures than a plot can show
        keep(reports, f"c{k}", campaign(OLD, "2026-12-01T10:00:00Z", 8.0, 1e-3, tier=f"t{k}"))
    rc, out, err = history(capsys, reports, "--plot", tmp_path / "many.png")
    assert rc == 2 and out == "" and "--plot draws at most 16 figures" in err
    assert not (tmp_path / "many.png").exists()


def test_a_subset_of_a_tier_is_its_own_series(capsys, reports):
    keep(reports, "subset", campaign(NEW, "2026-12-02T11:00:00Z", 1.0, 1.1e-3,
                                     cid=f"smoke-{NEW[:12]}-cases-W2"))
    rc, out, _ = history(capsys, reports, "--figure", "smoke*wall_seconds")
    assert rc == 0
    assert table_rows(out, "smoke (cases-W2) wall_seconds")[0][3].strip() == "1"
    assert len(table_rows(out, "smoke wall_seconds")) == 2        # the whole tier's alone
    # the run's own figure is the same run whatever the campaign: one series, two tiers
    rc, out, _ = history(capsys, reports, "--figure", "W2*l2_h")
    rows = table_rows(out, "W2 alpha=0 N642 1d l2_h")
    assert [r[2] for r in rows] == ["smoke", "smoke", "smoke (cases-W2)"]


def test_a_point_read_twice_counts_once(capsys, reports):
    shutil.copytree(reports / "a-new", reports / "copy-of-new")
    rc, out, _ = history(capsys, reports, "--figure", "smoke wall_seconds")
    assert len(table_rows(out, "smoke wall_seconds")) == 2


def test_a_comparison_gives_its_figures_at_heads_commit_and_each_sides_runs(capsys, reports):
    keep(reports, "compare-x", comparison(OLD, NEW), "compare.json")
    rc, out, _ = history(capsys, reports, "--csv")
    assert rc == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    ratio = [r for r in rows if r["figure"] == "compare smoke (cases-W2) core_seconds_ratio"]
    assert [(r["commit_key"], float(r["value"])) for r in ratio] == [
        (NEW[:12] + "-dirty-abcd1234", 0.8)]
    cores = {(r["commit"], r["tier"], float(r["value"])) for r in rows
             if r["figure"] == "W2 alpha=0 N642 1d core_seconds"}
    assert cores == {(OLD, "smoke", 1.5), (NEW, "smoke", 1.5),
                     (OLD, "smoke (cases-W2)", 3.0), (NEW, "smoke (cases-W2)", 2.4)}


def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path):
    rc, out, err = history(capsys, tmp_path / "nowhere")
    assert (rc, out) == (2, "") and "nowhere: no such folder or file" in err
    (tmp_path / "empty").mkdir()
    rc, out, err = history(capsys, tmp_path / "empty")
    assert (rc, out) == (2, "") and "no campaign metrics.json or compare.json" in err
    bad = keep(tmp_path / "r", "broken", {"campaign": {}})
    bad.write_text("{not json")
    rc, out, err = history(capsys, tmp_path / "r")
    assert (rc, out) == (2, "") and f"{bad}: not a readable JSON file" in err
    bad.write_text(json.dumps({"something": "else"}))
    rc, out, err = history(capsys, tmp_path / "r")
    assert (rc, out) == (2, "") and "not a campaign's metrics.json" in err
    assert err.count("\n") == 1


def test_the_command_line_exits_2_with_one_line(tmp_path):
    p = subprocess.run([sys.executable, "-m", "sphsw_validate", "history", str(tmp_path)],
                       cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.startswith("validate: no campaign metrics.json") and p.stderr.count("\n") == 1


def git(repo: Path, *args, date: str | None = None) -> str:
    env = {**os.environ, "GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t",
           "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@t"}
    if date:
        env.update(GIT_AUTHOR_DATE=date, GIT_COMMITTER_DATE=date)
    return subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True,
                          env=env, check=True).stdout.strip()


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_points_are_ordered_by_commit_date_where_git_knows_the_commit(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    git(repo, "init", "-q")
    git(repo, "commit", "-q", "--allow-empty", "-m", "first", date="2026-11-01T09:00:00+00:00")
    first = git(repo, "rev-parse", "HEAD")
    git(repo, "commit", "-q", "--allow-empty", "-m", "second", date="2026-11-05T09:00:00+00:00")
    second = git(repo, "rev-parse", "HEAD")
    # measured in the other order: the second commit's campaign ran first
    late = points.campaign_points(campaign(first, "2026-12-09T00:00:00Z", 5.0, 1e-3), "late")
    early = points.campaign_points(campaign(second, "2026-12-01T00:00:00Z", 4.0, 1e-3), "early")
    dated = points.ordered(points.dated(early + late, repo=repo))
    walls = [p for p in dated if p.figure == "smoke wall_seconds"]
    assert [p.commit for p in walls] == [first, second]
    assert walls[0].committed == "2026-11-01T09:00:00+00:00"
    assert points.dated(points.campaign_points(campaign(OLD, "x", 1.0, 1.0), "s"),
                        repo=repo)[0].committed is None


@pytest.mark.skipif(not (ROOT / "reports" / "example-smoke" / "metrics.json").is_file(),
                    reason="no example reports in this checkout")
def test_the_repositorys_kept_reports(capsys):
    rc, out, _ = history(capsys, ROOT / "reports", "--figure", "smoke wall_seconds",
                         "--figure", "compare smoke core_seconds_ratio")
    assert rc == 0
    smoke = json.loads((ROOT / "reports" / "example-smoke" / "metrics.json").read_text())
    row = next(r for r in table_rows(out, "smoke wall_seconds") if r[-1] == "example-smoke")
    assert row[0] == smoke["campaign"]["commit_key"]
    assert float(row[3]) == pytest.approx(smoke["campaign"]["wall_seconds"], rel=1e-3)
    assert len(table_rows(out, "compare smoke core_seconds_ratio")) >= 1
