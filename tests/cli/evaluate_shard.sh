#!/usr/bin/env bash
# evaluate --shard I/N scores every N-th cloud of the whole list, and `report merge` joins the N
# reports into the report of one unsharded run: the same clouds in the same order, the same mean,
# pooled and per-directory metrics bit for bit (only latencies and memory are the shards' own).
# Wrong, missing, repeated or foreign shards exit 2 with one line. Run as: bash evaluate_shard.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

two_worlds 3 2  # 5 clouds: 3 shards are uneven and cross the directories
ev=(evaluate --mode wofine --data "$dir/a" "$dir/b")
check whole "$T" "${ev[@]}" -o "$dir/whole.json" -o "$dir/whole.csv"
for i in 0 1 2; do check "shard-$i" "$T" "${ev[@]}" --shard "$i/3" -o "$dir/s$i.json"; done
# any order of the shards
check merge "$T" report merge "$dir/s2.json" "$dir/s0.json" "$dir/s1.json" -o "$dir/all.json" -o "$dir/all.csv"
$py - "$dir" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
whole, merged = (json.load(open(f"{d}/{n}.json")) for n in ("whole", "all"))
shards = [json.load(open(f"{d}/s{i}.json")) for i in range(3)]
assert [len(s["clouds"]) for s in shards] == [2, 2, 1], [len(s["clouds"]) for s in shards]
assert [c["index"] for c in shards[1]["clouds"]] == [1, 4]
assert shards[0]["shard"] == {"index": 0, "count": 3, "clouds": 5}
# a shard alone is not the whole: the test can tell them apart
assert shards[0]["mean"] != whole["mean"]
for key in ("method", "variant", "data", "mean", "pooled", "sets"):
    assert merged[key] == whole[key], (key, merged[key], whole[key])
strip = lambda c: {k: v for k, v in c.items() if k != "latency_ms"}
assert [strip(c) for c in merged["clouds"]] == [strip(c) for c in whole["clouds"]]
assert "shard" not in merged and "shard" not in whole
assert merged["peak_rss_mb"] == max(s["peak_rss_mb"] for s in shards)
rows = lambda f: [{k: v for k, v in r.items() if k != "latency_ms"} for r in csv.DictReader(open(f))]
assert rows(f"{d}/all.csv") == rows(f"{d}/whole.csv")
PY

expect_fail repeated "s1.json: shard 1/3 again (also" report merge "$dir/s0.json" "$dir/s1.json" "$dir/s1.json" -o "$dir/x.json"
$py -c 'import json,sys; r=json.load(open(sys.argv[1])); r["clouds"].pop(); json.dump(r, open(sys.argv[2], "w"))' "$dir/s0.json" "$dir/cut.json"
expect_fail incomplete "the shards hold 4 clouds, the evaluation 5" report merge "$dir/cut.json" "$dir/s1.json" "$dir/s2.json" -o "$dir/x.json"
expect_fail fewer "but 2 reports to merge" report merge "$dir/s0.json" "$dir/s1.json" -o "$dir/x.json"
check shard-limit "$T" "${ev[@]}" --limit 1 --shard 1/3 -o "$dir/other.json"
expect_fail foreign "other.json: a shard of an evaluation of 2 clouds" report merge "$dir/s0.json" "$dir/other.json" "$dir/s2.json" -o "$dir/x.json"
expect_fail not-shard "whole.json: not a shard" report merge "$dir/whole.json" -o "$dir/x.json"
echo '{"method": 1}' >"$dir/bad.json"
expect_fail bad-report "bad.json: not an evaluation report" report merge "$dir/bad.json" -o "$dir/x.json"
expect_fail bad-shard "--shard: '3/3' is not I/N with 0 <= I < N" "${ev[@]}" --shard 3/3
expect_fail bad-shard-text "--shard: 'x' is not I/N" "${ev[@]}" --shard x
expect_fail empty-shard "--shard 6/7: no cloud in it (5 clouds in all)" "${ev[@]}" --shard 6/7
[ ! -e "$dir/x.json" ] || { echo "FAIL: a refused merge wrote its output"; fail=1; }
exit $fail
