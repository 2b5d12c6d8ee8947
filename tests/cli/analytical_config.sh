#!/bin/bash
# Analytical configs through the CLI: every committed preset file gives what its mode gives, the
# stage switches do what they say, and bad configs exit 2 with one line naming the file and the key.
# Run as: bash analytical_config.sh TRUSSSEG SRCDIR
set -u
T="$1"
src="$2"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

check simulate "$T" simulate --scene ortho-test --count 1 --seed 3 --out "$dir/data" --jobs 1
# pooled NAME JSON: "tp fp fn" of an evaluation.
pooled() { $py -c 'import json, sys; p = json.load(open(sys.argv[1]))["pooled"]; print(p["tp"], p["fp"], p["fn"])' "$1"; }

# A preset file names its mode and spells out that preset: evaluating with it gives exactly the
# counts of --mode (a file the CLI ignored would give the improved default's counts instead).
for f in "$src"/configs/analytical/*.yaml; do
  name="$(basename "$f" .yaml)"
  mode="$(sed -n 's/^mode: *\([a-z_]*\).*/\1/p' "$f")"
  check "config $name" "$T" evaluate --data "$dir/data" --config "$f" -o "$dir/$name.json"
  [ "$name" = default ] || [ "$name" = improved-every-row ] || [ "$mode" = "$name" ] ||
    { echo "FAIL $name: the file's mode is '$mode'"; fail=1; }
  [ "$name" = improved-every-row ] && continue
  check "mode $name" "$T" evaluate --data "$dir/data" --mode "$mode" -o "$dir/$name-mode.json"
  [ "$(pooled "$dir/$name.json")" = "$(pooled "$dir/$name-mode.json")" ] ||
    { echo "FAIL $name: --config gives $(pooled "$dir/$name.json"), --mode $mode $(pooled "$dir/$name-mode.json")"; fail=1; }
done
# The every-row file changes the improved preset (row_step 1 and its own values): other decisions.
[ "$(pooled "$dir/improved-every-row.json")" != "$(pooled "$dir/improved.json")" ] ||
  { echo "FAIL improved-every-row: same counts as improved"; fail=1; }

# Every stage off: nothing is structure, so TP = FP = 0 and FN = the scan's structure points
# (finite points with label > 0, counted here from the file).
printf 'coarse: false\nfine: false\ndensity: false\n' >"$dir/off.yaml"
check stages-off "$T" evaluate --data "$dir/data" --config "$dir/off.yaml" -o "$dir/off.json"
want="$($py - "$(dirname "$0")/lib" "$dir/data/00000.pcd" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import pcd
_, f = pcd.read(sys.argv[2])
finite = np.isfinite(f["x"]) & np.isfinite(f["y"]) & np.isfinite(f["z"])
print(0, 0, int(np.count_nonzero(finite & (f["label"] > 0))))
PY
)"
[ "$(pooled "$dir/off.json")" = "$want" ] || { echo "FAIL stages-off: $(pooled "$dir/off.json"), wanted $want"; fail=1; }
case "$want" in "0 0 0" | "") echo "FAIL stages-off: the scan has no structure points"; fail=1 ;; esac

# Bad configs: exit 2, one line naming the file and the key or value.
expect_error() {  # NAME YAML-TEXT NEEDLE
  printf '%b' "$2" >"$dir/bad.yaml"
  expect_fail "$1" "$3" evaluate --data "$dir/data" --config "$dir/bad.yaml"
  grep -qF "bad.yaml" "$dir/err" || { echo "FAIL $1: the message does not name the file: $(cat "$dir/err")"; fail=1; }
}
expect_error unknown-key 'mode: hybrid\nvoxel_size: 0.1\n' voxel_size
expect_error unknown-mode 'mode: fancy\n' fancy
expect_error negative 'density_radius: -0.25\n' density_radius
expect_error not-a-number 'normals_k: ten\n' normals_k
expect_error bad-check 'cluster_check: both\n' cluster_check
expect_error row-step 'row_step: 0\n' row_step
exit $fail
