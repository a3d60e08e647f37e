"""Fixtures of the command-line tests: the programs (SPHSW, SPHSW_SPECTRAL
from the environment, as ctest sets them, else build/ at the project root)
and one good run file made once per session."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def program(env, default):
    path = pathlib.Path(os.environ.get(env, ROOT / "build" / default))
    if not path.exists():
        pytest.exit(f"{path} does not exist: build first (bash tests/build.sh) or set {env}", 2)
    return str(path)


@pytest.fixture(scope="session")
def sphsw():
    return program("SPHSW", "solver/sphsw")


@pytest.fixture(scope="session")
def spectral():
    return program("SPHSW_SPECTRAL", "reference/spectral/sphsw-spectral")


@pytest.fixture(scope="session")
def good_run(sphsw, tmp_path_factory):
    """A short W2 run (642 particles, 0.05 days: about a second)."""
    path = tmp_path_factory.mktemp("good") / "good.nc"
    subprocess.run([sphsw, "run", "--case", "W2", "--particles", "642", "--days", "0.05", "--out", str(path), "-q"],
                   check=True, timeout=120)
    return path
