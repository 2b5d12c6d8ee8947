#!/usr/bin/env bash
# Reproduces the paper's Table 4 (inference and training latency and memory of every method) on
# this machine, by one command:
#
#   bash scripts/table4.sh                    # timing inputs from the test split (timing only)
#   SPLIT=validation bash scripts/table4.sh   # trials
#
# Inference: `trussseg evaluate` on the first LIMIT scans of every world of ortho-test and
# crossed-test (file I/O excluded; median and p95 per scan, peak RSS of the process). Training:
# `trussseg train --bench-steps STEPS --batch 4` (the training loop's own steps, after one warm-up)
# on the first TRAIN_SCANS scans of the first ortho-test world. The scans are timing inputs only:
# nothing is chosen on them.
#
# Environment (defaults in brackets):
#   SPLIT [test]        validation | test (scripts/lib/splits.sh holds their seeds and sizes)
#   SENSOR [simulate's] sensor preset or YAML file of the simulated scans
#   TRUSSSEG [build/trussseg], DATA [data/splits] (simulated worlds, reused), OUT [out/table4]
#   LIMIT [2]           scans per world for inference (2 x 10 worlds x 2 structures = 40 scans)
#   STEPS [3]           timed training steps per model; 0 skips training
#   TRAIN_SCANS [8]     scans the training steps draw from
#   ROWS                only the rows whose name matches this extended regex [all]
# Writes OUT/table4.md and, on the test split, docs/results/table4.md.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/splits.sh
. scripts/lib/table.sh

table_setup table4 "see the header of $0" "$@"
limit="${LIMIT:-2}"
steps="${STEPS:-3}"
train_scans="${TRAIN_SCANS:-8}"
only="${ROWS:-.}"
mkdir -p "$out/json" "$out/untrained"

# One row per method: name | evaluate options | train options (empty: not trained) | the paper's
# inference ms | inference GB | training ms | training GB. `untrained:ARCH:FEATURES` stands for a
# model of that architecture after a single training step (no trained one ships): its latency and
# memory are those of a trained one, its scores are not. Adding a method is adding a line.
rows="$(cat <<'ROWS'
H (hybrid)           | --method analytical --mode hybrid          |                                                          | 212 | 0.09 | –   | –
improved             | --method analytical --mode improved        |                                                          | –   | –    | –   | –
PN VC                | --method learned --model models/pointnet-vc   | --model pointnet --features VC --init models/pointnet-vc    | 117 | 0.41 | 15  | 3.68
PN VNC               | --method learned --model models/pointnet-vnc  | --model pointnet --features VNC --init models/pointnet-vnc  | 117 | 0.41 | 15  | 3.68
PN++ VC              | --method learned --model models/pointnet2-vc  | --model pointnet2 --features VC --init models/pointnet2-vc  | 345 | 1.11 | 82  | 4.34
PN++ VNC             | --method learned --model models/pointnet2-vnc | --model pointnet2 --features VNC --init models/pointnet2-vnc | 345 | 1.11 | 82  | 4.34
MKN34C C             | --method learned --model models/minkunet34c-c    | --model minkunet34c --features C --init models/minkunet34c-c | 260 | 0.36 | 41  | 1.56
PTV3 small C         | --method learned --model models/ptv3-small-c     | --model ptv3 --features C --init models/ptv3-small-c  | 599 | 0.72 | 105 | 16.18
PTV3 (untrained)     | --method learned --model untrained:ptv3:VNC       | --model ptv3 --features VNC                         | 599 | 0.72 | 105 | 16.18
ROWS
)"

# shellcheck disable=SC2086  # the lists are words
table_simulate $SPLIT_PAPER_SCENES
# shellcheck disable=SC2046
dirs=($(for scene in $SPLIT_PAPER_SCENES; do split_dirs "$data" "$split" "$scene"; done))
first_world="${dirs[0]}"
trim() { sed -e 's/^ *//' -e 's/ *$//' <<<"$1"; }

# untrained ARCH FEATURES: a model directory of ARCH after one step on one scan (cached under OUT).
untrained() {
  local dir="$out/untrained/$1-$2"
  if [ ! -f "$dir/model.json" ] || [ "$T" -nt "$dir/model.json" ]; then
    echo "table4: a $1 ($2) model after one training step (no trained one ships)" >&2
    rm -rf "$dir"
    "$T" train --model "$1" --features "$2" --data "$first_world" --max-scans 2 --val-split 0.5 --epochs 1 \
      --out "$dir" >/dev/null
  fi
  echo "$dir"
}

