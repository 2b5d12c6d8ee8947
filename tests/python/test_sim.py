"""simulate_scan equals the CLI's dataset scans bit for bit; truss() gives the generator's mesh."""
import numpy as np

import trussseg
from conftest import run_cli, same_bits


def test_scan_equals_cli_dataset(scans):
    for index in (0, 1):
        cli = trussseg.read_pcd(scans / "ortho" / f"{index:05d}.pcd")
        mine = trussseg.simulate_scan("ortho-test", "os1-128", seed=31, index=index)
        for name in ("x", "y", "z", "label"):
            assert same_bits(mine["fields"][name], cli["fields"][name]), (index, name)
        # the pose is the one poses.csv records
        row = (scans / "ortho" / "poses.csv").read_text().splitlines()[1 + index].split(",")
        assert np.allclose(mine["pose"], [float(v) for v in row[2:9]], atol=1e-6)
        assert mine["scene_seed"] == int(row[9])
    flat = trussseg.read_pcd(scans / "crossed-flat" / "00000.pcd")
    mine = trussseg.simulate_scan("crossed-test", seed=32, organized=False)
    assert mine["height"] == 1 and same_bits(mine["fields"]["x"], flat["fields"]["x"])


def test_given_pose_as_matrix_or_numbers():
    ref = trussseg.simulate_scan("ortho-test", "vlp-16", seed=5)
    t, q = ref["pose"][:3], ref["pose"][3:]
    w, x, y, z = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    by_numbers = trussseg.simulate_scan("ortho-test", "vlp-16", pose=ref["pose"], seed=5)
    assert same_bits(by_numbers["fields"]["x"], ref["fields"]["x"])
    by_matrix = trussseg.simulate_scan("ortho-test", "vlp-16", pose=m, seed=5)
    valid = np.isfinite(ref["fields"]["x"])
    assert np.array_equal(np.isfinite(by_matrix["fields"]["x"]), valid) or \
        np.mean(np.isfinite(by_matrix["fields"]["x"]) == valid) > 0.99
    assert by_matrix["fields"]["x"].shape == (16, 1800)


def test_truss_mesh_matches_the_cli(tmp_path):
    mesh = trussseg.truss("crossed", size=(4, 2, 2), profile="box", labels="bar")
    v, f, l = mesh["vertices"], mesh["faces"], mesh["labels"]
    assert v.dtype == np.float32 and v.shape[1] == 3 and f.dtype == np.int32 and f.shape[1] == 3
    assert l.shape == (len(f),) and l.min() == 1 and l.max() == mesh["label_count"] == mesh["bars"]
    assert f.min() == 0 and f.max() == len(v) - 1
    # the structure's frame: footprint centred on x = y = 0, lowest surface at z = 0, 2 m bars
    assert abs(v[:, 2].min()) < 1e-6 and np.allclose(v[:, :2].min(0), -v[:, :2].max(0), atol=1e-5)
    assert np.allclose(v.max(0) - v.min(0), [4.15, 2.15, 2.15], atol=1e-4)
    out = run_cli("truss", "--layout", "crossed", "--size", "4,2,2", "--labels", "bar", "-o", tmp_path / "t.ply")
    assert f"{mesh['bars']} bars, {mesh['label_count']} labels" in out.stdout
    assert f"{len(f)} triangles" in out.stdout
    # every face of a box bar is planar: the per-face labels of one bar give 6 labels per bar
    faces = trussseg.truss(cells=(1, 1, 1))
    assert faces["label_count"] == 6 * faces["bars"]
