"""What `--version` prints: the version, the git commit (with -dirty) and
where the code comes from.

VERSION is the project's (CMakeLists.txt `project(sphsw VERSION ...)`;
validate/tests/test_cli_conventions.py keeps the two equal). From a source
tree the commit is the checkout's; an installed copy (cmake --install) has
the commit and build type of the build it was installed from in
_build_info.py, written by reference/format/build_info.cmake.
"""

from __future__ import annotations

VERSION = "0.1"


def commit_and_origin() -> tuple[str, str]:
    try:
        from . import _build_info  # only in an installed copy
        return (_build_info.GIT_COMMIT[:12] + ("-dirty" if _build_info.GIT_DIRTY else ""),
                f"installed, {_build_info.BUILD_TYPE} build")
    except ImportError:
        from .execute import commit_key
        from .locations import in_source_tree
        full, key, _ = commit_key()
        return ("unknown" if full == "unknown" else key), ("source tree" if in_source_tree() else "installed")


def version_text(prog: str) -> str:
    commit, origin = commit_and_origin()
    return f"{prog} {VERSION} (commit {commit}, {origin})"
