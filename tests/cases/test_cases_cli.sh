#!/usr/bin/env bash
# sphsw cases [--json]: lists W1..W7, GAL and LSB with their reference kinds,
# W7's reason, and the same as JSON for machines.
set -euo pipefail
sphsw=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
table=$("$sphsw" cases)
for id in W1 W2 W3 W4 W5 W6 W7 GAL LSB; do
  grep -Eq "^$id +(analytic|spectral|unavailable) " <<<"$table" || fail "no row for $id in: $table"
done
grep -q "unavailable: needs the ECMWF analysed 500 hPa fields" <<<"$table" || fail "W7's reason missing"
grep -Eq "^W2 +analytic .*alpha=pi/4" <<<"$table" || fail "W2 variants missing"
"$sphsw" cases --json | /usr/bin/python3 -c '
import json, sys
cases = {c["id"]: c for c in json.load(sys.stdin)}
assert list(cases) == ["W1", "W2", "W3", "W4", "W5", "W6", "W7", "GAL", "LSB"], list(cases)
assert cases["W7"]["reference"] == "unavailable" and cases["W7"]["reason"], cases["W7"]
assert not cases["W7"]["available"]
assert [v["name"] for v in cases["W1"]["variants"]] == ["alpha=0", "alpha=0.05", "alpha=pi/2-0.05", "alpha=pi/2"]
assert len(cases["W2"]["variants"]) == 6 and len(cases["W3"]["variants"]) == 2
# a variant of other parameters: listed with them, and a slug of its own
u0x2 = cases["W2"]["variants"][5]
assert u0x2["name"] == "u0 doubled" and u0x2["slug"] == "alpha0_u0_doubled", u0x2
assert abs(u0x2["parameters"]["u0"] - 2 * cases["W2"]["parameters"]["u0"]) < 1e-12, u0x2
assert cases["W1"]["physics"]["momentum"] is False
assert cases["LSB"]["reference"] == "analytic" and cases["W5"]["reference"] == "spectral"
assert [v["reference"] for v in cases["GAL"]["variants"]] == ["analytic", "spectral"]
assert cases["W2"]["ladder"] == [2562, 10242, 40962]
' || fail "cases --json"
# An unknown catalog directory is one line on stderr and a non-zero exit.
if "$sphsw" cases --catalog /nonexistent 2>/tmp/sphsw_cases_err.$$; then fail "no error for a missing catalog"; fi
[ "$(wc -l </tmp/sphsw_cases_err.$$)" -eq 1 ] || fail "error is not one line"
rm -f /tmp/sphsw_cases_err.$$
# Issue 37, defect 4: a wrong-typed catalog value is refused by every command
# that reads the catalog, with exit 2 and one line naming the file, the table
# and the key (before, W2's alpha = "0.05" ran at alpha 0).
bad=$(mktemp -d)
trap 'rm -rf "$bad"' EXIT
cp "$(dirname "$0")/../../cases/"*.toml "$bad/"
sed -i 's/^alpha = 0.05$/alpha = "0.05"/' "$bad/w2.toml"
grep -q '^alpha = "0.05"$' "$bad/w2.toml" || fail "the probe did not change w2.toml"
expect_refusal() {
  local status=0
  "$@" >/dev/null 2>"$bad/err" || status=$?
  [ "$status" -eq 2 ] || fail "exit $status, not 2, for: $* ($(cat "$bad/err"))"
  [ "$(wc -l <"$bad/err")" -eq 1 ] || fail "not one line: $(cat "$bad/err")"
  grep -qF "catalog file $bad/w2.toml: [[variants]] 'alpha=0.05': alpha must be a number, got the string '0.05'" \
    "$bad/err" || fail "message: $(cat "$bad/err")"
}
expect_refusal "$sphsw" cases --catalog "$bad"
expect_refusal "$sphsw" cases --json --catalog "$bad"
expect_refusal env SPHSW_CATALOG_DIR="$bad" "$sphsw" run --case W2 --particles 642 --days 0.01 -q --out "$bad/run.nc"
[ ! -e "$bad/run.nc" ] || fail "a run file was written from a bad catalog"
echo "cases CLI: ok"
