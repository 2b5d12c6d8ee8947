#!/usr/bin/env bash
# Figure 7 of Soler Mora et al. (CMES 2025) by one command: mean IoU of the learned models on the
# ortho-test and crossed-test structures of an evaluation split (docs/guide/evaluation.md), per model x
# feature set x threshold rule (PR = max F1, ROC = max gmean, both chosen on the model's own
# validation scans), as a Markdown table and an SVG bar chart.
#
#   bash scripts/figure7.sh [TRUSSSEG] [OUTDIR]
#
# TRUSSSEG defaults to build/trussseg, OUTDIR to figure7/. Environment (defaults in brackets):
#   SPLIT [test]       validation | test (scripts/lib/splits.sh holds their seeds and sizes)
#   SENSOR             sensor preset or YAML file for the simulated scans [simulate's default]
#   DATA [data/splits] where the split's worlds are simulated (shared with table3.sh)
#   MODELS             model directories [every models/pointnet-* and models/pointnet2-*]
#   RULES [pr roc]     threshold rules
#   PER_WORLD [0]      only the first N scans of each world (evaluate --limit; 0 = all 100)
#   VOTES              passes averaged per scan (segment --votes) for every model [each model's own,
#                      its model.json inference.votes, which its thresholds were chosen with]
#   NICE [0]           niceness of the evaluate runs
#   RENDER_ONLY [0]    1: run nothing, write the table from the worlds already scored (a run that
#                      was cut off still gives its complete worlds; the table says how many)
# Each model is scored world by world, the worlds of both structures interleaved: one evaluate run
# per (model, structure, world) scores every rule from one inference pass and writes one JSON per
# (model, structure, world, rule) under OUTDIR/json; a world is redone (all its rules) when one of
# its JSONs is missing or older than the model; so a run cut off early gives whole worlds of both
# structures. A structure's row pools its worlds: mean IoU over all their scans. The table goes to
# OUTDIR/figure7.md and, for SPLIT=test with the default sensor and votes, to docs/results/figure7.md
# (docs/results/figure7-SPLIT[-SENSOR][-vN].md otherwise), the file the README quotes. The paper's values
# are read from scripts/figure7_paper.csv.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
. "$here/scripts/lib/splits.sh"
T="${1:-$here/build/trussseg}"
out="${2:-$here/figure7}"
split="${SPLIT:-test}"
split_check "$split" || exit 2
data="${DATA:-$here/data/splits}"
rules="${RULES:-pr roc}"
rules_list="$(echo $rules | tr ' ' ,)"  # evaluate --threshold pr,roc: every rule from one pass
per_world="${PER_WORLD:-0}"
niceness="${NICE:-0}"
py=/usr/bin/python3
models_env="${MODELS:-}"  # as given, for the table's command line
if [ -z "${MODELS:-}" ]; then
  MODELS="$(ls -d "$here"/models/pointnet-* "$here"/models/pointnet2-* 2>/dev/null || true)"
fi
[ -n "$MODELS" ] || { echo "figure7: no model directories (set MODELS)" >&2; exit 2; }
mkdir -p "$out/json"
echo "figure7: $(split_describe "$split"), sensor ${SENSOR:-the default of simulate}, $([ "$per_world" = 0 ] && echo "all" || echo "$per_world") scans per world" >&2

votes="${VOTES:-0}"  # 0: the model's own
vtag=""
[ "$votes" = 0 ] || vtag=".v$votes"
stag="$split-$(split_sensor_tag)"
if [ "${RENDER_ONLY:-0}" = 0 ]; then
  for set in $SPLIT_PAPER_SCENES; do split_simulate "$T" "$data" "$split" "$set"; done
  for seed in $(split_seeds "$split"); do
    for m in $MODELS; do
      name="$(basename "$m")"
      for set in $SPLIT_PAPER_SCENES; do
        world="$data/$split/$(split_sensor_tag)/$set/s$seed"
        base="$out/json/$name.$stag.$set.s$seed.n$per_world$vtag"  # + .RULE.json
        stale=0
        for rule in $rules; do
          j="$base.$rule.json"
          if [ ! -s "$j" ] || [ "$m/model.pt" -nt "$j" ] || [ "$m/model.json" -nt "$j" ]; then stale=1; fi
        done
        if [ "$stale" = 1 ]; then
          echo "figure7: $name on $set seed $seed ($rules_list)" >&2
          # evaluate writes $base.RULE.part.json for every rule, each complete before it is moved.
          nice -n "$niceness" "$T" evaluate --method learned --model "$m" --threshold "$rules_list" --votes "$votes" \
            --limit "$per_world" --data "$world" -o "$base.{threshold}.part.json" >/dev/null
          for rule in $rules; do mv "$base.$rule.part.json" "$base.$rule.json"; done
        fi
      done
    done
  done
