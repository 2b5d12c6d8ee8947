"""trussseg_bag: the bags it writes read back through python3-rosbag (an independent reader).

1. A simulated sequence (`trussseg_bag --count 3 --seed S`) holds 3 sensor_msgs/PointCloud2 on the
   topic asked for, in order, 1 / rate apart, with fields x y z (FLOAT32) label (UINT32) intensity (FLOAT32) and every
   point's x, y, z and label equal to the scans `trussseg simulate` writes with the same options.
2. Converting that PCD directory gives the same clouds; --unorganized clouds have height 1.
3. Bad options exit 2 with one line and leave no bag (nor a temporary) behind.
5. `trussseg_bag extract BAG -o DIR`: a bag recorded with rospy holding clouds in Ouster's 48-byte
   os_cloud_node layout on one topic and other clouds and messages on others; the chosen topic's
   clouds come back as DIR/NNNNN.pcd, organized, every field with its name, type and values; a bag
   with several cloud topics needs --topic; a missing bag, an unknown topic and a file that is not a
   bag exit 2 with one line.
4. Hostile input (issue 33): a sensor beyond +-1e6 m, a full disk (a file size limit), a FIFO or
   device as -o, stamps beyond ROS time, a signed --seed, --jobs 100000 are refused within 10 s with
   exit 2 and one line, changing nothing; a symbolic link is written through; a killed run's
   temporaries (scans folder included) go with the next run.
Usage: python3 bag.py <build-dir> <source-dir>
"""
import os
import resource
import signal
import stat
import subprocess
import sys
import tempfile

import numpy as np
import rosbag

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import check, run  # noqa: E402

build = os.path.abspath(sys.argv[1])
trussseg, bag_exe = os.path.join(build, "trussseg"), os.path.join(build, "trussseg_bag")


def messages(path):
    with rosbag.Bag(path) as bag:
        return [(topic, msg, t) for topic, msg, t in bag.read_messages()]


def check_bag(path, scans_dir, count, topic, rate, what, organized=True):
    msgs = messages(path)
    check(len(msgs) == count, f"{what}: {count} messages, got {len(msgs)}")
    for i, (t, msg, stamp) in enumerate(msgs):
        check(t == topic, f"{what}: message {i} on {topic}, got {t}")
        check(msg._type == "sensor_msgs/PointCloud2", f"{what}: message {i} is a PointCloud2")
        check(abs(msg.header.stamp.to_sec() - (1.0 + i / rate)) < 1e-6 and stamp == msg.header.stamp,
              f"{what}: message {i} stamped 1 + i / rate")
        # The realistic OS1-128 (the default sensor) also returns an intensity per point.
        check([(f.name, f.datatype, f.count) for f in msg.fields]
              == [("x", 7, 1), ("y", 7, 1), ("z", 7, 1), ("label", 6, 1), ("intensity", 7, 1)],
              f"{what}: fields x y z FLOAT32, label UINT32, intensity FLOAT32")
        scan, _ = harness.read_pcd(os.path.join(scans_dir, f"{i:05d}.pcd"))
        check((msg.height, msg.width) == scan.shape and (msg.height > 1) == organized, f"{what}: message {i} layout")
        got = harness.cloud_array(msg)
        for c in ("x", "y", "z"):
            check(np.array_equal(got[c], scan[c], equal_nan=True), f"{what}: message {i} {c} equal to the scan's")
        check(np.array_equal(got["label"], scan["label"]), f"{what}: message {i} labels equal to the scan's")
        check(0 < (got["label"] > 0).sum() < got.size, f"{what}: message {i} holds structure and background")
        check(msg.is_dense == (not organized), f"{what}: is_dense only without NaN rays")


