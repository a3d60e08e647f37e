"""The verification campaign (`sphsw-validate campaign`), one module a step:

  options      the command line, checked before anything runs
  catalog      the case catalog, through `sphsw cases --json`
  plan         the catalog and a tier to runs (run_groups: a tier of run groups)
  planned_run  a planned run: what it runs, its folder, its days
  execute      running (or reusing) them
  run_status   each run scored and given its status
  tables       convergence tables, metrics.csv
  progress     the `[k/n] ... ETA` of the runs as they finish
  summary      what the campaign prints at its end
  command      the steps strung together, metrics.json
"""
