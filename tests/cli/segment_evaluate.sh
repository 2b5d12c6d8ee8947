#!/usr/bin/env bash
# segment / evaluate / tune end to end on two simulated scans: outputs keep every input field and the
# organized layout and add pred; the evaluation JSON has the documented keys; bad options exit 2 with
# one line. Run as: bash segment_evaluate.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3


check simulate "$T" simulate --scene crossed-test --count 2 --seed 3 --out "$dir/scans"

# segment keeps the fields and the layout, and adds pred in {0, 1}
check segment "$T" segment "$dir/scans/00000.pcd" -o "$dir/seg.pcd"
check info-json "$T" info "$dir/seg.pcd" --json
$py - "$dir/out" <<'PY' || fail=1
import json, sys
info = json.load(open(sys.argv[1]))
names = [f["name"] for f in info["fields"]]
assert names == ["x", "y", "z", "label", "intensity", "pred"], names
assert info["width"] == 512 and info["height"] == 128, (info["width"], info["height"])
PY

# a directory input gives a directory of outputs
check segment-dir "$T" segment --mode wofine "$dir/scans" -o "$dir/segdir"
[ -f "$dir/segdir/00000.pcd" ] && [ -f "$dir/segdir/00001.pcd" ] || { echo "FAIL segment-dir: outputs missing"; fail=1; }

# evaluate: the JSON keys of the issue, consistent pooled counts, sane values
check evaluate "$T" evaluate --method analytical --mode hybrid --data "$dir/scans" -o "$dir/eval.json" -o "$dir/eval.csv"
$py - "$dir/eval.json" "$dir/eval.csv" <<'PY' || fail=1
import csv, json, sys
r = json.load(open(sys.argv[1]))
for key in ("clouds", "mean", "pooled", "latency_ms", "peak_rss_mb"):
    assert key in r, key
assert set(r["mean"]) >= {"precision", "recall", "f1", "iou"}
assert set(r["pooled"]) >= {"tp", "fp", "tn", "fn", "precision", "recall", "f1", "iou"}
assert set(r["latency_ms"]) >= {"mean", "median", "p95"}
assert len(r["clouds"]) == 2
p = r["pooled"]
assert p["tp"] == sum(c["tp"] for c in r["clouds"])
assert abs(p["iou"] - p["tp"] / (p["tp"] + p["fp"] + p["fn"])) < 1e-9
assert abs(r["mean"]["iou"] - sum(c["iou"] for c in r["clouds"]) / 2) < 1e-9
assert 0.5 < r["mean"]["iou"] <= 1.0, r["mean"]["iou"]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 2 and int(rows[0]["tp"]) == r["clouds"][0]["tp"]
PY

# tune from a start that is known to be poor (a density filter asking for 60 neighbours within
# 0.25 m removes most structure points): the written config changes the tuned key and nothing else,
# and evaluate (not tune) finds its mean IoU above the start's, as tune reported it.
printf 'mode: hybrid\ndensity_min_neighbours: 60\n' >"$dir/start.yaml"
check tune "$T" tune --data "$dir/scans" --config "$dir/start.yaml" --trials 4 --parameters density_min_neighbours \
  -o "$dir/tuned.yaml"
cp "$dir/out" "$dir/tune.out"
check evaluate-start "$T" evaluate --config "$dir/start.yaml" --data "$dir/scans" -o "$dir/start.json"
check evaluate-tuned "$T" evaluate --config "$dir/tuned.yaml" --data "$dir/scans" -o "$dir/tuned.json"
check start-yaml "$T" tune --data "$dir/scans" --config "$dir/start.yaml" --trials 1 --parameters density_min_neighbours \
  -o "$dir/start-full.yaml"
$py - "$dir/start-full.yaml" "$dir/tuned.yaml" "$dir/start.json" "$dir/tuned.json" "$dir/tune.out" <<'PY' || fail=1
import json, re, sys
def keys(path):
    out = {}
    for line in open(path):
        line = line.split("#", 1)[0].strip()
        if line:
            k, v = line.split(":", 1)
            out[k.strip()] = v.strip()
    return out
start, tuned = keys(sys.argv[1]), keys(sys.argv[2])
assert start.keys() == tuned.keys()
changed = {k for k in start if start[k] != tuned[k]}
assert changed == {"density_min_neighbours"}, changed
assert int(tuned["density_min_neighbours"]) < 60, tuned["density_min_neighbours"]
a, b = (json.load(open(f))["mean"]["iou"] for f in sys.argv[3:5])
assert b > a + 1e-6, (a, b)
m = re.search(r"best mean IoU ([0-9.e-]+) \(from ([0-9.e-]+)\)", open(sys.argv[5]).read())
assert m and abs(float(m.group(1)) - b) < 1e-5 and abs(float(m.group(2)) - a) < 1e-5, (m and m.groups(), a, b)
PY

