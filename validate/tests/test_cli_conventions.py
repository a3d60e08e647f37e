"""The command-line conventions of issue 14 for `python3 -m sphsw_validate` and
each subcommand: --help exits 0 with the usage on stdout; a usage error
exits 2 with one line on stderr and nothing on stdout; --version names the
version (the project's), the commit and where the code comes from. And the
campaign's progress: `[k/n] ... ETA` as each run finishes.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from sphsw_validate.campaign import progress
from sphsw_validate.version import VERSION

ROOT = Path(__file__).resolve().parents[2]
SUBCOMMANDS = ("score", "convergence", "find-reference", "campaign", "report", "compare", "bitwise",
               "wave-phase", "history")


def validate(*args):
    return subprocess.run([sys.executable, "-m", "sphsw_validate", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.parametrize("args", [(), *((s,) for s in SUBCOMMANDS)])
def test_help_everywhere(args):
    p = validate(*args, "--help")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("usage: python3 -m sphsw_validate"), p.stdout


@pytest.mark.parametrize("args", [
    (),                                   # no command
    ("frobnicate",),                      # unknown command
    ("score",),                           # missing argument
    ("score", "run.nc", "--frobnicate"),  # unknown option
    ("score", "run.nc", "--time-days", "five"),   # malformed number
    ("campaign", "--tier"),               # missing value
    ("convergence", "a.nc", "--measure", "l7_h"), # bad choice
    ("bitwise", "a.nc"),
])
def test_usage_errors_exit_2_with_one_line(args):
    p = validate(*args)
    assert p.returncode == 2, (args, p.returncode, p.stderr)
    assert p.stdout == ""
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and "error:" in lines[0], p.stderr


def test_version_names_version_commit_and_origin():
    p = validate("--version")
    assert p.returncode == 0, p.stderr
    m = re.fullmatch(r"python3 -m sphsw_validate (\S+) \(commit ([0-9a-f]{12}(-dirty)?|unknown), source tree\)\n",
                     p.stdout)
    assert m, p.stdout
    assert m.group(1) == VERSION
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    if head:
        assert m.group(2).startswith(head[:12])


def test_version_is_the_projects():
    cmake = (ROOT / "CMakeLists.txt").read_text()
    assert re.search(r"project\(sphsw VERSION (\S+) ", cmake).group(1) == VERSION


def test_progress_counts_and_scales_the_eta_by_cost():
    now = [0.0]
    p = progress.Progress([4.0, 1.0, 1.0, 2.0], clock=lambda: now[0])
    assert p.eta() == "ETA ?"                 # nothing computed yet
    now[0] = 10.0
    assert p.finished(1.0, reused=True) == "[1/4]"
    assert p.eta() == "ETA ?"                 # a reused run says nothing of the speed
    now[0] = 40.0
    assert p.finished(4.0, reused=False) == "[2/4]"
    # 40 s for a cost of 4 (the reused run cost none); 3 to go: 30 s
    assert p.eta_seconds() == pytest.approx(30.0)
    assert p.eta() == "ETA 30s"
    now[0] = 50.0
    p.finished(1.0, reused=False)
    assert p.eta_seconds() == pytest.approx(50.0 * 2.0 / 5.0)
    p.finished(2.0, reused=False)
    assert p.eta() == "ETA 0s" and p.done == p.total == 4
    assert progress.duration(200) == "3m20s" and progress.duration(7500) == "2h05m"
