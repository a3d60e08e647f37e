#!/usr/bin/env bash
# Benchmark (prints figures; asserts nothing): the time loop's cost per
# particle-step of sphsw against PySPH's shallow-water solver, measured the
# same way in the same run, side by side.
#
#   bash tests/benchmarks/pysph_comparison.sh [SPHSW_N] [PYSPH_RINGS]
#
# sphsw: W6 at SPHSW_N particles (default 40962), one rank, run for 0.5 and
# for 1.5 days; PySPH 1.0 (Debian python3-pysph): the 2-D cylindrical dam
# break of its examples (shallow_water/cylindrical_dambreak, Vacondio et al.
# 2010) with PYSPH_RINGS rings (default 70: about 9940 particles), one core
# (--no-openmp), run to t = 0.05 and 0.15 s. For each, the cost per
# particle-step is (CPU seconds, user + system, of the long run - of the
# short run) / (steps of the long run - of the short run) / particles:
# set-up, compiling (PySPH's Cython, also done once beforehand) and output
# cancel. CPU time, not wall time, so that other processes on the machine
# count less (they still share the caches and the memory bus: the load is
# printed). The ratio PySPH / sphsw is printed.
#
# python3-pysph is installed here if missing (apt-get, as root); it is a
# benchmark dependency only, never one of CI's.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
n_sphsw=${1:-40962}
rings=${2:-70}
py=/usr/bin/python3
sphsw="$root/build/solver/sphsw"
[[ -x "$sphsw" ]] || { echo "pysph_comparison: $sphsw not built (bash tests/build.sh)" >&2; exit 2; }
[[ "$n_sphsw" =~ ^[0-9]+$ && "$n_sphsw" -ge 642 ]] || { echo "pysph_comparison: SPHSW_N must be an integer >= 642" >&2; exit 2; }
[[ "$rings" =~ ^[0-9]+$ && "$rings" -ge 5 ]] || { echo "pysph_comparison: PYSPH_RINGS must be an integer >= 5" >&2; exit 2; }
if ! "$py" -c "import pysph" 2>/dev/null; then
  echo "installing python3-pysph (benchmark only) ..."
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q python3-pysph >/dev/null
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# CPU seconds (user + system) of a command and its children.
cpu_seconds() { # command... -> seconds
  "$py" -c '
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(r.ru_utime + r.ru_stime)' "$@"
}

# sphsw: CPU seconds and steps (from the run file).
sphsw_run() { # days -> "seconds steps"
  local s
  s=$(cpu_seconds "$sphsw" run -q --case W6 --particles "$n_sphsw" --days "$1" --output-days "$1" \
        --out "$work/w6_$1.nc")
  "$py" -c '
import sys, netCDF4
with netCDF4.Dataset(sys.argv[1]) as d:
    print(sys.argv[2], int(d.getncattr("steps")))' "$work/w6_$1.nc" "$s"
}

# The example itself, its --n made an integer: it parses the ring count as
# a float, which its range() then refuses.
pysph_app='
from pysph.examples.shallow_water.cylindrical_dambreak import CylindricalDamBreak
class Rings(CylindricalDamBreak):
    def consume_user_options(self):
        super().consume_user_options()
        self.n = int(self.n)
Rings(fname="cylindrical_dambreak").run()'

# PySPH: CPU seconds, iterations and particles (from its log, whose
# per-iteration lines need --loglevel debug).
pysph_run() { # tf -> "seconds steps particles"
  local dir="$work/pysph_$1" s
  s=$(cd "$work" && cpu_seconds "$py" -c "$pysph_app" --n "$rings" --tf "$1" --disable-output --no-openmp \
        --loglevel debug -d "$dir")
  "$py" -c '
import re, sys, pathlib
log = (pathlib.Path(sys.argv[1]) / "cylindrical_dambreak.log").read_text()
steps = max(int(m) for m in re.findall(r"Iteration=(\d+)", log))
n = int(re.search(r"fluid:\s*(\d+)", log).group(1))
print(sys.argv[2], steps, n)' "$dir" "$s"
}

echo "PySPH cylindrical dam break, $rings rings: t = 0.05 and 0.15 s ..."
pysph_run 0.01 >/dev/null # compiles the Cython extension once
read -r p1 j1 np < <(pysph_run 0.05)
read -r p2 j2 _ < <(pysph_run 0.15)
echo "sphsw W6 N=$n_sphsw: 0.5 and 1.5 days ..."
read -r s1 k1 < <(sphsw_run 0.5)
read -r s2 k2 < <(sphsw_run 1.5)

"$py" - "$n_sphsw" "$s1" "$k1" "$s2" "$k2" "$np" "$p1" "$j1" "$p2" "$j2" "$root" <<'EOF'
import os, subprocess, sys
n, s1, k1, s2, k2, np_, p1, j1, p2, j2 = (float(a) for a in sys.argv[1:11])
root = sys.argv[11]
us_sphsw = (s2 - s1) / (k2 - k1) / n * 1e6
us_pysph = (p2 - p1) / (j2 - j1) / np_ * 1e6
commit = subprocess.run(["git", "-C", root, "describe", "--always", "--dirty"], capture_output=True, text=True).stdout.strip()
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
print(f"{'code':<44} {'particles':>10} {'steps':>8} {'CPU s':>10} {'us/particle-step':>17}")
print(f"{'sphsw W6 (default scheme), 1 rank':<44} {n:>10.0f} {k2 - k1:>8.0f} {s2 - s1:>10.2f} {us_sphsw:>17.3f}")
print(f"{'PySPH 1.0 cylindrical dam break, 1 core':<44} {np_:>10.0f} {j2 - j1:>8.0f} {p2 - p1:>10.2f} {us_pysph:>17.3f}")
print(f"PySPH / sphsw per particle-step: {us_pysph / us_sphsw:.1f}")
print(f"(differences of a long and a short run, CPU seconds; sphsw {commit}; {cpu}; {os.cpu_count()} cores; "
      f"1-minute load at the end {os.getloadavg()[0]:.2f})")
EOF