# several --data directories (the worlds of a split) are one set: tune reads the clouds of both
# (2 + 1), its header names both, and the tuned config's mean IoU over both, measured by evaluate,
# is above the start's and is the one tune reported.
check simulate-b "$T" simulate --scene crossed-test --count 1 --seed 4 --out "$dir/scans-b"
check tune-sets "$T" tune --data "$dir/scans" "$dir/scans-b" --config "$dir/start.yaml" --trials 4 \
  --parameters density_min_neighbours -o "$dir/tuned-sets.yaml"
cp "$dir/out" "$dir/tune-sets.out"
check evaluate-start-sets "$T" evaluate --config "$dir/start.yaml" --data "$dir/scans" "$dir/scans-b" -o "$dir/start-sets.json"
check evaluate-tuned-sets "$T" evaluate --config "$dir/tuned-sets.yaml" --data "$dir/scans" "$dir/scans-b" \
  -o "$dir/tuned-sets.json"
$py - "$dir" <<'PY' || fail=1
import json, re, sys
d = sys.argv[1]
out = open(f"{d}/tune-sets.out").read()
assert "tune: 3 clouds" in out, out
header = open(f"{d}/tuned-sets.yaml").readline()
assert f"{d}/scans {d}/scans-b (3 clouds" in header, header
a, b = (json.load(open(f"{d}/{n}.json"))["mean"]["iou"] for n in ("start-sets", "tuned-sets"))
assert b > a + 1e-6, (a, b)
m = re.search(r"best mean IoU ([0-9.e-]+) \(from ([0-9.e-]+)\)", out)
assert m and abs(float(m.group(1)) - b) < 1e-5 and abs(float(m.group(2)) - a) < 1e-5, (m and m.groups(), a, b)
PY
expect_fail tune-twice "given twice" tune --data "$dir/scans" "$dir/scans/" -o "$dir/twice.yaml"
expect_fail tune-bool "not numeric" tune --data "$dir/scans" --parameters coarse -o "$dir/bool.yaml"
expect_fail tune-check "not numeric" tune --data "$dir/scans" --parameters cluster_check -o "$dir/check.yaml"

# --mode on top of --config: the mode's preset is the base, the file's keys override it
printf 'density_radius: 0.25\n' >"$dir/radius.yaml"
check mode-alone "$T" evaluate --mode wofine --data "$dir/scans" -o "$dir/wofine.json"
check mode-config "$T" evaluate --mode wofine --config "$dir/radius.yaml" --data "$dir/scans" -o "$dir/wofine-config.json"
check config-alone "$T" evaluate --config "$dir/radius.yaml" --data "$dir/scans" -o "$dir/improved-config.json"
$py - "$dir/wofine.json" "$dir/wofine-config.json" "$dir/improved-config.json" <<'PY' || fail=1
import json, sys
a, b, c = (json.load(open(f))["pooled"] for f in sys.argv[1:])
key = lambda p: (p["tp"], p["fp"], p["fn"])
assert key(a) == key(b), (a, b)
assert key(a) != key(c), "a config without mode: should start from the improved preset"
PY

# bad options and configs
printf 'mode: hybrid\ndensity_radius: -1\n' >"$dir/negative.yaml"
printf 'mode: hybrid\nno_such_key: 1\n' >"$dir/unknown.yaml"
expect_fail negative-radius "density_radius" evaluate --config "$dir/negative.yaml" --data "$dir/scans"
expect_fail unknown-key "no_such_key" segment --config "$dir/unknown.yaml" "$dir/scans/00000.pcd" -o "$dir/x.pcd"
expect_fail unknown-mode "nonsense" segment --mode nonsense "$dir/scans/00000.pcd" -o "$dir/x.pcd"
expect_fail missing-config "nothere.yaml" segment --config "$dir/nothere.yaml" "$dir/scans/00000.pcd" -o "$dir/x.pcd"
expect_fail missing-input "nothere.pcd" segment "$dir/nothere.pcd" -o "$dir/x.pcd"
mkdir -p "$dir/empty"
expect_fail no-pcd-dir "no .pcd files" evaluate --data "$dir/empty"
expect_fail wrong-label "reflectivity" evaluate --data "$dir/scans" --label-field reflectivity
expect_fail bad-method "--method" segment --method magic "$dir/scans/00000.pcd" -o "$dir/x.pcd"
expect_fail model-missing "--model" segment --method learned "$dir/scans/00000.pcd" -o "$dir/x.pcd"
expect_fail bad-encoding "encoding" segment --encoding zip "$dir/scans/00000.pcd" -o "$dir/x.pcd"
[ ! -e "$dir/x.pcd" ] || { echo "FAIL: a failed segment left an output file"; fail=1; }

exit $fail
