"""sphsw validation layer.

Reads field files (docs/user/file_contract.md) and scores them against
references with the measures of Williamson et al. (1992), section 4.
It never links or imports the solver: it talks to it only through files
and its command line (the case catalog is `sphsw cases --json`).

Subpackages, each importing only those above it in this list:
  files/     field files, grids, the remap, references, metrics.json's paths
  metrics/   norms, conservation, stability, convergence, W6's wave, one
             run's score, the verdicts from scored rows
  report/    the campaign's report, its figures, the template engine
  campaign/  the campaign's steps: catalog, plan, execute, run statuses, tables
  compare/   two revisions' campaigns run by run; run files bit for bit
  history/   every figure of the kept campaigns and compares against commit
and, under them all:
  errors     the one exception type that the CLI turns into one line
  constants  the case constants and the tolerance on output times
  locations  the repository root, programs, references and output folders
  git        git, run on a working tree
  version    what --version prints, and which commit this code is
__main__.py wires the subcommands (sphsw-validate --help).
"""

__all__ = ["ValidationError"]

from .errors import ValidationError  # noqa: E402
