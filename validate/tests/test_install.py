"""Installable (issue 14, item 3): `cmake --install build --prefix P` gives
P/bin/sphsw, sphsw-spectral and sphsw-validate, the catalog and the
references, and they work from any folder: the installed sphsw reads the
installed catalog, sphsw-validate runs a campaign with the installed
programs, writing runs/ and reports/ in the current folder. And
validate/pyproject.toml builds a wheel (setuptools, offline) with the
package and the sphsw-validate entry point.

Needs the build (build/; tests/run_all.sh builds it first; skipped if not
built). About 15 s.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
VERSION_LINE = r"{} \S+ \(commit ([0-9a-f]{{12}}(-dirty)?|unknown), {}\)"

pytestmark = pytest.mark.skipif(
    not (BUILD / "solver" / "sphsw").exists() or not (BUILD / "reference" / "spectral" / "sphsw-spectral").exists(),
    reason="sphsw and sphsw-spectral not built (bash tests/build.sh builds them)")

TINY_TIER = """
[tiers.tiny]
description = "one tiny case, from the installed programs"
variants = "first"
ladder = [642]
days = 0.2
spectral = []
"""


@pytest.fixture(scope="module")
def prefix(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("prefix")
    r = subprocess.run(["cmake", "--install", str(BUILD), "--prefix", str(p)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return p


@pytest.fixture()
def elsewhere(tmp_path) -> Path:
    """A folder outside the source tree and the prefix, with no PATH to the build."""
    d = tmp_path / "elsewhere"
    d.mkdir()
    return d


def run(cmd, cwd, timeout=120):
    env = {"PATH": "/usr/bin:/bin", "HOME": str(cwd), "OMPI_ALLOW_RUN_AS_ROOT": "1",
           "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
    return subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def head_commit() -> str:
    return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()[:12]


def test_installed_programs_name_version_commit_and_build(prefix, elsewhere):
    for name in ("sphsw", "sphsw-spectral"):
        p = run([prefix / "bin" / name, "--version"], elsewhere)
        assert p.returncode == 0, p.stderr
        m = re.fullmatch(VERSION_LINE.format(re.escape(name), r"[A-Za-z]+ build") + "\n", p.stdout)
        assert m, p.stdout
        assert m.group(1).startswith(head_commit()), (p.stdout, head_commit())
    p = run([prefix / "bin" / "sphsw-validate", "--version"], elsewhere)
    assert p.returncode == 0, p.stderr
    m = re.fullmatch(VERSION_LINE.format("sphsw-validate", r"installed, [A-Za-z]+ build") + "\n", p.stdout)
    assert m and m.group(1).startswith(head_commit()), p.stdout


def test_installed_sphsw_reads_the_installed_catalog(prefix, elsewhere):
    p = run([prefix / "bin" / "sphsw", "cases", "--json"], elsewhere)
    assert p.returncode == 0, p.stderr
    cases = json.loads(p.stdout)
    ids = {c["id"] for c in cases}
    assert {"W1", "W2", "W5", "W6", "GAL", "LSB"} <= ids
    installed = prefix / "share" / "sphsw" / "cases"
    # the catalog beside the program, not the source tree's cases/
    assert all(Path(c["file"]).parent == installed for c in cases), [c["file"] for c in cases]
    assert sorted(p.name for p in installed.glob("*.toml")) == sorted(p.name for p in (ROOT / "cases").glob("*.toml"))


def test_installed_validate_helps_and_runs_a_campaign_from_any_folder(prefix, elsewhere):
    p = run([prefix / "bin" / "sphsw-validate", "--help"], elsewhere)
    assert p.returncode == 0 and p.stdout.startswith("usage: sphsw-validate"), p.stdout + p.stderr
    (elsewhere / "tiers.toml").write_text(TINY_TIER)
    p = run([prefix / "bin" / "sphsw-validate", "campaign", "--tier", "tiny", "--tiers", "tiers.toml",
             "--cases", "W2", "--jobs", "1", "--no-spectral"], elsewhere, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "[1/1] PASS" in p.stdout
    metrics = next((elsewhere / "reports").glob("*/metrics.json"))
    m = json.loads(metrics.read_text())
    assert Path(m["campaign"]["solver"]) == prefix / "bin" / "sphsw"
    assert m["campaign"]["commit"].startswith(head_commit())
    assert [r["status"] for r in m["runs"]] == ["PASS"]
    # runs/ in the current folder, under the installed build's commit (the
    # metrics hold it relative to the report folder: validate/sphsw_validate/files/metrics_paths.py)
    run_file = (metrics.parent / m["runs"][0]["run_file"]).resolve()
    assert run_file.is_file() and run_file.is_relative_to((elsewhere / "runs" / m["campaign"]["commit_key"]).resolve())
    assert (prefix / "share" / "sphsw" / "reference" / "data" / "W5_T213.nc").is_file()


def test_pyproject_builds_a_wheel_with_the_package_and_command(tmp_path):
    src = tmp_path / "validate"
    shutil.copytree(ROOT / "validate", src, ignore=shutil.ignore_patterns("__pycache__", "build", "*.egg-info"))
    out = tmp_path / "dist"
    code = ("import setuptools.build_meta as b, sys; "
            f"print(b.build_wheel({str(out)!r}))")
    p = subprocess.run([sys.executable, "-c", code], cwd=src, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    wheel = out / p.stdout.strip().splitlines()[-1]
    from sphsw_validate.version import VERSION
    assert wheel.name == f"sphsw_validate-{VERSION}-py3-none-any.whl"
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        entry = z.read(f"sphsw_validate-{VERSION}.dist-info/entry_points.txt").decode()
    assert {"sphsw_validate/__main__.py", "sphsw_validate/metrics/score.py",
            "sphsw_validate/tiers.toml", "sphsw_validate/history/command.py",
            "sphsw_validate/report/templates/campaign.html.j2",
            "sphsw_validate/report/templates/compare.css"} <= names
    # Nothing at the top level named validate: Debian's python3-configobj
    # installs a module of that name, and the two would shadow each other.
    assert not any(n.startswith(("validate/", "validate.py", "tests/")) for n in names), sorted(names)[:20]
    assert "sphsw-validate = sphsw_validate.__main__:console" in entry
