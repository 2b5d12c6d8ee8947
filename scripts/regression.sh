#!/usr/bin/env bash
# The regression gate (issue #35): scores the default analytical mode (`improved`) and every shipped
# model (models/*) on the structure family's validation members (scripts/lib/splits.sh,
# split_family), member by member, with both sensors, against the committed numbers of the last
# release (docs/results/regression-baseline.csv), and prints the members that lost more than
# TOLERANCE points of mean IoU. Exit status 1 if any did, 2 on bad input.
#
#   bash scripts/regression.sh                   # the gate: compare with the committed baseline
#   bash scripts/regression.sh --write-baseline  # (a release) rewrite docs/results/regression-baseline.{csv,md}
#   MODELS=models/NEW bash scripts/regression.sh --update-baseline   # (a model shipped or replaced)
#                                                # its rows and improved's replace theirs in the baseline
#   SPLIT=test bash scripts/regression.sh --table docs/results/family-test.md   # report only, no gate
#   QUICK=1 bash scripts/regression.sh           # the CI version: analytical, os1-128, 2 scans a world
#   CONFIG=candidate.yaml bash scripts/regression.sh   # a candidate default: scored in improved's rows
#
# Samples: the analytical mode on all 10 worlds x SCANS (10) scans of every member (100 per member
# and sensor); each model on the first LEARNED_SCANS (2) scans of all 10 worlds (20 per member and
# sensor: the learned models are slow on one core, and 5 scans, the former sample, let one world's
# scan move a member by more than the tolerance). QUICK=1: the analytical mode only, the realistic
# sensor only, the first 2 scans of every world (20 per member). A world's scan i is a function of
# (seed, i) alone, so a smaller sample is the first scans of the same worlds, and the baseline holds
# a row for each sample. Environment: TRUSSSEG (build/trussseg), DATA (data/regression: the worlds,
# simulated once and reused), OUT (out/regression), SENSORS ("os1-128 os1-128-ideal"), MODELS
# (every models/*/ with a model.json; "" for none), TOLERANCE (0.3 points), NICE (5), CONFIG (an
# analytical YAML scored in place of the default: how a change to the default is checked before it
# is made; not with --write-baseline).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
. "$root/scripts/lib/splits.sh"

T="${TRUSSSEG:-$root/build/trussseg}"
DATA="${DATA:-$root/data/regression}"
[ "${QUICK:-0}" != 1 ] || DATA="${DATA%/}-quick"  # a sample of its own: simulate refuses to mix counts
OUT="${OUT:-$root/out/regression}"
SPLIT="${SPLIT:-validation}"
TOLERANCE="${TOLERANCE:-0.3}"
NICE="${NICE:-5}"
BASELINE="$root/docs/results/regression-baseline.csv"
QUICK="${QUICK:-0}"
mode=gate table=""
while [ $# -gt 0 ]; do
  case "$1" in
    --write-baseline) mode=baseline ;;
    --update-baseline) mode=update ;;
    --table)
      [ $# -ge 2 ] || { echo "regression: --table needs a file name" >&2; exit 2; }
      mode=table table="$2"
      shift
      ;;
    *) echo "regression: unknown argument '$1' (--write-baseline, --update-baseline, --table FILE)" >&2; exit 2 ;;
  esac
  shift
done
split_check "$SPLIT" || exit 2
if [ "$mode" != table ] && [ "$SPLIT" != validation ]; then
  echo "regression: the gate and its baseline are on the validation split only (SPLIT=$SPLIT: use --table FILE)" >&2
  exit 2
fi
[ -x "$T" ] || { echo "regression: $T: no trussseg binary (build first, or set TRUSSSEG)" >&2; exit 2; }
case "$TOLERANCE" in '' | *[!0-9.]*) echo "regression: TOLERANCE='$TOLERANCE' is not a number of points" >&2; exit 2 ;; esac

