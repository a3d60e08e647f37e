#!/usr/bin/env bash
# The short form of a branch comparison (a regression gate):
#
#   bash reports/compare.sh BASE HEAD [validate compare options]
#   bash reports/compare.sh main .          # main against the working tree as it is
#
# Installs what is missing (tests/install_dependencies.sh), then runs
# `validate/sphsw-validate compare BASE HEAD --report-dir reports/compare-<BASE>-<HEAD>`:
# both revisions checked out and built once under build/compare/, the smoke
# tier run for each on HEAD's ruler, one class per run printed as a table.
# The report folder holds index.html (the changed runs' errors side by
# side), index.md (a pull-request comment), compare.json and the figures.
# Exit status: compare's (0 nothing regressed or failed, 1 something did,
# 2 the comparison could not be made).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -lt 2 ]; then
  echo "usage: bash reports/compare.sh BASE HEAD [--tier T] [--cases IDS] [--repeat K] ..." >&2
  exit 2
fi
base=$1
head=$2
shift 2
bash "$root/tests/install_dependencies.sh"
name=$(printf '%s-%s' "$(basename "$base")" "$(basename "$head")" | tr -c 'A-Za-z0-9._-' '_' | cut -c1-80)
cd "$root"
exec validate/sphsw-validate compare "$base" "$head" --report-dir "reports/compare-$name" "$@"
