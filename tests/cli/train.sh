#!/usr/bin/env bash
# train on a tiny dataset (3 small clouds, 1 epoch) gives a loadable model directory that segment
# and evaluate use; --resume without an unfinished run, bad options and unlabelled data exit 2 with
# one line. A build without libtorch fails this test (train says "no libtorch" with exit 2 there).
# A learned-methods plugin that does not load is one line and exit 2 as well.
# Run as: bash train.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3

# Three labelled clouds: a ground plane (label 0) and a vertical bar (label 7), plus NaN rays.
mkdir -p "$dir/data" "$dir/nolabel"
for s in 1 2 3; do
  $py - "$dir/data/0000$s.pcd" "$s" <<'PY'
import math, random, sys
random.seed(int(sys.argv[2]))
rows = []
for _ in range(300):
    rows.append((random.uniform(-2, 2), random.uniform(-2, 2), -1.0, 0))
cx, cy = random.uniform(-1, 1), random.uniform(-1, 1)
for _ in range(150):
    t = random.uniform(0, 2 * math.pi)
    rows.append((cx + 0.08 * math.cos(t), cy + 0.08 * math.sin(t), random.uniform(-0.9, 1.0), 7))
rows += [(float("nan"),) * 3 + (0,)] * 4
with open(sys.argv[1], "w") as f:
    f.write("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n")
    f.write(f"WIDTH {len(rows)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(rows)}\nDATA ascii\n")
    for r in rows:
        f.write("%s %s %s %d\n" % ("nan" if math.isnan(r[0]) else repr(r[0]), "nan" if math.isnan(r[1]) else repr(r[1]),
                                   "nan" if math.isnan(r[2]) else repr(r[2]), r[3]))
PY
done
$py - "$dir/data/00001.pcd" "$dir/nolabel/00000.pcd" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
out = []
for l in lines:
    if l.startswith("FIELDS"): l = "FIELDS x y z intensity"
    out.append(l)
open(sys.argv[2], "w").write("\n".join(out) + "\n")
PY
cp "$dir/nolabel/00000.pcd" "$dir/nolabel/00001.pcd"

# The learned methods are a plugin loaded on first use, in every build: one that does not load is
# one line and exit 2; option errors and the analytical method never load it.
export TRUSSSEG_LEARN_PLUGIN="$dir/none.so"
expect_fail plugin-train "$dir/none.so" train --model pointnet --data "$dir/data" --out "$dir/x"
expect_fail plugin-segment "$dir/none.so" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/x"
expect_fail plugin-option "--epochs" train --model pointnet --data "$dir/data" --out "$dir/x" --epochs many
expect_ok plugin-analytical segment "$dir/data/00001.pcd" -o "$dir/s.pcd"
unset TRUSSSEG_LEARN_PLUGIN

"$T" train --model pointnet --data "$dir/data" --out "$dir/m" --epochs 1 --points 128 --val-split 0.34 >"$dir/out" 2>"$dir/err"
rc=$?
if [ "$rc" -eq 2 ] && grep -q "no libtorch" "$dir/err"; then
  # A missing dependency fails the suite: the test is registered only where the learned methods
  # were asked for (TRUSSSEG_WITH_TORCH), and there the build must have them.
  echo "FAIL train: this build has no libtorch (install libtorch-dev: scripts/install-deps.sh)"
  exit 1
fi
if [ "$rc" -ne 0 ]; then
  echo "FAIL train: exit $rc: $(head -3 "$dir/err")"
  exit 1
fi
for f in model.pt model.json MODEL_CARD.md epochs.csv; do
  [ -s "$dir/m/$f" ] || { echo "FAIL train: $f missing"; fail=1; }
done
for f in checkpoint.pt optimizer.pt train_state.json; do
  [ -e "$dir/m/$f" ] && { echo "FAIL train: $f left behind"; fail=1; }
done
$py - "$dir/m/model.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
assert m["format"] == "trussseg-model", m["format"]
assert m["architecture"]["kind"] == "pointnet"
assert m["input"]["features"] == "VC" and m["input"]["points"] == 128
assert m["data"]["scans"] == 3 and m["data"]["train_scans"] == 2 and m["data"]["val_scans"] == 1, m["data"]
assert m["training"]["epochs_run"] == 1
for rule in ("pr", "roc"):
    assert 0 <= m["thresholds"][rule]["threshold"] <= 1
assert len(open(sys.argv[1].replace("model.json", "epochs.csv")).read().splitlines()) == 2
PY

