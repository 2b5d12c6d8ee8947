#!/usr/bin/env bash
# trussseg segment: a one-line summary on success; a directory shows progress on stderr and resumes:
# a rerun keeps the outputs that are complete and valid, redoes the missing and broken ones, writes
# the same bytes as a fresh run, and refuses a directory segmented with other settings unless
# --force. Run as: bash segment_resume.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

# has NAME PATTERN: the last stdout has a line matching this extended regular expression.
has() { grep -qE -- "$2" "$dir/out" || { echo "FAIL $1: no line /$2/ in:"; sed 's/^/  | /' "$dir/out"; fail=1; }; }

tiny_sensor "$dir/tiny.yaml"
check simulate "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" --seed 5 --count 3 -o "$dir/scans"
f0="$(ls "$dir/scans" | grep '\.pcd$' | head -1)"

# One file: a summary line with the points and the structure share.
expect_ok file segment --mode wofine "$dir/scans/$f0" -o "$dir/one.pcd"
has file "^segment: .*$f0 -> .*one.pcd: [0-9]+ points, [0-9]+ structure \([0-9.]+ %\)$"

# A directory: progress lines on stderr (not a terminal here), a summary on stdout.
expect_ok fresh segment --mode wofine "$dir/scans" -o "$dir/fresh"
has fresh "^segment: 3 clouds in .*fresh \(3 segmented, 0 already there\)"
grep -qE '^segment: 3/3 clouds' "$dir/err" || { echo "FAIL fresh: no progress line: $(cat "$dir/err")"; fail=1; }
cp -r "$dir/fresh" "$dir/ref"

# Rerun: everything is kept, untouched.
expect_ok rerun segment --mode wofine "$dir/scans" -o "$dir/fresh"
has rerun "\(0 segmented, 3 already there\)"
same rerun "$dir/ref" "$dir/fresh"

# An interrupted run: one output missing, one cut short, a writer's temporary left behind.
names=($(ls "$dir/fresh" | grep '\.pcd$'))
rm "$dir/fresh/${names[0]}"
head -c 100 "$dir/ref/${names[1]}" >"$dir/fresh/${names[1]}"
touch "$dir/fresh/.${names[2]}.tmp-999999-1"
expect_ok resume segment --mode wofine "$dir/scans" -o "$dir/fresh"
has resume "\(2 segmented, 1 already there\)"
rm -f "$dir/fresh/.${names[2]}.tmp-999999-1"
same resume "$dir/ref" "$dir/fresh"

# Other settings: refused (the outputs would mix two methods), unless --force.
expect_fail other-settings "segmented with other settings" segment --mode improved "$dir/scans" -o "$dir/fresh"
same other-settings-untouched "$dir/ref" "$dir/fresh"
expect_ok force segment --mode improved --force "$dir/scans" -o "$dir/fresh"
has force "\(3 segmented, 0 already there\)"
expect_ok improved segment --mode improved "$dir/scans" -o "$dir/improved"
same force-is-fresh "$dir/improved" "$dir/fresh"

[ "$fail" -eq 0 ] && echo "segment resume: ok"
exit $fail
