"""Hostile input through the module (issue 33): each case a one-line ValueError naming the problem,
and every file the module writes one that it reads back."""
import json
import os
import shutil

import numpy as np
import pytest

import trussseg
from conftest import SOURCE_DIR


def one_line_value_error(f, *needles):
    with pytest.raises(ValueError) as e:
        f()
    text = str(e.value)
    assert "\n" not in text, text
    for n in needles:
        assert n in text, text
    return text


@pytest.mark.parametrize("x", [1e7, 1e20, 1e30])
def test_far_sensor_pose(x):
    one_line_value_error(lambda: trussseg.simulate_scan("ortho-test", pose=[x, 0, 0, 1, 0, 0, 0]),
                         "sensor position", "beyond +-1e6 m")


def test_model_with_absurd_width(tmp_path):
    model = tmp_path / "wide"
    shutil.copytree(os.path.join(SOURCE_DIR, "models", "pointnet-vnc"), model)
    meta = json.loads((model / "model.json").read_text())
    meta["architecture"]["global_mlp"][-1] = 2000000000
    (model / "model.json").write_text(json.dumps(meta))
    one_line_value_error(lambda: trussseg.LearnedSegmenter(str(model)), "model.json", "layer widths")


def test_learned_votes_bounded():
    # named as the module's argument (votes=), not the CLI's --votes
    text = one_line_value_error(lambda: trussseg.LearnedSegmenter(os.path.join(SOURCE_DIR, "models", "pointnet-vnc"),
                                                                  votes=1000000), "votes: must be in [1, 1000]")
    assert text.startswith("votes: "), text


def xyz(n=3):
    return {"x": np.zeros(n, np.float32), "y": np.zeros(n, np.float32), "z": np.zeros(n, np.float32)}


def test_write_pcd_writes_only_what_read_pcd_reads(tmp_path):
    one_line_value_error(lambda: trussseg.write_pcd(tmp_path / "a.pcd", {"x": np.zeros(3, np.float32)}),
                         "no 'y' field")
    one_line_value_error(lambda: trussseg.write_pcd(tmp_path / "a.pcd", {**xyz(), "a\nb": np.zeros(3, np.uint8)}),
                         "field name 'a\\x0ab'")
    one_line_value_error(lambda: trussseg.write_pcd(tmp_path / "a.pcd", {**xyz(), b"lab": np.zeros(3, np.uint8)}),
                         "field names must be str, got bytes")
    assert not list(tmp_path.iterdir())


def test_non_utf8_field_name_round_trips(tmp_path):
    path = tmp_path / "a.pcd"
    path.write_bytes(b"FIELDS x y z l\xffb\nSIZE 4 4 4 1\nTYPE F F F U\nWIDTH 1\nDATA ascii\n1 2 3 4\n")
    cloud = trussseg.read_pcd(path)
    name = b"l\xffb".decode("utf-8", "surrogateescape")
    assert cloud["fields"][name].tolist() == [4]
    trussseg.write_pcd(tmp_path / "b.pcd", cloud, encoding="ascii")
    assert b"FIELDS x y z l\xffb\n" in (tmp_path / "b.pcd").read_bytes()


def test_metrics_of_strings():
    one_line_value_error(lambda: trussseg.metrics(np.array(["a", "b"]), np.array([1, 0])), "pred has dtype <U1")
    one_line_value_error(lambda: trussseg.metrics(np.array([1, 0]), np.array(["a", "b"])), "label has dtype <U1")


@pytest.mark.parametrize("v", [1e30, 1e300])
def test_float64_beyond_the_range(v):
    points = np.zeros((10, 3), np.float64)
    points[4, 1] = v
    one_line_value_error(lambda: trussseg.AnalyticalSegmenter().segment(points),
                         "points: point 4 has a coordinate beyond +-1e6 m (y = ")
