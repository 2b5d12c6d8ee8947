#!/usr/bin/env bash
# trussseg truss: summary line, exports, and exit code 2 with one stderr line naming the option.
# Run as: bash truss.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

# has NAME PATTERN: the last output has a line matching PATTERN.
has() { grep -q -- "$2" "$dir/out" || { echo "FAIL $1: no '$2' in: $(cat "$dir/out")"; fail=1; }; }

# 2 x 2 x 2 cells: 18 bars per axis = 54 bars, 6 faces each, 12 triangles each.
expect_ok summary truss --layout orthogonal --size 4,4,4
has summary "54 bars, 324 labels (face), 648 triangles"
# crossed adds 2*(2*2) + 2*(2*2) = 16 braces; bar labels = bars.
expect_ok crossed truss --layout crossed --cells 2,2,2 --labels bar
has crossed "70 bars, 70 labels (bar)"
# Sizes round to whole bars: 9.2 m of 2 m bars -> 5 cells.
expect_ok rounding truss --size 9.2,4.1,2 --bar-length 2
has rounding "5x2x1 cells"

expect_ok exports truss --layout tower --size 6,6,10 --profile angle -o "$dir/t.sdf" -o "$dir/t.ply"
grep -q "<static>true</static>" "$dir/t.sdf" || { echo "FAIL exports: no static model"; fail=1; }
head -c 200 "$dir/t.ply" | grep -aq "binary_little_endian" || { echo "FAIL exports: PLY header"; fail=1; }
head -c 400 "$dir/t.ply" | grep -aq "property uint label" || { echo "FAIL exports: PLY label"; fail=1; }
expect_ok obj truss --size 2,2,2 --profile tube -o "$dir/t.obj"
# One cell: 12 bars of 14 faces; every face label has its group.
[ "$(grep -c '^g label_' "$dir/t.obj")" -eq 168 ] || { echo "FAIL obj: groups $(grep -c '^g label_' "$dir/t.obj")"; fail=1; }
[ "$(grep -c '^f ' "$dir/t.obj")" -eq $((12 * (24 + 20))) ] || { echo "FAIL obj: faces"; fail=1; }

expect_fail negative-width "--bar-width" truss --size 4,4,4 --bar-width -0.1
expect_fail wide-width "--bar-width" truss --size 4,4,4 --bar-width 2.5
expect_fail unknown-layout "--layout" truss --layout spiral --size 4,4,4
expect_fail unknown-profile "--profile" truss --size 4,4,4 --profile i-beam
expect_fail unknown-labels "--labels" truss --size 4,4,4 --labels vertex
expect_fail bad-size "--size" truss --size 4,4
expect_fail tiny-size "--size" truss --size 4,4,0.5
expect_fail nan-size "--size" truss --size 4,nan,4
expect_fail no-size "--size" truss
expect_fail zero-cells "--cells" truss --cells 0,2,2
expect_fail bad-mesh "unknown kind of output" truss --size 4,4,4 -o "$dir/t.stl"
# The former spellings stay for one release (hidden from --help); the mesh writer's own check.
expect_fail bad-mesh-old "unknown mesh format" truss --size 4,4,4 --mesh "$dir/t.stl"
expect_ok old-spellings truss --size 2,2,2 --sdf "$dir/old.sdf" --mesh "$dir/old.ply"
[ -s "$dir/old.sdf" ] && [ -s "$dir/old.ply" ] || { echo "FAIL old-spellings: --sdf/--mesh wrote nothing"; fail=1; }
expect_fail two-meshes "a second mesh" truss --size 2,2,2 -o "$dir/a.ply" "$dir/b.obj"
expect_fail unwritable "$dir/no/such/dir" truss --size 4,4,4 -o "$dir/no/such/dir/t.sdf"
[ ! -e "$dir/t.stl" ] || { echo "FAIL bad-mesh left a file"; fail=1; }
# --scene: the whole world of one seed, reproducible.
expect_ok scene truss --scene ortho-test --seed 3 -o "$dir/s1.ply" -o "$dir/s.sdf"
has scene "scene: ortho-test seed 3, 760 bars, 4560 labels"
expect_ok scene-again truss --scene ortho-test --seed 3 -o "$dir/s2.ply"
cmp -s "$dir/s1.ply" "$dir/s2.ply" || { echo "FAIL scene: same seed, different mesh"; fail=1; }
expect_ok scene-seed truss --scene ortho-test --seed 4 -o "$dir/s3.ply"
! cmp -s "$dir/s1.ply" "$dir/s3.ply" || { echo "FAIL scene: other seed, same mesh"; fail=1; }
expect_ok scene-train truss --scene train -o "$dir/t.obj"
expect_fail scene-train-sdf "has no structure" truss --scene train -o "$dir/t.sdf"
expect_fail scene-mixed "--scene" truss --scene ortho-test --size 4,4,4
expect_fail scene-missing "no-such.yaml" truss --scene no-such.yaml
exit $fail
