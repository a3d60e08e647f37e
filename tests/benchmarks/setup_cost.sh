#!/usr/bin/env bash
# The set-up's cost against a run's (a benchmark: it prints figures and
# asserts nothing). W6 with the default scheme at N particles on 1 to R
# ranks: the set-up (particle set, volume fit, distribution, first forces)
# as `sphsw run` prints it, the time loop of a DAYS-day run, and the set-up
# as a share of the whole run.
#   bash tests/benchmarks/setup_cost.sh [SPHSW] [N]
# Environment: RANKS (default "1 2"), DAYS (default 1), WORK (a folder).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
sphsw=${1:-$root/build/solver/sphsw}
n=${2:-163842}
days=${DAYS:-1}
work=${WORK:-$(mktemp -d)}
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "commit $(git -C "$root" rev-parse --short HEAD), $(git -C "$root" status --short | wc -l) changed files;" \
     "$(nproc) cores; $(lscpu | sed -n 's/^Model name: *//p'); $(mpirun --version | head -1)"
printf "%8s %6s %10s %10s %10s %10s %12s %9s\n" N ranks "set-up [s]" "fit [s]" "loop [s]" steps "set-up share" "load"
for r in ${RANKS:-1 2}; do
  log="$work/w6_${n}_${r}.log"
  mpiexec --oversubscribe -n "$r" "$sphsw" run --case W6 --particles "$n" --days "$days" --output-days "$days" \
    --out "$work/w6_${n}_${r}.nc" >"$log" 2>&1
  setup=$(sed -nE 's/^sphsw: set-up ([0-9.]+) s.*/\1/p' "$log")
  fit=$(sed -nE 's/^sphsw: set-up .*fit ([0-9.]+),.*/\1/p' "$log")
  loop=$(sed -nE 's/^sphsw: wrote .*\(([0-9]+) steps, ([0-9.]+) s.*/\2/p' "$log")
  steps=$(sed -nE 's/^sphsw: wrote .*\(([0-9]+) steps.*/\1/p' "$log")
  load=$(cut -d' ' -f1 /proc/loadavg)
  /usr/bin/python3 -c "s, l = $setup, $loop; print(f'{$n:8d} {$r:6d} {s:10.2f} {$fit:10.2f} {l:10.1f} {$steps:10d} {100 * s / (s + l):11.1f}% {\"$load\":>9}')"
done
echo "(W6, default scheme, $days day(s); set-up: the slowest rank's wall time; loop: the time loop's wall time" \
     "with its output; share: set-up / (set-up + loop); logs in $work)"
