"""A planned run of a campaign: what it runs, where its files go, and how
its days and variant are written on the programs' command lines and in its
folder's name (plan.py and run_groups.py make them, execute.py runs them):

    <runs>/<CASE>/<variant slug>/<N2562|T42>_<days>d/
    <runs>/<CASE>/<variant slug>/<scheme>/N2562_<days>d/   (an SPH run of a named
                                          scheme preset, `sphsw run --scheme NAME`)

A run of the solver's default scheme gives no --scheme (its folder, command
and run digest are those of the runs made before the presets existed, so
they are reused); a run of another preset (tiers.toml `schemes`, e.g. the
seed paper's purely Lagrangian `paper`) is measured beside it, never judged
by the catalog's thresholds, which are set for the default (run_status.py).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..metrics.verdict import series_name

# Run lengths and output days are catalog numbers or tier numbers, not
# accumulated times: they agree exactly or differ by far more than this.
DAYS_TOL = 1e-9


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
    # The scheme preset of an SPH run (`sphsw run --scheme NAME`); None: the
    # solver's default, no --scheme on the command line.
    scheme: str | None = None
    # Where the variant's analytic reference goes (default: the folder's parent).
    reference_folder: Path | None = None

    @property
    def measured_only(self) -> bool:
        """A run of a named (non-default) scheme: scored, not judged."""
        return self.scheme is not None

    @property
    def series(self) -> str:
        return series_name(self.method, self.scheme)

    @property
    def resolution(self) -> str:
        return f"{'N' if self.method == 'sph' else 'T'}{self.n}"

    @property
    def run_file(self) -> Path:
        return self.folder / "run.nc"

    @property
    def label(self) -> str:
        scheme = f" {self.scheme}" if self.scheme else ""
        return f"{self.case} {self.variant['name']} {self.resolution}{scheme} {fmt_days(self.days)}d"

    def cost_estimate(self) -> float:
        """Relative cost for scheduling (largest first)."""
        if self.method == "spectral":
            return self.n ** 3 * self.days * 1e-4
        return self.n ** 1.5 * self.days


def exact(x: float) -> str:
    """A number as a program's argument or a folder name: the short form
    (`:g`, 0.5, 12) when it reads back as the same double, else every digit
    (repr: 0.4000001 stays 0.4000001, never 0.4; issue 37)."""
    x = float(x)
    s = f"{x:g}"
    return s if float(s) == x else repr(x)


def fmt_days(d: float) -> str:
    return exact(d)


def days_csv(days) -> str:
    return ",".join(exact(d) for d in days)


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
