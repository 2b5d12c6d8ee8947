#!/usr/bin/env bash
# scripts/regression.sh, the short version (QUICK=1: the default analytical mode, the realistic
# sensor, the first 2 scans of every validation world of every family member) against the committed
# baseline (docs/results/regression-baseline.csv): the default as committed passes; a candidate that
# turns the range smoothing off (it costs points on the family) fails with status 1 and names the
# members that lost; bad settings fail with status 2 and one line. Run as: bash regression.sh TRUSSSEG SRCDIR
set -u
T="$1"
SRC="$2"
. "$(dirname "$0")/lib/common.sh"
run() { TRUSSSEG="$T" DATA="$dir/data" OUT="$dir/out" QUICK=1 NICE=0 bash "$SRC/scripts/regression.sh" "$@"; }

run >"$dir/log" 2>&1
rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: the committed default: rc=$rc"; tail -20 "$dir/log" | sed 's/^/  | /'; fail=1; }
[ "$(grep -c ' baseline ' "$dir/log")" -eq 9 ] || { echo "FAIL: nine members compared"; fail=1; }

printf 'mode: improved\nsmooth_window: 0\n' >"$dir/off.yaml"
CONFIG="$dir/off.yaml" run >"$dir/log" 2>&1
rc=$?
if [ "$rc" -ne 1 ] || ! grep -q "lost more than 0.3 points" "$dir/log" || ! grep -q "^  family-5003 os1-128 improved" "$dir/log"; then
  echo "FAIL: smoothing off was not caught: rc=$rc"; tail -20 "$dir/log" | sed 's/^/  | /'; fail=1
fi

for bad in "TOLERANCE=lots" "SPLIT=test" "CONFIG=$dir/none.yaml"; do
  env "$bad" TRUSSSEG="$T" DATA="$dir/data" OUT="$dir/out" QUICK=1 bash "$SRC/scripts/regression.sh" >"$dir/out.txt" 2>"$dir/err"
  rc=$?
  [ "$rc" -eq 2 ] && [ "$(wc -l <"$dir/err")" -eq 1 ] || { echo "FAIL $bad: rc=$rc"; sed 's/^/  | /' "$dir/err"; fail=1; }
done
exit $fail
