#!/usr/bin/env bash
# The README's main command: installs, builds and runs the main job on built-in defaults:
# simulates a few OS1-128 scans of the paper's orthogonal test truss, segments them with the default
# analytical mode, prints the metrics and writes a picture of the result.
# Usage: scripts/demo.sh [OUT_DIR=out/demo]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out="${1:-out/demo}"
bin=build/trussseg
mkdir -p "$out"

"$bin" simulate --scene ortho-test --count 8 --seed 7 --out "$out/scans"
"$bin" evaluate --method analytical --data "$out/scans" --per-cloud -o "$out/metrics.json"
"$bin" segment --method analytical "$out/scans/00000.pcd" -o "$out/segmented-00000.pcd"
"$bin" render "$out/segmented-00000.pcd" -o "$out/confusion-00000.png" --color confusion
echo "metrics: $out/metrics.json   picture: $out/confusion-00000.png (green TP, red FP, blue FN, grey TN)"
