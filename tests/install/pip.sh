#!/usr/bin/env bash
# The Python package: a fresh virtual environment (Debian's python3, its numpy through
# --system-site-packages), `pip install --no-index --no-build-isolation BUILD/python` into it, and,
# from a directory outside the source and build trees with neither PYTHONPATH nor
# TRUSSSEG_LEARN_PLUGIN set, the installed trussseg: a simulated scan (trussseg._sim), the
# analytical `improved` mode (pred equal to the build's CLI's) and, in a build with libtorch, a
# learned segmentation (a copy of models/pointnet2-vnc) through the plugin installed next to the
# module. Every file the process
# maps must come from the environment or the system, none from BUILD or SRCDIR.
# Run as: bash pip.sh PYTHON BUILD SRCDIR
set -eu
python="$1" build="$2" src="$3"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$python" -m venv --system-site-packages "$dir/venv"
"$dir/venv/bin/pip" install --no-index --no-build-isolation --disable-pip-version-check -q "$build/python" \
  >"$dir/pip.log" 2>&1 || { tail -30 "$dir/pip.log"; exit 1; }
"$build/trussseg" simulate --scene ortho-test --count 1 --seed 53 --out "$dir/scans" --jobs 1 >/dev/null
"$build/trussseg" segment "$dir/scans/00000.pcd" -o "$dir/seg.pcd" >/dev/null
learned=0
if [ -f "$build/libtrussseg_learn_plugin.so" ]; then learned=1; cp -r "$src/models/pointnet2-vnc" "$dir/model"; fi
mkdir "$dir/work"
cd "$dir/work"
env -u PYTHONPATH -u TRUSSSEG_LEARN_PLUGIN "$dir/venv/bin/python" - "$dir" "$build" "$src" "$learned" <<'PY'
import os, sys
import numpy as np
import trussseg

root, build, src, learned = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] == "1"
venv = os.path.realpath(os.path.join(root, "venv"))
here = os.path.realpath(trussseg.__file__)
assert here.startswith(venv + os.sep), f"trussseg imported from {here}, not from the environment"
cloud = trussseg.read_pcd(os.path.join(root, "scans/00000.pcd"))
points = trussseg.xyz(cloud)
mask = trussseg.AnalyticalSegmenter("improved").segment(points)
cli = trussseg.read_pcd(os.path.join(root, "seg.pcd"))["fields"]["pred"]
assert np.array_equal(mask, cli), "the installed module's improved differs from the CLI's"
m = trussseg.metrics(mask, cloud["fields"]["label"], points)
assert m["iou"] > 0.5, m
scan = trussseg.simulate_scan("ortho-test", "os1-128", seed=53, index=0)
assert np.array_equal(scan["fields"]["label"], cloud["fields"]["label"]), "simulate_scan differs from simulate"
line = f"installed trussseg {trussseg.__version__}: improved IoU {m['iou']:.3f} (= the CLI's)"
if learned:
    seg = trussseg.LearnedSegmenter(os.path.join(root, "model"), votes=1)
    lm = trussseg.metrics(seg.segment(points), cloud["fields"]["label"], points)
    assert lm["iou"] > 0.5, lm
    line += f", pointnet2-vnc IoU {lm['iou']:.3f}"
maps = {l.split(None, 5)[5].strip() for l in open("/proc/self/maps") if len(l.split(None, 5)) == 6}
maps = {os.path.realpath(p) for p in maps if p.startswith("/")}
ours = [p for p in maps if "trussseg" in p]
for tree in (os.path.realpath(build), os.path.realpath(src)):
    bad = [p for p in maps if p.startswith(tree + os.sep)]
    assert not bad, f"maps files of {tree}: {bad}"
assert all(p.startswith(venv + os.sep) for p in ours), ours
want = {"_trussseg", "_sim"} | ({"libtrussseg_learn_plugin"} if learned else set())
pkg = os.path.dirname(here)
got = {os.path.basename(p).split(".")[0] for p in ours if os.path.dirname(p) == pkg}
assert want <= got, f"expected {want} mapped from the environment, got {got}"
print(line)
PY
