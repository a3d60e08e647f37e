"""A tier made of run groups (the hard tier of validate/sphsw_validate/tiers.toml): each
group is a case variant run at the particle counts it lists, to the day it
says, with the solver options it adds, and judged by the verdict rules it
states (metrics/group_verdicts.py). Nothing here names a case: which runs break a
solver, and how they are judged, is data in tiers.toml.

Keys of a group ([[tiers.T.groups]]):
    id           a name, unique in the tier; also its run folder
                 (<runs>/<CASE>/<variant slug>/<id>/N2562_30d/)
    case         a catalog case id
    variant      a catalog variant's name (default: the case's first)
    days         run length (default: the variant's)
    output_days  output days (default: the variant's up to `days`, and `days`)
    particles    particle counts of the SPH runs
    options      solver options the runs add, { particle-set = "fibonacci",
                 jitter = 0.2 } (names of `sphsw run --help`, without dashes)
    scheme       a scheme preset of sphsw (`sphsw run --scheme NAME`, e.g. "paper")
                 for the group's SPH runs (default: the solver's default scheme).
                 A group of a named scheme measures it: its verdicts are
                 judged and shown, but one not met does not fail the tier
                 (metrics/verdict.py)
    spectral     truncations run with sphsw-spectral over the same days
    reference    "catalog" (default: the variant's analytic or stored
                 reference) or "T85": the group's own spectral run at that
                 truncation (a reference as long as the group's runs)
    verdicts     the rules (metrics/group_verdicts.py)
    cost         optional text: why a group is expensive (shown when it is
                 left out with the campaign's --max-particles)
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import ValidationError
from .planned_run import DAYS_TOL, Run, exact, fmt_days, output_days_for, variant_slug


def option_args(options: dict) -> list[str]:
    args = []
    for k, v in options.items():
        if not re.fullmatch(r"[a-z][a-z0-9-]*", k):
            raise ValidationError(f"tiers.toml: solver option {k!r} is not an option name "
                                  f"(e.g. particle-set, jitter)")
        # every digit of a number (0.4000001 is not 0.4: issue 37)
        args += [f"--{k}", v if isinstance(v, str) else exact(v) if isinstance(v, float) else str(v)]
    return args


def find_variant(c: dict, name: str | None, gid: str) -> dict:
    if name is None:
        return c["variants"][0]
    for v in c["variants"]:
        if v["name"] == name:
            return v
    raise ValidationError(f"tiers.toml group {gid}: case {c['id']} has no variant {name!r} "
                          f"(variants: {', '.join(v['name'] for v in c['variants'])})")


def plan(catalog: list[dict], tier: dict, runs_root: Path, cases: list[str] | None,
         spectral_available: bool, particles: list[int] | None = None,
         days_override: float | None = None,
         max_particles: int | None = None) -> tuple[list[Run], list[dict]]:
    """(runs, skipped groups with reasons); --particles and --days replace every
    group's counts and length (a quick look at the tier, not the tier)."""
    by_id = {str(c["id"]).upper(): c for c in catalog}
    want = {c.upper() for c in cases} if cases else None
    runs, skipped, seen = [], [], set()
    # A spectral run of the same case, variant, days and output days serves
    # every group that asks for it (W6 to day 40 on two particle sets): run once.
    shared: dict[tuple, Run] = {}
    for g in tier["groups"]:
        gid = str(g.get("id", ""))
        if not gid or gid in seen or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._=-]*", gid):
            raise ValidationError(f"tiers.toml: a group needs a unique id of [A-Za-z0-9._=-] "
                                  f"(got {gid!r})")
        seen.add(gid)
        cid = str(g["case"]).upper()
        if want is not None and cid not in want:
            continue
        c = by_id.get(cid)
        if c is None:
            raise ValidationError(f"tiers.toml group {gid}: no case {g['case']!r} in the catalog")
        if not c["available"]:
            skipped.append({"case": cid, "group": gid,
                            "reason": c.get("reason") or "unavailable"})
            continue
        v = find_variant(c, g.get("variant"), gid)
        d = float(days_override if days_override is not None else g.get("days", v["days"]))
        if "output_days" in g and days_override is None:
            out = sorted(float(x) for x in g["output_days"])
            if abs(out[-1] - d) > DAYS_TOL:
                raise ValidationError(f"tiers.toml group {gid}: the last output day "
                                      f"{out[-1]:g} is not the run length {d:g}")
        else:
            out = output_days_for(v, d)
        folder = runs_root / cid / variant_slug(v) / gid
        ns = [int(n) for n in (particles or g.get("particles", []))]
        extra = option_args(g.get("options", {}))
        scheme = g.get("scheme")
        if scheme is not None and not (isinstance(scheme, str)
                                       and re.fullmatch(r"[a-z][a-z0-9-]*", scheme)):
            raise ValidationError(f"tiers.toml group {gid}: scheme {scheme!r} is not a scheme "
                                  f"name (e.g. \"paper\", sphsw run --help)")
        spectral_runs = {}
        if spectral_available and c.get("spectral") and not particles:
            for t in g.get("spectral", []):
                key = (cid, variant_slug(v), int(t), d, tuple(out))
                if key not in shared:
                    taken = any(k[:4] == key[:4] for k in shared)
                    where = folder if taken else folder.parent
                    shared[key] = Run(cid, v, "spectral", int(t), d, out,
                                      where / f"T{int(t)}_{fmt_days(d)}d", v["reference"], c, gid)
                    runs.append(shared[key])
                spectral_runs[int(t)] = shared[key]
        ref = str(g.get("reference", "catalog"))
        reference_run = None
        if ref != "catalog":
            m = re.fullmatch(r"T(\d+)", ref)
            if not m or int(m.group(1)) not in [int(t) for t in g.get("spectral", [])]:
                raise ValidationError(f"tiers.toml group {gid}: reference {ref!r} is neither "
                                      f"'catalog' nor a truncation of its spectral runs")
            reference_run = spectral_runs.get(int(m.group(1)))
            if reference_run is None:
                skipped.append({"case": cid, "group": gid,
                                "reason": f"reference {ref} is a spectral run, and the spectral "
                                          f"model is not run (not built, --no-spectral or "
                                          f"--particles)"})
                continue
        for n in ns:
            if max_particles is not None and n > max_particles:
                skipped.append({"case": cid, "group": gid, "n": n,
                                "reason": f"N{n} left out by --max-particles {max_particles}"
                                          + (f" ({g['cost']})" if g.get("cost") else "")})
                continue
            runs.append(Run(cid, v, "sph", n, d, out, folder / f"N{n}_{fmt_days(d)}d",
                            "run" if reference_run else v["reference"], c, gid, extra,
                            reference_run, scheme=scheme))
    return runs, skipped
