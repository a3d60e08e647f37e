"""The campaign's first step: the catalog and a tier to the list of runs.

A tier (validate/tiers.toml) only chooses a subset of what the catalog
holds: which variants, which rungs of the resolution ladder, which run
length, which spectral truncations. The cases, their variants, run
lengths, output days, reference kinds, ladders and spectral support come
from the catalog (catalog.py). Run folders:

    <runs>/<CASE>/<variant slug>/<N2562|T42>_<days>d/
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

TIERS_FILE = Path(__file__).resolve().parent / "tiers.toml"

# Run lengths and output days are catalog numbers or tier numbers, not
# accumulated times: they agree exactly or differ by far more than this.
DAYS_TOL = 1e-9


def load_tiers(path: Path | None = None) -> dict:
    with open(path or TIERS_FILE, "rb") as f:
        return tomllib.load(f)["tiers"]


def tier_settings(tier: dict, case_id: str) -> dict:
    s = {k: v for k, v in tier.items() if k != "case"}
    s.update(tier.get("case", {}).get(case_id, {}))
    return s


@dataclass
class Run:
    case: str
    variant: dict               # catalog variant (name, slug, alpha, perturbed, days, ...)
    method: str                 # sph | spectral
    n: int                      # particles or truncation
    days: float
    output_days: list[float]
    folder: Path
    reference_kind: str = "analytic"
    catalog: dict = field(default_factory=dict)   # the case's catalog entry
    # A tier's run group (run_groups.py): its id, the solver options it adds
    # (e.g. --particle-set fibonacci, --jitter 0.2), and the campaign run
    # scored as its reference instead of a stored or analytic one.
    group: str | None = None
    extra_args: list[str] = field(default_factory=list)
    reference_run: "Run | None" = None

    @property
    def resolution(self) -> str:
        return f"{'N' if self.method == 'sph' else 'T'}{self.n}"

    @property
    def run_file(self) -> Path:
        return self.folder / "run.nc"

    @property
    def label(self) -> str:
        return f"{self.case} {self.variant['name']} {self.resolution} {fmt_days(self.days)}d"

    def cost_estimate(self) -> float:
        """Relative cost for scheduling (largest first)."""
        if self.method == "spectral":
            return self.n ** 3 * self.days * 1e-4
        return self.n ** 1.5 * self.days


def fmt_days(d: float) -> str:
    return f"{d:g}"


def days_csv(days) -> str:
    return ",".join(f"{d:g}" for d in days)


def variant_slug(v: dict) -> str:
    """The catalog's file-name fragment of a variant (cases/catalog.cpp
    CatalogVariant::slug). Worked out here only for a solver older than the
    slug in `sphsw cases --json` (fe89511 and before), which a comparison of
    commits may run."""
    if "slug" in v:
        return v["slug"]
    parts = []
    if "alpha" in v:
        parts.append(f"alpha{float(v['alpha']):.4g}")
    if "perturbed" in v:
        parts.append(f"perturbed{int(bool(v['perturbed']))}")
    name = re.sub(r"[^A-Za-z0-9.=-]+", "_", v.get("name", "default"))
    if v.get("parameters"):   # a variant of other parameters: its name too
        parts.append(name)
    return "_".join(parts) or name


def variant_args(v: dict) -> list[str]:
    """The options selecting a variant, the same for sphsw and sphsw-spectral."""
    a = []
    if "alpha" in v:
        a += ["--alpha", repr(float(v["alpha"]))]
    if v.get("perturbed"):
        a += ["--perturbed"]
    if v.get("parameters"):
        # a variant of other case parameters (e.g. W2's "u0 doubled") is named
        a += ["--variant", v["name"]]
    return a


def output_days_for(v: dict, days: float) -> list[float]:
    out = [float(d) for d in v["output_days"] if float(d) <= days + DAYS_TOL]
    if not out or abs(out[-1] - days) > DAYS_TOL:
        out.append(float(days))
    return out


def plan(catalog: list[dict], tier: dict, runs_root: Path, cases: list[str] | None,
         spectral_available: bool, particles: list[int] | None = None,
         days_override: float | None = None,
         max_particles: int | None = None) -> tuple[list[Run], list[dict]]:
    """(runs, skipped cases with reasons)."""
    if tier.get("groups"):
        from . import run_groups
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
