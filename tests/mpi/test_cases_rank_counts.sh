#!/usr/bin/env bash
# Every case and scheme variant keeps the guarantee (docs/design/parallel.md): at
# N = 2562 for one day, a run on 3 ranks equals the run on 1 rank bitwise in
# its values, and a run restarted at day 0.5 on 2 ranks equals the unsplit
# run at the common times. Covers what the W6 acceptance test does not:
# advection only (W1: carried particle volumes, no ghosts), topography,
# the Balsara switch (its lagged factor), the symmetric gradient and a
# forced case (W4: its sources at the particles, the ghosts' masses).
# Usage: test_cases_rank_counts.sh SPHSW MPIEXEC [WORKDIR]
set -uo pipefail
sphsw=$1
mpiexec=$2
work=${3:-$(mktemp -d)}
here=$(cd "$(dirname "$0")" && pwd)
compare=("$here/../../validate/sphsw-validate" bitwise --ignore-attributes --skip-variable diagnostics/wall_seconds)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
status=0
variants=("--case W1 --alpha 0.05" "--case W2 --alpha 1.5207963" "--case W3 --alpha 1.0471976"
          "--case W4" "--case W5" "--case GAL --perturbed" "--case LSB"
          "--case W6 --depth summation --gradient corrected --remap-every 0 --viscosity 1 --viscosity-switch balsara"
          "--case W6 --depth summation --gradient symmetric --remap-every 0 --viscosity 0"
          "--case W6 --viscosity 1")
for args in "${variants[@]}"; do
  # shellcheck disable=SC2086
  "$mpiexec" -n 1 "$sphsw" run $args --particles 2562 --days 1 --output-days 0.5,1 -q --out "$work/one.nc" &&
  "$mpiexec" --oversubscribe -n 3 "$sphsw" run $args --particles 2562 --days 1 --output-days 0.5,1 -q --out "$work/three.nc" &&
  "$mpiexec" -n 1 "$sphsw" run $args --particles 2562 --days 0.5 -q --out "$work/half.nc" &&
  "$mpiexec" --oversubscribe -n 2 "$sphsw" run --restart "$work/half.nc" --days 1 -q --out "$work/continued.nc" ||
    { echo "FAIL $args: a run failed"; status=1; continue; }
  if ! "${compare[@]}" "$work/one.nc" "$work/three.nc" > "$work/ranks.txt"; then
    echo "FAIL $args: 1 and 3 ranks differ"; grep -v ' same' "$work/ranks.txt"; status=1
  elif ! "${compare[@]}" --times-of-b "$work/one.nc" "$work/continued.nc" > "$work/restart.txt"; then
    echo "FAIL $args: restarted run differs"; grep -v ' same' "$work/restart.txt"; status=1
  else
    echo "ok   $args: 3 ranks and restart bitwise equal"
  fi
done
# A run that becomes unstable (GAL with no viscosity, eta 0.8 and CFL 2
# blows up before day 1) ends the whole job with exit 3 (unstable), no
# output and its last good state, instead of leaving ranks waiting in a
# collective.
rm -f "$work/unstable.nc" "$work/unstable.nc.last-good.nc"
timeout 300 "$mpiexec" --oversubscribe -n 2 "$sphsw" run --case GAL --perturbed --particles 642 --cfl 2 \
     --viscosity 0 --eta 0.8 --days 6 -q --out "$work/unstable.nc" > "$work/unstable.log" 2>&1
rc=$?
if [ "$rc" -ne 3 ]; then
  echo "FAIL unstable run on 2 ranks exited $rc, not 3"; cat "$work/unstable.log"; status=1
elif [ -e "$work/unstable.nc" ] || [ ! -f "$work/unstable.nc.last-good.nc" ] ||
     ! grep -q "sphsw: unstable: step" "$work/unstable.log"; then
  echo "FAIL unstable run on 2 ranks: output left, no last good state or no message"; cat "$work/unstable.log"; status=1
else
  echo "ok   an unstable run on 2 ranks ends the job: $(grep -m1 'unstable' "$work/unstable.log")"
fi
exit $status
