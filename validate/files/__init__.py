"""The files the validation layer reads: field files (docs/user/file_contract.md,
or another model's output), their grids and the conservative remap between
grids, the stored references, and the paths a metrics.json holds.

  grid           the lat-lon grid and its exact cell areas
  fields         reading field and run files
  remap          first-order conservative remap between lat-lon grids
  reference      finding the stored reference for a run
  metrics_paths  the paths in a metrics.json, relative to its folder
"""
