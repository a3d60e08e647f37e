"""The campaign's first step: the catalog and a tier to the list of runs.

A tier (validate/sphsw_validate/tiers.toml) only chooses a subset of what the catalog
holds: which variants, which rungs of the resolution ladder, which run
length, which spectral truncations. The cases, their variants, run
lengths, output days, reference kinds, ladders and spectral support come
from the catalog (catalog.py). Run folders:

    <runs>/<CASE>/<variant slug>/<N2562|T42>_<days>d/
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..locations import PACKAGE_DIR
from . import run_groups
from .planned_run import Run, fmt_days, output_days_for, variant_slug

TIERS_FILE = PACKAGE_DIR / "tiers.toml"


def load_tiers(path: Path | None = None) -> dict:
    with open(path or TIERS_FILE, "rb") as f:
        return tomllib.load(f)["tiers"]


def tier_settings(tier: dict, case_id: str) -> dict:
    s = {k: v for k, v in tier.items() if k != "case"}
    s.update(tier.get("case", {}).get(case_id, {}))
    return s


def plan(catalog: list[dict], tier: dict, runs_root: Path, cases: list[str] | None,
         spectral_available: bool, particles: list[int] | None = None,
         days_override: float | None = None,
         max_particles: int | None = None) -> tuple[list[Run], list[dict]]:
    """(runs, skipped cases with reasons)."""
    if tier.get("groups"):
        return run_groups.plan(catalog, tier, runs_root, cases, spectral_available, particles,
                              days_override, max_particles)
    runs, skipped = [], []
    want = {c.upper() for c in cases} if cases else None
    for c in catalog:
        cid = str(c["id"])
        if want is not None and cid.upper() not in want:
            continue
        if not c["available"]:
            skipped.append({"case": cid, "reason": c.get("reason") or "unavailable"})
            continue
        s = tier_settings(tier, cid)
        if s.get("skip"):
            skipped.append({"case": cid, "reason": "not in this tier"})
            continue
        vs = list(c["variants"])
        if s.get("variants", "first") == "first":
            vs = vs[:1]
        ladder = s.get("ladder", "catalog")
        if particles:
            ladder = list(particles)
        elif ladder == "catalog":
            ladder = list(c["ladder"])
        elif ladder == "smallest":
            ladder = list(c["ladder"])[:1]
        by_n = {int(k): float(v) for k, v in (s.get("days_by_particles") or {}).items()}
        for v in vs:
            d = s.get("days", "catalog")
            if days_override is not None:
                d = days_override
            elif d == "catalog":
                d = v["days"]
            elif d == "first-output":
                d = v["output_days"][0]
            d = float(d)
            vfolder = runs_root / cid / variant_slug(v)
            for n in ladder:
                dn = min(d, by_n.get(int(n), d))
                runs.append(Run(cid, v, "sph", int(n), dn, output_days_for(v, dn),
                                vfolder / f"N{int(n)}_{fmt_days(dn)}d", v["reference"], c))
            if spectral_available and c.get("spectral"):
                for t in s.get("spectral", []) if not particles else []:
                    runs.append(Run(cid, v, "spectral", int(t), d, output_days_for(v, d),
                                    vfolder / f"T{int(t)}_{fmt_days(d)}d", v["reference"], c))
    return runs, skipped
