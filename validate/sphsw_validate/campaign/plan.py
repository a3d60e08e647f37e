"""The campaign's first step: the catalog and a tier to the list of runs.

A tier (validate/sphsw_validate/tiers.toml) only chooses a subset of what the catalog
holds: which variants, which rungs of the resolution ladder, which run
length, which spectral truncations. The cases, their variants, run
lengths, output days, reference kinds, ladders and spectral support come
from the catalog (catalog.py). Run folders:

    <runs>/<CASE>/<variant slug>/<N2562|T42>_<days>d/
    <runs>/<CASE>/<variant slug>/<scheme>/N2562_<days>d/

The second are the runs of the tier's `schemes` (sphsw's scheme presets
other than its default, e.g. "paper"): the same ladder, days and output
days as the default's SPH runs, each preset a ladder of its own.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..locations import PACKAGE_DIR
from ..errors import ValidationError
from . import run_groups
from .planned_run import Run, fmt_days, output_days_for, variant_slug

SCHEME_NAME = r"[a-z][a-z0-9-]*"


def tier_schemes(s: dict, where: str) -> list[str]:
    """The tier's `schemes` (a list of preset names) for a case, checked; which
    of its variants each leaves out is scheme_skipped_for's."""
    schemes = s.get("schemes", [])
    if not isinstance(schemes, list) or not all(isinstance(x, str) and re.fullmatch(SCHEME_NAME, x)
                                                 for x in schemes):
        raise ValidationError(f"tiers.toml {where}: schemes = {schemes!r} is not a list of "
                              f"scheme names (e.g. [\"paper\"], sphsw run --help)")
    if len(set(schemes)) != len(schemes):
        raise ValidationError(f"tiers.toml {where}: schemes = {schemes!r} repeats a name")
    return schemes


def scheme_skipped_for(s: dict, scheme: str, variant: dict) -> str | None:
    """Why the case's `skip_schemes` leaves the scheme out of this variant, or
    None. A value is the reason (the whole case), or a table
    { variants = ["perturbed"], why = "..." } naming the variants left out."""
    entry = (s.get("skip_schemes") or {}).get(scheme)
    if isinstance(entry, dict):
        names = entry.get("variants")
        if not isinstance(names, list) or not isinstance(entry.get("why"), str):
            raise ValidationError(f"tiers.toml: skip_schemes.{scheme} = {entry!r} needs variants = [names] "
                                  f"and why = \"...\"")
        return entry["why"] if variant.get("name") in names else None
    return entry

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
            # each scheme preset of the tier: the same rungs and days, its own folders
            for scheme in tier_schemes(s, f"tier {cid}"):
                if scheme_skipped_for(s, scheme, v):
                    continue
                for n in ladder:
                    dn = min(d, by_n.get(int(n), d))
                    runs.append(Run(cid, v, "sph", int(n), dn, output_days_for(v, dn),
                                    vfolder / scheme / f"N{int(n)}_{fmt_days(dn)}d",
                                    v["reference"], c, scheme=scheme, reference_folder=vfolder))
            if spectral_available and c.get("spectral"):
                for t in s.get("spectral", []) if not particles else []:
                    runs.append(Run(cid, v, "spectral", int(t), d, output_days_for(v, d),
                                    vfolder / f"T{int(t)}_{fmt_days(d)}d", v["reference"], c))
        for scheme, why in (s.get("skip_schemes") or {}).items():
            if scheme in s.get("schemes", []):
                if isinstance(why, dict):
                    for name in why.get("variants", []):
                        if any(v.get("name") == name for v in vs):
                            skipped.append({"case": cid, "scheme": scheme, "variant": name,
                                            "reason": f"the {scheme} scheme is left out of variant {name}: "
                                                      f"{why['why']}"})
                    continue
                skipped.append({"case": cid, "scheme": scheme,
                                "reason": f"the {scheme} scheme is left out of this case: {why}"})
    return runs, skipped