fi

suffix=""
[ "$split" = test ] || suffix="-$split"
[ -z "${SENSOR:-}" ] || suffix="$suffix-$(split_sensor_tag)"
[ "$votes" = 0 ] || suffix="$suffix-v$votes"
[ "$per_world" = 0 ] || suffix="$suffix-n$per_world"
first_world="$(split_dirs "$data" "$split" ortho-test | sed -n 1p)"
"$py" - "$out" "$here/scripts/figure7_paper.csv" "$stag" "$per_world" "$votes" "$(split_describe "$split")" \
  "$(split_sensor_name "$first_world")" "$(split_seeds "$split" | tr '\n' ' ')" "$rules" "$here/docs/results/figure7$suffix.md" \
  "$split" "${SENSOR:-}" "$models_env" "${RULES:-}" "$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  $MODELS <<'PY'
import csv, json, os, sys
(out, paper_csv, stag, per_world, votes, described, sensor, seeds, rules, doc, split, sensor_env, models_env,
 rules_env, commit) = sys.argv[1:16]
models = sys.argv[16:]
votes, seeds, rules = int(votes), seeds.split(), rules.split()
vtag = f".v{votes}" if votes else ""
paper = {}
if os.path.exists(paper_csv):
    for r in csv.DictReader(open(paper_csv)):
        paper[(r["model"], r["features"], r["set"], r["rule"])] = r["mean_iou"].strip()
