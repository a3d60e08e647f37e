"""`validate compare` builds through ccache where it is installed
(compare/revisions.py): two revisions' worktrees, whose paths differ in
their commit folder, share the object files of unchanged sources.

A two-file C++ project is built twice by revisions.build() as two cache
folders would hold it (<cache>/<a>/src, <cache>/<b>/src); the second build
must take the unchanged file from the cache and compile only the changed
one. ccache's own statistics, in a private CCACHE_DIR, count it. A second
or so on one core; needs cmake, a C++ compiler and ccache."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from sphsw_validate.compare import revisions

needs = pytest.mark.skipif(not (shutil.which("ccache") and shutil.which("cmake") and shutil.which("c++")),
                           reason="needs ccache, cmake and a C++ compiler (tests/install_dependencies.sh)")

CMAKE = """cmake_minimum_required(VERSION 3.25)
project(tiny LANGUAGES CXX)
add_subdirectory(solver)
"""


def project(root: Path, greeting: str) -> Path:
    src = root / "src"
    src.mkdir(parents=True)
    (src / "CMakeLists.txt").write_text(CMAKE)
    src = src / "solver"   # where revisions.BINARIES looks for sphsw
    src.mkdir()
    (src / "CMakeLists.txt").write_text("add_executable(sphsw main.cpp other.cpp)\n")
    (src / "main.cpp").write_text('#include <cstdio>\nint other();\nint main() { std::printf("%d\\n", other()); }\n')
    (src / "other.cpp").write_text(f'int other() {{ return {greeting}; }}\n')
    return src.parent


def stats(env: dict) -> dict[str, int]:
    out = subprocess.run(["ccache", "--print-stats"], env=env, capture_output=True, text=True, check=True).stdout
    return {k: int(v) for k, v in (line.split("\t") for line in out.splitlines() if "\t" in line)}


def test_settings_follow_the_environment():
    args, env = revisions.ccache_settings(Path("/c"), env={}, which=lambda _: "/usr/bin/ccache")
    assert "-DCMAKE_CXX_COMPILER_LAUNCHER=/usr/bin/ccache" in args
    assert env == {"CCACHE_BASEDIR": str(Path("/c").resolve()), "CCACHE_NOHASHDIR": "1"}
    assert revisions.ccache_settings(Path("/c"), env={"SPHSW_CCACHE": "0"},
                                     which=lambda _: "/usr/bin/ccache") == ([], {})
    assert revisions.ccache_settings(Path("/c"), env={}, which=lambda _: None) == ([], {})


@needs
def test_a_neighbouring_revision_compiles_only_what_changed(tmp_path, monkeypatch):
    monkeypatch.setenv("CCACHE_DIR", str(tmp_path / "ccache"))
    monkeypatch.delenv("SPHSW_CCACHE", raising=False)
    env = dict(os.environ)
    subprocess.run(["ccache", "--zero-stats"], env=env, check=True, capture_output=True)
    cache = tmp_path / "compare"
    a = project(cache / "aaaaaaaaaaaa", "1")
    built = revisions.build(a, a.parent, "aaaaaaaaaaaa", 1, lambda *_: None)
    assert built.error is None, built.log.read_text()
    first = stats(env)
    # the cold build compiled both files, none from the cache
    assert first.get("direct_cache_hit", 0) + first.get("preprocessed_cache_hit", 0) == 0
    assert first.get("cache_miss", 0) == 2, first
    b = project(cache / "bbbbbbbbbbbb", "2")   # other.cpp changed, main.cpp the same
    built = revisions.build(b, b.parent, "bbbbbbbbbbbb", 1, lambda *_: None)
    assert built.error is None, built.log.read_text()
    assert subprocess.run([str(built.sphsw)], capture_output=True, text=True).stdout == "2\n"
    second = stats(env)
    hits = second.get("direct_cache_hit", 0) + second.get("preprocessed_cache_hit", 0)
    assert hits == 1 and second.get("cache_miss", 0) - first.get("cache_miss", 0) == 1, second
    assert re.search(r"through ccache|COMPILER_LAUNCHER", built.log.read_text())
