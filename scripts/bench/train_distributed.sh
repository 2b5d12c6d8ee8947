#!/usr/bin/env bash
# Training steps per second of one process against a group of local ranks on the same global batch
# (docs/results/distributed.md): 17 simulated scans (16 train, 1 validation), PointNet V on 4096
# points, global batch 4, 4 epochs; the rate is over epochs 2-4 from epochs.csv (each epoch's seconds
# include validating the one scan). Usage: bash scripts/bench/train_distributed.sh [TRUSSSEG] [MODEL]
set -euo pipefail
T="${1:-build/trussseg}"
model="${2:-pointnet}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf 'name: mid\nchannels: 32\nvertical_fov_deg: 45\nhorizontal_steps: 512\n' >"$work/mid.yaml"
"$T" simulate --scene ortho-test --sensor "$work/mid.yaml" --seed 3 --count 17 -o "$work/data" >/dev/null 2>&1
common=(train --model "$model" --features V --block 0 --points 4096 --epochs 4 --val-split 0.06 --early-stop 100
        --data "$work/data")
rate() {  # NAME DIR
  python3 - "$@" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[2] + "/epochs.csv")))[1:]
secs = sum(float(r["seconds"]) for r in rows)
print(f"{sys.argv[1]}: {4 * len(rows) / secs:.3f} steps/s ({len(rows)} epochs of 4 steps in {secs:.1f} s)")
PY
}
for round in 1 2; do
  "$T" "${common[@]}" --batch 4 --threads 2 -o "$work/a$round" >/dev/null 2>&1
  rate "1 process x 2 threads, batch 4" "$work/a$round"
  "$T" "${common[@]}" --batch 2 --threads 1 --nproc 2 -o "$work/b$round" >/dev/null 2>&1
  rate "2 ranks x 1 thread, batch 2 each" "$work/b$round"
  "$T" "${common[@]}" --batch 4 --threads 1 -o "$work/c$round" >/dev/null 2>&1
  rate "1 process x 1 thread, batch 4" "$work/c$round"
done
