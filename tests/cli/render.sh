#!/usr/bin/env bash
# trussseg render: PNG output for every colour mode and view, exit code 2 for bad options and for
# colour modes whose fields the cloud lacks. Run as: bash render.sh TRUSSSEG SRCDIR
set -u
T="$1"
. "$(dirname "$0")/lib/common.sh"

py=/usr/bin/python3

is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }

# colours PNG W H NAME=COUNT...: decodes PNG (PyPNG, not the project's writer) at W x H and counts
# its pixels by palette colour (render.cpp's palette; a disc is its colour times a depth shade in
# [0.55, 1]). NAME=COUNT wants exactly COUNT pixels, NAME=+ at least one, NAME any number; every
# pixel must be paper white or of a named colour.
colours() {
  $py - "$@" <<'PY'
import sys
import png
path, w, h, wants = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
palette = {"structure": (255, 140, 20), "background": (120, 150, 135), "tp": (40, 185, 60), "fp": (225, 35, 35),
           "fn": (45, 85, 235), "tn": (175, 175, 175)}
width, height, rows, _ = png.Reader(filename=path).asRGB8()
assert (width, height) == (w, h), (width, height)
def name_of(px):
    if px == (255, 255, 255):
        return "white"
    for name, c in palette.items():
        k = max(range(3), key=lambda i: c[i])
        s = px[k] / c[k]
        if 0.54 <= s <= 1.0 and all(abs(px[i] - c[i] * s) <= 2 for i in range(3)):
            return name
    return "other %s" % (px,)
counts = {}
for row in rows:
    row = list(row)
    for x in range(width):
        n = name_of(tuple(row[3 * x:3 * x + 3]))
        counts[n] = counts.get(n, 0) + 1
named = {"white"}
for want in wants:
    name, n = (want.split("=") + ["any"])[:2]  # NAME alone: allowed, any count
    named.add(name)
    if n == "any":
        continue
    got = counts.get(name, 0)
    assert (got > 0) if n == "+" else got == int(n), "%s: %d pixels, wanted %s (all: %s)" % (name, got, n, counts)
extra = {k: v for k, v in counts.items() if k not in named}
assert not extra, "unexpected colours %s" % extra
PY
}

printf 'name: tiny\nchannels: 16\nvertical_fov_deg: 45\nhorizontal_steps: 128\n' >"$dir/tiny.yaml"
"$T" simulate --sensor "$dir/tiny.yaml" --count 1 --out "$dir/d" >/dev/null 2>&1 || { echo "FAIL simulate"; exit 1; }
scan="$dir/d/00000.pcd"

for color in label height; do
  for view in perspective top side; do
    if ! "$T" render "$scan" -o "$dir/$color-$view.png" --color "$color" --view "$view" --size 320,240 --plain \
      2>"$dir/err"; then
      echo "FAIL $color/$view: $(cat "$dir/err")"
      fail=1
    elif ! is_png "$dir/$color-$view.png"; then
      echo "FAIL $color/$view: not a PNG"
      fail=1
    elif [ "$color" = label ] && ! colours "$dir/$color-$view.png" 320 240 structure=+ background=+; then
      echo "FAIL $color/$view: not the label palette"
      fail=1
    fi
  done
done

# A hand-written cloud with a prediction field: confusion and pred colours work.
cat >"$dir/pred.pcd" <<'PCD'
# .PCD v0.7
VERSION 0.7
FIELDS x y z label pred
SIZE 4 4 4 4 1
TYPE F F F U U
COUNT 1 1 1 1 1
WIDTH 6
HEIGHT 1
VIEWPOINT 0 0 0 1 0 0 0
POINTS 6
DATA ascii
0 0 0 0 0
1 0 0 0 1
0 1 0 1 1
1 1 0 1 0
0 0 1 1 1
nan nan nan 0 0
PCD
# Seen from above (up z) the five points fall on four spots of the unit square, each drawn as a
# 9-pixel disc (radius 1.5 px); the TP at z = 1 hides the TN under it. Confusion: TP twice, FP and
# FN once, no TN. Labels: three structure spots (the point above wins), one background.
# Prediction: three structure spots (pred 1 on top, at (1, 0) and at (0, 1)), one background.
"$T" render "$dir/pred.pcd" -o "$dir/confusion.png" --color confusion --view top --up z --size 200,160 --plain 2>"$dir/err" &&
  colours "$dir/confusion.png" 200 160 tp=18 fp=9 fn=9 tn=0 || { echo "FAIL confusion: $(cat "$dir/err")"; fail=1; }
"$T" render "$dir/pred.pcd" -o "$dir/label.png" --color label --view top --up z --size 200,160 --plain 2>"$dir/err" &&
  colours "$dir/label.png" 200 160 structure=27 background=9 || { echo "FAIL label: $(cat "$dir/err")"; fail=1; }
