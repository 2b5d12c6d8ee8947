"""What a staggered (not destaggered) organized cloud does to the methods (measure and print; not a test).

Ouster's driver can publish its clouds as the sensor measures them, each row shifted by the beam's
column offset (metadata `pixel_shift_by_row`), instead of destaggered (every column one azimuth).
This staggers destaggered scans the way the driver would leave them, row u as
staggered[u, v] = destaggered[u, (v + shift[u]) % W] (labels move with their points), and prints
the mean structure IoU of each method on both.

    PYTHONPATH=build/python python3 bench/bench_stagger.py DIR... [--shifts 6,2,-2,-6] \
        [--model models/pointnet2-vnc]

Each DIR holds organized PCD scans (`build/trussseg simulate --scene ortho-test --count 2 --seed 100
--out DIR`). --shifts repeats over the rows: an OS1-128's 12/4/-4/-12 at 1024 columns is
6/2/-2/-6 at the simulator's 512.
"""
import argparse
import pathlib

import numpy as np

import trussseg


def stagger(a, shifts):
    out = np.empty_like(a)
    for u in range(a.shape[0]):
        out[u] = np.roll(a[u], -shifts[u % len(shifts)], axis=0)
    return out


def destagger(a, shifts):
    # docs/guide/datasets-and-sensors.md's helper: the inverse of stagger().
    return np.stack([np.roll(row, shifts[u % len(shifts)], axis=0) for u, row in enumerate(a)])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", nargs="+")
    ap.add_argument("--shifts", default="6,2,-2,-6")
    ap.add_argument("--modes", default="improved")
    ap.add_argument("--model", action="append", default=[])
    args = ap.parse_args()
    shifts = [int(s) for s in args.shifts.split(",")]
    files = [f for d in args.data for f in sorted(pathlib.Path(d).glob("*.pcd"))]
    if not files:
        raise SystemExit(f"{args.data}: no PCD files")
    methods = [(m, trussseg.AnalyticalSegmenter(m)) for m in args.modes.split(",")]
    methods += [(pathlib.Path(m).name, trussseg.LearnedSegmenter(m)) for m in args.model]
    iou = {name: ([], []) for name, _ in methods}
    for f in files:
        cloud = trussseg.read_pcd(f)
        points, label = trussseg.xyz(cloud), cloud["fields"]["label"]
        if points.ndim != 3:
            raise SystemExit(f"{f}: not organized")
        s_points, s_label = stagger(points, shifts), stagger(label, shifts)
        if not np.array_equal(destagger(s_points, shifts), points, equal_nan=True):
            raise SystemExit("destagger() does not undo stagger()")
        for name, seg in methods:
            iou[name][0].append(trussseg.metrics(seg.segment(points), label, points)["iou"])
            iou[name][1].append(trussseg.metrics(seg.segment(s_points), s_label, s_points)["iou"])
    print(f"{len(files)} scans, shifts {shifts} (repeating over {points.shape[0]} rows x {points.shape[1]} columns)")
    print("| method | destaggered | staggered | change |")
    print("|---|---|---|---|")
    for name, (d, s) in iou.items():
        d, s = 100 * np.mean(d), 100 * np.mean(s)
        print(f"| {name} | {d:.2f} % | {s:.2f} % | {s - d:+.2f} |")


if __name__ == "__main__":
    main()
