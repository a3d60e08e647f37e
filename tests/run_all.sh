#!/usr/bin/env bash
# Every test of sphsw: installs what is missing, builds, then runs the C++
# tests (ctest: GoogleTest, MPI and CLI tests) and the validation layer's
# pytest suite. Exits non-zero if anything fails.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tests/build.sh"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
status=0
(cd "$root/build" && ctest --output-on-failure -j "$(nproc)") || status=1
(cd "$root" && /usr/bin/python3 -m pytest -q validate/tests) || status=1
exit $status
