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


def read_ruler(root: Path, state: str, what: str) -> Ruler:
    try:
        with open(root / "validate" / "tiers.toml", "rb") as f:
            tiers = tomllib.load(f)["tiers"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        raise ValidationError(f"{root}/validate/tiers.toml: cannot read the tiers ({e})")
    catalog = read_catalog(root)
    if not catalog:
        raise ValidationError(f"no case catalog in {root}/cases")
    # What a solver could read from the catalog: everything but the tables that only
    # plan runs (the command line carries the run's N and days) or judge them.
    inputs = {k: {t: v for t, v in c.items() if t not in JUDGING_TABLES}
              for k, c in catalog.items()}
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True, default=str).encode()).hexdigest()
    help_text = subprocess.run([sys.executable, "-m", "validate", "campaign", "--help"],
                               cwd=root, env=campaign_env(root), capture_output=True,
                               text=True).stdout
    if "--tier" not in help_text:
        raise ValidationError(f"{root}: `python3 -m validate campaign --help` does not run there")
    return Ruler(root, state, what, tiers, catalog, digest[:8], "--runs-key" not in help_text,
                 "--catalog-sphsw" in help_text)


def campaign_env(ruler_root: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ruler_root)
    env["SPHSW_CATALOG_DIR"] = str(ruler_root / "cases")
    return env
