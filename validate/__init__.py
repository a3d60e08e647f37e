"""sphsw validation layer.

Reads field files (docs/file_contract.md) and scores them against
references with the measures of Williamson et al. (1992), section 4.
It never links or imports the solver: it talks to it only through files
and its command line (the case catalog is `sphsw cases --json`).

Modules, one concept each:
  errors        the one exception type that the CLI turns into one line
  constants     the case constants and the tolerance on output times
  grid          the lat-lon grid and its exact cell areas
  fields        reading field and run files
  reference     finding the stored reference for a run
  norms         normalised l1, l2, linf errors
  conservation  drift of the invariants from the diagnostics group
  stability     finished, finite, bounds on h
  convergence   observed order over a resolution ladder
  score         one run's metrics (what `python3 -m validate score` prints)
and the campaign's steps (campaign.py strings them together):
  catalog       the case catalog, through `sphsw cases --json`
  plan          the catalog and a tier to runs
  execute       running (or reusing) them
  verdict       thresholds, statuses, the overall verdict
  tables        convergence tables, metrics.csv
  report        the report
  progress      the `[k/n] ... ETA` of the runs as they finish
and around them:
  locations     the programs, references and output folders (source tree or installed)
  version       what --version prints
"""

__all__ = ["ValidationError"]

from .errors import ValidationError  # noqa: E402
