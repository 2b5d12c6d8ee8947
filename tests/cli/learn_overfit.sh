#!/usr/bin/env bash
# The voxel networks learn: PTv3's CPU configuration (--small, C, 0.10 m cells, bf16 products)
# trained on one simulated OS1-128 scan that is also its validation scan reaches >= 99 % IoU in
# inference mode within 120 steps (20 per epoch, 6 epochs, one one-cycle schedule), which needs the
# BatchNorm statistics recomputed for the weights (--bn-scans; with the running averages of its
# momentum 0.01 the same run stays near 66 %). About a minute and a half on one core.
# Run as: bash learn_overfit.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

check simulate "$T" simulate --scene train-trees --count 4 --seed 9 -o "$dir/sim" --jobs 1
mkdir -p "$dir/one"
cp "$dir/sim/00003.pcd" "$dir/one/a.pcd"
cp "$dir/sim/00003.pcd" "$dir/one/b.pcd"
if ! OPENBLAS_NUM_THREADS=1 "$T" train --model ptv3 --small --features C --voxel 0.1 --batch 1 --data "$dir/one" \
  --val-split 0.5 --samples-per-scan 20 --epochs 6 --early-stop 100 --no-rotate --jitter 0 --threads 1 --bn-scans 1 \
  --precision bf16 -o "$dir/m" >"$dir/out" 2>"$dir/err"; then
  echo "FAIL train: $(tail -3 "$dir/err")"
  exit 1
fi
/usr/bin/python3 - "$dir/m/epochs.csv" "$dir/m/model.json" <<'PY' || fail=1
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
iou = [float(r["val_iou"]) for r in rows]
assert len(iou) == 6, iou
assert max(iou) >= 0.99, f"inference-mode IoU per epoch {iou}: the network does not fit one scan"
m = json.load(open(sys.argv[2]))
assert m["training"]["precision"] == "bf16" and m["inference"]["precision"] == "bf16", m["training"]
assert m["training"]["batchnorm_recomputed_over_scans"] == 1, m["training"]
print("inference-mode IoU per epoch:", " ".join(f"{100 * x:.2f}" for x in iou))
PY
exit $fail
