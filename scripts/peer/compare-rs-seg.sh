#!/usr/bin/env bash
# trussseg's paper modes against the paper authors' own implementation (analytical_rs_seg of
# github.com/Urwik/rs_seg_methods), on the same validation scans: mean IoU side by side and the
# fraction of points on which the decisions agree. Writes the table into docs/results/peer-rs-seg.md
# (between its "table: begin/end" markers; TABLE=file elsewhere) and per-scan TSVs into the work folder.
#
#   scripts/peer/compare-rs-seg.sh <rs_seg_methods source folder> [work folder, default out/peer-rs-seg]
#
# Needs build/trussseg and libpcl-dev (for the peer only, scripts/peer/build-rs-seg-methods.sh).
# The scans: validation split, seeds 100-103, 10 scans each, of ortho-test and crossed-test.
# Both implementations get the same clouds: the finite points of each scan, unorganized (the form
# of the authors' data). trussseg is also run on the organized scans themselves (range-image
# neighbourhoods, as in Table 3); the peer drops the same non-returns, so its points match.
# The peer reads its parameters from its own config/config.yaml (the paper's): only MODE changes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: $0 <rs_seg_methods source folder> [work folder]" >&2; exit 2; }
src="$(cd "$1" && pwd)"
work="${2:-$root/out/peer-rs-seg}"
mkdir -p "$work"
work="$(cd "$work" && pwd -P)"  # absolute: the organized scans are symbolic links into it
bin="${TRUSSSEG:-$root/build/trussseg}"
seeds="${SEEDS:-100 101 102 103}"
count="${COUNT:-10}"
scenes="${SCENES:-ortho-test crossed-test}"
modes="${MODES:-ratio magnitude hybrid wofine wocoarse_ratio wocoarse_magnitude wocoarse_hybrid}"
table="${TABLE:-$root/docs/results/peer-rs-seg.md}"
[ -x "$bin" ] || { echo "$0: $bin: not built (scripts/build.sh)" >&2; exit 2; }
pkg="$src"; [ -d "$src/analytical_rs_seg" ] && pkg="$src/analytical_rs_seg"
# TABLE_ONLY=1: only rewrite the table from the TSVs of an earlier run (e.g. one run per scene
# in parallel, SCENES=..., then one TABLE_ONLY run with every scene).
driver="$work/peer-build/out/rs_seg_compare"
if [ "${TABLE_ONLY:-0}" != 1 ]; then
# DRIVER=path: an rs_seg_compare built before (no build step: for several runs side by side).
driver="${DRIVER:-$("$root/scripts/peer/build-rs-seg-methods.sh" "$src" "$work/peer-build" | tail -n 1)}"
# The peer's decisions are cached per mode and scan (they do not change when trussseg does), under
# a folder named after the driver and the peer's config: a new build or config starts afresh.
stamp="$(cat "$driver" "$pkg/config/config.yaml" | md5sum | cut -d' ' -f1)"
export RS_SEG_PEER_CACHE="${RS_SEG_PEER_CACHE:-$work/peer-cache}/$stamp"
mkdir -p "$RS_SEG_PEER_CACHE"

for scene in $scenes; do
  for seed in $seeds; do
    raw="$work/raw/$scene-$seed"
    [ -f "$raw/$(printf '%05d' $((count - 1))).pcd" ] ||
      "$bin" simulate --scene "$scene" --seed "$seed" --count "$count" --out "$raw" >/dev/null
    mkdir -p "$work/organized/$scene" "$work/dense/$scene"
    for f in "$raw"/*.pcd; do
      name="s$seed-$(basename "$f")"
      [ -e "$work/organized/$scene/$name" ] || ln -sf "$f" "$work/organized/$scene/$name"
      [ -f "$work/dense/$scene/$name" ] || "$driver" densify "$f" "$work/dense/$scene/$name"
    done
  done
done
fi

# Rows: each paper mode's preset, then each VARIANTS file (an analytical YAML config with a `mode:`
# key, compared with the peer in that mode): e.g. scripts/peer/stages/*.yaml, which add the
# authors' settings to the earlier presets one stage at a time.
rows=()
compare() {  # row-name mode trussseg-options...
  local name="$1" mode="$2"; shift 2
  rows+=("$name")
  [ "${TABLE_ONLY:-0}" != 1 ] || return 0
  local inputs="dense organized"
  [ "$name" = "$mode" ] || inputs="${VARIANT_INPUTS:-$inputs}"  # VARIANT_INPUTS=dense: quicker
  for scene in $scenes; do
    local dirs=()
    for input in $inputs; do
      "$bin" segment --method analytical "$@" "$work/$input/$scene" -o "$work/ours/$input/$scene/$name" >/dev/null
      dirs+=("$work/ours/$input/$scene/$name")
    done
    "$driver" run "$pkg/config/config.yaml" "$mode" "$work/dense/$scene" "$work/$scene-$name.tsv" "${dirs[@]}"
  done
}
for mode in $modes; do compare "$mode" "$mode" --mode "$mode"; done
for f in ${VARIANTS:-}; do
  mode="$(sed -n 's/^mode: *\([a-z_]*\).*/\1/p' "$f")"
  [ -n "$mode" ] || { echo "$0: $f: no mode: key" >&2; exit 2; }
  compare "$(basename "$f" .yaml)" "$mode" --config "$f"
