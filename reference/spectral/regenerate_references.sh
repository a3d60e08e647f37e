#!/bin/sh
# Regenerates the stored spectral references in reference/data/ (issue 5;
# docs/design/spectral_model.md). Not a CI step: about an hour on one core.
# Usage: reference/spectral/regenerate_references.sh BUILD_DIR [OUT_DIR]
# Run it from the repository root with relative paths, so that the files'
# command_line and history name paths relative to it. The stored T213 and
# T256 files of before issue 14 had their metadata upgraded instead
# (reference/upgrade_metadata.py, values unchanged).
set -eu
bin="$1/reference/spectral/sphsw-spectral"
out="${2:-$(dirname "$0")/../data}"
run() { nice -n 10 "$bin" run --scheme rk4 --threads 1 "$@"; }

# File names start with the case id, which is how validate/reference.py
# finds a run's reference; the quick-rerun file of
# tests/spectral/test_stored_reference.cpp deliberately does not (it is no
# reference for scoring): semi-implicit leapfrog, as STSWM, at STSWM's T42
# time step.
nice -n 10 "$bin" run --case W5 --truncation 42 --dt 900 --out "$out/spectral_rerun_W5_T42.nc"

# W5 and W6 at T213, STSWM's del^4 coefficient 8e12 m^4/s, RK4.
run --case W5 --truncation 213 --dt 150 --output-days 5,10,15 --days 15 --out "$out/W5_T213.nc"
run --case W6 --truncation 213 --dt 100 --output-days 7,10,14 --days 14 --out "$out/W6_T213.nc"

# Perturbed Galewsky jet, nu = 1e5 m^2/s Laplacian diffusion, RK4.
run --case GAL --perturbed --truncation 256 --dt 90 --output-days 4,5,6 --days 6 --out "$out/GAL_perturbed1_T256.nc"
