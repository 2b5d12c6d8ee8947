#!/usr/bin/env bash
# trussseg faces and trussseg map: outputs decoded by independent readers (the tests' own PCD reader,
# PyPNG, json), checked against the simulator's labels and poses; exit code 2 with one line for bad
# input. Run as: bash faces.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"
py=/usr/bin/python3
lib="$(dirname "$0")/lib"

expect_ok simulate simulate --scene ortho-test --count 3 --seed 41 --jobs 1 -o "$dir/ortho"
# One scan with the truth as the mask: a PCD with face and bar (I4) and a picture.
expect_ok faces-file faces "$dir/ortho/00000.pcd" --mask-field label -o "$dir/f.pcd" -o "$dir/f.png"
check faces-fields $py - "$lib" "$dir/f.pcd" "$dir/f.png" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
import numpy as np, pcd, png
header, f = pcd.read(sys.argv[2])
assert "face" in f and "bar" in f, header["FIELDS"]
face, bar, label = f["face"].ravel(), f["bar"].ravel(), f["label"].ravel()
assert f["face"].dtype == np.int32 and (face[label == 0] == -1).all(), "faces on structure points only"
assert ((face >= 0) == (bar >= 0)).all(), "every face point has a bar"
# Most true faces of >= 50 points are one face at IoU >= 0.5.
ok = total = 0
for l in np.unique(label[label > 0]):
    t = label == l
    if t.sum() < 50:
        continue
    total += 1
    ids, n = np.unique(face[t], return_counts=True)
    ok += max([k / (t.sum() + (face == i).sum() - k) for i, k in zip(ids, n) if i >= 0] + [0]) >= 0.5
assert total > 20 and ok > 0.7 * total, (ok, total)
w, h, rows, _ = png.Reader(filename=sys.argv[3]).asRGB8()
assert (w, h) == (1280, 960)
PY
# A directory, with the analytical method's mask (no pred field: `improved` runs).
expect_ok faces-dir faces "$dir/ortho" -o "$dir/faces"
[ "$(ls "$dir/faces" | wc -l)" -eq 3 ] || { echo "FAIL faces-dir: 3 clouds expected"; fail=1; }
# The map of the three scans: JSON (read back) and PLY.
expect_ok map map "$dir/ortho" --mask-field label -o "$dir/map.json" -o "$dir/map.ply"
check map-json $py - "$dir/map.json" "$dir/map.ply" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
assert m["format"] == "trussseg-face-map" and m["version"] == 2 and m["scans"] == 3, m.get("format")
faces = [dict(zip(m["columns"], row)) for row in m["faces"]]
assert len(faces) > 20
assert all(1 <= f["views"] <= 3 and f["width"] >= 0 and f["length"] > 0 for f in faces), faces
assert any(f["views"] > 1 for f in faces), "some face seen in two scans is merged"
head = open(sys.argv[2], "rb").read(400).decode("ascii", "replace")
assert f"element face {2 * len(faces)}" in head, head
PY
# Bad input: one line, exit 2.
expect_fail faces-no-field "no field 'nope'" faces "$dir/ortho/00000.pcd" --mask-field nope -o "$dir/x.pcd"
expect_fail faces-bad-out "unknown kind of output" faces "$dir/ortho/00000.pcd" --mask-field label -o "$dir/x.txt"
expect_fail faces-into-input "is the input directory" faces "$dir/ortho" -o "$dir/ortho"
expect_fail map-no-json "needs a .json output" map "$dir/ortho" -o "$dir/m.ply"
printf 'index,file,tx\n' >"$dir/bad.csv"
expect_fail map-bad-poses "bad.csv:1: header" map "$dir/ortho" --poses "$dir/bad.csv" -o "$dir/m.json"
expect_fail map-no-scan "no such file" map "$dir" --poses "$dir/ortho/poses.csv" -o "$dir/m.json"
[ ! -e "$dir/m.json" ] || { echo "FAIL map: a failed run left m.json"; fail=1; }
exit $fail
