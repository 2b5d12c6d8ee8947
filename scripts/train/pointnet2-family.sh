#!/usr/bin/env bash
# Trains (or, when interrupted, resumes) models/pointnet2-vnc-family: PointNet++ VNC fine-tuned from
# models/pointnet2-vnc (the paper-protocol model, which keeps Figure 7's rows) on the realistic
# train-trees scans (seed 9) and on the structure family's training members: 36 structures (seeds
# 7000-7035, four of each kind; never a validation or test member, docs/guide/evaluation.md), 10
# scans each in world seed 9. Adam 1e-4, batch 4, 4 epochs (early stop 2), 10 % held out. Rerun the
# same command after any interruption: the checkpoint in OUT is atomic and `--resume` continues it.
#
#   bash scripts/train/pointnet2-family.sh
#
# Environment: BUILD (build), DATA (data/train-trees-s9), FAMILY (data/family-train), OUT
# (checkpoints/pointnet2-vnc-family: keep it outside the repository on a machine that is reused),
# THREADS (1).
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${BUILD:-build}"
data="${DATA:-data/train-trees-s9}"
family="${FAMILY:-data/family-train}"
out="${OUT:-checkpoints/pointnet2-vnc-family}"

"$build/trussseg" simulate --scene train-trees --count 240 --seed 9 -o "$data" >&2
dirs=("$data")
for n in $(seq 7000 7035); do
  "$build/trussseg" simulate --scene "family-$n" --count 10 --seed 9 -o "$family/family-$n" >&2
  dirs+=("$family/family-$n")
done
start=(--init models/pointnet2-vnc)
if [ -f "$out/train_state.json" ]; then start=(--resume); fi
OPENBLAS_NUM_THREADS=1 exec "$build/trussseg" train --model pointnet2 --features VNC "${start[@]}" --data "${dirs[@]}" \
  --epochs 4 --early-stop 2 --lr 0.0001 --batch 4 --val-split 0.1 --threads "${THREADS:-1}" --seed 11 --out "$out"