SCANS=10 LEARNED_SCANS=2 sensors="${SENSORS-os1-128 os1-128-ideal}"
if [ -n "${MODELS+x}" ]; then models="$MODELS"; else
  models=""
  for m in "$root"/models/*/; do [ -f "$m/model.json" ] && models+="models/$(basename "$m") "; done
fi
if [ "$QUICK" = 1 ]; then SCANS=2 sensors=os1-128 models=""; fi
[ "$mode" = baseline ] || [ "$mode" = update ] && [ "$QUICK" = 1 ] && { echo "regression: --write-baseline and --update-baseline write every sample; drop QUICK=1" >&2; exit 2; }
analytical=(--method analytical --mode improved)
if [ -n "${CONFIG:-}" ]; then
  [ "$mode" != baseline ] && [ "$mode" != update ] || { echo "regression: CONFIG: the baseline is the default's; drop CONFIG" >&2; exit 2; }
  [ -f "$CONFIG" ] || { echo "regression: CONFIG=$CONFIG: no such file" >&2; exit 2; }
  analytical=(--method analytical --config "$CONFIG")
fi
members="$(split_family "$SPLIT")"
mkdir -p "$OUT"
rows="$OUT/rows-$SPLIT.csv"
echo "method,sensor,member,scans,iou" >"$rows"

# score METHOD_ARGS... : one evaluate call over every member's worlds; appends one row per member.
# Arguments: label, sensor, scans per world, worlds per member, then the evaluate options.
score() {
  local label="$1" sensor="$2" limit="$3" worlds="$4"
  shift 4
  local dirs=() worlds_of=() m json="$OUT/$(echo "$label-$sensor-$limit" | tr '/' '_').json"
  for m in $members; do
    worlds_of=($(SENSOR="$sensor" split_dirs "$DATA" "$SPLIT" "$m"))
    dirs+=("${worlds_of[@]:0:$worlds}")
  done
  nice -n "$NICE" "$T" evaluate "$@" --data "${dirs[@]}" --limit "$limit" -o "$json" >/dev/null 2>"$OUT/evaluate.log" || {
    echo "regression: evaluate $label failed:" >&2
    tail -3 "$OUT/evaluate.log" >&2
    exit 2
  }
  /usr/bin/python3 - "$json" "$label" "$sensor" "$limit" "$worlds" "$rows" $members <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
label, sensor, limit, worlds, rows = sys.argv[2:7]
members = sys.argv[7:]
with open(rows, "a") as out:
    for m in members:
        sets = [s for s in j["sets"] if os.path.basename(os.path.dirname(os.path.normpath(s["data"]))) == m]
        n = sum(s["clouds"] for s in sets)
        iou = sum(s["mean"]["iou"] * s["clouds"] for s in sets) / n
        out.write(f"{label},{sensor},{m},{n},{100 * iou:.2f}\n")
PY
}

echo "regression: $(split_describe "$SPLIT"), family members: $(echo $members)" >&2
for sensor in $sensors; do
  for m in $members; do COUNT="$SCANS" SENSOR="$sensor" split_simulate "$T" "$DATA" "$SPLIT" "$m" || exit 2; done
  score improved "$sensor" "$SCANS" 10 "${analytical[@]}"
  [ "$mode" != baseline ] && [ "$mode" != update ] || score improved "$sensor" 2 10 "${analytical[@]}"
  for model in $models; do
    score "$model" "$sensor" "$LEARNED_SCANS" 10 --method learned --model "$root/$model"
  done
done

# The table (markdown) and, for the gate, the comparison.
commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
/usr/bin/python3 - "$rows" "$mode" "$BASELINE" "$TOLERANCE" "$table" "$SPLIT" "$commit" "$OUT" <<'PY'
import csv, sys
rows_path, mode, baseline_path, tol, table, split, commit, out = sys.argv[1:9]
tol = float(tol)
rows = list(csv.DictReader(open(rows_path)))
key = lambda r: (r["method"], r["sensor"], r["member"], r["scans"])

def markdown(rows, base=None):
    kinds = "ortho crossed xbraced warren pratt k tower xtower space".split()
    lines = []
    for sensor in sorted({r["sensor"] for r in rows}):
        methods = list(dict.fromkeys(r["method"] for r in rows if r["sensor"] == sensor))
        cols = [(m, s) for m in methods for s in sorted({r["scans"] for r in rows if r["method"] == m and r["sensor"] == sensor}, key=int, reverse=True)]
        lines += [f"### {sensor}", "", "| member | kind | " + " | ".join(f"{m} ({s} scans)" for m, s in cols) + " |",
                  "|---|---|" + "---|" * len(cols)]
        members = list(dict.fromkeys(r["member"] for r in rows if r["sensor"] == sensor))
        cell = {key(r): float(r["iou"]) for r in rows}
        for mem in members:
            vals = []
            for m, s in cols:
                v = cell.get((m, sensor, mem, s))
                txt = "" if v is None else f"{v:.2f}"
                if base is not None and v is not None and (m, sensor, mem, s) in base:
                    d = v - base[(m, sensor, mem, s)]
                    txt += f" ({d:+.2f})"
                vals.append(txt)
            seed = int(mem.split("-")[1])
            lines.append(f"| {mem} | {kinds[seed % 9]} | " + " | ".join(vals) + " |")
        lines.append("")
    return "\n".join(lines)

heading = (f"Mean IoU (%) per structure-family member, {split} split (worlds "
           + ("100-109" if split == "validation" else "1000-1009")
           + f"), commit {commit}. Analytical: `improved`, the default configuration; learned: each model's "
           "own defaults (threshold pr). Made by `bash scripts/regression.sh"
           + (" --write-baseline" if mode == "baseline" else " --write-baseline`; the rows of the models scored at this commit by `"
              "MODELS=... bash scripts/regression.sh --update-baseline" if mode == "update"
              else f" --table {table}" if mode == "table" else "") + "`.\n")
if mode == "update":  # the rows scored now replace theirs in place; the others stay as the last release wrote them
    fresh = {key(r): r for r in rows}
    old = list(csv.DictReader(open(baseline_path)))
    rows = [fresh.pop(key(r), r) for r in old] + list(fresh.values())
    with open(rows_path, "w") as out:
        w = csv.DictWriter(out, fieldnames=["method", "sensor", "member", "scans", "iou"], lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
if mode in ("baseline", "update"):
    import shutil
    shutil.copy(rows_path, baseline_path)
    open(baseline_path.replace(".csv", ".md"), "w").write("# Regression baseline: the structure family\n\n" + heading + "\n"
        "The gate (`bash scripts/regression.sh`) compares every cell with this table (regression-baseline.csv) "
        f"and fails when a member loses more than {tol} points.\n\n" + markdown(rows))
    print(f"regression: wrote {baseline_path} and its .md")
    sys.exit(0)
if mode == "table":
    open(table, "w").write("# The structure family\n\n" + heading + "\n" + markdown(rows))
    print(f"regression: wrote {table}")
    sys.exit(0)
base = {key(r): float(r["iou"]) for r in csv.DictReader(open(baseline_path))}
open(f"{out}/report.md", "w").write(heading + "\nIn brackets: the change against docs/results/regression-baseline.csv.\n\n" + markdown(rows, base))
lost, missing = [], []
for r in rows:
    b = base.get(key(r))
    if b is None:
        missing.append(key(r))
        continue
    d = float(r["iou"]) - b
    print(f"{r['method']:<24} {r['sensor']:<14} {r['member']:<12} {r['scans']:>4} scans  {float(r['iou']):6.2f}  baseline {b:6.2f}  {d:+.2f}")
    if d < -tol:
        lost.append((r, b, d))
for k in missing:
    print(f"regression: no baseline for {k}: run --write-baseline on the last release", file=sys.stderr)
if lost:
    print(f"regression: {len(lost)} member(s) lost more than {tol} points:")
    for r, b, d in lost:
        print(f"  {r['member']} {r['sensor']} {r['method']}: {b:.2f} -> {float(r['iou']):.2f} ({d:+.2f})")
    sys.exit(1)
print(f"regression: no member lost more than {tol} points ({len(rows) - len(missing)} compared); table in {out}/report.md")
sys.exit(2 if missing else 0)
PY
