#!/usr/bin/env bash
# Face instances and the face map against the generator's truth (issue #30's targets) on the
# validation and test splits of docs/guide/evaluation.md, by one command:
#
#   bash scripts/faces.sh            # writes docs/results/faces.md
#
# Per scan (bench_faces scans): the true faces with >= 50 points matched at point IoU >= 0.5,
# the median normal and width errors of the matched ones, the instance step's time on one thread.
# Map (bench_faces map): each world's first 100 scans fused; the true faces seen with >= 50 points
# in some scan present exactly once, the position error, the time and the size.
# Masks: `improved` (the analytical default: what a robot has) and `truth` (label > 0: the instance
# step alone). Environment (defaults in brackets): SENSOR [simulate's, os1-128], DATA [data/splits],
# PER_WORLD [20] scans per world for the per-scan rows (the map rows take 100), OUT [out/faces].
# Each run's JSON is kept under OUT and redone only when bench_faces is newer, so an interrupted
# run continues where it stopped (remove OUT to redo all).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/splits.sh
T="${TRUSSSEG:-build/trussseg}"
B="${BENCH:-build/bench/bench_faces}"
data="${DATA:-data/splits}"
out="${OUT:-out/faces}"
per_world="${PER_WORLD:-20}"
for x in "$T" "$B"; do [ -x "$x" ] || { echo "faces: $x: not built (bash scripts/build.sh)" >&2; exit 2; }; done
mkdir -p "$out"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
for split in validation test; do
  for scene in ortho-test crossed-test; do
    echo "faces: $split $scene: simulating" >&2
    split_simulate "$T" "$data" "$split" "$scene"
    for mask in improved truth; do
      echo "faces: $split $scene $mask: scans" >&2
      json="$out/scans-$split-$scene-$mask.json"
      [ "$json" -nt "$B" ] && continue
      # shellcheck disable=SC2046  # one directory per world
      taskset -c 0 "$B" scans --scene "$scene" --mask "$mask" --limit "$per_world" \
        $(split_dirs "$data" "$split" "$scene") >"$json.tmp"
      mv "$json.tmp" "$json"
    done
  done
  for mask in improved truth; do
    echo "faces: $split ortho-test $mask: map" >&2
    json="$out/map-$split-ortho-test-$mask.json"
    [ "$json" -nt "$B" ] && continue
    # shellcheck disable=SC2046
    taskset -c 0 "$B" map --scene ortho-test --mask "$mask" --limit 100 \
      $(split_dirs "$data" "$split" ortho-test) >"$json.tmp"
    mv "$json.tmp" "$json"
  done
done
sensor="$(split_sensor_name "$(split_dirs "$data" test ortho-test | head -1)")"
/usr/bin/python3 - "$out" "$sensor" "$per_world" "$load_before" "$(cut -d' ' -f1-3 /proc/loadavg)" \
  >docs/results/faces.md.tmp <<'PY'
import json, sys
out, sensor, per_world, load0, load1 = sys.argv[1:6]
def load(name): return json.load(open(f"{out}/{name}.json"))
f = lambda v, d=1: "n/a" if v is None or v != v else f"{v:.{d}f}"
print("# Face instances and the face map (issue #30)\n")
print(f"Made by `bash scripts/faces.sh` (bench/bench_faces.cpp) on the validation (seeds 100-109) and "
      f"test (seeds 1000-1009) splits of docs/guide/evaluation.md, sensor `{sensor}`, one thread "
      f"pinned to core 0 (`taskset -c 0`) of the 2-core development machine, which was shared "
      f"(load average {load0} at the start, {load1} at the end): times are the thread's processor "
      "time, still upper bounds on a shared core. "
      "Parameters were chosen on validation worlds 100 and 101 only; the test rows were "
      "generated and scored once.\n")
print(f"## Per scan ({per_world} scans per world, 10 worlds)\n")
print("Mask `improved`: the analytical default's structure points (what a robot has); `truth`: the "
      "simulator's (label > 0), the instance step alone. Faces: the true faces with at least 50 "
      "points in the scan; matched: a face of the step with point IoU >= 0.5 against it.\n")
