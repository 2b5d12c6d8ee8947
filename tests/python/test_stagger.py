"""Staggered Ouster clouds: pixel_shift_by_row= makes both segmenters give a staggered scan the
destaggered scan's decisions in the scan's own order, as the CLI's --pixel-shift-by-row does."""
import os

import numpy as np
import pytest

import trussseg
from conftest import SOURCE_DIR, same_bits

PATTERN = [6, 2, -2, -6]  # an OS1-128's 12/4/-4/-12 at the simulator's 512 columns


def stagger(a):
    # The driver's order, with numpy alone: staggered[u, v] = destaggered[u, (v + shift[u]) % W].
    return np.stack([np.roll(row, -PATTERN[u % len(PATTERN)], axis=0) for u, row in enumerate(a)])


@pytest.fixture(scope="module")
def scan(scans):
    return trussseg.xyz(trussseg.read_pcd(str(scans / "ortho" / "00000.pcd")))


@pytest.mark.parametrize("mode", ["improved", "hybrid"])
def test_analytical_destaggers(scan, mode):
    plain = trussseg.AnalyticalSegmenter(mode)
    expected = plain.segment(scan)
    assert 0 < expected.sum() < expected.size
    seg = trussseg.AnalyticalSegmenter(mode, pixel_shift_by_row=PATTERN)
    got = seg.segment(stagger(scan))
    assert same_bits(got, stagger(expected)), f"{int((got != stagger(expected)).sum())} decisions differ"
    for per_point in ("region", "coarse_ground"):
        want = plain.last_result[per_point]
        if want is not None:
            assert np.array_equal(seg.last_result[per_point], stagger(want)), f"{per_point} in the scan's order"
    if mode == "improved":  # its range-image neighbourhoods zigzag on the staggered grid
        as_is = trussseg.AnalyticalSegmenter(mode).segment(stagger(scan))
        assert (as_is != stagger(expected)).sum() > 100, "segmented as is, a staggered scan decides otherwise"


def test_refusals_name_the_argument(scan):
    with pytest.raises(ValueError, match="^pixel_shift_by_row: the cloud is not organized"):
        trussseg.AnalyticalSegmenter(pixel_shift_by_row=PATTERN).segment(scan.reshape(-1, 3))
    with pytest.raises(ValueError, match="^pixel_shift_by_row: 3 values for 128 rows"):
        trussseg.AnalyticalSegmenter(pixel_shift_by_row=[1, 2, 3]).segment(scan)


def test_learned_destaggers(scan):
    assert os.environ.get("TRUSSSEG_HAVE_TORCH") in ("ON", "OFF"), "run through ctest"
    if os.environ["TRUSSSEG_HAVE_TORCH"] == "OFF":
        return  # test_learned checks the error of a build without libtorch
    model = os.path.join(SOURCE_DIR, "models", "pointnet2-vnc")
    expected = trussseg.LearnedSegmenter(model).segment(scan)
    seg = trussseg.LearnedSegmenter(model, pixel_shift_by_row=PATTERN)
    got = seg.segment(stagger(scan))
    assert same_bits(got, stagger(expected))
    assert seg.last_score.shape == got.shape


def test_faces_destagger(scan):
    mask = trussseg.AnalyticalSegmenter().segment(scan)
    expected = trussseg.faces(scan, mask)
    assert len(expected["faces"]) > 5
    got = trussseg.faces(stagger(scan), stagger(mask), pixel_shift_by_row=PATTERN)
    assert np.array_equal(got["face"], stagger(expected["face"])) and np.array_equal(got["bar"], stagger(expected["bar"]))
    assert len(got["faces"]) == len(expected["faces"])
