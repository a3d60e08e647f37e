#!/usr/bin/env bash
# Per-rank traffic and memory of the solver, 1 to R ranks (a benchmark: it
# prints figures and asserts nothing; issue 35 item 3). For each N and rank
# count, one W6 run under Open MPI's own monitoring (pml_monitoring: every
# byte a rank sends, point-to-point and collective, per peer) prints per
# rank: bytes and messages sent and received per step (point-to-point,
# collective), peak resident memory (the run file's rank_peak_resident_bytes)
# and the share of the stepping loop's wall time spent in ghost exchanges
# (rank_exchange_seconds); then whether every rank count's run file is
# bitwise the 1-rank one's (validate bitwise, values only).
#   bash tests/benchmarks/rank_traffic.sh [SPHSW] [N...]
# Environment: RANKS (default "1 2 4 8 16"; more ranks than cores are
# oversubscribed), DAYS (default 0.05: 54 steps and 5 remaps at N = 163842),
# WORK (a folder; default a new temporary one).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
sphsw=${1:-$root/build/solver/sphsw}
shift || true
sizes=${*:-40962 163842}
work=${WORK:-$(mktemp -d)}
days=${DAYS:-0.05}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "commit $(git -C "$root" rev-parse --short HEAD), $(git -C "$root" status --short | wc -l) changed files;" \
     "$(nproc) cores; $(lscpu | sed -n 's/^Model name: *//p'); $(mpirun --version | head -1); load $(cut -d' ' -f1-3 /proc/loadavg)"
for n in $sizes; do
  for r in ${RANKS:-1 2 4 8 16}; do
    prof="$work/prof_${n}_${r}"
    out="$work/w6_${n}_${r}.nc"
    mpirun --oversubscribe -n "$r" --mca pml_monitoring_enable 2 --mca pml_monitoring_enable_output 3 \
      --mca pml_monitoring_filename "$prof" "$sphsw" run -q --case W6 --particles "$n" --days "$days" \
      --out "$out"
    /usr/bin/python3 "$root/tests/benchmarks/rank_traffic_table.py" "$out" "$prof" "$r"
    if [ "$r" -ne 1 ] && [ -f "$work/w6_${n}_1.nc" ]; then
      "$root/validate/sphsw-validate" bitwise --skip-variable diagnostics/wall_seconds "$work/w6_${n}_1.nc" "$out" | tail -1 | sed "s/^/  $r ranks against 1: /"
    fi
  done
done
echo "(W6 to day $days; files in $work)"