with tempfile.TemporaryDirectory() as scratch:
    sim = ["--scene", "ortho-test", "--count", "3", "--seed", "41"]
    scans = os.path.join(scratch, "scans")
    run(trussseg, "simulate", *sim, "--out", scans)
    simulated = os.path.join(scratch, "simulated.bag")
    run(bag_exe, *sim, "-o", simulated, "--topic", "/os1_cloud_node/points", "--rate", "10")
    check_bag(simulated, scans, 3, "/os1_cloud_node/points", 10.0, "simulated")
    check(sorted(os.listdir(scratch)) == ["scans", "simulated.bag"], f"no temporaries left: {os.listdir(scratch)}")

    converted = os.path.join(scratch, "converted.bag")
    run(bag_exe, scans, "-o", converted, "--topic", "/lidar/points", "--rate", "4")
    check_bag(converted, scans, 3, "/lidar/points", 4.0, "converted")

    unorg = os.path.join(scratch, "unorg")
    run(trussseg, "simulate", "--scene", "crossed-test", "--count", "1", "--seed", "42", "--unorganized", "--out", unorg)
    run(bag_exe, unorg, "-o", os.path.join(scratch, "unorg.bag"))
    check_bag(os.path.join(scratch, "unorg.bag"), unorg, 1, "/os1_cloud_node/points", 10.0, "unorganized", organized=False)

    before = sorted(os.listdir(scratch))
    for argv, needle in (([], "--count"), (["--count", "0"], "--count"), ([scans, "--count", "2"], "not both"),
                         ([scans, "--rate", "0"], "--rate"), ([scans, "--topic", "points"], "--topic"),
                         ([os.path.join(scratch, "missing")], "missing"), (["--count", "1", "--scene", "nope"], "nope")):
        out = subprocess.run([bag_exe, *argv, "-o", os.path.join(scratch, "bad.bag")], capture_output=True, text=True,
                             timeout=60)
        lines = out.stderr.strip().splitlines()
        check(out.returncode == 2 and len(lines) == 1 and needle in lines[0],
              f"{argv}: exit 2 with one line naming {needle}, got {out.returncode}: {lines}")
    out = subprocess.run([bag_exe, scans, "-o", os.path.join(scratch, "no", "dir.bag")], capture_output=True, text=True)
    check(out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, "a missing output directory: exit 2, one line")
    check(sorted(os.listdir(scratch)) == before, f"failed runs leave nothing: {sorted(os.listdir(scratch))}")



def refused(argv, needle, what, **kw):
    out = subprocess.run([bag_exe, *argv], capture_output=True, text=True, timeout=10, **kw)
    lines = out.stderr.strip().splitlines()
    check(out.returncode == 2 and len(lines) == 1 and needle in lines[0],
          f"{what}: exit 2 with one line naming {needle}, got {out.returncode}: {lines}")


def small_files():
    # A 2 MB file size limit (SIGXFSZ ignored: writes fail as on a full disk, without root or a mount).
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (2 << 20, 2 << 20))


