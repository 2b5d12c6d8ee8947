#!/usr/bin/env bash
# Trains (or, when interrupted, resumes) Point Transformer V3 with Pointcept's recipe (CE + Lovász,
# AdamW 0.002 with the blocks at a tenth, one one-cycle schedule over EPOCHS) on 12 m crops of
# realistic-sensor train-trees scans (seed 9), batch 4, bf16 products, BatchNorm statistics
# recomputed before each validation. Rerun the same command after any interruption: the checkpoint
# in OUT is atomic and `--resume` continues it (the one-cycle step included).
#
#   bash scripts/train/ptv3.sh [FEATURES=C] [GRID=0.1] [small|paper]
#
# Environment: BUILD (build), DATA (data/train-trees-s9), OUT (checkpoints/ptv3-CONFIG-FEATURES-vGRID:
# keep it outside the repository on a machine that is reused), SCANS (240), EPOCHS (30), THREADS (1),
# INIT (a model directory to fine-tune from on a new run: a new one-cycle over EPOCHS from its
# weights), LR (the one-cycle's peak, 0.002), SEED (1).
set -euo pipefail
cd "$(dirname "$0")/../.."
features="${1:-C}"
grid="${2:-0.1}"
config="${3:-small}"
build="${BUILD:-build}"
data="${DATA:-data/train-trees-s9}"
tag="$config-$(echo "$features" | tr '[:upper:]' '[:lower:]')-v$(echo "$grid" | sed 's/^0\.//; s/0*$//')"
out="${OUT:-checkpoints/ptv3-$tag}"
epochs="${EPOCHS:-30}"

"$build/trussseg" simulate --scene train-trees --count "${SCANS:-240}" --seed 9 -o "$data" >&2
# The network's shape on a new run; a resumed run keeps its own (run.json in OUT) and refuses them.
shape=(--voxel "$grid" --block 12)
if [ "$config" = small ]; then shape+=(--small); fi
if [ -n "${INIT:-}" ]; then shape=(--init "$INIT"); fi
if [ -f "$out/train_state.json" ]; then shape=(--resume); fi
# One libtorch thread and one OpenBLAS thread (see minkunet34c.sh). Early stopping is set to the
# whole run: a one-cycle schedule is meant to be run to its end.
OPENBLAS_NUM_THREADS=1 exec "$build/trussseg" train --model ptv3 "${shape[@]}" --features "$features" \
  --batch 4 --precision bf16 --data "$data" -o "$out" --epochs "$epochs" --early-stop "$epochs" \
  --val-split 0.2 --threads "${THREADS:-1}" --seed "${SEED:-1}" --lr "${LR:-0.002}"