tsv="$out/table4.tsv"
: >"$tsv"
while IFS='|' read -r name eval_opts train_opts p_ms p_gb p_tms p_tgb; do
  name="$(trim "$name")"
  [ -n "$name" ] || continue
  grep -Eq -- "$only" <<<"$name" || continue
  eval_opts="$(trim "$eval_opts")"
  train_opts="$(trim "$train_opts")"
  if [[ "$eval_opts" =~ untrained:([a-z0-9]+):([A-Z]+) ]]; then
    dir="$(untrained "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}")"
    eval_opts="${eval_opts/${BASH_REMATCH[0]}/$dir}"
  fi
  tag="$(tr -c 'A-Za-z0-9+\n' _ <<<"$name")"
  echo "table4: $name: inference" >&2
  # shellcheck disable=SC2086
  "$T" evaluate $eval_opts --data "${dirs[@]}" --limit "$limit" -o "$out/json/$tag.json" >/dev/null
  train_line="-"
  if [ -n "$train_opts" ] && [ "$steps" -gt 0 ]; then
    echo "table4: $name: $steps training steps" >&2
    # shellcheck disable=SC2086
    train_line="$("$T" train $train_opts --batch 4 --bench-steps "$steps" --data "$first_world" \
      --max-scans "$train_scans" 2>/dev/null | grep '^train step ms')"
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$out/json/$tag.json" "$train_line" \
    "$(trim "$p_ms")" "$(trim "$p_gb")" "$(trim "$p_tms")" "$(trim "$(tr -d '\n' <<<"$p_tgb")")" >>"$tsv"
done <<<"$rows"

doc=""
[ "$split" != test ] || doc="docs/results/table4.md"
env=""
[ "$split" = test ] || env="SPLIT=$split "
[ -z "${SENSOR:-}" ] || env="${env}SENSOR=$SENSOR "
[ "$limit" = 2 ] || env="${env}LIMIT=$limit "
[ "$steps" = 3 ] || env="${env}STEPS=$steps "
[ "$train_scans" = 8 ] || env="${env}TRAIN_SCANS=$train_scans "
[ "$only" = . ] || env="${env}ROWS='$only' "
cpu="$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)"
/usr/bin/python3 - "$tsv" "$doc" "$out/table4.md" "$(split_describe "$split")" "${#dirs[@]}" "$limit" "$steps" \
  "$train_scans" "$("$T" --version 2>/dev/null || echo unknown), commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)" "$env" "$cpu" "$(nproc)" \
  "$load_before / $(cut -d' ' -f1-3 /proc/loadavg)" "$(split_sensor_name "$first_world")" <<'PY'
import json, os, re, sys
(tsv, doc, out_md, described, worlds, limit, steps, train_scans, version, env, cpu, cores, loads,
 sensor) = sys.argv[1:]
rows = [line.rstrip("\n").split("\t") for line in open(tsv) if line.strip()]
lines = [f"# Table 4: latency and memory of every method",
         "",
         f"Written by `{env}bash scripts/table4.sh` ({version}) on {cpu}, {cores} cores, load average",
         f"{loads} (1, 5, 15 min; at the start / end of the run). Latencies of a loaded machine are",
         "time shares: compare rows of one table only.",
         "",
         f"Inference: `trussseg evaluate` on the first {limit} scans of each of {worlds} worlds of ortho-test",
         f"and crossed-test of the {described} (sensor `{sensor}`; timing only, nothing is chosen",
         "on them); latency per scan, file I/O excluded; memory is the process's peak RSS (libtorch",
         "alone holds about 150 MB of it). Training: `trussseg train --bench-steps` at batch 4, the",
         f"training loop's own steps (sample, forward, loss, backward, Adam), median and p95 of {steps}",
         f"steps after a warm-up one, drawing from {train_scans} scans; memory is the process's peak RSS",
         "(scans held for sampling included). Learned methods use every core (libtorch's threads).",
         "",
         "The paper's values are on other hardware: an NVIDIA A30 GPU for the learned methods (memory =",
         "GPU memory) and an Intel i7-10700K CPU for the analytical one (H = hybrid).",
         "",
         "| method | inference ms median | p95 | peak GB | training ms / step median | p95 | peak GB | paper inference ms | paper GB | paper training ms | paper GB |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
for name, js, train, p_ms, p_gb, p_tms, p_tgb in rows:
    r = json.load(open(js))
    lat = r["latency_ms"]
    t = re.search(r"median ([0-9.]+)\s+p95 ([0-9.]+)\s+peak RSS ([0-9.]+) MB", train)
    tcells = (f"{float(t[1]):.1f} | {float(t[2]):.1f} | {float(t[3]) / 1024:.2f}" if t else "– | – | –")
    lines.append(f"| {name} | {lat['median']:.1f} | {lat['p95']:.1f} | {r['peak_rss_mb'] / 1024:.2f} | {tcells} | "
                 f"{p_ms} | {p_gb} | {p_tms} | {p_tgb} |")
lines += ["", "Rows marked untrained time an architecture after one training step, because no trained model",
          "of it ships: its latency and memory are a trained one's, its scores are not reported."]
text = "\n".join(lines) + "\n"
open(out_md, "w").write(text)
if doc:
    open(doc + ".part", "w").write(text)
    os.replace(doc + ".part", doc)
print(text)
PY
