"""A minimal PCD reader for the tests (ascii and binary; not the project's reader, so that the tests
check the files against an independent parser). Imported by tests/cli/*.sh and ros/tests/harness.py
as `sys.path.insert(0, LIBDIR); import pcd`."""
import numpy as np

_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "<u1", ("U", 2): "<u2", ("U", 4): "<u4",
          ("I", 1): "<i1", ("I", 2): "<i2", ("I", 4): "<i4"}


def _header(data):
    """(header dict of lists of strings, offset of the first data byte)."""
    header, pos = {}, 0
    while True:
        end = data.index(b"\n", pos)
        line = data[pos:end].decode("ascii").strip()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key] = values
        if key == "DATA":
            return header, pos


def read(path):
    """Returns (header dict of lists of strings, dict field name -> numpy array of the points)."""
    data = open(path, "rb").read()
    header, pos = _header(data)
    names, sizes, types = header["FIELDS"], [int(s) for s in header["SIZE"]], header["TYPE"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(names))]
    assert all(c == 1 for c in counts), "COUNT > 1 is not needed by the tests"
    n = int(header.get("POINTS", [int(header["WIDTH"][0]) * int(header.get("HEIGHT", ["1"])[0])])[0])
    encoding = header["DATA"][0]
    if encoding == "binary":
        dtype = np.dtype([(name, _TYPES[(t, s)]) for name, t, s in zip(names, types, sizes)])
        rec = np.frombuffer(data, dtype=dtype, count=n, offset=pos)
        assert len(data) - pos == n * dtype.itemsize, "trailing bytes"
        return header, {name: rec[name] for name in names}
    if encoding == "ascii":
        rows = [l.split() for l in data[pos:].decode("ascii").splitlines() if l.strip()]
        assert len(rows) == n, (len(rows), n)
        return header, {name: np.array([float(r[k]) for r in rows]) for k, name in enumerate(names)}
    raise ValueError("unsupported PCD encoding " + encoding)


def read_structured(path):
    """A binary PCD file as (structured array of shape (HEIGHT, WIDTH), header dict); a field with
    COUNT > 1 becomes a sub-array."""
    data = open(path, "rb").read()
    header, pos = _header(data)
    if header["DATA"][0] != "binary":
        raise ValueError(f"{path}: DATA {header['DATA'][0]}, the tests write binary")
    counts = header.get("COUNT", ["1"] * len(header["FIELDS"]))
    dtype = np.dtype([(name, _TYPES[(t, int(s))], (int(c),)) if int(c) > 1 else (name, _TYPES[(t, int(s))])
                      for name, s, t, c in zip(header["FIELDS"], header["SIZE"], header["TYPE"], counts)])
    width, height = int(header["WIDTH"][0]), int(header.get("HEIGHT", ["1"])[0])
    points = np.frombuffer(data, dtype=dtype, count=width * height, offset=pos)
    return points.reshape(height, width), header
