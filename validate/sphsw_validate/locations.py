"""Where the programs, the stored references and the default output folders
are, for validate run from a source tree or installed.

- From a source tree (this package inside a checkout: CMakeLists.txt and
  cases/ beside it): the tree's build/ programs, reference/, runs/ and
  reports/, as always.
- Installed (`cmake --install build --prefix P`, run as P/bin/sphsw-validate,
  which sets SPHSW_PREFIX): P/bin/sphsw, P/bin/sphsw-spectral,
  P/share/sphsw/reference; runs/ and reports/ in the current folder.
- Otherwise (e.g. installed with pip): the programs on PATH, ./reference.
The catalog is always the solver's reading of it (`sphsw cases --json`),
and an installed sphsw reads the catalog installed beside it.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

# The folder that holds this package: a checkout's root when run from a
# source tree (every module asks here, none works it out itself).
PACKAGE_DIR = Path(__file__).resolve().parent
ROOT = PACKAGE_DIR.parent.parent  # the package is validate/sphsw_validate/
BUILD_PATHS = {"sphsw": Path("build") / "solver" / "sphsw",
               "sphsw-spectral": Path("build") / "reference" / "spectral" / "sphsw-spectral"}


def in_source_tree() -> bool:
    return (ROOT / "CMakeLists.txt").is_file() and (ROOT / "cases").is_dir()


def prefix() -> Path | None:
    p = os.environ.get("SPHSW_PREFIX")
    return Path(p) if p else None


def program(name: str) -> Path:
    """sphsw or sphsw-spectral (which may not exist: callers say so)."""
    if in_source_tree():
        return ROOT / BUILD_PATHS[name]
    if prefix() is not None:
        return prefix() / "bin" / name
    found = shutil.which(name)
    return Path(found) if found else Path(name)


def reference_dir() -> Path:
    if in_source_tree():
        return ROOT / "reference"
    if prefix() is not None:
        return prefix() / "share" / "sphsw" / "reference"
    return Path.cwd() / "reference"


def work_dir() -> Path:
    """Where runs/ and reports/ go by default."""
    return ROOT if in_source_tree() else Path.cwd()
