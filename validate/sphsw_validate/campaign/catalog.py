"""The case catalog, as the solver reads it.

The catalog is the TOML files in cases/, and cases/catalog.cpp is their one
parser; this module asks the solver for the parsed entries
(`sphsw cases --json [--catalog DIR]`), so that the validation layer and
the solver can never read a case differently, and talks to it only through
its command line. Each entry is a dict with the keys of docs/user/cases.md
("sphsw cases --json"): id, title, source, file, reference, available,
reason, physics, parameters, days, output_days, ladder, variants (name,
slug, alpha, perturbed, days, output_days, reference: every one filled in),
thresholds, solver, spectral.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from ..errors import ValidationError


def load(sphsw: str | Path, cases_dir: str | Path | None = None) -> list[dict]:
    """The catalog entries, W1..W7 first, then the others (the solver's order)."""
    cmd = [str(sphsw), "cases", "--json"]
    if cases_dir is not None:
        cmd += ["--catalog", str(cases_dir)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    except OSError as e:
        raise ValidationError(f"cannot run {sphsw} to read the catalog: {e}") from None
    if p.returncode != 0:
        why = (p.stderr.strip().splitlines() or [f"exit status {p.returncode}"])[-1]
        raise ValidationError(f"{' '.join(cmd)} failed: {why}")
    try:
        entries = json.loads(p.stdout)
    except ValueError as e:
        raise ValidationError(f"{' '.join(cmd)} printed no catalog JSON ({e})") from None
    if not entries:
        raise ValidationError(f"the catalog {cases_dir or ''} has no cases")
    return entries


def entry(entries: list[dict], case_id: str) -> dict:
    for c in entries:
        if c["id"].upper() == case_id.upper():
            return c
    raise ValidationError(f"unknown case {case_id!r} (known: {', '.join(c['id'] for c in entries)})")
