"""Every library tests/install_dependencies.sh installs is one the build uses
(issue 14: libfftw3-dev was installed while nothing used it).

Each -dev package is mapped to the name the build finds it by; the test
fails for a -dev package with no such use in a CMakeLists.txt, and for a
-dev package missing from the map (add it, with where it is used).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Debian -dev package -> what CMake finds it by (find_package or pkg-config
# module) in some CMakeLists.txt.
FOUND_AS = {
    "libeigen3-dev": r"find_package\(Eigen3",
    "libopenmpi-dev": r"find_package\(MPI",
    "libnetcdf-dev": r"pkg_check_modules\(NETCDF[^)]*\bnetcdf\b",
    "libgtest-dev": r"find_package\(GTest",
    "libcli11-dev": r"find_package\(CLI11",
    "libtomlplusplus-dev": r"find_package\(tomlplusplus",
    "libsharp-dev": r"pkg_check_modules\(SHARP[^)]*\blibsharp\b",
}


def installed_packages() -> list[str]:
    text = (ROOT / "tests" / "install_dependencies.sh").read_text()
    block = re.search(r"packages=\((.*?)\)", text, re.S).group(1)
    return [w for line in block.splitlines() for w in line.split("#")[0].split()]


def cmake_text() -> str:
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "CMakeLists.txt", "*/CMakeLists.txt"],
                           capture_output=True, text=True, check=True).stdout.split()
    return "\n".join((ROOT / f).read_text() for f in files)


def test_every_development_package_is_used_by_the_build():
    cmake = cmake_text()
    dev = [p for p in installed_packages() if p.endswith("-dev")]
    assert "libnetcdf-dev" in dev  # the list was read
    for package in dev:
        assert package in FOUND_AS, f"{package}: installed, but no use of it is known to this test"
        assert re.search(FOUND_AS[package], cmake), f"{package}: installed, but no CMakeLists.txt finds it"


def test_fftw_is_gone():
    # libsharp does its own FFTs (docs/design/spectral_model.md); nothing else transforms.
    assert not any("fftw" in p for p in installed_packages())
    assert "fftw" not in cmake_text().lower()
