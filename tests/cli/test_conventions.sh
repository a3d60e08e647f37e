#!/usr/bin/env bash
# The command-line conventions of issue 14 for every program: a parse error
# (unknown option, missing or malformed value, missing subcommand) exits 2
# with one line on stderr; --help exits 0 and prints the usage on stdout;
# --version names the version, the git commit (with -dirty) and the build
# type; a run whose stderr is not a terminal prints a progress line as each
# tenth of the run is reached.
#   test_conventions.sh SPHSW SPHSW_SPECTRAL
set -u
sphsw=$1
spectral=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

parse_error() {
  local what=$1; shift
  "$@" >"$work/stdout" 2>"$work/stderr" </dev/null
  local rc=$? lines
  lines=$(wc -l <"$work/stderr")
  if [ "$rc" -ne 2 ]; then fail "$what: exit $rc, expected 2 ($(head -c 300 "$work/stderr"))"; return; fi
  if [ "$lines" -ne 1 ]; then fail "$what: $lines lines on stderr"; cat "$work/stderr"; return; fi
  if [ -s "$work/stdout" ]; then fail "$what: output on stdout"; return; fi
  echo "ok   $what: $(cat "$work/stderr")"
}

helps() {
  local what=$1; shift
  "$@" >"$work/stdout" 2>"$work/stderr" </dev/null
  local rc=$?
  if [ "$rc" -ne 0 ]; then fail "$what: exit $rc"; return; fi
  if ! grep -qi "usage" "$work/stdout"; then fail "$what: no usage on stdout"; return; fi
  echo "ok   $what"
}

out="$work/out.nc"
parse_error "sphsw: unknown option"          "$sphsw" run --case W2 --particles 642 --days 1 --out "$out" --frobnicate 3
parse_error "sphsw: malformed number"        "$sphsw" run --case W2 --particles many --days 1 --out "$out"
parse_error "sphsw: missing value"           "$sphsw" run --case W2 --days 1 --out
parse_error "sphsw: missing required option" "$sphsw" run --particles 642 --days 1 --out "$out"
parse_error "sphsw: no subcommand"           "$sphsw"
parse_error "sphsw: unknown subcommand"      "$sphsw" frobnicate
parse_error "sphsw: extra argument"          "$sphsw" cases --json extra
parse_error "sphsw-spectral: unknown option" "$spectral" run --case W5 -T 10 --out "$out" --frobnicate
parse_error "sphsw-spectral: malformed value" "$spectral" run --case W5 -T ten --out "$out"
parse_error "sphsw-spectral: out of range"   "$spectral" run --case W5 -T 0 --out "$out"
parse_error "sphsw-spectral: no subcommand"  "$spectral"
if ls "$work"/out.nc* >/dev/null 2>&1; then fail "a parse error left an output file"; fi

helps "sphsw --help"                 "$sphsw" --help
for sub in run reference cases; do helps "sphsw $sub --help" "$sphsw" "$sub" --help; done
helps "sphsw-spectral --help"        "$spectral" --help
helps "sphsw-spectral run --help"    "$spectral" run --help

commit=$(git -C "$(dirname "$0")" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
for prog in "$sphsw" "$spectral"; do
  name=$(basename "$prog")
  v=$("$prog" --version 2>&1); rc=$?
  if [ "$rc" -ne 0 ]; then fail "$name --version: exit $rc"; continue; fi
  # e.g. "sphsw 0.1 (commit 653d6e1abcde-dirty, Release build)"
  if ! [[ "$v" =~ ^$name\ [0-9]+\.[0-9]+(\.[0-9]+)?\ \(commit\ ([0-9a-f]{12}(-dirty)?|unknown),\ [A-Za-z]+\ build\)$ ]]; then
    fail "$name --version: '$v'"; continue
  fi
  # the commit compiled is this checkout's (a stale build could differ: then
  # the build is what is wrong)
  [[ "$v" == *"commit $commit"* ]] || fail "$name --version names another commit than HEAD ($commit): '$v'"
  echo "ok   $name --version: $v"
done

# The tenths of the run (1 to 10) in which no "  day D of E:" line falls:
# a line is due as soon as each tenth is reached, so each of [k/10, (k+1)/10)
# must hold one (the last, 10, the end itself); empty when none is missing.
missing_tenths() {
  awk '/^  day [0-9.e+-]+ of [0-9.e+-]+:/ {e = $4 + 0; seen[int(10 * ($2 + 0) / e + 1e-9)] = 1}
       END {for (k = 1; k <= 10; ++k) if (!(k in seen)) printf "%d ", k}' "$1"
}

# Progress outside a terminal (stderr to a file): a line at least every 10 %
# of the run. One output day at the end, so the day-by-day lines alone
# would print nothing in between; about 35 steps, so every tenth holds a step.
"$sphsw" run --case W2 --particles 642 --days 1 --out "$work/run.nc" 2>"$work/progress.txt" </dev/null
if [ $? -ne 0 ]; then fail "sphsw run: $(tail -1 "$work/progress.txt")"; else
  missing=$(missing_tenths "$work/progress.txt")
  if [ -z "$missing" ]; then echo "ok   sphsw run progress: a line in every tenth of the run ($(grep -c '^  day' "$work/progress.txt") lines)"
  else fail "sphsw run progress: no line in tenth(s) $missing of the run"; cat "$work/progress.txt"; fi
fi
"$spectral" run --case W5 -T 10 --dt 1800 --days 0.5 --out "$work/spectral.nc" 2>"$work/progress.txt" </dev/null
if [ $? -ne 0 ]; then fail "sphsw-spectral run: $(tail -1 "$work/progress.txt")"; else
  missing=$(missing_tenths "$work/progress.txt")
  if [ -z "$missing" ]; then echo "ok   sphsw-spectral run progress: a line in every tenth of the run ($(grep -c '^  day' "$work/progress.txt") lines)"
  else fail "sphsw-spectral run progress: no line in tenth(s) $missing of the run"; cat "$work/progress.txt"; fi
fi

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