print("| split | structure | mask | scans | faces >= 50 pts | matched | median normal error | median width error | width bias | instance step (median / p95) | segmentation (median) |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for split in ("validation", "test"):
    for scene in ("ortho-test", "crossed-test"):
        for mask in ("improved", "truth"):
            r = load(f"scans-{split}-{scene}-{mask}")
            seg = f(r['median_segment_ms']) + " ms" if mask == "improved" else "-"
            print(f"| {split} | {scene} | {mask} | {r['scans']} | {r['true_faces_50']} | **{f(r['matched_pct'])} %** | "
                  f"{f(r['median_normal_error_deg'], 2)} deg | {f(r['median_width_error_cm'], 2)} cm | "
                  f"{f(r['median_width_bias_cm'], 2)} cm | {f(r['median_instance_ms'])} / {f(r['p95_instance_ms'])} ms | {seg} |")
print("\n## Map of 100 scans per world (ortho-test, 10 worlds)\n")
print("Seen faces: true faces with at least 50 points in some scan of the world. Present once: exactly "
      "one map face belongs to it (the true face nearest the map face's centre, same side, within "
      "5 cm); duplicated: more than one; the rest are missing. Position error: distance from a map "
      "face's centre to its true face's rectangle. Build: the instance step and the fusion of the "
      "100 scans (reading and segmenting the scans not included), median over the worlds. Size: the "
      "map's JSON over the bytes of the scans' points (x, y, z as float32 of every return).\n")
print("| split | mask | seen faces | present once | duplicated | map faces (spurious) | median position error | build (fusion alone) | size |")
print("|---|---|---|---|---|---|---|---|---|")
for split in ("validation", "test"):
    for mask in ("improved", "truth"):
        r = load(f"map-{split}-ortho-test-{mask}")
        print(f"| {split} | {mask} | {r['seen_faces']} | **{f(r['present_once_pct'])} %** | {f(r['duplicated_pct'])} % | "
              f"{r['map_faces']} ({r['spurious']}) | {f(r['median_position_error_cm'], 2)} cm | "
              f"{f(r['median_build_ms'] / 1000, 2)} s ({f(r['median_fuse_ms'] / 1000, 2)} s) | {f(r['median_size_pct'], 2)} % |")

# The targets of issue #30, on the test split with the `improved` mask (what a robot has).
print("\n## Targets (test split, mask `improved`)\n")
print("| target | measured | met |")
print("|---|---|---|")
o, c, m = load("scans-test-ortho-test-improved"), load("scans-test-crossed-test-improved"), load("map-test-ortho-test-improved")
rows = [
    ("faces >= 50 points matched >= 90 %, ortho-test", o["matched_pct"], "%", o["matched_pct"] >= 90),
    ("the same, crossed-test", c["matched_pct"], "%", c["matched_pct"] >= 90),
    ("median normal error <= 2 deg (worse structure)", max(o["median_normal_error_deg"], c["median_normal_error_deg"]), "deg",
     max(o["median_normal_error_deg"], c["median_normal_error_deg"]) <= 2),
    ("median width error <= 1 cm (worse structure)", max(o["median_width_error_cm"], c["median_width_error_cm"]), "cm",
     max(o["median_width_error_cm"], c["median_width_error_cm"]) <= 1),
    ("map: seen faces present once >= 95 %", m["present_once_pct"], "%", m["present_once_pct"] >= 95),
    ("map: median position error <= 2 cm", m["median_position_error_cm"], "cm", m["median_position_error_cm"] <= 2),
    ("map of 100 scans built in <= 2 s (instance step + fusion)", m["median_build_ms"] / 1000, "s", m["median_build_ms"] <= 2000),
    ("map size <= 1 % of the points' bytes", m["median_size_pct"], "%", m["median_size_pct"] <= 1),
    ("instance step <= 5 ms per scan on one core (median, worse structure)",
     max(o["median_instance_ms"], c["median_instance_ms"]), "ms", max(o["median_instance_ms"], c["median_instance_ms"]) <= 5),
]
for name, v, unit, ok in rows:
    print(f"| {name} | {f(v, 2)} {unit} | {'yes' if ok else '**no**'} |")
print("\nThe position error is the distance of a map face's centre to its true face's rectangle: with "
      "the centre on the face it is the plane's offset, averaged over thousands of returns; it does "
      "not measure where along the face the extent ends. What limits the rest: docs/guide/faces.md, "
      "\"Limits\".")
PY
mv docs/results/faces.md.tmp docs/results/faces.md
echo "faces: wrote docs/results/faces.md" >&2
