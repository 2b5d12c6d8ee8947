#!/usr/bin/env bash
# No returns sent as x = y = z = 0 (Ouster's older ROS driver, SICK, several simulators): a scan in
# os_cloud_node's 48-byte layout with zeros for its no returns must be segmented exactly as the same
# scan with NaN no returns (--no-return auto, the default), every origin point background, in
# improved and hybrid; --no-return nan keeps origin points as measurements; --no-return zero also
# takes points with range 0 that lie off the origin (a driver's beam-origin offset). Run as:
# bash no_return.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3
lib="$(dirname "$0")/lib"

check simulate "$T" simulate --scene ortho-test --count 1 --seed 31 --out "$dir/scans"
check ouster $py "$lib/ouster.py" "$dir/scans/00000.pcd" "$dir/zero.pcd" "$dir/nan.pcd" "$dir/offset.pcd"
for mode in improved hybrid; do
  check "nan-$mode" "$T" segment "$dir/nan.pcd" -o "$dir/nan-$mode.pcd" --mode $mode
  check "zero-$mode" "$T" segment "$dir/zero.pcd" -o "$dir/zero-$mode.pcd" --mode $mode
  check "zero-as-nan-$mode" "$T" segment "$dir/zero.pcd" -o "$dir/zero-nan-$mode.pcd" --mode $mode --no-return nan
  check "offset-$mode" "$T" segment "$dir/offset.pcd" -o "$dir/offset-$mode.pcd" --mode $mode --no-return zero
done
$py - "$dir" "$lib" <<'PY' || fail=1
import sys
sys.path.insert(0, sys.argv[2])
import numpy as np
import pcd
d = sys.argv[1]
for mode in ("improved", "hybrid"):
    nan, _ = pcd.read_structured(f"{d}/nan-{mode}.pcd")
    zero, _ = pcd.read_structured(f"{d}/zero-{mode}.pcd")
    none = zero["range"] == 0
    assert none.sum() > 1000, f"the scan has {none.sum()} no returns: too few for the test to mean much"
    assert (zero["x"][none] == 0).all() and np.isnan(nan["x"][none]).all()
    assert 0 < nan["pred"].sum() < nan["pred"].size, "both classes in the oracle"
    assert (zero["pred"][none] == 0).all(), f"{mode}: {int(zero['pred'][none].sum())} origin points called structure"
    diff = int((zero["pred"] != nan["pred"]).sum())
    assert diff == 0, f"{mode}: zeros and NaN no returns give {diff} different decisions"
    for name in ("intensity", "t", "reflectivity", "ring", "ambient", "range"):
        assert (zero[name] == pcd.read_structured(f"{d}/zero.pcd")[0][name]).all(), f"{name} kept"
    as_points, _ = pcd.read_structured(f"{d}/zero-nan-{mode}.pcd")
    assert as_points["pred"][none].sum() > 0, f"{mode}: --no-return nan: origin points are measurements (some structure)"
    offset, _ = pcd.read_structured(f"{d}/offset-{mode}.pcd")
    diff = int((offset["pred"] != nan["pred"]).sum())
    assert diff == 0, f"{mode}: --no-return zero: range-0 points off the origin give {diff} different decisions"
PY
expect_fail bad-no-return "--no-return" segment "$dir/zero.pcd" -o "$dir/x.pcd" --no-return maybe
exit $fail
