#!/usr/bin/env bash
# Trains (or, when interrupted, resumes) the shipped MinkUNet34C: the paper's protocol (BCE, Adam
# 1e-3, ReduceLROnPlateau 0.1 / patience 3, early stop 10) on whole realistic-sensor train-trees
# scans (seed 9), 0.10 m voxels, batch 4, bf16 products. An epoch draws 4 samples (turned and
# jittered) of every training scan (192 steps): the paper's epochs are 2500 steps of 10 000 scans,
# and with one per scan (48 steps) its patience of 3 epochs cut the rate after 150 steps. The
# paper's 8 m crops (BLOCK=8) did not carry over to whole scans here: held-out loss rose from the
# first epoch while the crops' fell (docs/results/learned-runtime.md). Rerun the same command after
# any interruption: the checkpoint in OUT is atomic and `--resume` continues it.
#
#   bash scripts/train/minkunet34c.sh [FEATURES=C] [VOXEL=0.1]
#
# Environment: BUILD (build), DATA (data/train-trees-s9), OUT (checkpoints/minkunet34c-FEATURES-vVOXEL:
# keep it outside the repository on a machine that is reused), SCANS (240), EPOCHS (40), THREADS (1),
# BLOCK (0: whole scans; a side in metres trains on crops of it).
set -euo pipefail
cd "$(dirname "$0")/../.."
features="${1:-C}"
voxel="${2:-0.1}"
build="${BUILD:-build}"
data="${DATA:-data/train-trees-s9}"
tag="$(echo "$features" | tr '[:upper:]' '[:lower:]')-v$(echo "$voxel" | sed 's/^0\.//; s/0*$//')"
out="${OUT:-checkpoints/minkunet34c-$tag}"
scans="${SCANS:-240}"

"$build/trussseg" simulate --scene train-trees --count "$scans" --seed 9 --out "$data" >&2
# The network's shape on a new run; a resumed run keeps its own (run.json in OUT) and refuses them.
shape=(--voxel "$voxel" --block "${BLOCK:-0}")
if [ -f "$out/train_state.json" ]; then shape=(--resume); fi
# One libtorch thread and one OpenBLAS thread: on a shared machine a second worker thread spins
# waiting for its partner and costs more processor time than it saves.
OPENBLAS_NUM_THREADS=1 exec "$build/trussseg" train --model minkunet34c "${shape[@]}" --features "$features" \
  --batch 4 --samples-per-scan 4 --precision bf16 --data "$data" --out "$out" --epochs "${EPOCHS:-40}" --val-split 0.2 \
  --threads "${THREADS:-1}" --seed 1
