#!/usr/bin/env bash
# Hostile input, round two (issue 33): far sensor positions, model directories with absurd widths,
# corrupt checkpoints of a resumed training, dataset.json counts far beyond the scans, bounded
# --votes and --limit, a config's unknown mode under --mode. Each is refused within 10 s with exit
# 2 and one line (verify: its problem lines, then one error line), leaving the files as they were.
# Run as: bash hostile2.sh TRUSSSEG SRCDIR
set -u
T="$1"
SRC="$2"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

# fast_fail NAME NEEDLE ARGS...: as expect_fail, within 10 s.
fast_fail() { EXPECT_TIMEOUT=10 expect_fail "$@"; }

tiny_sensor "$dir/tiny.yaml"
check make_scan "$T" simulate --scene ortho-test --sensor "$dir/tiny.yaml" --count 2 --seed 1 --out "$dir/d"
scan="$dir/d/00000.pcd"
mkdir "$dir/data" && cp "$dir/d/00000.pcd" "$dir/d/00001.pcd" "$dir/data/"
# The learned cases (4, 5, 6, 9) need the learned methods. The sanitizer pass of scripts/test.sh
# builds the core without libtorch on purpose (TRUSSSEG_WITH_TORCH=OFF) and the release pass runs
# them; a build that asked for libtorch and found none fails cli.train.
learned=1
"$T" segment "$scan" -o "$dir/probe.pcd" --method learned --model "$dir/no-model" 2>&1 | grep -q "has no libtorch" && learned=0

# ---- 1. a fixed sensor beyond +-1e6 m is refused with the scene file's key, before any ray
for x in 1e20 1e30 1e7; do
  cat >"$dir/far.yaml" <<YAML
name: far
placement: fixed
fixed_sensor_position: [$x, 0, 1.5]
structure:
  layout: orthogonal
  size: [4, 4, 4]
YAML
  fast_fail "far_sensor_$x" "fixed_sensor_position" simulate --scene "$dir/far.yaml" --sensor "$dir/tiny.yaml" \
    --count 1 --out "$dir/far"
  [ -e "$dir/far" ] && { echo "FAIL far_sensor_$x: output directory created"; fail=1; rm -rf "$dir/far"; }
done

if [ "$learned" = 1 ]; then
# ---- 4. a model.json asking for layers no memory holds: one line naming model.json, no trace
widen() {  # widen NAME PYTHON-EXPRESSION-ON-a: a copy of models/pointnet-vnc with its architecture changed
  cp -r "$SRC/models/pointnet-vnc" "$dir/$1"
  $py - "$dir/$1/model.json" "$2" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
a = m["architecture"]
exec(sys.argv[2])
json.dump(m, open(sys.argv[1], "w"))
PY
}
widen wide 'a["global_mlp"][-1] = 2000000000'
widen wider 'a["local_mlp"][0] = 20000'
widen heavy 'a["global_mlp"] = [16384, 16384, 16384]'
for m in wide wider; do
  fast_fail "model_${m}_segment" "$m/model.json: layer widths and depths must be in [1, 16384]" \
    segment "$scan" -o "$dir/s.pcd" --method learned --model "$dir/$m"
done
fast_fail model_heavy "heavy/model.json: the layers would hold more than 2^28 weights" \
  segment "$scan" -o "$dir/s.pcd" --method learned --model "$dir/heavy"
# (nlohmann's get<int> wrapped 2^32 + 64 to a width of 64, and cast 1e300 with undefined behaviour)
widen wrapped 'a["global_mlp"][-1] = 2**32 + 64'
fast_fail model_wrapped "wrapped/model.json: global_mlp: expected an integer in [-2^31, 2^31), got 4294967360" \
  segment "$scan" -o "$dir/s.pcd" --method learned --model "$dir/wrapped"
widen float 'm["input"]["points"] = 1e300'
fast_fail model_float "float/model.json: input.points: expected an integer" \
  segment "$scan" -o "$dir/s.pcd" --method learned --model "$dir/float"
fast_fail model_wide_evaluate "wide/model.json: layer widths" evaluate --data "$dir/data" --method learned --model "$dir/wide"
fast_fail model_wide_init "wide/model.json: layer widths" train --model pointnet --features VNC --data "$dir/data" \
  --out "$dir/ft" --init "$dir/wide"
[ -e "$dir/s.pcd" ] || [ -e "$dir/ft" ] && { echo "FAIL model_wide: an output was written"; fail=1; }
fi

# ---- 9, 12. bounded options: --votes as train bounds it, --limit -1 in one short line
[ "$learned" = 1 ] && fast_fail votes_huge "--votes: must be in [1, 1000]" segment "$scan" -o "$dir/s.pcd" \
  --method learned --model "$SRC/models/pointnet-vnc" --votes 1000000
