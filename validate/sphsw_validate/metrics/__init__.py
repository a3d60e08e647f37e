"""The measures of a run against its reference (Williamson et al. 1992,
section 4), and the verdicts drawn from them.

  norms           normalised l1, l2, linf errors
  conservation    drift of the invariants from the diagnostics group
  stability       finished, finite, bounds on h
  convergence     observed order over a resolution ladder
  wave_phase      W6's wavenumber-4 wave: crest, speed, amplitude
  score           one run's metrics (what `sphsw-validate score` prints)
  verdict         a campaign's case statuses and overall verdict from its rows
  group_verdicts  the rules of a tier of run groups, judged on their rows
  commands        the score, convergence and find-reference subcommands
"""
