"""A model's learning curve as an SVG chart: the epochs.csv that `trussseg train` writes (epoch,
train_loss, val_loss, val_iou, lr, seconds), losses on the left axis, held-out IoU on the right.
Several CSV files are drawn one after the other along the epoch axis (a run fine-tuned from
another: the base run first). Plain SVG, no plotting library.

    python3 scripts/lib/learning_curve.py OUT.svg TITLE EPOCHS.csv [MORE.csv ...]
"""
import csv
import sys


def read(paths):
    rows, starts = [], []
    for p in paths:
        starts.append(len(rows))
        rows += [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(p))]
    return rows, starts


def main():
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    out, title, paths = sys.argv[1], sys.argv[2], sys.argv[3:]
    rows, starts = read(paths)
    if not rows:
        raise SystemExit(f"{paths}: no epochs")
    w, h, left, top = 640, 300, 60, 40
    n = len(rows)
    top_loss = max(max(r["train_loss"], r["val_loss"]) for r in rows) * 1.05
    x = lambda i: left + (i + 0.5) * w / n
    y_loss = lambda v: top + h - h * min(v, top_loss) / top_loss
    y_iou = lambda v: top + h - h * v
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w + 2 * left}" height="{h + top + 60}" '
           'font-family="sans-serif" font-size="12">',
           f'<text x="{left}" y="20" font-size="14">{title}</text>']
    for k in range(6):  # grid: IoU 0, 20 ... 100 %
        yy = y_iou(k / 5)
        svg.append(f'<line x1="{left}" x2="{left + w}" y1="{yy:.1f}" y2="{yy:.1f}" stroke="#ddd"/>')
        svg.append(f'<text x="{left + w + 6}" y="{yy + 4:.1f}">{20 * k} %</text>')
        svg.append(f'<text x="{left - 6}" y="{yy + 4:.1f}" text-anchor="end">{top_loss * k / 5:.2g}</text>')
    for s in starts[1:]:  # where a fine-tuning run begins
        xs = left + s * w / n
        svg.append(f'<line x1="{xs:.1f}" x2="{xs:.1f}" y1="{top}" y2="{top + h}" stroke="#999" stroke-dasharray="4"/>')
    for key, scale, colour in (("train_loss", y_loss, "#1f77b4"), ("val_loss", y_loss, "#ff7f0e"),
                               ("val_iou", y_iou, "#2ca02c")):
        pts = " ".join(f"{x(i):.1f},{scale(r[key]):.1f}" for i, r in enumerate(rows))
        svg.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="2"/>')
    for k, (name, colour) in enumerate((("train loss (left)", "#1f77b4"), ("held-out loss (left)", "#ff7f0e"),
                                         ("held-out IoU (right)", "#2ca02c"))):
        lx = left + k * 190
        svg.append(f'<rect x="{lx}" y="{top + h + 30}" width="12" height="12" fill="{colour}"/>'
                   f'<text x="{lx + 16}" y="{top + h + 41}">{name}</text>')
    svg.append(f'<text x="{left + w / 2}" y="{top + h + 20}" text-anchor="middle">epoch (1 to {n})</text>')
    svg.append("</svg>")
    with open(out + ".tmp", "w") as f:
        f.write("\n".join(svg) + "\n")
    import os
    os.replace(out + ".tmp", out)


if __name__ == "__main__":
    main()
