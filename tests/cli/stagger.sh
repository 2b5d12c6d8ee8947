#!/usr/bin/env bash
# Staggered Ouster clouds (the driver's own column order, each row shifted by its beam's
# pixel_shift_by_row): with --pixel-shift-by-row (or --sensor-metadata) every method must give a
# staggered scan exactly the decisions of the destaggered scan, point for point, in the file's own
# order; without it the decisions differ (the grid neighbourhoods zigzag). The staggered files are
# made here with numpy (rows rolled), independently of the project's code. Run as:
# bash stagger.sh TRUSSSEG SRCDIR
set -u
T="$1"
src="$2"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3
lib="$(dirname "$0")/lib"

check simulate "$T" simulate --scene ortho-test --count 1 --seed 32 --out "$dir/scans"
$py - "$dir" "$lib" <<'PY' || fail=1
import json, sys
sys.path.insert(0, sys.argv[2])
import numpy as np
import ouster, pcd
d = sys.argv[1]
scan, _ = pcd.read_structured(f"{d}/scans/00000.pcd")
pattern = [6, 2, -2, -6]  # an OS1-128's 12/4/-4/-12 at the simulator's 512 columns
full = [pattern[u % 4] for u in range(scan.shape[0])]
# The driver's order: staggered[u, v] = destaggered[u, (v + shift[u]) % W].
stag = np.stack([np.roll(row, -full[u], axis=0) for u, row in enumerate(scan)])
ouster.write_pcd(f"{d}/destaggered.pcd", scan)
ouster.write_pcd(f"{d}/staggered.pcd", stag)
ouster.write_pcd(f"{d}/flat.pcd", scan.reshape(1, -1))
json.dump({"lidar_data_format": {"pixel_shift_by_row": full, "columns_per_frame": scan.shape[1]}},
          open(f"{d}/meta.json", "w"))
json.dump({"data_format": {"pixel_shift_by_row": "six"}}, open(f"{d}/bad-meta.json", "w"))
PY
for mode in improved hybrid; do
  expect_ok "destaggered-$mode" segment "$dir/destaggered.pcd" -o "$dir/d-$mode.pcd" --mode $mode
  expect_ok "staggered-as-is-$mode" segment "$dir/staggered.pcd" -o "$dir/s0-$mode.pcd" --mode $mode
  expect_ok "staggered-pattern-$mode" segment "$dir/staggered.pcd" -o "$dir/s1-$mode.pcd" --mode $mode --pixel-shift-by-row 6,2,-2,-6
  expect_ok "staggered-metadata-$mode" segment "$dir/staggered.pcd" -o "$dir/s2-$mode.pcd" --mode $mode --sensor-metadata "$dir/meta.json"
done
# Faces grow over the grid too: `faces` of the staggered decisions equal the destaggered ones'.
expect_ok faces-destaggered faces "$dir/d-improved.pcd" -o "$dir/fd.pcd"
expect_ok faces-staggered faces "$dir/s1-improved.pcd" -o "$dir/fs.pcd" --pixel-shift-by-row 6,2,-2,-6
$py - "$dir" "$lib" <<'PY' || fail=1
import sys
sys.path.insert(0, sys.argv[2])
import numpy as np
import pcd
d = sys.argv[1]
fd, _ = pcd.read_structured(f"{d}/fd.pcd")
fs, _ = pcd.read_structured(f"{d}/fs.pcd")
assert fd["face"].max() > 5, "faces found"
full = [[6, 2, -2, -6][u % 4] for u in range(fd.shape[0])]
for name in ("face", "bar"):
    want = np.stack([np.roll(row, -full[u], axis=0) for u, row in enumerate(fd[name])])
    assert np.array_equal(fs[name], want), f"faces: {name} ids differ from the destaggered scan's"
for mode in ("improved", "hybrid"):
    dest, _ = pcd.read_structured(f"{d}/d-{mode}.pcd")
    assert 0 < dest["pred"].sum() < dest["pred"].size, "both classes in the oracle"
    full = [[6, 2, -2, -6][u % 4] for u in range(dest.shape[0])]
    want = np.stack([np.roll(row, -full[u], axis=0) for u, row in enumerate(dest["pred"])])
    for name in ("s1", "s2"):
        got, _ = pcd.read_structured(f"{d}/{name}-{mode}.pcd")
        assert np.array_equal(got["x"], np.stack([np.roll(r, -full[u]) for u, r in enumerate(dest["x"])]), equal_nan=True), "points kept in the file's order"
        diff = int((got["pred"] != want).sum())
        assert diff == 0, f"{mode} {name}: {diff} decisions differ from the destaggered scan's"
    as_is, _ = pcd.read_structured(f"{d}/s0-{mode}.pcd")
    assert (as_is["pred"] != want).sum() > 100, f"{mode}: a staggered scan segmented as is should differ (the test would mean nothing)"
PY
expect_fail not-organized "--pixel-shift-by-row: the cloud is not organized" segment "$dir/flat.pcd" -o "$dir/x.pcd" --pixel-shift-by-row 6,2,-2,-6
expect_fail bad-length "--pixel-shift-by-row: 3 values for 128 rows" segment "$dir/staggered.pcd" -o "$dir/x.pcd" --pixel-shift-by-row 6,2,-2
expect_fail bad-metadata "bad-meta.json: pixel_shift_by_row is not a non-empty list of integers" segment "$dir/staggered.pcd" -o "$dir/x.pcd" --sensor-metadata "$dir/bad-meta.json"
expect_fail no-metadata "nothing.json: no such file" segment "$dir/staggered.pcd" -o "$dir/x.pcd" --sensor-metadata "$dir/nothing.json"
expect_fail both "--sensor-metadata" segment "$dir/staggered.pcd" -o "$dir/x.pcd" --sensor-metadata "$dir/meta.json" --pixel-shift-by-row 1
expect_fail not-integers "--pixel-shift-by-row" segment "$dir/staggered.pcd" -o "$dir/x.pcd" --pixel-shift-by-row 6,two
for f in "$dir"/x.pcd; do [ -e "$f" ] && { echo "FAIL: a refused run wrote $f"; fail=1; }; done
exit $fail
