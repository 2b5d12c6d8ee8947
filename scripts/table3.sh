#!/usr/bin/env bash
# Reproduces the paper's Table 3 (every analytical variant on the ortho-test and crossed-test
# structures) and the unseen-structure table (tower, 0.08 m bars, tubes, angle profiles) on an
# evaluation split of docs/guide/evaluation.md, by one command:
#
#   bash scripts/table3.sh                    # the test split: 1000 + 1000 scans, 4 x 200 unseen
#   SPLIT=validation bash scripts/table3.sh   # the split where choices are made
#
# Environment (defaults in brackets):
#   SPLIT [test]          validation | test (scripts/lib/splits.sh holds their seeds and sizes)
#   SENSOR [simulate's]   sensor preset or YAML file for the simulated scans
#   TRUSSSEG [build/trussseg], DATA [data/splits] (simulated worlds, reused), OUT [out/table3]
#   MODES                 Table 3 rows [the seven paper modes, improved, improved-every-row]
#   UNSEEN_MODES          unseen-structure rows [hybrid improved improved-every-row]
#   JOBS [1]              runs at a time, each pinned to its own core (taskset -c K, K < JOBS)
#   LIMIT [0]             only the first N scans of each world (a quick look; then the tables are
#                         written under OUT only, never to docs/)
# A mode is a name of `evaluate --mode`, or `improved-every-row` for
# configs/analytical/improved-every-row.yaml. Each run's JSON is kept under OUT/json and redone only
# when the binary or its config is newer, so an interrupted run continues where it stopped.
# Writes OUT/table3.md and, for a full run, docs/results/table3.md (test split, simulate's default sensor)
# or docs/results/table3-SPLIT[-SENSOR].md, the file the README quotes.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/splits.sh
. scripts/lib/table.sh

table_setup table3 "the split fixes the scans; see the header of $0" "$@"
jobs="${JOBS:-1}"
limit="${LIMIT:-0}"
modes="${MODES:-ratio magnitude hybrid wofine wocoarse_ratio wocoarse_magnitude wocoarse_hybrid improved improved-every-row}"
unseen_modes="${UNSEEN_MODES:-hybrid improved improved-every-row}"
mkdir -p "$out/json"
# shellcheck disable=SC2086  # the lists are words
table_simulate $SPLIT_PAPER_SCENES $SPLIT_UNSEEN_SCENES

mode_args() {
  case "$1" in
    improved-every-row) echo "--mode improved --config configs/analytical/improved-every-row.yaml" ;;
    *) echo "--mode $1" ;;
  esac
}

# One evaluate run: all worlds of a scene as one set, on one core, niced so others keep theirs.
run_one() {
  local scene="$1" mode="$2" core="$3"
  local j="$out/json/$split-$(split_sensor_tag)-$scene-$mode-l$limit.json"
  if [ -s "$j" ] && [ "$j" -nt "$T" ] && [ "$j" -nt configs/analytical/improved-every-row.yaml ]; then return 0; fi
  echo "table3: $mode on $scene" >&2
  # shellcheck disable=SC2046
  taskset -c "$core" nice -n 10 "$T" evaluate --method analytical $(mode_args "$mode") --limit "$limit" \
    --data $(split_dirs "$data" "$split" "$scene") -o "$j.part.json" >/dev/null
  mv "$j.part.json" "$j"
}

# The headline rows first (the default mode and the paper's two quoted ones), every-row last, so
# that a run cut short has the rows that matter most; the table keeps the order of MODES.
first="improved hybrid magnitude"
ordered=""
for mode in $first $modes; do
  case " $modes " in *" $mode "*) case " $ordered " in *" $mode "*) ;; *) ordered="$ordered $mode" ;; esac ;; esac
done
runs=()
for mode in $ordered; do
  [ "$mode" = improved-every-row ] && continue
  for scene in $SPLIT_PAPER_SCENES; do runs+=("$scene $mode"); done