"$T" render "$dir/pred.pcd" -o "$dir/pred.png" --color pred --view top --up z --size 200,160 --plain 2>"$dir/err" &&
  colours "$dir/pred.png" 200 160 structure=27 background=9 || { echo "FAIL pred: $(cat "$dir/err")"; fail=1; }
# In perspective the spots may overlap; every drawn pixel is still one of the four classes.
"$T" render "$dir/pred.pcd" -o "$dir/confusion-persp.png" --color confusion --up z --size 320,240 --plain 2>"$dir/err" &&
  colours "$dir/confusion-persp.png" 320 240 tp=+ fp=+ fn tn || { echo "FAIL confusion perspective: $(cat "$dir/err")"; fail=1; }

# Without --plain: a frame of ink round the view, the file name and the cloud's numbers on top (ink
# on white), the colour mode's legend at the bottom left (swatches in the palette's own colours).
# The title must be the cloud's file name: the rows of its glyphs are compared with a second picture
# of a copy under another name, which differs there and nowhere else.
cp "$dir/pred.pcd" "$dir/other-name.pcd"
for c in confusion label; do
  expect_ok "annotated_$c" render "$dir/pred.pcd" -o "$dir/annotated-$c.png" --color "$c" --view top --up z --size 320,240
done
expect_ok annotated_other render "$dir/other-name.pcd" -o "$dir/annotated-other.png" --color confusion --view top --up z \
  --size 320,240
$py - "$dir/annotated-confusion.png" "$dir/annotated-label.png" "$dir/annotated-other.png" <<'PY' || fail=1
import sys
import png
def read(path):
    w, h, rows, _ = png.Reader(filename=path).asRGB8()
    rows = [list(r) for r in rows]
    return w, h, [[tuple(r[3 * x:3 * x + 3]) for x in range(w)] for r in rows]
ink = (40, 40, 40)
w, h, conf = read(sys.argv[1])
assert (w, h) == (320, 240), (w, h)
for x, y in ((0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1), (w // 2, 0), (0, h // 2)):
    assert conf[y][x] == ink, ("frame", x, y, conf[y][x])
title = [p for row in conf[3:10] for p in row[3:100]]
numbers = [p for row in conf[13:20] for p in row[3:300]]
assert title.count(ink) > 20 and numbers.count(ink) > 50, "no title or numbers"
assert all(p in (ink, (255, 255, 255)) for p in title + numbers), "text is not ink on white"
legend = [p for row in conf[h - 10:h - 3] for p in row[3:200]]
for name, colour in (("TP", (40, 185, 60)), ("FP", (225, 35, 35)), ("FN", (45, 85, 235)), ("TN", (175, 175, 175))):
    assert legend.count(colour) >= 49, (name, legend.count(colour))
_, _, label = read(sys.argv[2])
legend = [p for row in label[h - 10:h - 3] for p in row[3:200]]
assert legend.count((255, 140, 20)) >= 49 and legend.count((120, 150, 135)) >= 49, "label legend"
_, _, other = read(sys.argv[3])
differ = [y for y in range(h) if conf[y] != other[y]]
assert differ and min(differ) >= 2 and max(differ) <= 11, ("the title rows", differ[:3], differ[-3:])
PY

expect_fail no_pred "pred" render "$scan" -o "$dir/x.png" --color confusion
expect_fail bad_color "--color" render "$scan" -o "$dir/x.png" --color rainbow
expect_fail bad_view "--view" render "$scan" -o "$dir/x.png" --view fisheye
expect_fail bad_size "--size" render "$scan" -o "$dir/x.png" --size 100
expect_fail tiny_size "--size" render "$scan" -o "$dir/x.png" --size 4,4
expect_fail bad_up "--up" render "$scan" -o "$dir/x.png" --up w
expect_fail no_label_field "nope" render "$scan" -o "$dir/x.png" --label-field nope
expect_fail missing_input "missing.pcd" render "$dir/missing.pcd" -o "$dir/x.png"
expect_fail bad_out_dir "$dir/no/such" render "$scan" -o "$dir/no/such/x.png"
expect_fail no_out "--out" render "$scan"
# PNG only: another extension is refused before anything is written, not given PNG bytes.
for ext in jpg jpeg pdf png.tmp ""; do
  expect_fail "ext_$ext" "render writes PNG only" render "$scan" -o "$dir/x.$ext"
  [ -e "$dir/x.$ext" ] && { echo "FAIL ext_$ext: wrote $dir/x.$ext"; fail=1; }
done
[ -e "$dir/x.png" ] && { echo "FAIL: a failed render left an output"; fail=1; }

exit $fail
