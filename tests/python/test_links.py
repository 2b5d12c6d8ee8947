"""Segmenting from Python loads no simulator: the module links the method library, PCD files and
metrics only, and the simulator (Embree) comes with trussseg._sim, imported on first use."""
import subprocess
import sys

SCRIPT = r"""
import numpy as np, sys, trussseg
def loaded():
    return open("/proc/self/maps").read()
pts = np.zeros((64, 3), np.float32)
pts[:, 0] = np.linspace(1, 5, 64)
trussseg.AnalyticalSegmenter("improved").segment(pts)
maps = loaded()
assert "libembree" not in maps and "trussseg._sim" not in sys.modules, "segmenting loaded the simulator"
assert "libpng" not in maps, "segmenting loaded libpng (the renderer's)"
mesh = trussseg.truss("crossed", size=(4, 2, 2))
assert len(mesh["faces"]) > 0
assert "libembree" in loaded() and "trussseg._sim" in sys.modules
print("ok")
"""


def test_segmenting_loads_no_simulator():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_simulator_names_stay_in_the_package():
    import trussseg
    assert "simulate_scan" in trussseg.__all__ and trussseg.simulate_scan.__doc__
    assert trussseg.truss.__doc__
