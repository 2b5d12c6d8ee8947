"""trussseg: segmentation of the bars of lattice structures in 3D LiDAR scans.

A thin layer over the C++ library: numpy in, numpy out. Bad input raises ValueError with the
library's one-line message. See trussseg/__init__.pyi for the signatures.
"""
import os as _os

import numpy as _np

from ._trussseg import (  # noqa: F401  (re-exported)
    AnalyticalSegmenter,
    LearnedSegmenter,
    __version__,
    analytical_modes,
    faces,
    read_pcd,
)
from . import _trussseg

__all__ = [
    "AnalyticalSegmenter", "LearnedSegmenter", "analytical_modes", "faces", "metrics", "read_pcd", "simulate_scan",
    "truss", "write_pcd", "xyz",
]


def __getattr__(name):
    # The simulator is a module of its own (Embree), loaded on first use: segmenting never loads it.
    if name in ("simulate_scan", "truss"):
        from . import _sim
        return getattr(_sim, name)
    raise AttributeError(f"module 'trussseg' has no attribute '{name}'")


def xyz(cloud):
    """The (N, 3) or (H, W, 3) float32 points of a read_pcd/simulate_scan dict (a copy: the library
    stores x, y and z as separate fields)."""
    fields = cloud["fields"] if "fields" in cloud else cloud
    try:
        return _np.stack([fields["x"], fields["y"], fields["z"]], axis=-1).astype(_np.float32, copy=False)
    except KeyError as e:
        raise ValueError(f"cloud has no {e.args[0]} field") from None


def write_pcd(path, fields, width=None, height=None, viewpoint=None, encoding="binary"):
    """Writes a PCD file atomically (temporary file + rename).

    fields: a dict {name: array} or a read_pcd dict (whose width, height and viewpoint are used
    unless given). The layout comes from width/height, else from the shape of x (or the first
    field): (N,) unorganized, (H, W) organized; a field may add a trailing axis (its COUNT).
    Types follow the dtypes (float32 -> F4, uint8 -> U1, bool -> U1, ...); encoding is
    "binary", "binary_compressed" or "ascii". The fields are copied once into the writer's cloud.
    """
    if "fields" in fields and isinstance(fields["fields"], dict):
        cloud = fields
        fields = cloud["fields"]
        if width is None and height is None:
            width, height = cloud.get("width"), cloud.get("height")
        if viewpoint is None:
            viewpoint = cloud.get("viewpoint")
    if viewpoint is not None:
        viewpoint = [float(v) for v in viewpoint]
    _trussseg._write_pcd(_os.fspath(path), dict(fields), width, height, viewpoint, encoding)


def _numeric(what, a):
    # A mask or labels of strings or objects compare unequal to 0 as one scalar: refuse them.
    a = _np.asarray(a)
    if a.dtype.kind not in "biuf":
        raise ValueError(f"metrics: {what} has dtype {a.dtype}, expected numbers or booleans")
    return a


def _structure_truth(label, points):
    # The rule of `trussseg evaluate` (structure_truth): label > 0 is structure, a point without a
    # finite x, y and z is ignored (-1).
    label = _numeric("label", label)
    truth = (label > 0).astype(_np.int8).reshape(-1)
    if points is not None:
        points = _np.asarray(points)
        if points.shape[-1:] != (3,) or points.shape[:-1] != label.shape:
            raise ValueError(f"metrics: points of shape {points.shape} do not match label of shape {label.shape}")
        truth[~_np.isfinite(points).all(axis=-1).reshape(-1)] = -1
    return truth


def metrics(pred, label, points=None):
    """Precision, recall, F1 and IoU of the structure class, as `trussseg evaluate` computes them.

    pred: a mask (nonzero = structure); label: ground truth (> 0 = structure); points: optional
    (..., 3) points, whose NaN rows are ignored as evaluate ignores no-return points. For one cloud
    returns {"precision", "recall", "f1", "iou", "tp", "fp", "tn", "fn"}; given lists of arrays
    (one per cloud) returns evaluate's JSON summary {"clouds": [...], "mean": {...},
    "pooled": {...}}. A ratio whose denominator is 0 counts as 1.
    """
    many = isinstance(pred, (list, tuple))
    preds = list(pred) if many else [pred]
    labels = list(label) if many else [label]
    pts = (list(points) if points is not None else [None] * len(preds)) if many else [points]
    if not (len(preds) == len(labels) == len(pts)):
        raise ValueError("metrics: pred, label and points need one entry per cloud")
    truth, masks = [], []
    for p, l, x in zip(preds, labels, pts):
        p = _numeric("pred", p)
        if p.shape != _np.shape(l):
            raise ValueError(f"metrics: pred of shape {p.shape} and label of shape {_np.shape(l)} differ")
        truth.append(_structure_truth(l, x))
        masks.append((p != 0).astype(_np.uint8).reshape(-1))
    summary = _trussseg._summarize(truth, masks)
    return summary if many else summary["clouds"][0]
