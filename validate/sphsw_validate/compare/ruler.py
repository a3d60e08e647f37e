"""The ruler of `validate compare`: whose validate/ package, tiers, catalog
and references judge both sides (HEAD's, or this checkout's when HEAD is a
stored baseline), and the digest of the catalog that keys the runs.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import ValidationError

# Catalog tables no solver reads: left out of the catalog digest of the run key.
JUDGING_TABLES = ("title", "source", "reference", "resolution", "thresholds", "compare")


@dataclass
class Ruler:
    root: Path
    state: str
    what: str                        # for the reader: whose ruler this is
    tiers: dict
    catalog: dict[str, dict]         # case id -> catalog table
    digest: str                      # of the parsed catalog
    legacy: bool = False             # campaign without --runs-key
    catalog_sphsw: bool = False      # campaign with --catalog-sphsw


def read_catalog(root: Path) -> dict[str, dict]:
    """Case id (upper case) -> the parsed cases/<id>.toml of a tree."""
    catalog = {}
    for path in sorted((root / "cases").glob("*.toml")):
        try:
            with open(path, "rb") as f:
                c = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise ValidationError(f"{path}: {e}")
        catalog[str(c.get("id", path.stem)).upper()] = c
    return catalog


def package_layout(root: Path) -> tuple[str, Path, Path]:
    """(module, its PYTHONPATH entry, tiers file) of the validation layer in a
    tree: the package validate/sphsw_validate/ since it carries the project's
    name, the folder validate/ itself before (a ruler or a side may be an older
    revision)."""
    package = root / "validate" / "sphsw_validate"
    if package.is_dir():
        return "sphsw_validate", root / "validate", package / "tiers.toml"
    return "validate", root, root / "validate" / "tiers.toml"


def validate_command(root: Path) -> list[str]:
    """The command that runs the validation layer of the tree at root (with
    campaign_env(root))."""
    return [sys.executable, "-m", package_layout(root)[0]]


def read_ruler(root: Path, state: str, what: str) -> Ruler:
    tiers_file = package_layout(root)[2]
    try:
        with open(tiers_file, "rb") as f:
            tiers = tomllib.load(f)["tiers"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        raise ValidationError(f"{tiers_file}: cannot read the tiers ({e})")
    catalog = read_catalog(root)
    if not catalog:
        raise ValidationError(f"no case catalog in {root}/cases")
    # What a solver could read from the catalog: everything but the tables that only
    # plan runs (the command line carries the run's N and days) or judge them.
    inputs = {k: {t: v for t, v in c.items() if t not in JUDGING_TABLES}
              for k, c in catalog.items()}
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True, default=str).encode()).hexdigest()
    help_text = subprocess.run(validate_command(root) + ["campaign", "--help"],
                               cwd=root, env=campaign_env(root), capture_output=True,
                               text=True).stdout
    if "--tier" not in help_text:
        raise ValidationError(f"{root}: `sphsw-validate campaign --help` does not run there")
    return Ruler(root, state, what, tiers, catalog, digest[:8], "--runs-key" not in help_text,
                 "--catalog-sphsw" in help_text)


def campaign_env(ruler_root: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(package_layout(ruler_root)[1])
    env["SPHSW_CATALOG_DIR"] = str(ruler_root / "cases")
    return env
