"""Revisions of the repository, checked out and built for `validate compare`.

A git revision (branch, tag, sha, HEAD~3) is checked out, detached, in its
own worktree and built in its own build folder, both under the compare
cache and named by the commit, and reused by every later comparison:

    <cache>/<commit12>/src/          git worktree at the commit (do not edit)
    <cache>/<commit12>/build/        its build folder (Release, its own CMakeLists)
    <cache>/<commit12>/build.json    what was built, when, how long it took
    <cache>/<commit12>/build.log     cmake's output

A working tree (a directory such as `.`) is built as it is, uncommitted
edits included, in <cache>/tree-<hash of its path>/build/ (incrementally);
its state is named <commit12>-dirty-<hash8>, hash8 a digest of its
uncommitted changes (tracked diff and untracked files), so the same edits
are built and run once.

The cache is <repository>/build/compare/ unless $SPHSW_COMPARE_CACHE is
set. Where ccache is on PATH (Debian's ccache; SPHSW_CCACHE=0 turns it
off) the compiler is launched through it with its base directory at the
compare cache, so the object files of two revisions' worktrees, whose
paths differ only in <commit12>, hash alike: a cold compare of
neighbouring revisions compiles only the files that changed between them
(and those that include the build's commit, build_info.hpp). Both sides build the same targets (sphsw, and sphsw-spectral where the
revision has it) with the same cmake invocation as tests/build.sh:
Release, this machine's compiler, flags from the revision's CMakeLists.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import re
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from .. import git

TARGETS = ("sphsw", "sphsw-spectral")
BINARIES = {"sphsw": Path("solver") / "sphsw",
            "sphsw-spectral": Path("reference") / "spectral" / "sphsw-spectral"}
# Changes that do not matter to a comparison: they neither build nor judge.
IRRELEVANT = re.compile(r"(^|/)[^/]*\.md$|^docs/|^reports/")


def relevant_changes(tree: Path) -> list[str]:
    """Tracked files with uncommitted changes that would build or judge differently
    (everything except *.md, docs/ and reports/)."""
    out = git.run(tree, "diff", "HEAD", "--name-only", "--no-renames")
    return [p for p in out.splitlines() if p and not IRRELEVANT.search(p)]


def tree_state(tree: Path) -> tuple[str, bool]:
    """(<commit12> or <commit12>-dirty-<hash8>, dirty) of a working tree: the digest
    covers the diff of tracked files against HEAD and the untracked files that are
    not ignored, names and contents, except those that do not matter (IRRELEVANT:
    a tree whose only changes are there is its commit)."""
    commit = git.head_commit(tree)
    diff = git.run_bytes(tree, "diff", "HEAD", "--binary", "--", ".",
                         ":(exclude,glob)**/*.md", ":(exclude)docs", ":(exclude)reports")
    untracked = git.run_bytes(tree, "ls-files", "--others", "--exclude-standard", "-z")
    names = sorted(n for n in untracked.decode().split("\0") if n and not IRRELEVANT.search(n))
    if not diff and not names:
        return commit[:12], False
    h = hashlib.sha256(diff)
    for name in names:
        h.update(b"\0" + name.encode() + b"\0")
        with contextlib.suppress(OSError):
            h.update((tree / name).read_bytes())
    return f"{commit[:12]}-dirty-{h.hexdigest()[:8]}", True


@contextlib.contextmanager
def locked(path: Path):
    """An exclusive lock on path (created): concurrent comparisons sharing a
    revision wait for each other instead of building it twice."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def worktree(repo: Path, commit: str, path: Path, log) -> Path:
    """A detached worktree of repo at commit at path (made once, reused)."""
    if (path / ".git").exists() and git.run(path, "rev-parse", "HEAD", check=False) == commit:
        return path
    git.run(repo, "worktree", "prune")
    if path.exists():
        shutil.rmtree(path)
    log(f"checking out {commit[:12]} in {path}")
    git.run(repo, "worktree", "add", "--detach", "--quiet", str(path), commit)
    return path


@dataclass
class Build:
    state: str                 # commit12 or commit12-dirty-hash8
    sphsw: Path | None
    spectral: Path | None
    seconds: float             # the build's wall time (this time; 0 if reused)
    reused: bool
    error: str | None = None   # the build failed: its first error line
    log: Path | None = None


