"""The tests run the package sphsw_validate (validate/sphsw_validate/) in
subprocesses too (`python3 -m sphsw_validate ...`), from folders other than
validate/: pytest.ini puts validate/ on this process's path, and this puts
it on theirs."""
import os
from pathlib import Path

VALIDATE_DIR = str(Path(__file__).resolve().parents[1])
os.environ["PYTHONPATH"] = os.pathsep.join(
    [VALIDATE_DIR] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
