"""What the ROS tests and the node benchmark share: a private roscore, binary PCD files as numpy
arrays, and PointCloud2 messages built and read with numpy alone (independently of the node's C++
conversion, which is what they check).

Every ROS process runs with its own environment (ROS_MASTER_URI on a free loopback port, ROS_IP
127.0.0.1, ROS_HOME in a scratch directory), in its own process group, and is killed on exit.
"""
import os
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "cli", "lib"))
import pcd  # noqa: E402  (the tests' independent PCD reader)

# PointField datatypes (sensor_msgs/PointField constants).
POINTFIELD = {1: "i1", 2: "u1", 3: "<i2", 4: "<u2", 5: "<i4", 6: "<u4", 7: "<f4", 8: "<f8"}
POINTFIELD_OF = {np.dtype(v).str: k for k, v in POINTFIELD.items()}  # "<f4" -> 7, "|u1" -> 2, ...


failures = []


def check(cond, what):
    """Records a failed check (the test goes on, so one run shows every failure)."""
    if not cond:
        failures.append(what)
        print("FAIL:", what, flush=True)


def run(*argv, env=None):
    """Runs a command that must succeed (a step of the test's setup, not a check); returns its result."""
    out = subprocess.run(argv, capture_output=True, text=True, timeout=120, env=env)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({out.returncode}): {out.stderr.strip()}")
    return out


def finish(name):
    """Prints the verdict and exits 1 if any check failed."""
    print(f"{name}:", "FAILED" if failures else "ok", f"({len(failures)} failures)")
    sys.exit(1 if failures else 0)


def read_pcd(path):
    """A binary PCD file as (structured array of shape (HEIGHT, WIDTH), header dict): the tests' one
    independent PCD reader, tests/cli/lib/pcd.py."""
    return pcd.read_structured(path)


def add_field(points, name, values):
    """points (a structured array) with one more field, `name`, holding `values`."""
    out = np.empty(points.shape, np.dtype(points.dtype.descr + [(name, values.dtype.str)]))
    for n in points.dtype.names:
        out[n] = points[n]
    out[name] = values
    return out


def cloud_dtype(msg):
    """The numpy dtype of one point of a PointCloud2, from its fields, offsets and point_step."""
    names, formats, offsets = [], [], []
    for f in msg.fields:
        names.append(f.name)
        formats.append(np.dtype(POINTFIELD[f.datatype]) if f.count <= 1 else np.dtype((POINTFIELD[f.datatype], f.count)))
        offsets.append(f.offset)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": msg.point_step})


def cloud_array(msg):
    """The points of a PointCloud2 as a structured array of shape (height, width), rows read at row_step."""
    dtype = cloud_dtype(msg)
    rows = [np.frombuffer(msg.data, dtype=dtype, count=msg.width, offset=r * msg.row_step) for r in range(msg.height)]
    return np.stack(rows) if rows else np.zeros((0, msg.width), dtype)


def make_cloud(points, layout=None, row_padding=0, stamp=None, frame_id="lidar"):
    """A PointCloud2 of `points` (structured array (H, W)); layout: a list of (name, numpy type,
    offset) with an itemsize entry ("", None, point_step), else the array's own packed layout."""
    from sensor_msgs.msg import PointCloud2, PointField

    if layout is None:
        dtype = points.dtype
    else:
        fields = [entry for entry in layout if entry[0]]
        itemsize = [entry[2] for entry in layout if not entry[0]][0]
        dtype = np.dtype({"names": [f[0] for f in fields], "formats": [f[1] for f in fields],
                          "offsets": [f[2] for f in fields], "itemsize": itemsize})
    height, width = points.shape
    out = np.zeros((height, width), dtype=dtype)
    for name in dtype.names:
        out[name] = points[name]
    raw = out.view(np.uint8).reshape(height, width * dtype.itemsize)
    if row_padding:
        raw = np.concatenate([raw, np.full((height, row_padding), 0xAB, np.uint8)], axis=1)
    msg = PointCloud2()
    msg.header.frame_id = frame_id
    if stamp is not None:
        msg.header.stamp = stamp
    msg.height, msg.width = height, width
    for name in dtype.names:
        sub, offset = dtype.fields[name][0], dtype.fields[name][1]
        base = sub.base if sub.subdtype else sub
        msg.fields.append(PointField(name=name, offset=offset, datatype=POINTFIELD_OF[base.str],
                                     count=int(np.prod(sub.shape)) if sub.shape else 1))
    msg.is_bigendian = False
    msg.point_step = dtype.itemsize
    msg.row_step = width * dtype.itemsize + row_padding
    msg.data = raw.tobytes()
    msg.is_dense = bool(all(np.isfinite(points[c]).all() for c in ("x", "y", "z")))
    return msg


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Roscore:
    """A roscore of our own on a free loopback port; `env` is what every process of the test uses.
    Use as a context manager; every process started through `start` is killed (its whole group) on exit."""

    def __init__(self, scratch):
        self.scratch = scratch
        self.procs = []
        self.env = None

    def __enter__(self):
        for attempt in range(3):  # the free port may be taken between free_port() and roscore's bind
            port = free_port()
            env = dict(os.environ)
            env.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1",
                       ROS_HOME=os.path.join(self.scratch, "ros_home"), ROS_LOG_DIR=os.path.join(self.scratch, "ros_log"),
                       ROSCONSOLE_STDOUT_LINE_BUFFERED="1", PYTHONUNBUFFERED="1")
            env.pop("ROS_NAMESPACE", None)
            self.env = env
            core = self.start(["roscore", "-p", str(port)], "roscore")
            if self._wait_master(core, port, timeout=30):
                return self
            self._kill(core)
        self.__exit__(None, None, None)
        raise RuntimeError("roscore did not come up (see " + os.path.join(self.scratch, "roscore.log") + ")")

    def _wait_master(self, core, port, timeout):
        master = xmlrpc.client.ServerProxy(f"http://127.0.0.1:{port}")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if core.poll() is not None:
                return False
            try:
                code, _, _ = master.getSystemState("/harness")
                # rosout is up too: the node's ROS_WARN lines also reach /rosout, as on a robot.
                if code == 1:
                    return True
            except (OSError, xmlrpc.client.Error):
                pass
            time.sleep(0.1)
        return False

    def start(self, argv, name, env=None, cwd=None):
        log = open(os.path.join(self.scratch, name + ".log"), "wb")
        proc = subprocess.Popen(argv, env=env or self.env, cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        log.close()
        self.procs.append(proc)
        return proc

    def log(self, name):
        with open(os.path.join(self.scratch, name + ".log"), "rb") as f:
            return f.read().decode("utf-8", "replace")

    @staticmethod
    def _kill(proc):
        if proc.poll() is not None:
            return
        for sig, wait in ((signal.SIGINT, 5), (signal.SIGKILL, 5)):
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                return
            try:
                proc.wait(timeout=wait)
                return
            except subprocess.TimeoutExpired:
                continue

    def __exit__(self, *exc):
        for proc in reversed(self.procs):
            self._kill(proc)
        self.procs = []
        return False


def wait_for(predicate, timeout, what):
    """Polls `predicate` every 10 ms until true; raises TimeoutError naming `what` after `timeout` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.01)
    raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
