#!/usr/bin/env bash
# One option vocabulary: every subcommand that writes a file or directory names it -o/--out in its
# --help; the former spellings (--output, --json, --csv, --sdf, --mesh) still work but are hidden;
# --data takes several directories wherever it is taken. Run as: bash options.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

# Each writing subcommand's help lists -o,--out and none of the former spellings.
for sub in simulate segment render evaluate tune train truss; do
  expect_ok "help $sub" "$sub" --help
  grep -qE -- '^ +-o,--out' "$dir/out" || { echo "FAIL help $sub: no -o,--out line"; sed 's/^/  | /' "$dir/out"; fail=1; }
  if grep -qE -- '--(output|json|csv|sdf|mesh|bag)\b' "$dir/out"; then
    echo "FAIL help $sub: lists a former output spelling"; grep -E -- '--(output|json|csv|sdf|mesh|bag)\b' "$dir/out"; fail=1
  fi
  # --data, where taken, takes several directories.
  if grep -qE -- '^ +--data' "$dir/out"; then
    grep -E -- '^ +--data' "$dir/out" | grep -qF -- '...' ||
      { echo "FAIL help $sub: --data takes one directory: $(grep -E -- '^ +--data' "$dir/out")"; fail=1; }
  fi
done
# evaluate's help mentions .json and .csv as kinds of -o, not as options of their own.
expect_ok "help evaluate" evaluate --help
! grep -qE -- '^ +--(json|csv)' "$dir/out" || { echo "FAIL help evaluate: lists --json/--csv"; fail=1; }

tiny_sensor "$dir/tiny.yaml"
sim() { "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" --count 1 "$@"; }

# -o, --out and (for segment) the former --output all write the same bytes.
check simulate-o sim -o "$dir/a"
check simulate-out sim --out "$dir/b"
same simulate-o-out "$dir/a" "$dir/b"
scan="$dir/a/$(ls "$dir/a" | grep '\.pcd$' | head -1)"
expect_ok segment-o segment "$scan" -o "$dir/s1.pcd"
expect_ok segment-out segment "$scan" --out "$dir/s2.pcd"
expect_ok segment-output segment "$scan" --output "$dir/s3.pcd"
cmp -s "$dir/s1.pcd" "$dir/s2.pcd" && cmp -s "$dir/s1.pcd" "$dir/s3.pcd" ||
  { echo "FAIL segment: -o, --out and --output wrote different files"; fail=1; }
expect_fail segment-no-out "run 'trussseg segment --help'" segment "$scan"
grep -qF -- "--out" "$dir/err" || { echo "FAIL segment-no-out: does not name -o/--out: $(cat "$dir/err")"; fail=1; }
expect_fail simulate-no-out "run 'trussseg simulate --help'" simulate --count 1

# evaluate: one -o per report kind, told apart by extension; the former --json/--csv the same.
expect_ok evaluate-o evaluate --mode wofine --data "$dir/a" -o "$dir/e.json" "$dir/e.csv"
[ -s "$dir/e.json" ] && [ -s "$dir/e.csv" ] || { echo "FAIL evaluate-o: no e.json and e.csv"; fail=1; }
expect_ok evaluate-old evaluate --mode wofine --data "$dir/a" --json "$dir/f.json" --csv "$dir/f.csv"
[ -s "$dir/f.json" ] && [ -s "$dir/f.csv" ] || { echo "FAIL evaluate-old: no f.json and f.csv"; fail=1; }
expect_fail evaluate-bad-ext "e.txt: unknown kind of output" evaluate --mode wofine --data "$dir/a" -o "$dir/e.txt"
expect_fail evaluate-two-json "a second output of this kind" evaluate --mode wofine --data "$dir/a" -o "$dir/x.json" "$dir/y.json"

# trussseg_bag (built with ROS): -o,--out as well, the former --bag hidden but accepted.
bag="$(dirname "$T")/trussseg_bag"
if [ -x "$bag" ]; then
  "$bag" --help >"$dir/out" 2>&1 || { echo "FAIL trussseg_bag --help: exit $?"; fail=1; }
  grep -qE -- '^ +-o,--out' "$dir/out" || { echo "FAIL trussseg_bag --help: no -o,--out line"; fail=1; }
  ! grep -qE -- '--bag\b' "$dir/out" || { echo "FAIL trussseg_bag --help: lists --bag"; fail=1; }
  "$bag" "$dir/a" --bag "$dir/old.bag" >/dev/null 2>"$dir/err" && [ -s "$dir/old.bag" ] ||
    { echo "FAIL trussseg_bag --bag: $(cat "$dir/err")"; fail=1; }
  "$bag" "$dir/a" >/dev/null 2>"$dir/err"
  [ $? -eq 2 ] && grep -qF "run 'trussseg_bag --help'" "$dir/err" ||
    { echo "FAIL trussseg_bag without -o: $(cat "$dir/err")"; fail=1; }
fi

[ "$fail" -eq 0 ] && echo "options: ok"
exit $fail