fast_fail limit_negative "--limit: must be a non-negative integer, got '-1'" evaluate --data "$dir/data" --limit -1
[ "$(wc -c <"$dir/err")" -lt 200 ] || { echo "FAIL limit_negative: $(wc -c <"$dir/err")-byte message"; fail=1; }

# ---- 12. a config's own mode is checked even when --mode replaces it
printf 'mode: nonsense\n' >"$dir/nonsense.yaml"
fast_fail config_mode "nonsense.yaml: mode: unknown analytical mode 'nonsense'" segment "$scan" -o "$dir/s.pcd" \
  --mode hybrid --config "$dir/nonsense.yaml"

# ---- 8, 12. verify: the count is bounded, work follows the directory, the manifest is trusted no further
# verify_fail NAME NEEDLE: verify $dir/v exits 2 within 10 s and its stderr contains NEEDLE.
verify_fail() {
  local t0=$SECONDS
  timeout 10 "$T" verify "$dir/v" >"$dir/out" 2>"$dir/err"
  local rc=$?
  if [ "$rc" -ne 2 ] || ! grep -qF -- "$2" "$dir/err" || [ $((SECONDS - t0)) -gt 10 ]; then
    echo "FAIL $1: rc=$rc after $((SECONDS - t0)) s, wanted exit 2 with '$2':"
    sed 's/^/  | /' "$dir/err" | head -5
    fail=1
  fi
}
set_count() {
  $py - "$dir/v/dataset.json" "$1" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["count"] = int(float(sys.argv[2]))
json.dump(j, open(sys.argv[1], "w"))
PY
}
cp -r "$dir/d" "$dir/v"
set_count 1e15
verify_fail verify_count_1e15 "dataset.json: count 1000000000000000 is not in [1, 100000000]"
set_count 1e8
verify_fail verify_count_1e8 "00002.pcd .. 99999999.pcd: missing (99999998 scans)"
grep -qF "99999998 scan(s) missing or damaged" "$dir/err" || { echo "FAIL verify_count_1e8: $(tail -1 "$dir/err")"; fail=1; }
set_count 1
verify_fail verify_lowered_count "00001.pcd: listed in the manifests beyond the dataset's count 1"
set_count 2
cp "$dir/v/manifest.csv" "$dir/manifest.good"
sed 's/$/\r/' "$dir/manifest.good" >"$dir/v/manifest.csv"
check verify_crlf "$T" verify "$dir/v"
cp "$dir/manifest.good" "$dir/v/manifest.csv"
echo "00000.pcd,12,0123456789abcdef" >>"$dir/v/manifest.csv"
verify_fail verify_conflicting_row "00000.pcd: listed with conflicting sizes or hashes"

if [ "$learned" = 1 ]; then
# ---- 5, 6. a resumed training whose optimiser state or best weights are corrupt is refused at
# once, before any epoch, and leaves every file of the run as it was
kill_when "$dir/run/train_state.json" "$T" train --model pointnet --data "$dir/data" --out "$dir/run" --epochs 500 \
  --points 64 --val-split 0.5
# spoil NAME FILE HOW: a copy of the killed run with FILE truncated, random or another file's bytes.
spoil() {
  rm -rf "$dir/$1" && cp -r "$dir/run" "$dir/$1"
  case "$3" in
    truncated) head -c 300 "$dir/run/$2" >"$dir/$1/$2" ;;
    random) head -c 4096 /dev/urandom >"$dir/$1/$2" ;;
    other) cp "$dir/run/train_state.json" "$dir/$1/$2" ;;
  esac
  (cd "$dir/$1" && md5sum ./* >"$dir/$1.sums")
}
for how in truncated random other; do
  spoil "opt_$how" optimizer.pt "$how"
  fast_fail "resume_optimizer_$how" "opt_$how/optimizer.pt: not this run's optimiser state" train --model pointnet \
    --data "$dir/data" --out "$dir/opt_$how" --epochs 3 --val-split 0.5 --resume
  (cd "$dir/opt_$how" && md5sum -c --quiet "$dir/opt_$how.sums") || { echo "FAIL resume_optimizer_$how: files changed"; fail=1; }
done
spoil best_truncated model.pt truncated
fast_fail resume_best_truncated "best_truncated/model.pt: weights do not load" train --model pointnet \
  --data "$dir/data" --out "$dir/best_truncated" --epochs 3 --val-split 0.5 --resume
(cd "$dir/best_truncated" && md5sum -c --quiet "$dir/best_truncated.sums") ||
  { echo "FAIL resume_best_truncated: files changed"; fail=1; }
fi

[ "$fail" -eq 0 ] && echo "hostile2: ok"
exit "$fail"
