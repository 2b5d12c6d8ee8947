#!/usr/bin/env bash
# evaluate --data with several directories (the worlds of a split, docs/guide/evaluation.md) scores them
# as one set: its mean and pooled metrics equal those recomputed from the single-directory runs,
# `sets` holds each directory's, --limit takes the first N clouds of each, and a directory given
# twice or missing exits 2 with one line. Run as: bash evaluate_sets.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

two_worlds 3 1

check eval-a "$T" evaluate --mode wofine --data "$dir/a" -o "$dir/a.json"
check eval-b "$T" evaluate --mode wofine --data "$dir/b" -o "$dir/b.json"
check eval-ab "$T" evaluate --mode wofine --data "$dir/a" "$dir/b" -o "$dir/ab.json" -o "$dir/ab.csv"
check eval-ab-repeated "$T" evaluate --mode wofine --data "$dir/a" --data "$dir/b" -o "$dir/ab2.json"
check eval-limit "$T" evaluate --mode wofine --data "$dir/a" "$dir/b" --limit 2 -o "$dir/limit.json"
$py - "$dir" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
a, b, ab, ab2, lim = (json.load(open(f"{d}/{n}.json")) for n in ("a", "b", "ab", "ab2", "limit"))
clouds = a["clouds"] + b["clouds"]
assert len(ab["clouds"]) == 4 and [c["set"] for c in ab["clouds"]] == [0, 0, 0, 1], ab["clouds"]
assert ab["data"] == [f"{d}/a", f"{d}/b"], ab["data"]
# mean over all clouds (not over the two worlds), from the single-directory runs' own clouds
mean = sum(c["iou"] for c in clouds) / 4
assert abs(ab["mean"]["iou"] - mean) < 1e-12, (ab["mean"], mean)
assert abs(mean - (a["mean"]["iou"] + b["mean"]["iou"]) / 2) > 1e-6, "the test needs worlds that differ"
for k in ("tp", "fp", "tn", "fn"):
    assert ab["pooled"][k] == a["pooled"][k] + b["pooled"][k], k
p = ab["pooled"]
assert abs(p["iou"] - p["tp"] / (p["tp"] + p["fp"] + p["fn"])) < 1e-12
# each directory's own summary equals its single-directory run
for s, single in zip(ab["sets"], (a, b)):
    assert s["clouds"] == len(single["clouds"])
    assert s["pooled"] == single["pooled"], (s["pooled"], single["pooled"])
    assert abs(s["mean"]["iou"] - single["mean"]["iou"]) < 1e-12
assert ab2["pooled"] == ab["pooled"] and ab2["data"] == ab["data"]
# --limit 2: the first two of a, the only one of b
assert [(c["set"], c["file"]) for c in lim["clouds"]] == [(0, "00000.pcd"), (0, "00001.pcd"), (1, "00000.pcd")]
rows = list(csv.DictReader(open(f"{d}/ab.csv")))
assert [r["data"] for r in rows] == [f"{d}/a"] * 3 + [f"{d}/b"], rows
PY

# --per-cloud names each cloud by its directory, so that same-named files stay apart
check per-cloud "$T" evaluate --mode wofine --data "$dir/a" "$dir/b/" --per-cloud
grep -q '^a/00002.pcd ' "$dir/out" && grep -q '^b/00000.pcd ' "$dir/out" ||
  { echo "FAIL per-cloud: rows not named by directory"; sed 's/^/  | /' "$dir/out" | head -8; fail=1; }

expect_fail twice "given twice" evaluate --mode wofine --data "$dir/a" "$dir/b" "$dir/a/../a"
expect_fail missing "$dir/nothere" evaluate --mode wofine --data "$dir/a" "$dir/nothere"
exit $fail
