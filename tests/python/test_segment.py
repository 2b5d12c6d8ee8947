"""AnalyticalSegmenter and metrics against the CLI on the same files: bit for bit."""
import json

import numpy as np
import pytest

import trussseg
from conftest import cli_segment, points_of, run_cli, same_bits


@pytest.mark.parametrize("mode", ["improved", "hybrid", "wocoarse_ratio"])
def test_organized_scan_equals_cli(scans, tmp_path, mode):
    for f in sorted((scans / "ortho").glob("*.pcd")):
        expected = cli_segment(f, tmp_path / f.name, "--mode", mode)
        pts = points_of(f)
        assert pts.shape == (128, 512, 3) and pts.dtype == np.float32
        mask = trussseg.AnalyticalSegmenter(mode).segment(pts)
        assert mask.dtype == np.uint8 and mask.shape == (128, 512)
        assert same_bits(mask, expected.astype(np.uint8)), f"{mode} {f.name}"
        assert 0 < mask.sum() < np.isfinite(pts).all(-1).sum()


def test_unorganized_and_float64_equal_cli(scans, tmp_path):
    f = scans / "crossed-flat" / "00000.pcd"
    expected = cli_segment(f, tmp_path / "seg.pcd").astype(np.uint8)
    pts = points_of(f)
    assert pts.ndim == 2
    seg = trussseg.AnalyticalSegmenter()
    assert same_bits(seg.segment(pts), expected)
    assert seg.last_result["input_copied"] is False  # float32 C-contiguous: read in place
    # float64 and a strided view are converted (to the same float32 values) first
    assert same_bits(seg.segment(pts.astype(np.float64)), expected)
    assert seg.last_result["input_copied"] is True
    wide = np.zeros((len(pts), 6), np.float32)
    wide[:, ::2] = pts
    assert same_bits(seg.segment(wide[:, ::2]), expected)
    # a misaligned float32 view of raw bytes is copied first, not read in place
    raw = bytearray(pts.nbytes + 1)
    odd = np.frombuffer(raw, np.float32, count=pts.size, offset=1).reshape(pts.shape)
    odd[...] = pts
    assert not odd.flags.aligned
    assert same_bits(seg.segment(odd), expected) and seg.last_result["input_copied"] is True


def test_config_path_and_dict_equal_cli(scans, tmp_path):
    f = scans / "ortho" / "00000.pcd"
    cfg = tmp_path / "radius.yaml"
    cfg.write_text("density_radius: 0.3\nnormals_k: 12\n")
    pts = points_of(f)
    expected = cli_segment(f, tmp_path / "a.pcd", "--config", cfg)
    assert same_bits(trussseg.AnalyticalSegmenter(config=cfg).segment(pts), expected)
    assert same_bits(trussseg.AnalyticalSegmenter(config={"density_radius": 0.3, "normals_k": 12}).segment(pts),
                     expected)
    # --mode with --config: the mode's preset with the file's keys on top
    expected = cli_segment(f, tmp_path / "b.pcd", "--mode", "wofine", "--config", cfg)
    assert same_bits(trussseg.AnalyticalSegmenter("wofine", str(cfg)).segment(pts), expected)
    assert "mode: wofine" in trussseg.AnalyticalSegmenter("wofine", cfg).config_yaml


def test_last_result_describes_the_scan(scans):
    pts = points_of(scans / "ortho" / "00000.pcd")
    seg = trussseg.AnalyticalSegmenter("hybrid")
    assert seg.last_result is None
    mask = seg.segment(pts)
    r = seg.last_result
    assert r["plane_found"] is True
    n = np.array(r["plane"][:3])
    assert abs(np.linalg.norm(n) - 1) < 1e-5 and r["plane"][3] >= 0
    # the plane is the ground: every coarse-ground point lies within the slab (hybrid: 0.8 m) of it
    ground = r["coarse_ground"].astype(bool) & np.isfinite(pts).all(-1)
    dist = np.abs(pts[ground] @ n + r["plane"][3])
    assert ground.any() and (dist <= 0.8 + 1e-3).all()
    assert r["clusters"] and set(r["clusters"][0]) >= {"size", "eigenvalues", "accepted", "centroid"}
    assert r["region"].shape == mask.shape and r["region"].max() == len(r["clusters"]) - 1
    assert sum(c["size"] for c in r["clusters"]) == (r["region"] >= 0).sum()
    assert set(r["timings_ms"]) >= {"voxel", "ransac", "normals", "total"}
    assert r["call_ms"] >= r["timings_ms"]["total"] * 0.99


def test_metrics_equal_evaluate(scans, tmp_path):
    d = scans / "ortho"
    report = tmp_path / "r.json"
    run_cli("evaluate", "--mode", "hybrid", "--data", d, "-o", report)
    expected = json.loads(report.read_text())
    seg = trussseg.AnalyticalSegmenter("hybrid")
    preds, labels, points = [], [], []
    for f in sorted(d.glob("*.pcd")):
        cloud = trussseg.read_pcd(f)
        pts = trussseg.xyz(cloud)
        preds.append(seg.segment(pts))
        labels.append(cloud["fields"]["label"])
        points.append(pts)
    got = trussseg.metrics(preds, labels, points)
    assert got["mean"] == expected["mean"]
    for key in ("tp", "fp", "tn", "fn", "precision", "recall", "f1", "iou"):
        assert got["pooled"][key] == expected["pooled"][key], key
    for mine, theirs in zip(got["clouds"], expected["clouds"]):
        for key in ("tp", "fp", "tn", "fn"):
            assert mine[key] == theirs[key]
    one = trussseg.metrics(preds[0], labels[0], points[0])
    assert one == got["clouds"][0]


def test_metrics_known_counts():
    pred = np.array([1, 1, 0, 0, 1], np.uint8)
    label = np.array([1, 0, 0, 2, 7], np.uint32)
    m = trussseg.metrics(pred, label)
    assert (m["tp"], m["fp"], m["tn"], m["fn"]) == (2, 1, 1, 1)
    assert m["precision"] == 2 / 3 and m["recall"] == 2 / 3 and m["iou"] == 0.5
    pts = np.zeros((5, 3), np.float32)
    pts[1] = np.nan  # the false positive has no return: ignored
    m = trussseg.metrics(pred, label, pts)
    assert (m["tp"], m["fp"], m["tn"], m["fn"]) == (2, 0, 1, 1)
    # nothing predicted, nothing true: every ratio is 1 (zero_division=1)
    m = trussseg.metrics(np.zeros(3, np.uint8), np.zeros(3))
    assert m["precision"] == m["recall"] == m["f1"] == m["iou"] == 1


def test_presets_listed():
    assert trussseg.analytical_modes()[-1] == "improved" and "hybrid" in trussseg.analytical_modes()