def ccache_settings(base: Path, env: dict | None = None, which=shutil.which) -> tuple[list[str], dict]:
    """(cmake arguments, environment) that launch the compilers through ccache,
    or ([], {}) where there is none or SPHSW_CCACHE=0. CCACHE_BASEDIR = base,
    the folder holding both the source and the build folder, makes the
    absolute paths under it relative before hashing (<cache>/<a>/src/x.cpp
    from <cache>/<a>/build/solver is ../../src/x.cpp, as it is for <b>);
    CCACHE_NOHASHDIR leaves the working directory out of the hash (only -g
    builds would record it; Release has no -g)."""
    env = os.environ if env is None else env
    path = which("ccache")
    if not path or env.get("SPHSW_CCACHE", "1") == "0":
        return [], {}
    return ([f"-DCMAKE_CXX_COMPILER_LAUNCHER={path}", f"-DCMAKE_C_COMPILER_LAUNCHER={path}"],
            {"CCACHE_BASEDIR": str(base.resolve()), "CCACHE_NOHASHDIR": "1"})


def first_error(text: str) -> str:
    lines = [x.strip() for x in text.splitlines() if x.strip()]
    errs = [x for x in lines if re.search(r"\berror\b|Error", x)]
    return (errs[0] if errs else " | ".join(lines[-2:]))[:300]


def build(source: Path, folder: Path, state: str, jobs: int, log) -> Build:
    """Configure and build source's sphsw (and sphsw-spectral if it has one) in
    folder/build, unless folder/build.json says this state is built already."""
    bdir, stamp, logf = folder / "build", folder / "build.json", folder / "build.log"
    with locked(folder / "build.lock"):
        try:
            s = json.loads(stamp.read_text())
            if s.get("state") == state and s.get("sphsw") and Path(s["sphsw"]).exists():
                return Build(state, Path(s["sphsw"]), s["spectral"] and Path(s["spectral"]),
                             0.0, True, log=logf)
        except (OSError, ValueError):
            pass
        launcher, launcher_env = ccache_settings(Path(os.path.commonpath([source.resolve(),
                                                                          folder.resolve()])))
        env = {**os.environ, **launcher_env}
        log(f"building {state} from {source} in {bdir} (-j{jobs}"
            f"{', through ccache' if launcher else ''}; log {logf})")
        t0 = time.monotonic()
        with open(logf, "w") as out:
            def step(cmd):
                out.write(f"$ {' '.join(cmd)}\n")
                out.flush()
                return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, env=env).returncode
            # -U the launchers: a build folder configured with ccache that is
            # rebuilt without it (SPHSW_CCACHE=0) must not keep the cached value.
            ok = step(["cmake", "-S", str(source), "-B", str(bdir), "-DCMAKE_BUILD_TYPE=Release",
                       *(launcher or ["-UCMAKE_CXX_COMPILER_LAUNCHER", "-UCMAKE_C_COMPILER_LAUNCHER"])]) == 0
            targets = []
            if ok:
                helptext = subprocess.run(["cmake", "--build", str(bdir), "--target", "help"],
                                          capture_output=True, text=True).stdout
                # "... sphsw" (Makefiles) or "sphsw: phony" (Ninja)
                have = {m.group(1) for m in re.finditer(r"^(?:\.\.\. )?([\w.+-]+)(?::|\s*$)",
                                                        helptext, re.M)}
                targets = [t for t in TARGETS if t in have] or list(TARGETS[:1])
                ok = step(["cmake", "--build", str(bdir), "-j", str(jobs),
                           "--target", *targets]) == 0
        seconds = time.monotonic() - t0
        if not ok:
            return Build(state, None, None, seconds, False,
                         f"build of {state} failed: {first_error(logf.read_text(errors='replace'))}",
                         logf)
        found = {t: bdir / BINARIES[t] for t in targets if (bdir / BINARIES[t]).exists()}
        if "sphsw" not in found:
            return Build(state, None, None, seconds, False,
                         f"build of {state} made no {bdir / BINARIES['sphsw']}", logf)
        b = Build(state, found["sphsw"], found.get("sphsw-spectral"), seconds, False, log=logf)
        tmp = stamp.with_name(stamp.name + ".partial")
        tmp.write_text(json.dumps({
            "state": state, "source": str(source), "build": str(bdir),
            "sphsw": str(b.sphsw), "spectral": b.spectral and str(b.spectral),
            "targets": targets, "seconds": seconds, "jobs": jobs, "ccache": bool(launcher),
            "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}, indent=1) + "\n")
        os.replace(tmp, stamp)
        return b


def cache_root(repo: Path) -> Path:
    env = os.environ.get("SPHSW_COMPARE_CACHE")
    return Path(env).resolve() if env else repo / "build" / "compare"


def tree_folder(cache: Path, tree: Path) -> Path:
    return cache / f"tree-{hashlib.sha256(str(tree.resolve()).encode()).hexdigest()[:8]}"