# --data takes several directories: their scans in order, as one set (here 2 + 1 = the 3 above);
# -o is the model directory, as everywhere; a directory given twice would count its scans twice.
mkdir -p "$dir/part-a" "$dir/part-b"
cp "$dir/data/00001.pcd" "$dir/data/00002.pcd" "$dir/part-a/"
cp "$dir/data/00003.pcd" "$dir/part-b/"
expect_ok train-dirs train --model pointnet --data "$dir/part-a" "$dir/part-b" -o "$dir/m2" --epochs 1 --points 128 \
  --val-split 0.34
$py - "$dir/m2/model.json" <<'PY' || fail=1
import json, sys
d = json.load(open(sys.argv[1]))["data"]
assert d["scans"] == 3 and d["train_scans"] == 2 and d["val_scans"] == 1, d
assert d["directory"] == ["part-a", "part-b"], d["directory"]
PY
expect_fail train-dirs-twice "given twice" train --model pointnet --data "$dir/part-a" "$dir/part-a/" -o "$dir/m3"
expect_fail train-no-out "run 'trussseg train --help'" train --model pointnet --data "$dir/data"

# The model directory works for segment and evaluate. segment keeps every input point and field
# and adds pred and score: pred = score >= the model's ROC threshold (model.json), 0 for NaN rays.
if ! "$T" segment "$dir/data/00002.pcd" -o "$dir/seg.pcd" --method learned --model "$dir/m" --threshold roc \
    >"$dir/out" 2>"$dir/err"; then
  echo "FAIL segment: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$(dirname "$0")/lib" "$dir/data/00002.pcd" "$dir/seg.pcd" "$dir/m/model.json" <<'PY' || fail=1
import json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import pcd
_, src = pcd.read(sys.argv[2])
header, seg = pcd.read(sys.argv[3])
assert header["FIELDS"] == ["x", "y", "z", "label", "pred", "score"], header["FIELDS"]
for k in ("x", "y", "z", "label"):  # the F4 fields as the input's text reads into a float
    assert np.array_equal(src[k].astype(np.float32), seg[k].astype(np.float32), equal_nan=True), k
t = json.load(open(sys.argv[4]))["thresholds"]["roc"]["threshold"]
finite = np.isfinite(seg["x"])
assert np.all(seg["pred"][~finite] == 0) and np.all(seg["score"][~finite] == 0)
s = seg["score"][finite]
assert np.all((s >= 0) & (s <= 1))
assert np.array_equal(seg["pred"][finite] == 1, s >= np.float32(t)), "pred is not score >= the ROC threshold"
PY
fi
# evaluate's pooled counts are those of segment's outputs at the same threshold, counted here.
if ! "$T" evaluate --method learned --model "$dir/m" --threshold 0.5 --data "$dir/data" -o "$dir/e.json" \
    >"$dir/out" 2>"$dir/err" ||
   ! "$T" segment --method learned --model "$dir/m" --threshold 0.5 "$dir/data" -o "$dir/segdir" >"$dir/out" 2>"$dir/err"; then
  echo "FAIL evaluate: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$(dirname "$0")/lib" "$dir/segdir" "$dir/e.json" <<'PY' || fail=1
import glob, json, sys
sys.path.insert(0, sys.argv[1])
import numpy as np
import pcd
tp = fp = fn = tn = 0
for path in sorted(glob.glob(sys.argv[2] + "/*.pcd")):
    _, f = pcd.read(path)
    ok = np.isfinite(f["x"])
    truth, pred = f["label"][ok] > 0, f["pred"][ok] > 0
    tp += int(np.sum(truth & pred)); fp += int(np.sum(~truth & pred))
    fn += int(np.sum(truth & ~pred)); tn += int(np.sum(~truth & ~pred))
p = json.load(open(sys.argv[3]))["pooled"]
assert (p["tp"], p["fp"], p["fn"], p["tn"]) == (tp, fp, fn, tn), (p, (tp, fp, fn, tn))
assert tp + fn == 3 * 150, "every bar point of the three clouds is counted once"
PY
fi

# --points: a denser sample than the model was trained with; the report names it.
if ! "$T" evaluate --method learned --model "$dir/m" --points 256 --data "$dir/data" -o "$dir/e256.json" \
    >"$dir/out" 2>"$dir/err"; then
  echo "FAIL evaluate --points: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/e256.json" <<'PY' || fail=1
import json, sys
v = json.load(open(sys.argv[1]))["variant"]
assert v.endswith(":points=256"), v
PY
fi

# --votes: training chooses the thresholds on averaged passes and records the count, which
# segment and evaluate then use by default; an explicit count is named in the report.
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/vote" --epochs 1 --points 64 --block 3 --votes 3 \
    --val-split 0.34 >"$dir/out" 2>"$dir/err" ||
   ! "$T" evaluate --method learned --model "$dir/vote" --votes 2 --data "$dir/data" -o "$dir/ev.json" \
    >"$dir/out" 2>"$dir/err"; then
  echo "FAIL votes: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/vote/model.json" "$dir/ev.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
