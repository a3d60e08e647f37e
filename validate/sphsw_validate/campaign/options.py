"""The campaign's command line: its options (`sphsw-validate campaign
--help`), checked before anything runs, and the campaign's id.
"""

from __future__ import annotations

import math

from .. import locations
from ..errors import ValidationError
from . import slurm


def check(a) -> tuple[list[str] | None, list[int] | None, float | None]:
    """(--cases, --particles, --days) checked before anything runs: one line and exit 2
    for a bad value (issue 13, defect 12)."""
    cases = particles = None
    if a.cases is not None:
        cases = [c.strip() for c in a.cases.split(",") if c.strip()]
        if not cases:
            raise ValidationError(f"--cases {a.cases!r} names no case")
    if a.particles is not None:
        particles = []
        for x in a.particles.split(","):
            try:
                n = int(x.strip())
            except ValueError:
                raise ValidationError(f"--particles {a.particles!r}: {x.strip()!r} is not a "
                                      f"whole number (e.g. --particles 642,2562)") from None
            if n <= 0:
                raise ValidationError(f"--particles {a.particles!r}: {n} is not a positive count")
            particles.append(n)
        if len(set(particles)) != len(particles):
            raise ValidationError(f"--particles {a.particles!r} repeats a count")
    if a.days is not None and not (math.isfinite(a.days) and a.days > 0):
        raise ValidationError(f"--days {a.days:g}: the run length must be a positive number "
                              f"of days")
    if a.jobs < 0:
        raise ValidationError(f"--jobs {a.jobs}: must be 0 (the cores) or more")
    if a.max_particles is not None and a.max_particles < 642:
        raise ValidationError(f"--max-particles {a.max_particles}: below the smallest particle "
                              f"set (642)")
    if a.ranks < 1:
        raise ValidationError(f"--ranks {a.ranks}: must be 1 or more")
    if a.campaign_id is not None and (not a.campaign_id or "/" in a.campaign_id
                                      or a.campaign_id.startswith(".")):
        raise ValidationError(f"--campaign-id {a.campaign_id!r}: a folder name (no '/', not "
                              f"starting with '.')")
    return cases, particles, a.days


def default_id(tier: str, key: str, cases, particles, days, max_particles=None) -> str:
    """<tier>-<commit12>[-dirty], and what a subset changes, so that a subset never
    replaces the whole tier's report (issue 13, defect 13):
    e.g. smoke-0123456789ab-cases-W2-LSB-N642-days0.2."""
    parts = [tier, key]
    if cases:
        parts += ["cases", *[c.upper() for c in cases]]
    if particles:
        parts.append("N" + "+".join(str(n) for n in particles))
    if days is not None:
        parts.append(f"days{days:g}")
    if max_particles is not None:
        parts.append(f"max{max_particles}")
    return "-".join(parts)


def unknown_cases(cases: list[str], entries: list[dict]) -> None:
    known = {str(c["id"]).upper() for c in entries}
    bad = [c for c in cases if c.upper() not in known]
    if bad:
        raise ValidationError(f"--cases: no case {', '.join(bad)} in the catalog (cases: "
                              f"{', '.join(str(c['id']) for c in entries)})")


def add_parser(sub) -> None:
    p = sub.add_parser("campaign", help="run a tier of the verification campaign and report",
                       description="Run a campaign tier (validate/sphsw_validate/tiers.toml) over the case "
                                   "catalog (cases/*.toml), score every run, write "
                                   "metrics.json/csv and reports/<campaign-id>/index.{md,html}.",
                       epilog="Exit status: 0 no case FAIL or ERROR (expected failures and "
                              "missing references do not count), 1 otherwise, 2 bad input.")
    p.add_argument("--tier", required=True, help="smoke | standard | full | hard (validate/sphsw_validate/tiers.toml)")
    p.add_argument("--force", action="store_true", help="rerun runs already done")
    p.add_argument("--jobs", type=int, default=0,
                   help="runs in parallel (default: the cores; with --launcher slurm, jobs "
                        "in the queue at a time, default all)")
    p.add_argument("--ranks", type=int, default=1,
                   help="MPI ranks per SPH run (default 1): R > 1 starts each SPH run as "
                        "mpirun -n R (or mpiexec; --oversubscribe with Open MPI when R "
                        "exceeds the cores) and runs cores // R of them in parallel")
    p.add_argument("--out", default=str(locations.work_dir() / "runs"), help="runs directory (default runs/)")
    p.add_argument("--report-dir", default=str(locations.work_dir() / "reports"),
                   help="reports directory (default reports/): writes <campaign-id>/ in it")
    p.add_argument("--campaign-id", help="default <tier>-<commit>[-dirty]")
    p.add_argument("--runs-key", help="run folder key instead of <commit12>[-dirty], to reuse "
                                      "the runs of another commit (e.g. after a commit that "
                                      "changed only the catalog or the docs)")
    p.add_argument("--cases", help="comma-separated case ids (default: every available case)")
    p.add_argument("--particles", help="comma-separated particle counts instead of the tier's "
                                       "ladder (no spectral runs then)")
    p.add_argument("--days", type=float, help="run length instead of the tier's")
    p.add_argument("--max-particles", type=int, metavar="N",
                   help="leave out the SPH runs of more than N particles (listed as left out "
                        "in the report; e.g. the hard tier without its N = 163842 run)")
    p.add_argument("--tiers", help="tiers file (default validate/sphsw_validate/tiers.toml)")
    p.add_argument("--cases-dir", help="catalog directory (default: the solver's, cases/); read "
                                        "through sphsw cases --json and given to every run")
    p.add_argument("--reference-dir", help="stored references (default reference/)")
    p.add_argument("--sphsw", help="solver (default build/solver/sphsw)")
    p.add_argument("--catalog-sphsw", metavar="SPHSW",
                   help="the solver whose `sphsw cases --json` plans the runs (default: --sphsw); "
                        "validate compare gives HEAD's, so that an older BASE solver runs the "
                        "runs HEAD's reading of the catalog plans")
    p.add_argument("--spectral", help="spectral model (default build/reference/spectral/sphsw-spectral)")
    p.add_argument("--no-spectral", action="store_true", help="do not run the spectral model")
    p.add_argument("--no-report", action="store_true", help="metrics only, no report")
    p.add_argument("--quiet", action="store_true", help="summary only")
    slurm.add_options(p)