rows = []
for m in models:
    meta = json.load(open(os.path.join(m, "model.json")))
    kind, feats = meta["architecture"]["kind"], meta["input"]["features"]
    for s in ("ortho-test", "crossed-test"):
        for rule in rules:
            reps = []
            for seed in seeds:
                p = os.path.join(out, "json", f"{os.path.basename(m)}.{stag}.{s}.s{seed}.n{per_world}{vtag}.{rule}.json")
                if os.path.exists(p):
                    reps.append(json.load(open(p)))
            if not reps:
                continue
            clouds = [c for r in reps for c in r["clouds"]]
            n = len(clouds)
            mean = lambda k: sum(c[k] for c in clouds) / n
            lats = sorted(c["latency_ms"] for c in clouds)
            tp, fp, fn = (sum(c[k] for c in clouds) for k in ("tp", "fp", "fn"))
            world_ious = [r["mean"]["iou"] for r in reps]
            rows.append(dict(model=kind, features=feats, set=s, rule=rule.upper(), iou=100 * mean("iou"),
                             pooled=100 * tp / max(tp + fp + fn, 1), worlds=len(reps),
                             wmin=100 * min(world_ious), wmax=100 * max(world_ious),
                             votes=votes or meta.get("inference", {}).get("votes", 1),
                             f1=100 * mean("f1"), threshold=meta["thresholds"][rule]["threshold"],
                             clouds=n, latency=lats[len(lats) // 2], rss=max(r.get("peak_rss_mb", 0) for r in reps),
                             paper=paper.get((kind, feats, s, rule.upper()), "")))
env = "" if split == "test" else f"SPLIT={split} "
if models_env:  # the model directories by name (never this machine's paths)
    env += 'MODELS="' + " ".join("models/" + os.path.basename(m.rstrip("/")) for m in models_env.split()) + '" '
env += f'RULES="{rules_env}" ' if rules_env else ""
env += f"SENSOR={sensor_env} " if sensor_env else ""
env += f"PER_WORLD={per_world} " if per_world != "0" else ""
env += f"VOTES={votes} " if votes else ""
text = [f"# Figure 7 on the {described}: mean IoU of the learned models (structure class)", "",
        f"Written by `{env}bash scripts/figure7.sh` (commit {commit}); the protocol is docs/guide/evaluation.md. Sensor: `{sensor}`.",
        f"Scans per world: {'all' if per_world == '0' else per_world}. A row with fewer than {len(seeds)} worlds is a run that",
        "was cut off: its worlds are complete, the others were not scored. Worlds: lowest and highest mean",
        "IoU of one world. Latency: median per scan, normals included, on the machine of that run (a time",
        "share where that machine was loaded: compare latencies within one run only).", "",
        "| model | features | test set | rule | threshold | votes | mean IoU % | pooled IoU % | worlds (IoU range) | mean F1 % | paper mean IoU % | scans | median ms/scan | peak RSS MB |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for r in rows:
    # PTv3 decides by argmax (score > 0.5) whatever the rule: its rows differ in nothing else.
    shown = "argmax" if r["model"] == "ptv3" else f"{r['threshold']:.3f}"
    text.append(f"| {r['model']} | {r['features']} | {r['set']} | {r['rule']} | {shown} | {r['votes']} | "
                f"{r['iou']:.2f} | {r['pooled']:.2f} | {r['worlds']} ({r['wmin']:.2f}–{r['wmax']:.2f}) | {r['f1']:.2f} | "
                f"{r['paper'] or '-'} | {r['clouds']} | {r['latency']:.0f} | {r['rss']:.0f} |")
md = "\n".join(text) + "\n"
open(os.path.join(out, "figure7.md"), "w").write(md)
open(doc + ".part", "w").write(md)
os.replace(doc + ".part", doc)
# Hand-written SVG: one group of bars per model/features, one bar per (set, rule).
series = [("ortho-test", "PR", "#1f77b4"), ("ortho-test", "ROC", "#aec7e8"),
          ("crossed-test", "PR", "#d62728"), ("crossed-test", "ROC", "#ff9896")]
groups = []
for r in rows:
    g = f"{r['model']} {r['features']}"
    if g not in groups:
        groups.append(g)
bw, gap, h, top, left = 22, 30, 260, 40, 50
width = left + len(groups) * (4 * bw + gap) + 160
svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{h + top + 60}" font-family="sans-serif" font-size="12">',
       f'<text x="{left}" y="20" font-size="14">Mean IoU (%), {described}</text>']
for v in range(0, 101, 20):
    y = top + h - h * v / 100
    svg.append(f'<line x1="{left}" x2="{width - 160}" y1="{y}" y2="{y}" stroke="#ddd"/>'
               f'<text x="{left - 8}" y="{y + 4}" text-anchor="end">{v}</text>')
for gi, g in enumerate(groups):
    x0 = left + gap / 2 + gi * (4 * bw + gap)
    for si, (s, rule, colour) in enumerate(series):
        r = next((r for r in rows if f"{r['model']} {r['features']}" == g and r["set"] == s and r["rule"] == rule), None)
        if r is None:
            continue
        bh = h * max(r["iou"], 0) / 100
        x = x0 + si * bw
        svg.append(f'<rect x="{x}" y="{top + h - bh}" width="{bw - 2}" height="{bh}" fill="{colour}">'
                   f'<title>{g} {s} {rule}: {r["iou"]:.2f} %</title></rect>')
        svg.append(f'<text x="{x + bw / 2 - 1}" y="{top + h - bh - 3}" text-anchor="middle" font-size="9">{r["iou"]:.0f}</text>')
        if r["paper"]:
            py_ = top + h - h * float(r["paper"]) / 100
            svg.append(f'<line x1="{x}" x2="{x + bw - 2}" y1="{py_}" y2="{py_}" stroke="black" stroke-width="2"/>')
    svg.append(f'<text x="{x0 + 2 * bw}" y="{top + h + 18}" text-anchor="middle">{g}</text>')
for si, (s, rule, colour) in enumerate(series):
    y = top + 10 + si * 18
    svg.append(f'<rect x="{width - 150}" y="{y}" width="12" height="12" fill="{colour}"/>'
               f'<text x="{width - 132}" y="{y + 10}">{s} {rule}</text>')
svg.append(f'<line x1="{width - 150}" x2="{width - 138}" y1="{top + 90}" y2="{top + 90}" stroke="black" stroke-width="2"/>'
           f'<text x="{width - 132}" y="{top + 94}">paper</text>')
svg.append("</svg>")
svg_text = "\n".join(svg) + "\n"
open(os.path.join(out, "figure7.svg"), "w").write(svg_text)
open(doc[:-3] + ".svg.part", "w").write(svg_text)
os.replace(doc[:-3] + ".svg.part", doc[:-3] + ".svg")
print(md)
PY