assert m["inference"]["votes"] == 3, m.get("inference")
v = json.load(open(sys.argv[2]))["variant"]
assert v.endswith(":votes=2"), v
PY
  grep -q "the mean of 3 passes" "$dir/vote/MODEL_CARD.md" || { echo "FAIL votes: model card"; fail=1; }
fi
expect_fail votes-negative "--votes" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/vote" --votes -1
expect_fail train-votes-zero "--votes" train --model pointnet --data "$dir/data" --out "$dir/x" --votes 0

# --block: the network sees square columns of the scan; model.json and the card record it, a
# fine-tune keeps it, and segment scores every valid point from the block around it.
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/blk" --epochs 1 --points 64 --block 3 \
    --val-split 0.34 >"$dir/out" 2>"$dir/err"; then
  echo "FAIL block: $(head -3 "$dir/err")"
  fail=1
elif ! "$T" train --model pointnet --data "$dir/data" --out "$dir/blk2" --epochs 1 --val-split 0.34 \
    --init "$dir/blk" >"$dir/out" 2>"$dir/err" ||
     ! "$T" segment --method learned --model "$dir/blk2" "$dir/data/00001.pcd" -o "$dir/blk.pcd" 2>"$dir/err"; then
  echo "FAIL block fine-tune or segment: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/blk/model.json" "$dir/blk2/model.json" <<'PY' || fail=1
import json, sys
for path in sys.argv[1:]:
    m = json.load(open(path))
    assert m["architecture"]["block_m"] == 3 and m["input"]["points"] == 64, (path, m["architecture"], m["input"])
PY
  grep -q "points per block of 3 m x 3 m" "$dir/blk/MODEL_CARD.md" || { echo "FAIL block: model card"; fail=1; }
fi
expect_fail block-negative "--block" train --model pointnet --data "$dir/data" --out "$dir/x" --block -2

# --init fine-tunes a trained model: same architecture, recorded in model.json; another network or
# feature set is refused. --points sets another sample size; without it the base's is kept.
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/ft" --epochs 1 --points 192 --val-split 0.34 \
    --init "$dir/m" >"$dir/out" 2>"$dir/err"; then
  echo "FAIL init: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/ft/model.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
f = m["training"]["initialized_from"]
assert f["model"] == "m" and f["epochs_run"] == 1, f
assert m["input"]["points"] == 192, m["input"]
PY
  grep -q "fine-tuned from m" "$dir/ft/MODEL_CARD.md" || { echo "FAIL init: model card does not say so"; fail=1; }
fi
# Fine-tuning a fine-tuned model keeps the whole chain.
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/ft2" --epochs 1 --val-split 0.34 \
    --init "$dir/ft" >"$dir/out" 2>"$dir/err"; then
  echo "FAIL init chain: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/ft2/model.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
f = m["training"]["initialized_from"]
assert f["model"] == "ft" and f["initialized_from"]["model"] == "m", f
assert m["input"]["points"] == 192, m["input"]  # the base's, not the default 8192
PY
  grep -q "fine-tuned from ft (.*; ft was fine-tuned from m (" "$dir/ft2/MODEL_CARD.md" ||
    { echo "FAIL init chain: model card does not name both"; fail=1; }
fi
# A fine-tuning run killed after its first checkpoint and resumed (without --init, and without
# the --points it was started with) continues the same network on the same sample size, still
# records its base, and leaves no run.json behind. A resumed run refuses options that would change
# its network or its steps.
kill_when "$dir/ftk/train_state.json" "$T" train --model pointnet --data "$dir/data" --out "$dir/ftk" --epochs 500 \
  --points 128 --val-split 0.34 --init "$dir/m"
# --snapshot writes the unfinished run's best weights so far as a model directory that segment
# loads, here in bf16 (about half the file), and leaves the run as it was.
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/ftk" --val-split 0.34 --resume \
    --snapshot "$dir/snap" --weights bf16 >"$dir/out" 2>"$dir/err"; then
  echo "FAIL snapshot: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/snap/model.json" "$dir/snap/model.pt" "$dir/ftk/model.pt" <<'PY' || fail=1
