#!/usr/bin/env bash
# train --model ptv3 --small on three tiny simulated scans (one epoch) writes a model directory
# that segment uses with the argmax rule (no threshold: the default rule gives the same file as an
# explicit 0.5); a corrupt model directory and a bad --voxel exit 2 with one line.
# Run as: bash ptv3.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

tiny_dataset 11

train() { "$T" train --model ptv3 --small --features C --voxel 0.1 --data "$dir/data" --out "$dir/m" --val-split 0.34 --threads 1 "$@"; }
train --epochs 1 >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" -eq 2 ] && grep -q "no libtorch" "$dir/err"; then
  echo "this build has no libtorch: train reports it with exit 2"
  exit 0
fi
[ "$rc" -eq 0 ] || { echo "FAIL train: exit $rc: $(head -3 "$dir/err")"; exit 1; }
$py - "$dir/m/model.json" "$dir/m/epochs.csv" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
a = m["architecture"]
assert a["kind"] == "ptv3" and abs(a["grid_m"] - 0.1) < 1e-6, a
assert a["orders"] == ["z", "z-trans", "hilbert", "hilbert-trans"], a
assert len(a["enc_depths"]) == 5 and len(a["dec_depths"]) == 4, a
rows = open(sys.argv[2]).read().split("\n")[1:]
assert len([r for r in rows if r]) == 1, rows
PY

if ! "$T" segment "$dir/data/00001.pcd" -o "$dir/seg.pcd" --method learned --model "$dir/m" >"$dir/out" 2>"$dir/err"; then
  echo "FAIL segment: $(head -3 "$dir/err")"
  fail=1
else
  # The argmax rule: the default (pr) rule scores exactly as a threshold just above 0.5.
  expect_ok half segment "$dir/data/00001.pcd" -o "$dir/half.pcd" --method learned --model "$dir/m" --threshold 0.50000001
  cmp -s "$dir/seg.pcd" "$dir/half.pcd" || { echo "FAIL argmax: the default rule is not score > 0.5"; fail=1; }
fi

# A model directory whose description is cut short.
cp -r "$dir/m" "$dir/cut"
head -c 150 "$dir/m/model.json" >"$dir/cut/model.json"
expect_fail corrupt "model.json" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/cut"
expect_fail voxel "--voxel" train --model ptv3 --voxel 0 --data "$dir/data" --out "$dir/x"
exit $fail
