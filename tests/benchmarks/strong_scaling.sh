#!/usr/bin/env bash
# Strong scaling of the time-stepping loop, 1 to R ranks (a benchmark: it
# prints figures and asserts nothing). W6 with the default scheme; the time
# is the loop's wall time as `sphsw run` prints it (steps, ghost exchanges
# and output; not the replicated set-up). Per-rank halo figures are in each
# run file's rank_* attributes (ncdump -h).
#   bash tests/benchmarks/strong_scaling.sh [SPHSW] [N...]
# Environment: RANKS (default "1 2"), REPEATS (default 3), WORK (a folder).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
sphsw=${1:-$root/build/solver/sphsw}
shift || true
sizes=${*:-40962 163842}
work=${WORK:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "commit $(git -C "$root" rev-parse --short HEAD), $(git -C "$root" status --short | wc -l) changed files;" \
     "$(nproc) cores; $(lscpu | sed -n 's/^Model name: *//p'); $(mpirun --version | head -1)"
printf "%8s %6s %10s %10s %11s\n" N ranks "loop [s]" speed-up efficiency
for n in $sizes; do
  days=0.25 # about 135 steps at N = 40962; 0.1 day (108 steps) above it
  [ "$n" -gt 40962 ] && days=0.1
  t1=""
  for r in ${RANKS:-1 2}; do
    total=0
    each=""
    for k in $(seq "${REPEATS:-3}"); do
      line=$(mpiexec --oversubscribe -n "$r" "$sphsw" run --case W6 --particles "$n" --days "$days" \
               --out "$work/w6_${n}_${r}_$k.nc" 2>&1 | grep 'wrote')
      t=$(echo "$line" | sed -E 's/.*steps, ([0-9.]+) s.*/\1/')
      total=$(/usr/bin/python3 -c "print($total + $t)")
      each="$each $t"
    done
    mean=$(/usr/bin/python3 -c "print($total / ${REPEATS:-3})")
    [ -z "$t1" ] && t1=$mean
    /usr/bin/python3 -c "t1, t, r = $t1, $mean, $r; print(f'{$n:8d} {r:6d} {t:10.2f} {t1 / t:10.2f} {100 * t1 / (r * t):10.1f}%   runs:$each s')"
  done
done
echo "(W6; 0.25 days up to N = 40962, 0.1 above; means of ${REPEATS:-3} runs in $work)"
