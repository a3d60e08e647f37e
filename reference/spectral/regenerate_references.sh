#!/bin/sh
# Regenerates the stored spectral references in reference/data/ and their
# measured errors (docs/design/spectral_model.md; the group error_estimate
# of docs/user/file_contract.md). Not a CI step: each reference is one run
# and its self-convergence ladder is four more (a coarser and a finer
# truncation at the reference's time step, and the reference's truncation
# at half and a quarter of it), all with the same dissipation; about
# 6 core-hours in all (W5 2 h, W6 2.5 h, GAL 2 h on this 2-core machine).
#
# Usage: reference/spectral/regenerate_references.sh BUILD_DIR [OUT_DIR [WORK_DIR]]
#   CASES="W5 W6 GAL" (default) picks the references to make.
#
# Run it from the repository root with relative paths, so that the files'
# command_line and history name paths relative to it. Each file is written
# under a temporary name and renamed when complete; a ladder run already in
# WORK_DIR (default build/reference-ladder) is reused, the reference itself
# is always made anew (its error estimate is attached to the new file).
set -eu
bin="$1/reference/spectral/sphsw-spectral"
out="${2:-$(dirname "$0")/../data}"
work="${3:-build/reference-ladder}"
cases="${CASES:-W5 W6 GAL}"
here=$(dirname "$0")
mkdir -p "$work"
run() { nice -n 10 "$bin" run --scheme rk4 --threads 1 "$@"; }
ladder_run() { # FILE ARGS...: a rung of the ladder, reused when present
  f="$work/$1"; shift
  [ -f "$f" ] || run "$@" --out "$f"
}

# reference CASE_ARGS NAME T T_COARSER T_FINER DT DAYS OUTPUT_DAYS
reference() {
  args=$1 name=$2 T=$3 T1=$4 T2=$5 dt=$6 days=$7 output_days=$8
  half=$(awk "BEGIN { print $dt / 2 }")
  quarter=$(awk "BEGIN { print $dt / 4 }")
  common="$args --output-days $output_days --days $days"
  # shellcheck disable=SC2086
  # The reference keeps its spectral coefficients (validate synthesises it
  # at any model's points: docs/user/scoring.md); the ladder's rungs need not.
  run $common --truncation "$T" --dt "$dt" --coefficients --out "$out/$name.nc"
  # shellcheck disable=SC2086
  ladder_run "${name}_T${T1}_dt${dt}.nc" $common --truncation "$T1" --dt "$dt"
  # shellcheck disable=SC2086
  ladder_run "${name}_T${T2}_dt${dt}.nc" $common --truncation "$T2" --dt "$dt"
  # shellcheck disable=SC2086
  ladder_run "${name}_T${T}_dt${half}.nc" $common --truncation "$T" --dt "$half"
  # shellcheck disable=SC2086
  ladder_run "${name}_T${T}_dt${quarter}.nc" $common --truncation "$T" --dt "$quarter"
  /usr/bin/python3 "$here/reference_error.py" attach "$out/$name.nc" \
    --truncations "$work/${name}_T${T1}_dt${dt}.nc" "$work/${name}_T${T2}_dt${dt}.nc" \
    --time-steps "$work/${name}_T${T}_dt${half}.nc" "$work/${name}_T${T}_dt${quarter}.nc"
}

# File names start with the case id, which is how validate/sphsw_validate/files/reference.py
# finds a run's reference; the quick-rerun file of
# tests/spectral/test_stored_reference.cpp deliberately does not (it is no
# reference for scoring): semi-implicit leapfrog, as STSWM, at STSWM's T42
# time step.
nice -n 10 "$bin" run --case W5 --truncation 42 --dt 900 --out "$out/spectral_rerun_W5_T42.nc"

for c in $cases; do
  case $c in
    # W5 and W6 at T213, STSWM's del^4 coefficient 8e12 m^4/s, RK4.
    W5) reference "--case W5 --hyperdiffusion 8e12" W5_T213 213 170 341 150 15 5,10,15 ;;
    W6) reference "--case W6 --hyperdiffusion 8e12" W6_T213 213 170 341 100 14 7,10,14 ;;
    # Perturbed Galewsky jet, nu = 1e5 m^2/s Laplacian diffusion, RK4.
    GAL) reference "--case GAL --perturbed --diffusion 1e5" GAL_perturbed1_T256 256 170 341 90 6 4,5,6 ;;
    *) echo "regenerate_references.sh: unknown case $c (W5, W6 or GAL)" >&2; exit 2 ;;
  esac
done

# The digests validate checks before it reads a stored reference
# (validate/sphsw_validate/files/integrity.py): rewritten whole, as sha256sum writes them.
(cd "$out" && sha256sum ./*.nc | sed 's| \./| |' > SHA256SUMS.partial && mv SHA256SUMS.partial SHA256SUMS)
