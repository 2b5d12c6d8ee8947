#!/usr/bin/env bash
# `trussseg info` on the committed fixtures, an empty cloud and an all-NaN cloud: the report's lines
# are checked against the known content. Run as: bash info.sh TRUSSSEG SRCDIR
set -u
T="$1"
S="$2"
. "$(dirname "$0")/lib/common.sh"

# has NAME LINE: the last output contains exactly this line.
has() {
  grep -qxF -- "$2" "$dir/out" || { echo "FAIL $1: no line '$2' in:"; sed 's/^/  | /' "$dir/out"; fail=1; }
}
run() { expect_ok "info $*" info --all-labels "$@"; }
lacks() {
  ! grep -qxF -- "$2" "$dir/out" || { echo "FAIL $1: line '$2' should not be printed"; fail=1; }
}

# By default the labels are summarised: their number, range and the structure fraction, no
# line per value (a scan with bar labels has hundreds); --all-labels adds those lines.
expect_ok summary info "$S/tests/data/pcd/written_binary.pcd"
has summary "labels (label): 3 distinct"
has summary "label range: 0 to 2"
has summary "structure (label > 0): 8 of 12 labelled points (66.7 %)"
lacks summary "  2: 4"
expect_ok json-summary info --json "$S/tests/data/pcd/written_binary.pcd"
/usr/bin/python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert j["label_range"] == [0, 2] and j["structure_points"] == 8, j
assert abs(j["structure_fraction"] - 8 / 12) < 1e-12 and j["labels"] == {"0": 4, "1": 4, "2": 4}, j
' "$dir/out" || { echo "FAIL json-summary"; fail=1; }
# Many labels (one per bar face, as simulate writes): still a few lines.
/usr/bin/python3 -c '
import sys
n = 820
rows = "".join(f"{i} 0 0 {i}\n" for i in range(n))
open(sys.argv[1], "w").write(f"FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH {n}\nDATA ascii\n" + rows)
' "$dir/many.pcd"
expect_ok many-labels info "$dir/many.pcd"
has many-labels "labels (label): 820 distinct"
has many-labels "label range: 0 to 819"
has many-labels "structure (label > 0): 819 of 820 labelled points (99.9 %)"
[ "$(wc -l <"$dir/out")" -lt 25 ] || { echo "FAIL many-labels: $(wc -l <"$dir/out") lines"; fail=1; }

for enc in ascii binary binary_compressed; do
  run "$S/tests/data/pcd/written_$enc.pcd"
  has "$enc" "encoding: $enc"
  has "$enc" "version: 0.7"
  has "$enc" "width: 4"
  has "$enc" "height: 3 (organized)"
  has "$enc" "viewpoint: 0.5 0 1 1 0 0 0"
  has "$enc" "points: 12"
  has "$enc" "nan points: 1"
  has "$enc" "fields: 5"
  has "$enc" "  x F 4 1"
  has "$enc" "  label U 2 1"
  has "$enc" "bbox min: -1 0 0"
  has "$enc" "bbox max: 0.5 0.5 1.375"
  has "$enc" "labels (label): 3 distinct"
  has "$enc" "  2: 4"
done

run --label-field intensity "$S/tests/data/pcd/written_binary.pcd"
has intensity "labels (intensity): 12 distinct"
has intensity "  2.75: 1"
run --label-field class "$S/tests/data/pcd/written_binary.pcd"
has no_label "labels: no field 'class'"

printf 'FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA binary\n' >"$dir/empty.pcd"
run "$dir/empty.pcd"
has empty "points: 0"
has empty "bbox: none (no finite points)"
has empty "labels: no field 'label'"

printf 'FIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 2\nDATA ascii\nnan nan nan 1\nnan 0 nan 1\n' >"$dir/nan.pcd"
run "$dir/nan.pcd"
has all_nan "points: 2"
has all_nan "nan points: 2"
has all_nan "bbox: none (no finite points)"
has all_nan "  1: 2"
has all_nan "version: (none)"

printf 'FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 4\nDATA ascii\n0 0 0 nan\n1 1 1 2.5\n2 2 2 nan\n3 3 3 -1\n' >"$dir/nanlabel.pcd"
run "$dir/nanlabel.pcd"
has nan_label "labels (label): 3 distinct"
has nan_label "  nan: 2"
has nan_label "  -1: 1"
has nan_label "  2.5: 1"
has nan_label "bbox max: 3 3 3"

run --json "$S/tests/data/pcd/written_ascii.pcd"
grep -q '"nan_points": 1' "$dir/out" || { echo "FAIL json: $(cat "$dir/out")"; fail=1; }

[ "$fail" -eq 0 ] && echo "info: ok"
exit "$fail"
