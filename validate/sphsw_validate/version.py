"""What `--version` prints, and which commit this code is.

VERSION is the project's (CMakeLists.txt `project(sphsw VERSION ...)`;
validate/tests/test_cli_conventions.py keeps the two equal). From a source
tree the commit is the checkout's (with -dirty for uncommitted changes to
tracked files); an installed copy (cmake --install) has the commit and
build type of the build it was installed from in _build_info.py, written
by the build (the build_info target of the top-level CMakeLists.txt).
"""

from __future__ import annotations

from . import git
from .locations import ROOT, in_source_tree

VERSION = "0.1"


def commit_key() -> tuple[str, str, bool]:
    """(full commit, <commit12>[-dirty], dirty): the checkout's, else the build's
    an installed copy was made from, else ("unknown", "unknown", False)."""
    full = git.quiet(ROOT, "rev-parse", "HEAD")
    if full:
        dirty = bool(git.quiet(ROOT, "status", "--porcelain", "--untracked-files=no"))
    else:  # an installed copy: the commit it was built from
        try:
            from . import _build_info  # only in an installed copy
            full, dirty = _build_info.GIT_COMMIT, bool(_build_info.GIT_DIRTY)
        except ImportError:
            full, dirty = "unknown", False
    key = full[:12] + ("-dirty" if dirty else "")
    return full, key, dirty


def commit_and_origin() -> tuple[str, str]:
    try:
        from . import _build_info  # only in an installed copy
        return (_build_info.GIT_COMMIT[:12] + ("-dirty" if _build_info.GIT_DIRTY else ""),
                f"installed, {_build_info.BUILD_TYPE} build")
    except ImportError:
        full, key, _ = commit_key()
        return ("unknown" if full == "unknown" else key), ("source tree" if in_source_tree() else "installed")


def version_text(prog: str) -> str:
    commit, origin = commit_and_origin()
    return f"{prog} {VERSION} (commit {commit}, {origin})"
