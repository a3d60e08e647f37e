#!/usr/bin/env bash
# The main job: builds sphsw (tests/build.sh installs what is missing), runs
# the smoke tier of the verification campaign (validate/sphsw_validate/tiers.toml: every
# available case of the catalog at the smallest rung of its ladder, to its
# first output day, plus the spectral model at T42; seconds of runs on 2
# cores once built) and writes the report reports/<tier>-<commit>/index.{md,html} with
# metrics.json and metrics.csv. Runs go to runs/<commit>/ and are reused when
# present. Other tiers: SPHSW_TIER=standard (a few minutes) or
# full; extra arguments go to the campaign (e.g. --force, --jobs 1).
# Exit status: the campaign's (0 when no case FAILs or fails to run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tests/build.sh"
cd "$root"
tier=${SPHSW_TIER:-smoke}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
validate/sphsw-validate campaign --tier "$tier" "$@" | tee "$log" || status=${PIPESTATUS[0]}
report=$(sed -n 's/^report: *\([^ ]*\).*/\1/p' "$log")
echo
if [ -n "$report" ]; then
  echo "Report: $report (and index.md, metrics.json, metrics.csv next to it)"
else
  echo "No report written (see above)."
fi
exit $status