with tempfile.TemporaryDirectory() as scratch:
    scans = os.path.join(scratch, "scans")
    run(trussseg, "simulate", "--scene", "ortho-test", "--count", "3", "--seed", "41", "--out", scans)
    out_bag = os.path.join(scratch, "out.bag")
    for x in ("1e20", "1e7"):
        far = os.path.join(scratch, "far.yaml")
        with open(far, "w") as f:
            f.write(f"name: far\nplacement: fixed\nfixed_sensor_position: [{x}, 0, 1.5]\n"
                    "structure:\n  layout: orthogonal\n  size: [4, 4, 4]\n")
        refused(["--count", "1", "--scene", far, "-o", out_bag], "fixed_sensor_position", f"sensor at {x}")
    refused([scans, "-o", out_bag], "-o " + out_bag + ": ", "a full disk", preexec_fn=small_files)
    refused([scans, "-o", out_bag, "--rate", "1e-300"], "beyond ROS time", "--rate 1e-300")
    refused([scans, "-o", out_bag, "--start", "4000000000", "--rate", "1e-9"], "beyond ROS time", "--start 4e9")
    refused(["--count", "1", "--seed", "-1", "-o", out_bag], "must be a non-negative integer", "--seed -1")
    refused(["--count", "1", "--jobs", "100000", "-o", out_bag], "--jobs: must be in [0, 4096]", "--jobs 100000")
    fifo = os.path.join(scratch, "out.fifo")
    os.mkfifo(fifo)
    refused([scans, "-o", fifo], "not a regular file", "a FIFO as -o")
    check(stat.S_ISFIFO(os.lstat(fifo).st_mode), "the FIFO is still a FIFO")
    if os.geteuid() == 0:  # mknod needs CAP_MKNOD
        null = os.path.join(scratch, "null")
        os.mknod(null, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        refused([scans, "-o", null], "not a regular file", "a character device as -o")
        check(stat.S_ISCHR(os.lstat(null).st_mode), "the device is still a device")
        os.remove(null)
    os.remove(fifo)
    check(sorted(os.listdir(scratch)) == ["far.yaml", "scans"], f"refusals leave nothing: {os.listdir(scratch)}")

    # A killed run's temporaries (a dead writer's pid) are removed by the next run, a live one's kept.
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale_dir = os.path.join(scratch, f".stale.bag.tmp-{dead.pid}-scans")
    os.mkdir(stale_dir)
    open(os.path.join(stale_dir, "00000.pcd"), "w").close()
    stale_file = os.path.join(scratch, f".stale.bag.tmp-{dead.pid}-1-0")
    live_file = os.path.join(scratch, f".stale.bag.tmp-{os.getpid()}-1-0")
    for p in (stale_file, live_file):
        open(p, "w").close()
    run(bag_exe, scans, "-o", os.path.join(scratch, "stale.bag"))
    check(not os.path.exists(stale_dir) and not os.path.exists(stale_file), "a killed run's temporaries removed")
    check(os.path.exists(live_file), "a live writer's temporary kept")
    # A real kill -9 while the scans are simulated: the next run removes their folder.
    tiny = os.path.join(scratch, "tiny.yaml")
    with open(tiny, "w") as f:
        f.write("name: tiny\nchannels: 16\nvertical_fov_deg: 45\nhorizontal_steps: 64\n")
    killed = subprocess.Popen([bag_exe, "--count", "100000", "--sensor", tiny, "--jobs", "1", "-o",
                               os.path.join(scratch, "killed.bag")], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    left = os.path.join(scratch, f".killed.bag.tmp-{killed.pid}-scans")
    harness.wait_for(lambda: os.path.isfile(os.path.join(left, "00000.pcd")), 30, "the killed run's first scan")
    killed.kill()
    killed.wait()
    check(os.path.isdir(left), "kill -9 leaves the scans folder")
    run(bag_exe, scans, "-o", os.path.join(scratch, "killed.bag"))
    check(not os.path.exists(left), "the next run removes a killed run's scans folder")
    # Written through a symbolic link: the link stays, its target becomes the bag.
    target = os.path.join(scratch, "target.bag")
    open(target, "w").close()
    os.symlink(target, out_bag)
    run(bag_exe, scans, "-o", out_bag)
    check(os.path.islink(out_bag) and len(messages(target)) == 3, "-o through a link writes the link's target")

with tempfile.TemporaryDirectory() as scratch:
    # 5. extract: a bag as a driver and rosbag record would leave it
    import ouster  # noqa: E402  (tests/cli/lib, on the path harness set)
    import rospy  # noqa: E402
    from std_msgs.msg import String  # noqa: E402
    scans = os.path.join(scratch, "scans")
    run(trussseg, "simulate", "--scene", "ortho-test", "--count", "2", "--seed", "43", "--out", scans)
    clouds = [ouster.from_scan(harness.read_pcd(os.path.join(scans, f"{i:05d}.pcd"))[0], "zero") for i in range(2)]
    layout = ouster.LAYOUT + [("", None, ouster.POINT_STEP)]
    recorded = os.path.join(scratch, "recorded.bag")
    with rosbag.Bag(recorded, "w") as bag:
        for i, c in enumerate(clouds):
            t = rospy.Time(10 + i)
            bag.write("/os_cloud_node/points", harness.make_cloud(c, layout, stamp=t), t)
            bag.write("/chatter", String(data="not a cloud"), t)
        other, _ = harness.read_pcd(os.path.join(scans, "00000.pcd"))
        bag.write("/other/points", harness.make_cloud(other, stamp=rospy.Time(20)), rospy.Time(20))
    out_dir = os.path.join(scratch, "extracted")
    run(bag_exe, "extract", recorded, "-o", out_dir, "--topic", "/os_cloud_node/points")
    check(sorted(os.listdir(out_dir)) == ["00000.pcd", "00001.pcd"], f"one PCD per message: {os.listdir(out_dir)}")
    for i, c in enumerate(clouds):
        got, header = harness.read_pcd(os.path.join(out_dir, f"{i:05d}.pcd"))
        check(got.shape == c.shape, f"extracted {i}: organized {c.shape}, got {got.shape}")
        check(list(got.dtype.names) == [n for n, _, _ in ouster.LAYOUT] and
              all(got.dtype[n] == c.dtype[n] for n in c.dtype.names), f"extracted {i}: every field, its type: {got.dtype}")
        check(all(np.array_equal(got[n], c[n]) for n in c.dtype.names), f"extracted {i}: every value")
    refused(["extract", recorded, "-o", os.path.join(scratch, "x")], "several PointCloud2 topics", "two cloud topics")
    refused(["extract", recorded, "-o", os.path.join(scratch, "x"), "--topic", "/chatter"], "no PointCloud2 messages on",
            "a topic of other messages")
    refused(["extract", os.path.join(scratch, "missing.bag"), "-o", os.path.join(scratch, "x")], "missing.bag", "no bag")
    notbag = os.path.join(scratch, "not.bag")
    with open(notbag, "w") as f:
        f.write("hello\n")
    refused(["extract", notbag, "-o", os.path.join(scratch, "x")], "not.bag", "not a bag")
    check(not os.path.exists(os.path.join(scratch, "x")), "refused extractions write nothing")

harness.finish("bag test")
