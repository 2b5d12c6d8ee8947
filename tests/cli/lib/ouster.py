"""Clouds as Ouster's ROS driver (os_cloud_node) publishes them, for the no-return tests of the CLI,
the Python module and the ROS node: 48-byte points x y z (F4) intensity (F4) t (U4) reflectivity (U2)
ring (U1) ambient (U2) range (U4, mm), and no returns sent as x = y = z = 0 with range 0 (its older
releases, and bags recorded with them). Usable as a module (`import ouster`) or a script:

    python3 ouster.py SCAN.pcd OUT_ZERO.pcd OUT_NAN.pcd [OUT_OFFSET.pcd]

writes the simulated scan SCAN.pcd (NaN no returns) in the Ouster layout three times: no returns as
zeros, as NaN, and at the beam origin (a few cm from the sensor's, range 0: the newer drivers'
lidar-origin offset)."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pcd  # noqa: E402

# (name, numpy type, offset), point_step 48: the layout of ouster_ros's PointOS.
LAYOUT = [("x", "<f4", 0), ("y", "<f4", 4), ("z", "<f4", 8), ("intensity", "<f4", 16), ("t", "<u4", 20),
          ("reflectivity", "<u2", 24), ("ring", "<u1", 26), ("ambient", "<u2", 28), ("range", "<u4", 32)]
POINT_STEP = 48
BEAM_OFFSET = np.array([0.015806, 0.0, 0.036180], np.float32)  # an OS1's beam origin (m)


def from_scan(scan, no_return="zero"):
    """The structured (H, W) scan (x y z, NaN = no return) in the Ouster fields; no returns as
    `zero` (x = y = z = 0), `nan`, or `offset` (at BEAM_OFFSET); range 0 for every one."""
    h, w = scan.shape
    out = np.zeros((h, w), np.dtype([(n, t) for n, t, _ in LAYOUT]))
    xyz = np.stack([scan[c].astype(np.float32) for c in ("x", "y", "z")], axis=-1)
    none = ~np.isfinite(xyz).all(axis=-1)
    rng = np.linalg.norm(np.where(none[..., None], 0, xyz), axis=-1)
    fill = {"zero": np.zeros(3, np.float32), "nan": np.full(3, np.nan, np.float32), "offset": BEAM_OFFSET}[no_return]
    xyz[none] = fill
    for k, c in enumerate(("x", "y", "z")):
        out[c] = xyz[..., k]
    out["range"] = np.where(none, 0, np.round(rng * 1000)).astype(np.uint32)
    out["intensity"] = np.where(none, 0, 100 + (np.arange(h * w) % 900).reshape(h, w)).astype(np.float32)
    out["t"] = (np.arange(w, dtype=np.uint32) * 48828)[None, :]
    out["reflectivity"] = np.where(none, 0, 7)
    out["ring"] = np.arange(h, dtype=np.uint8)[:, None]
    out["ambient"] = 300
    return out


def write_pcd(path, points):
    """A structured (H, W) array as a binary PCD file (every field COUNT 1)."""
    kinds = {"f": "F", "u": "U", "i": "I"}
    dt = points.dtype
    names = list(dt.names)
    header = ("VERSION 0.7\nFIELDS " + " ".join(names) + "\nSIZE " +
              " ".join(str(dt[n].itemsize) for n in names) + "\nTYPE " + " ".join(kinds[dt[n].kind] for n in names) +
              "\nCOUNT " + " ".join("1" for _ in names) + f"\nWIDTH {points.shape[1]}\nHEIGHT {points.shape[0]}\n"
              "VIEWPOINT 0 0 0 1 0 0 0\n" + f"POINTS {points.size}\nDATA binary\n")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(points).tobytes())


if __name__ == "__main__":
    scan, _ = pcd.read_structured(sys.argv[1])
    for out, kind in zip(sys.argv[2:], ("zero", "nan", "offset")):
        write_pcd(out, from_scan(scan, kind))
