"""The files the validation layer reads: field files (docs/user/file_contract.md,
or another model's output), their grids and the conservative remap between
grids, the stored references, and the paths a metrics.json holds.

  grid           the lat-lon grid and its exact cell areas, pole rows, cell polygons
  fields         reading field and run files (grids and cell lists, roles of heights)
  units          CF units converted to the contract's (pint)
  times          CF time decoded with its date and calendar, from the case's start
  spectral       a spectral reference synthesised at any points from its coefficients
  solver         the solver's answers through its command line (sphsw reference --points)
  interpolate    bicubic interpolation: the fallback remap's measured error
  remap          first-order conservative remap between lat-lon grids
  reference      finding the stored reference for a run
  metrics_paths  the paths in a metrics.json, relative to its folder
"""
