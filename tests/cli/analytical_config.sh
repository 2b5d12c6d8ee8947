#!/bin/bash
# Analytical configs through the CLI: every committed preset runs, bad configs exit 2 with one line
# naming the file and the key.  Usage: analytical_config.sh <trussseg> <source-dir>
set -u
bin="$1"
src="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" simulate --scene ortho-test --count 1 --out "$tmp/data" --jobs 1 > /dev/null 2>&1 || fail "simulate"
for f in "$src"/configs/analytical/*.yaml; do
  out="$("$bin" evaluate --data "$tmp/data" --config "$f" 2>&1)" || fail "evaluate with $f: $out"
  echo "$out" | grep -q "iou" || fail "no IoU reported for $f"
done

expect_error() {  # yaml-text expected-substring...
  printf '%b' "$1" > "$tmp/bad.yaml"
  shift
  out="$("$bin" evaluate --data "$tmp/data" --config "$tmp/bad.yaml" 2>&1)"
  rc=$?
  [ "$rc" -eq 2 ] || fail "exit code $rc (expected 2) for: $(cat "$tmp/bad.yaml")"
  [ "$(echo "$out" | wc -l)" -eq 1 ] || fail "more than one line: $out"
  echo "$out" | grep -q "bad.yaml" || fail "message does not name the file: $out"
  for s in "$@"; do echo "$out" | grep -q -- "$s" || fail "message lacks '$s': $out"; done
}
expect_error 'mode: hybrid\nvoxel_size: 0.1\n' voxel_size
expect_error 'mode: fancy\n' fancy
expect_error 'density_radius: -0.25\n' density_radius
expect_error 'normals_k: ten\n' normals_k
expect_error 'cluster_check: both\n' cluster_check
expect_error 'row_step: 0\n' row_step
echo "ok"
