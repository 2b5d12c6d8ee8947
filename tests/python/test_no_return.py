"""No returns sent as zeros (Ouster's older ROS driver): the module decides them as NaN no returns,
as the CLI does, and takes the CLI's --no-return rules as no_return=."""
import os
import sys

import numpy as np
import pytest

import trussseg
from conftest import SOURCE_DIR, cli_segment, same_bits

sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "cli", "lib"))
import ouster  # noqa: E402
import pcd  # noqa: E402


@pytest.fixture(scope="module")
def ouster_files(scans, tmp_path_factory):
    d = tmp_path_factory.mktemp("ouster")
    scan, _ = pcd.read_structured(str(scans / "ortho" / "00000.pcd"))
    for kind in ("zero", "nan"):
        ouster.write_pcd(str(d / f"{kind}.pcd"), ouster.from_scan(scan, kind))
    return d


@pytest.mark.parametrize("mode", ["improved", "hybrid"])
def test_zeros_are_no_returns(ouster_files, tmp_path, mode):
    zero = trussseg.read_pcd(str(ouster_files / "zero.pcd"))
    none = zero["fields"]["range"] == 0
    assert none.sum() > 1000
    nan_points = trussseg.xyz(trussseg.read_pcd(str(ouster_files / "nan.pcd")))
    expected = trussseg.AnalyticalSegmenter(mode).segment(nan_points)
    assert 0 < expected.sum() < expected.size
    got = trussseg.AnalyticalSegmenter(mode).segment(trussseg.xyz(zero))
    assert same_bits(got, expected), f"{int((got != expected).sum())} decisions differ from the NaN scan's"
    assert not got[none].any()
    assert same_bits(got, cli_segment(ouster_files / "zero.pcd", tmp_path / "cli.pcd", "--mode", mode))
    as_points = trussseg.AnalyticalSegmenter(mode, no_return="nan").segment(trussseg.xyz(zero))
    assert as_points[none].any(), "no_return='nan': origin points are measurements"


def test_bad_no_return_names_it():
    with pytest.raises(ValueError, match="^no_return: 'zeros' is not auto, nan or zero$"):
        trussseg.AnalyticalSegmenter("improved", no_return="zeros")


def test_learned_zeros_are_no_returns(ouster_files, tmp_path):
    assert os.environ.get("TRUSSSEG_HAVE_TORCH") in ("ON", "OFF"), "run through ctest"
    if os.environ["TRUSSSEG_HAVE_TORCH"] == "OFF":
        return  # test_learned checks the error of a build without libtorch
    model = os.path.join(SOURCE_DIR, "models", "pointnet-vnc")
    zero = trussseg.read_pcd(str(ouster_files / "zero.pcd"))
    none = zero["fields"]["range"] == 0
    seg = trussseg.LearnedSegmenter(model, votes=1)
    expected = seg.segment(trussseg.xyz(trussseg.read_pcd(str(ouster_files / "nan.pcd"))))
    got = seg.segment(trussseg.xyz(zero))
    assert same_bits(got, expected) and not got[none].any()
    cli = cli_segment(ouster_files / "zero.pcd", tmp_path / "cli.pcd", "--method", "learned", "--model", model,
                      "--votes", "1")
    assert same_bits(got, cli)