done
for mode in $unseen_modes; do for scene in $SPLIT_UNSEEN_SCENES; do runs+=("$scene $mode"); done; done
case " $modes " in *" improved-every-row "*) for scene in $SPLIT_PAPER_SCENES; do runs+=("$scene improved-every-row"); done ;; esac
k=0
for r in "${runs[@]}"; do
  if [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; then wait -n; fi
  # shellcheck disable=SC2086
  run_one $r "$((k % jobs))" &
  k=$((k + 1))
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n; done

suffix=""
[ "$split" = test ] || suffix="-$split"
[ -z "${SENSOR:-}" ] || suffix="$suffix-$(split_sensor_tag)"
doc=""
[ "$limit" != 0 ] || doc="docs/results/table3$suffix.md"
first_world="$(split_dirs "$data" "$split" ortho-test | sed -n 1p)"

/usr/bin/python3 - "$out" "$doc" "$split-$(split_sensor_tag)" "l$limit" "$(split_describe "$split")" \
  "$(split_sensor_name "$first_world")" "$limit" "$SPLIT_PAPER_SCENES" "$SPLIT_UNSEEN_SCENES" "$modes" \
  "$unseen_modes" "$("$T" --version 2>/dev/null || echo unknown), commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown)" "${SENSOR:-}" "$split" \
  "$load_before / $(cut -d' ' -f1-3 /proc/loadavg)" "$(nproc)" <<'PY'
import json, sys
(out, doc, tag, ltag, described, sensor, limit, paper_scenes, unseen_scenes, modes, unseen_modes, version,
 sensor_env, split, loads, cores) = sys.argv[1:]
paper_scenes, unseen_scenes = paper_scenes.split(), unseen_scenes.split()
modes, unseen_modes = modes.split(), unseen_modes.split()
import os
def load(scene, mode):
    p = f"{out}/json/{tag}-{scene}-{mode}-{ltag}.json"
    return json.load(open(p)) if os.path.exists(p) else None
f = lambda x: f"{100 * x:.2f}"
# The paper's Table 3 values that we could verify (mean IoU %): the best variant per test set.
# The other cells of the published table are not reproduced here: we had no copy of them to check.
paper = {"hybrid": ("81.45", "–"), "magnitude": ("–", "87.19")}

def worlds(r):
    """Lowest and highest mean IoU of one world: the spread between places, not between poses."""
    ious = [s["mean"]["iou"] for s in r["sets"] if s["clouds"]]
    return f"{f(min(ious))}–{f(max(ious))}"

def scans(r):
    return f"{len(r['clouds'])} scans, {len(r['sets'])} worlds"

env = "" if split == "test" else f"SPLIT={split} "
env += f"SENSOR={sensor_env} " if sensor_env else ""
env += f"LIMIT={limit} " if limit != "0" else ""
o0 = next((r for m in modes if (r := load("ortho-test", m))), None)
c0 = next((r for m in modes if (r := load("crossed-test", m))), None)
scans_of = lambda r: scans(r) if r else "no scans"
lines = [f"# Table 3 on the {described}",
         "",
         f"Written by `{env}bash scripts/table3.sh` ({version}); the protocol is docs/guide/evaluation.md.",
         f"Sensor: `{sensor}`. ortho-test: {scans_of(o0)}; crossed-test: {scans_of(c0)}.",
         "Mean IoU / precision / recall over all scans (%), pooled IoU (all points of all scans), the",
         "lowest and highest mean IoU of a single world, median latency per scan (segmentation only, one",
         "core per run via taskset, on whatever else that machine was running), peak RSS of `trussseg evaluate`.",
         f"Load average of the machine ({cores} cores) at the start / end of the script's run that wrote this",
         f"table: {loads} (runs kept from an earlier interrupted run of the same binary are not redone).",
         "Latencies of a loaded machine are time shares: compare them within one table only.",
         "",
         "| mode | ortho IoU | ortho P / R | ortho pooled IoU | ortho worlds | crossed IoU | crossed P / R | crossed pooled IoU | crossed worlds | median ms (ortho / crossed) | peak RSS MB | paper ortho IoU | paper crossed IoU |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
missing = []
for m in modes:
    o, c = load("ortho-test", m), load("crossed-test", m)
    if o is None or c is None:
        missing.append(m)
        continue
    p = paper.get(m, ("–", "–"))
    lines.append(f"| {m} | {f(o['mean']['iou'])} | {f(o['mean']['precision'])} / {f(o['mean']['recall'])} | "
                 f"{f(o['pooled']['iou'])} | {worlds(o)} | "
                 f"{f(c['mean']['iou'])} | {f(c['mean']['precision'])} / {f(c['mean']['recall'])} | "
                 f"{f(c['pooled']['iou'])} | {worlds(c)} | "
                 f"{o['latency_ms']['median']:.1f} / {c['latency_ms']['median']:.1f} | "
                 f"{max(o['peak_rss_mb'], c['peak_rss_mb']):.0f} | {p[0]} | {p[1]} |")
if missing:
    lines += ["", "Not run (the run was cut off before them): " + ", ".join(missing) + "."]
u0 = next((r for m in unseen_modes for s in unseen_scenes if (r := load(s, m))), None)
lines += ["",
          f"## Unseen structures on the {described}",
          "",
          "configs/scenes/unseen/*.yaml (ortho-test with one key changed); mean IoU % over all scans, the",
          f"lowest and highest world's in brackets; {scans(u0) if u0 else 'no scans'} per structure.",
          "",
          "| mode | " + " | ".join(unseen_scenes) + " |",
          "|---|" + "---|" * len(unseen_scenes)]
for m in unseen_modes:
    cells = []
    for s in unseen_scenes:
        r = load(s, m)
        cells.append("not run" if r is None else f"{f(r['mean']['iou'])} ({worlds(r)})")
    lines.append(f"| {m} | " + " | ".join(cells) + " |")
text = "\n".join(lines) + "\n"
open(f"{out}/table3.md", "w").write(text)
if doc:
    open(doc + ".part", "w").write(text)
    import os
    os.replace(doc + ".part", doc)
print(text)
PY
