"""trussseg.faces: face instances of a simulated box-bar truss scan against the simulator's labels,
the same as `trussseg faces` writes, and ValueError for bad arrays."""
import numpy as np
import pytest

import trussseg
from conftest import run_cli, same_bits


def test_faces_match_the_labels_and_the_cli(scans, tmp_path):
    scan = scans / "ortho" / "00000.pcd"
    cloud = trussseg.read_pcd(str(scan))
    label = cloud["fields"]["label"]
    r = trussseg.faces(trussseg.xyz(cloud), label > 0)
    assert r["face"].shape == label.shape and r["face"].dtype == np.int32
    # Most true faces of >= 50 points have one face of IoU >= 0.5 (an independent count here).
    ok = total = 0
    for l in np.unique(label[label > 0]):
        t = label == l
        if t.sum() < 50:
            continue
        total += 1
        ids, n = np.unique(r["face"][t], return_counts=True)
        best = max((k / (t.sum() + (r["face"] == f).sum() - k) for f, k in zip(ids, n) if f >= 0), default=0)
        ok += best >= 0.5
    assert total > 20 and ok / total > 0.7
    assert all(abs(np.linalg.norm(f["normal"]) - 1) < 1e-4 for f in r["faces"])
    run_cli("faces", scan, "--mask-field", "label", "-o", tmp_path / "f.pcd")
    cli = trussseg.read_pcd(str(tmp_path / "f.pcd"))["fields"]
    assert same_bits(cli["face"], r["face"]) and same_bits(cli["bar"], r["bar"])


def test_bad_arrays_are_value_errors():
    with pytest.raises(ValueError, match="mask"):
        trussseg.faces(np.zeros((10, 3), np.float32), np.ones(3, np.uint8))
    with pytest.raises(ValueError):
        trussseg.faces(np.zeros((10, 2), np.float32), np.ones(10, np.uint8))
