#!/usr/bin/env bash
# The paper's Figures 9 and 10 as pictures (issue #34), by one command, on scans fixed in advance:
#  - Figure 9: the hybrid analytical variant beside the shipped PTv3 on the same test scans, scan 0
#    of test world 1000 of ortho-test and crossed-test (realistic sensor);
#  - Figure 10: the shipped PTv3 on structures it never saw in training (it trained on the
#    parallelepipeds-and-trees scenes only): scan 0 of test world 1000 of each member of the test
#    structure family.
# Each picture is `render --color confusion` (TP green, FP red, FN blue, TN grey), its IoU printed on
# it. Writes docs/results/figures-9-10.md and its PNGs in docs/results/figures-9-10/.
#
#   bash scripts/figures9-10.sh
#
# Environment: TRUSSSEG (build/trussseg), DATA (data/splits: the paper structures' test worlds, shared
# with table3.sh and figure7.sh), FAMILY_DATA (data/regression: the family's worlds, shared with
# scripts/regression.sh, which simulates them with 10 scans a world and SENSOR=os1-128), MODEL (models/ptv3-small-c).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
. "$root/scripts/lib/splits.sh"
T="${TRUSSSEG:-$root/build/trussseg}"
DATA="${DATA:-$root/data/splits}"
FAMILY_DATA="${FAMILY_DATA:-$root/data/regression}"
MODEL="${MODEL:-models/ptv3-small-c}"
[ -x "$T" ] || { echo "figures9-10: $T: no trussseg binary (build first, or set TRUSSSEG)" >&2; exit 2; }
[ -f "$root/$MODEL/model.json" ] || { echo "figures9-10: MODEL=$MODEL: no model.json" >&2; exit 2; }
docs="$root/docs/results"
pictures="$docs/figures-9-10"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$pictures"

# picture NAME SCAN METHOD_ARGS...: segments SCAN and renders its confusion into NAME.png.
picture() {
  local name="$1" scan="$2"
  shift 2
  "$T" segment "$@" "$scan" -o "$work/$name.pcd" >/dev/null 2>"$work/log" || { cat "$work/log" >&2; exit 2; }
  "$T" render "$work/$name.pcd" --color confusion --size 640,480 -o "$pictures/$name.png" >/dev/null
}
# The family's kinds, in the order of their structure seeds modulo 9 (truss_family.hpp).
kinds=(ortho crossed xbraced warren pratt k tower xtower space)
hybrid=(--method analytical --mode hybrid)
learned=(--method learned --model "$root/$MODEL")

{
  echo "# Figures 9 and 10: the hybrid analytical variant and PTv3, and PTv3 on unseen structures"
  echo
  echo "Made by \`bash scripts/figures9-10.sh\` (commit $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)): scan 0 of test world 1000 of each structure, realistic"
  echo "sensor, fixed before any was drawn. Colours: true positive green, false positive red, false"
  echo "negative blue, true negative grey; the IoU of the scan is printed on each picture. The model"
  echo "is \`$MODEL\`, trained on the parallelepipeds-and-trees scenes only (its model card)."
  echo
  echo "## Figure 9: hybrid against PTv3 on the same scans"
  echo
  echo "| structure | hybrid (analytical) | PTv3 |"
  echo "|---|---|---|"
} >"$work/md"
for scene in ortho-test crossed-test; do
  split_simulate "$T" "$DATA" test "$scene" >&2 || exit 2
  worlds=($(split_dirs "$DATA" test "$scene"))
  scan="${worlds[0]}/00000.pcd"
  picture "fig9-$scene-hybrid" "$scan" "${hybrid[@]}"
  picture "fig9-$scene-ptv3" "$scan" "${learned[@]}"
  echo "| $scene | ![hybrid on $scene](figures-9-10/fig9-$scene-hybrid.png) | ![PTv3 on $scene](figures-9-10/fig9-$scene-ptv3.png) |" >>"$work/md"
done
{
  echo
  echo "## Figure 10: PTv3 on structures it never saw"
  echo
  echo "The test members of the structure family (docs/guide/evaluation.md), one kind each."
  echo
  echo "| member | kind | PTv3 |"
  echo "|---|---|---|"
} >>"$work/md"
for member in $(split_family test); do
  COUNT=10 SENSOR=os1-128 split_simulate "$T" "$FAMILY_DATA" test "$member" >&2 || exit 2
  worlds=($(SENSOR=os1-128 split_dirs "$FAMILY_DATA" test "$member"))
  scan="${worlds[0]}/00000.pcd"
  picture "fig10-$member-ptv3" "$scan" "${learned[@]}"
  echo "| $member | ${kinds[$((${member#family-} % 9))]} | ![PTv3 on $member](figures-9-10/fig10-$member-ptv3.png) |" >>"$work/md"
done
mv "$work/md" "$docs/figures-9-10.md"
echo "figures9-10: docs/results/figures-9-10.md and $(ls "$pictures" | wc -l) pictures in docs/results/figures-9-10/" >&2
