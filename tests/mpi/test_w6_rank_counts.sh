#!/usr/bin/env bash
# Issue 6's acceptance run: W6 at N = 10242 for 2 days at 1, 2, 3 and 4
# ranks gives run files with bitwise-identical values (fields, particles,
# diagnostics, restart state; only provenance attributes and the wall-clock
# column differ), and a run split in two by a restart (second half on 2
# ranks) is bitwise the unsplit run at the common times.
# Usage: test_w6_rank_counts.sh SPHSW MPIEXEC [WORKDIR]
set -euo pipefail
sphsw=$1
mpiexec=$2
work=${3:-$(mktemp -d)}
here=$(cd "$(dirname "$0")" && pwd)
compare="$here/../../validate/sphsw-validate bitwise --ignore-attributes --skip-variable diagnostics/wall_seconds"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { # ranks, then sphsw run arguments
  local n=$1
  shift
  "$mpiexec" --oversubscribe -n "$n" "$sphsw" run --case W6 --particles 10242 -q "$@"
}
mkdir -p "$work"
for n in 1 2 3 4; do
  run "$n" --days 2 --output-days 1,2 --out "$work/w6_${n}ranks.nc"
done
status=0
for n in 2 3 4; do
  if $compare "$work/w6_1ranks.nc" "$work/w6_${n}ranks.nc" > "$work/compare_${n}.txt"; then
    echo "1 rank vs $n ranks: $(tail -1 "$work/compare_${n}.txt")"
  else
    echo "1 rank vs $n ranks: DIFFERENT"; grep -v ' same' "$work/compare_${n}.txt"; status=1
  fi
done
# The restart: day 0-1 on 3 ranks, day 1-2 on 2 ranks from its file.
run 3 --days 1 --out "$work/w6_first_day.nc"
"$mpiexec" --oversubscribe -n 2 "$sphsw" run --restart "$work/w6_first_day.nc" --days 2 -q --out "$work/w6_restarted.nc"
if $compare --times-of-b "$work/w6_1ranks.nc" "$work/w6_restarted.nc" > "$work/compare_restart.txt"; then
  echo "unsplit vs restarted: $(tail -1 "$work/compare_restart.txt")"
else
  echo "unsplit vs restarted: DIFFERENT"; grep -v ' same' "$work/compare_restart.txt"; status=1
fi
# A check that cannot fail is no check: the same comparison must see a run
# with a different Courant number as different.
run 2 --days 1 --cfl 0.39 --out "$work/w6_other_cfl.nc"
if $compare --times-of-b "$work/w6_1ranks.nc" "$work/w6_other_cfl.nc" > /dev/null; then
  echo "negative control: a run with another CFL compared equal"; status=1
fi
exit $status