import json, os, sys
m = json.load(open(sys.argv[1]))
assert m["weights"] == "bf16" and m["training"]["unfinished"]["run"] == "ftk", m["training"]
assert m["training"]["epochs_run"] >= 1 and m["input"]["points"] == 128, m["training"]
ratio = os.path.getsize(sys.argv[2]) / os.path.getsize(sys.argv[3])
assert 0.45 < ratio < 0.6, ratio
PY
  for f in train_state.json checkpoint.pt run.json; do
    [ -e "$dir/ftk/$f" ] || { echo "FAIL snapshot: the run lost $f"; fail=1; }
  done
  "$T" segment "$dir/data/00001.pcd" -o "$dir/snap.pcd" --method learned --model "$dir/snap" >/dev/null 2>"$dir/err" ||
    { echo "FAIL snapshot: segment: $(head -3 "$dir/err")"; fail=1; }
fi
expect_fail snapshot-no-resume "--snapshot: needs --resume" train --model pointnet --data "$dir/data" --out "$dir/ftk" \
  --val-split 0.34 --snapshot "$dir/snap2"
expect_fail snapshot-not-model "is not a model directory" train --model pointnet --data "$dir/data" --out "$dir/ftk" \
  --val-split 0.34 --resume --snapshot "$dir/data"
expect_fail weights "--weights" train --model pointnet --data "$dir/data" --out "$dir/ftk" --val-split 0.34 --resume \
  --snapshot "$dir/snap" --weights fp8
expect_fail resume-points "--points: not with --resume" train --model pointnet --data "$dir/data" --out "$dir/ftk" \
  --epochs 2 --points 64 --val-split 0.34 --resume
expect_fail resume-batch "was started with batch 4, not 2" train --model pointnet --data "$dir/data" --out "$dir/ftk" \
  --epochs 2 --batch 2 --val-split 0.34 --resume
expect_fail resume-model "holds a pointnet (VC) run, not pointnet2" train --model pointnet2 --data "$dir/data" \
  --out "$dir/ftk" --epochs 2 --val-split 0.34 --resume
if ! "$T" train --model pointnet --data "$dir/data" --out "$dir/ftk" --epochs 2 --val-split 0.34 \
    --resume >"$dir/out" 2>"$dir/err"; then
  echo "FAIL init resume: $(head -3 "$dir/err")"
  fail=1
else
  $py - "$dir/ftk/model.json" <<'PY' || fail=1
import json, sys
m = json.load(open(sys.argv[1]))
assert m["training"]["initialized_from"]["model"] == "m", m["training"]
assert m["input"]["points"] == 128, m["input"]  # the run's own, not the default 8192
PY
  [ ! -e "$dir/ftk/run.json" ] || { echo "FAIL init resume: run.json left behind"; fail=1; }
fi
expect_fail init-features "--init" train --model pointnet --features VN --data "$dir/data" --out "$dir/x" --init "$dir/m"
expect_fail init-model "--init" train --model pointnet2 --data "$dir/data" --out "$dir/x" --init "$dir/m"
expect_fail init-missing "--init" train --model pointnet --data "$dir/data" --out "$dir/x" --init "$dir/nothing"
expect_fail resume-finished "--resume" train --model pointnet --data "$dir/data" --out "$dir/m" --resume --epochs 1 --points 64
expect_fail model "--model" train --model resnet --data "$dir/data" --out "$dir/x"
expect_fail features "--features" train --model pointnet --features VQ --data "$dir/data" --out "$dir/x"
expect_fail val-split "--val-split" train --model pointnet --val-split 1.5 --data "$dir/data" --out "$dir/x"
expect_fail device "--device" train --model pointnet --device tpu --data "$dir/data" --out "$dir/x"
expect_fail label "label" train --model pointnet --data "$dir/nolabel" --out "$dir/x"
expect_fail threshold "--threshold" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/m" --threshold 1.5
expect_fail points-analytical "--points" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method analytical --points 64
expect_fail points-negative "--points" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/m" --points -1
# --bench-steps times the training loop's steps and writes nothing; without it --out is required.
if ! "$T" train --model pointnet --data "$dir/data" --points 64 --bench-steps 3 >"$dir/out" 2>"$dir/err"; then
  echo "FAIL bench-steps: $(head -3 "$dir/err")"
  fail=1
else
  grep -Eq '^train step ms \(batch 4, 3 steps, [0-9]+ threads\): mean [0-9.]+  median [0-9.]+  p95 [0-9.]+   peak RSS [0-9.]+ MB$' \
    "$dir/out" || { echo "FAIL bench-steps: $(cat "$dir/out")"; fail=1; }
fi
expect_fail bench-steps-zero "--bench-steps" train --model pointnet --data "$dir/data" --bench-steps 0
expect_fail out-missing "--out" train --model pointnet --data "$dir/data" --points 64
expect_fail model-dir "model.json" segment "$dir/data/00001.pcd" -o "$dir/s.pcd" --method learned --model "$dir/data"
exit $fail
