#!/usr/bin/env bash
# The CLI contract of issue 2: bad input exits non-zero with exactly one line
# on stderr, and nothing appears at the output path; good input exits 0 and
# writes the run file.
set -u
sphsw=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

expect_error() {
  local what=$1; shift
  local out="$work/out.nc"
  rm -f "$out"
  "$sphsw" "$@" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$work/stderr")
  if [ "$rc" -eq 0 ]; then echo "FAIL $what: exit 0"; failures=$((failures + 1)); return; fi
  if [ "$lines" -ne 1 ]; then echo "FAIL $what: $lines lines on stderr:"; cat "$work/stderr"; failures=$((failures + 1)); return; fi
  if ls "$work"/out.nc* >/dev/null 2>&1; then echo "FAIL $what: output left behind"; failures=$((failures + 1)); return; fi
  echo "ok   $what: $(cat "$work/stderr")"
}

expect_error "unknown case"      run --case W99 --particles 642 --days 1 --out "$work/out.nc"
expect_error "unknown option"    run --case W2 --particles 642 --days 1 --out "$work/out.nc" --frobnicate 3
expect_error "too few particles" run --case W2 --particles 100 --days 1 --out "$work/out.nc"
expect_error "zero days"         run --case W2 --particles 642 --days 0 --out "$work/out.nc"
expect_error "negative days"     run --case W2 --particles 642 --days -1 --out "$work/out.nc"
expect_error "alpha above pi"    run --case W2 --alpha 3.5 --particles 642 --days 1 --out "$work/out.nc"
expect_error "negative alpha"    run --case W2 --alpha -0.1 --particles 642 --days 1 --out "$work/out.nc"
expect_error "unwritable path"   run --case W2 --particles 642 --days 1 --out "$work/missing/dir/out.nc"
expect_error "output after end"  run --case W2 --particles 642 --days 1 --output-days 2 --out "$work/out.nc"
expect_error "bad output days"   run --case W2 --particles 642 --days 1 --output-days 0.5,x --out "$work/out.nc"
expect_error "missing --case"    run --particles 642 --days 1 --out "$work/out.nc"
expect_error "no subcommand"
# An instruction set that does not exist (or that this machine cannot run).
SPHSW_INSTRUCTION_SET=sse9 expect_error "bad SPHSW_INSTRUCTION_SET" run --case W2 --particles 642 --days 0.05 --out "$work/out.nc"

# Case ids are case-insensitive, and a good run writes the file (and no
# temporary) and exits 0.
if "$sphsw" run --case w2 --particles 642 --days 0.05 --out "$work/good.nc" -q 2>"$work/stderr"; then
  if [ -f "$work/good.nc" ] && ! ls "$work"/good.nc.partial* >/dev/null 2>&1; then echo "ok   good run"; else echo "FAIL good run: no file"; failures=$((failures + 1)); fi
else
  echo "FAIL good run: $(cat "$work/stderr")"; failures=$((failures + 1))
fi
# A failing run never overwrites a good result.
cp "$work/good.nc" "$work/keep.nc"
"$sphsw" run --case W2 --particles 100 --days 1 --out "$work/good.nc" 2>/dev/null
if cmp -s "$work/good.nc" "$work/keep.nc"; then echo "ok   good result kept"; else echo "FAIL good result overwritten"; failures=$((failures + 1)); fi
# Restarts: from a file that is not an SPH run file, to a day before the
# file's last, and with a scheme that differs from the file's.
expect_error "restart: missing file"     run --restart "$work/none.nc" --days 1 --out "$work/out.nc"
expect_error "restart: not a run file"   run --restart "$work/stderr" --days 1 --out "$work/out.nc"
expect_error "restart: day not after"    run --restart "$work/good.nc" --days 0.05 --out "$work/out.nc"
expect_error "restart: other scheme"     run --restart "$work/good.nc" --days 0.1 --eta 2 --out "$work/out.nc"
expect_error "restart: other case"       run --restart "$work/good.nc" --case W5 --days 0.1 --out "$work/out.nc"
if "$sphsw" run --restart "$work/good.nc" --days 0.1 --out "$work/continued.nc" -q 2>"$work/stderr"; then
  echo "ok   restart continues"
else
  echo "FAIL restart: $(cat "$work/stderr")"; failures=$((failures + 1))
fi
"$sphsw" --help >/dev/null && "$sphsw" run --help >/dev/null && echo "ok   --help" || { echo "FAIL --help"; failures=$((failures + 1)); }

[ "$failures" -eq 0 ]
