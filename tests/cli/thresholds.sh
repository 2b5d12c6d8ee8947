#!/usr/bin/env bash
# evaluate --threshold pr,roc,0 scores every threshold from one inference pass: each threshold's
# JSON (and CSV) equals that of its own single-threshold run but for the latency, which is the one
# pass's and so the same in every file; threshold 0 marks every valid point as structure. Several
# thresholds without {threshold} in --json/--csv, a repeated or empty item, several with
# --method analytical, or a list given to segment exit 2 with one line naming the option.
# Needs the learned methods: registered as a learning test, and fails in a build without libtorch.
# Run as: bash thresholds.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

tiny_dataset 12

# Option errors come before any model is loaded, so they need no model directory.
ev() { "$T" evaluate --method learned --model "$dir/m" --data "$dir/data" "$@"; }
expect_fail no-placeholder "x.json: several thresholds need {threshold}" evaluate --method learned --model "$dir/m" --data "$dir/data" \
  --threshold pr,roc -o "$dir/x.json"
expect_fail no-placeholder-csv "x.csv: several thresholds need {threshold}" evaluate --method learned --model "$dir/m" --data "$dir/data" \
  --threshold pr,roc -o "$dir/x.{threshold}.json" -o "$dir/x.csv"
expect_fail repeated "--threshold" evaluate --method learned --model "$dir/m" --data "$dir/data" \
  --threshold pr,roc,pr -o "$dir/x.{threshold}.json"
expect_fail empty "--threshold" evaluate --method learned --model "$dir/m" --data "$dir/data" \
  --threshold pr,,roc -o "$dir/x.{threshold}.json"
expect_fail empty-last "--threshold" evaluate --method learned --model "$dir/m" --data "$dir/data" \
  --threshold pr, -o "$dir/x.{threshold}.json"
expect_fail analytical "--threshold" evaluate --method analytical --data "$dir/data" \
  --threshold pr,roc -o "$dir/x.{threshold}.json"
expect_fail segment-list "--threshold" segment "$dir/data/00000.pcd" -o "$dir/x.pcd" --method learned \
  --model "$dir/m" --threshold pr,roc
if ls "$dir"/x.* >/dev/null 2>&1; then echo "FAIL errors: an output was written"; fail=1; fi

"$T" train --model pointnet --data "$dir/data" --out "$dir/m" --epochs 1 --points 128 --val-split 0.34 \
  --threads 1 >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" -eq 2 ] && grep -q "no libtorch" "$dir/err"; then
  echo "FAIL train: this build has no libtorch (install libtorch-dev: scripts/install-deps.sh)"
  exit 1
fi
[ "$rc" -eq 0 ] || { echo "FAIL train: exit $rc: $(head -3 "$dir/err")"; exit 1; }

# One pass, three thresholds; then each threshold on its own.
check several ev --threshold pr,roc,0 -o "$dir/multi.{threshold}.json" -o "$dir/multi.{threshold}.csv"
cp "$dir/out" "$dir/multi.txt"
for t in pr roc 0; do
  check "single-$t" ev --threshold "$t" -o "$dir/single.$t.json" -o "$dir/single.$t.csv"
done
# A name whose placeholder is the only difference still works with one threshold.
check one-placeholder ev --threshold roc -o "$dir/one.{threshold}.json"
[ -s "$dir/one.roc.json" ] || { echo "FAIL one-placeholder: one.roc.json missing"; fail=1; }

$py - "$dir" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
lat = None
for t in ("pr", "roc", "0"):
    multi = json.load(open(f"{d}/multi.{t}.json"))
    single = json.load(open(f"{d}/single.{t}.json"))
    assert multi["variant"] == single["variant"] + ":threshold=" + t, (multi["variant"], single["variant"])
    assert len(multi["clouds"]) == len(single["clouds"]) == 3
    for m, s in zip(multi["clouds"], single["clouds"]):
        for c in (m, s):
            c.pop("latency_ms")
        assert m == s, (t, m, s)
        if t == "0":  # every valid point is structure: no negatives at all
            assert m["fn"] == 0 and m["tn"] == 0 and m["tp"] + m["fp"] == m["valid"], m
    for k in ("mean", "pooled", "sets", "data", "method"):
        assert multi[k] == single[k], (t, k, multi[k], single[k])
    l = [c["latency_ms"] for c in json.load(open(f"{d}/multi.{t}.json"))["clouds"]]
    assert lat is None or l == lat, "one pass: every threshold's report has the same latencies"
    lat = l
    drop = lambda rows: [{k: v for k, v in r.items() if k != "latency_ms"} for r in rows]
    mc, sc = (drop(csv.DictReader(open(f"{d}/{w}.{t}.csv"))) for w in ("multi", "single"))
    assert mc == sc and len(mc) == 3, (t, mc, sc)
text = open(f"{d}/multi.txt").read()
assert text.startswith("threshold pr\n") and "\nthreshold roc\n" in text and "\nthreshold 0\n" in text, text
PY
exit $fail