done

peer_rev="${PEER_REV:-$(git -C "$src" rev-parse --short HEAD 2>/dev/null || echo "(revision unknown)")}"
python3 - "$work" "$table" "$peer_rev" "$seeds" "$count" "$scenes" "${rows[@]}" <<'PY'
import csv, sys
work, table, rev, seeds, count, scenes, modes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6].split(), sys.argv[7:]

def iou(tp, fp, fn):
    d = tp + fp + fn
    return tp / d if d else 1.0  # zero_division=1, as trussseg evaluate

import os
stats = {}
def complete(path):  # every scan's row is there (a run still going or cut short has fewer)
    return os.path.exists(path) and sum(1 for _ in open(path)) == 1 + len(seeds.split()) * int(count)
missing = [m for m in modes if not all(complete(f"{work}/{s}-{m}.tsv") for s in scenes)]
modes = [m for m in modes if m not in missing]  # TABLE_ONLY after an incomplete run
for s in scenes:
    for m in modes:
        rows = list(csv.DictReader(open(f"{work}/{s}-{m}.tsv"), delimiter="\t"))
        n = sum(int(r["points"]) for r in rows)
        def mean_iou(p):
            return 100 * sum(iou(int(r[p + "_tp"]), int(r[p + "_fp"]), int(r[p + "_fn"])) for r in rows) / len(rows)
        org = "ours2_tp" in rows[0]  # trussseg on the organized scans too
        stats[s, m] = dict(scans=len(rows), peer=mean_iou("peer"), ours=mean_iou("ours1"),
                           org=mean_iou("ours2") if org else None,
                           agree=100 * sum(int(r["ours1_agree"]) for r in rows) / n,
                           agree_org=100 * sum(int(r["ours2_agree"]) for r in rows) / n if org else None,
                           ms=sorted(int(r["peer_ms"]) for r in rows)[len(rows) // 2])
short = {"ortho-test": "ortho", "crossed-test": "crossed"}
head = "| mode | " + " | ".join(f"{short.get(s, s)}: authors | ours | agree | ours, organized | agree" for s in scenes) + " |"
lines = [f"<!-- written by scripts/peer/compare-rs-seg.sh; peer: rs_seg_methods {rev}, its config/config.yaml -->",
         f"Validation split, seeds {seeds.replace(' ', ', ')}, {count} scans each: "
         + ", ".join(f"{stats[s, modes[0]]['scans']} {s} scans" for s in scenes)
         + ". Mean IoU (%) of the structure class per scan; agree: % of points with the same decision as the authors' code.",
         "", head, "|---|" + "---|---|---|---|---|" * len(scenes)]
for m in modes:
    cells = []
    for s in scenes:
        t = stats[s, m]
        f = lambda v: "–" if v is None else f"{v:.2f}"
        cells.append(" | ".join(f(t[k]) for k in ("peer", "ours", "agree", "org", "agree_org")))
    lines.append(f"| {m} | " + " | ".join(cells) + " |")
paper = [m for m in modes if m in ("ratio", "magnitude", "hybrid", "wofine", "wocoarse_ratio", "wocoarse_magnitude", "wocoarse_hybrid")]
lines += ["", "Authors' code, median ms per scan on this machine (" + " / ".join(scenes) + "): "
          + "; ".join(f"{m} " + " / ".join(str(stats[s, m]['ms']) for s in scenes) for m in paper) + "."]
if missing:
    lines += ["", "Not run: " + ", ".join(missing) + "."]
text = "\n".join(lines) + "\n"
begin, end = "<!-- table: begin -->\n", "<!-- table: end -->\n"
doc = open(table).read() if os.path.exists(table) else ""
if begin in doc and end in doc:
    doc = doc[:doc.index(begin) + len(begin)] + text + doc[doc.index(end):]
else:
    doc = begin + text + end
open(table + ".tmp", "w").write(doc)
os.replace(table + ".tmp", table)
print(text)
PY
