"""trussseg_node against a real roscore (its own, on a free loopback port).

1. A rospy publisher sends simulated scans (organized float32 x y z label; the same scan in a
   shuffled layout with padding between fields and at the end of each row; an unorganized scan
   with float64 coordinates; the first scan in os_cloud_node's 48-byte Ouster layout with its no
   returns sent as x = y = z = 0, range 0, which must be decided as the NaN scan); for each, ~segmented must carry the input's header, width, height
   and every input field's values unchanged, and a `pred` equal, point for point, to what
   `trussseg segment` wrote for the same PCD file; ~structure must hold exactly the pred = 1 points.
2. Malformed clouds (no x field, a point_step shorter than the fields, data shorter than
   height * row_step) are each logged in exactly one line and dropped (nothing is published for
   them), and the node then serves the next valid cloud.
3. A bad parameter (~method learned without ~model, an unknown ~mode, a parameter of the wrong type
   such as `_points:=abc`, a ~threshold of 7, ~votes beyond 1000, a model.json asking for a layer
   width of 2e9) ends the node at start with exit code 2 and one line naming it.
4. roslaunch resolves ros/launch/trussseg.launch to the built node (build/ros is a package path) and
   loads ros/config/sample.yaml; the node runs with the sample config's parameters.
5. Configuration is never silent: every parameter is in `--help`, the sample config and the launch
   file (`mode:=hybrid` reaches the node); an unknown private parameter (`_moed:=hybrid`) is warned
   about; the node logs its method at start; a relative ~config is found in the package's directory.
   With a learned method, ~segmented carries each point's `score`, equal to `trussseg segment`'s.
With method options after the directories (e.g. --method learned --model DIR), the node runs with
the same settings as parameters (~method, ~model) and is compared with `trussseg segment` given them
(part 1 only: reading and dropping clouds does not depend on the method).
Usage: python3 node.py <build-dir> <source-dir> [--OPTION VALUE ...]
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import ouster  # noqa: E402  (tests/cli/lib, on the path harness set)
from harness import check, run  # noqa: E402

build = os.path.abspath(sys.argv[1])
trussseg, node_exe = os.path.join(build, "trussseg"), os.path.join(build, "trussseg_node")
method = sys.argv[3:] or ["--method", "analytical"]
node_params = [f"_{k[2:]}:={v}" for k, v in zip(method[::2], method[1::2])]  # --model M -> _model:=M


with tempfile.TemporaryDirectory() as scratch:
    # Scans and the CLI's decisions on them (the oracle the node must agree with).
    org, unorg = os.path.join(scratch, "org"), os.path.join(scratch, "unorg")
    run(trussseg, "simulate", "--scene", "ortho-test", "--count", "2", "--seed", "31", "--out", org)
    run(trussseg, "simulate", "--scene", "crossed-test", "--count", "1", "--seed", "32", "--unorganized", "--out", unorg)
    for d in (org, unorg):
        run(trussseg, "segment", *method, d, "-o", d + "-seg")
    scans = [harness.read_pcd(os.path.join(org, "00000.pcd"))[0], harness.read_pcd(os.path.join(org, "00001.pcd"))[0],
             harness.read_pcd(os.path.join(unorg, "00000.pcd"))[0]]
    segmented = [harness.read_pcd(os.path.join(org + "-seg", "00000.pcd"))[0],
                 harness.read_pcd(os.path.join(org + "-seg", "00001.pcd"))[0],
                 harness.read_pcd(os.path.join(unorg + "-seg", "00000.pcd"))[0]]
    expected = [s["pred"] for s in segmented]
    learned_run = "learned" in method
    expected_score = [s["score"] for s in segmented] if learned_run else None
    for e in expected:
        check(0 < e.sum() < e.size, "the CLI's decisions hold both classes (else the comparison is weak)")
    # The faces `trussseg faces` finds on the first scan's decisions: ~faces must draw as many.
    faces_out = run(trussseg, "faces", os.path.join(org + "-seg", "00000.pcd"), "-o", os.path.join(scratch, "f.pcd"))
    faces_expected = int(faces_out.stdout.split(": ")[-1].split()[0])

    with harness.Roscore(scratch) as core:
        # The launch file resolves the node (package `trussseg` of build/ros/setup.sh) and loads the
        # sample config; the node then runs with the sample config's parameters.
        launch_env = dict(core.env, ROS_PACKAGE_PATH=os.path.join(build, "ros", "share"),
                          CMAKE_PREFIX_PATH=os.path.join(build, "ros"))
        roslaunch = ["roslaunch", "trussseg", "trussseg.launch", "input:=/test/points"]
        out = subprocess.run(roslaunch[:1] + ["--args", "/trussseg"] + roslaunch[1:], env=launch_env, capture_output=True,
                             text=True, timeout=60)
        check(out.returncode == 0 and out.stdout.split()[-2:-1] == [os.path.join(build, "ros", "lib", "trussseg",
                                                                                  "trussseg_node")],
              f"roslaunch finds trussseg_node: {out.stdout.strip()} {out.stderr.strip()}")
        out = subprocess.run(roslaunch[:1] + ["--dump-params"] + roslaunch[1:], env=launch_env, capture_output=True,
                             text=True, timeout=60)
        check(out.returncode == 0 and "/trussseg/input: /test/points" in out.stdout and
              "/trussseg/method: analytical" in out.stdout, f"the launch file loads the sample config: {out.stdout} {out.stderr}")
        # A bad parameter ends the node at start: exit code 2 and one line naming the parameter.
        # Parameters are typed by the parameter server: a wrong type is refused, a number where a
        # threshold may be one is read as that number (7: out of range), never a silent default.
        model_dir = os.path.join(sys.argv[2], "models", "pointnet-vnc")
        learned = ["_method:=learned", f"_model:={model_dir}"]
        wide = os.path.join(scratch, "wide")  # a layer no memory holds: one FATAL line, not a trace
        shutil.copytree(model_dir, wide)
        with open(os.path.join(wide, "model.json")) as f:
            meta = json.load(f)
        meta["architecture"]["global_mlp"][-1] = 2000000000
        with open(os.path.join(wide, "model.json"), "w") as f:
            json.dump(meta, f)
        for k, (params, needle) in enumerate(((["_method:=learned"], "~model: required with ~method learned"),
                                              (["_mode:=nope"], "unknown analytical mode 'nope'"),
                                              (["_points:=abc"], "~points: must be an integer, got a string"),
                                              (["_input:=5"], "~input: must be a string, got an integer"),
                                              (["_no_return:=maybe"], "~no_return: 'maybe' is not auto, nan or zero"),
                                              (["_pixel_shift_by_row:=abc"],
                                               "~pixel_shift_by_row: must be a list of integers, got 'abc'"),
                                              ([f"_sensor_metadata:={scratch}/none.json"], "none.json: no such file"),
                                              (["_method:=nope"], "~method: 'nope' is not analytical or learned"),
                                              (["_points:=5"], "~points: only for ~method learned"),
                                              (["_threshold:=true"], "~threshold: must be a string or a number, got a boolean"),
                                              ([*learned, "_threshold:=7"], "~threshold: '7' is not pr, roc or a number"),
                                              ([*learned, "_threshold:=0.5", "_votes:=2000"],
                                               "~votes: must be in [1, 1000]"),
                                              (["_method:=learned", f"_model:={wide}"],
                                               "wide/model.json: layer widths and depths must be in [1, 16384]"))):
            # (a name of its own each: private parameters stay on the parameter server)
            out = subprocess.run([node_exe, f"__name:=bad_node_{k}", *params], env=core.env, capture_output=True, text=True,
                                 timeout=60)
            lines = [line for line in (out.stdout + out.stderr).splitlines() if line.strip()]
            check(out.returncode == 2 and len(lines) == 1 and needle in lines[0],
                  f"node with {params}: exit 2 and one line naming it, got {out.returncode}: {lines}")
        # 5. configuration: --help, the sample config and the launch file name every parameter
        params = ["input", "method", "mode", "config", "no_return", "model", "threshold", "device", "precision", "points",
                  "votes", "pixel_shift_by_row", "sensor_metadata"]
        out = subprocess.run([node_exe, "--help"], env=core.env, capture_output=True, text=True, timeout=30)
        check(out.returncode == 0 and all(f"~{p}" in out.stdout for p in params), f"--help lists every parameter: {out}")
        import xml.etree.ElementTree as ET  # noqa: E402
        import yaml  # noqa: E402
        launch = ET.parse(os.path.join(sys.argv[2], "ros", "launch", "trussseg.launch")).getroot()
        check(set(params) <= {a.get("name") for a in launch.iter("arg")}, "the launch file has an argument per parameter")
        with open(os.path.join(sys.argv[2], "ros", "config", "trussseg.rviz")) as f:
            displays = {d.get("Topic"): d for d in yaml.safe_load(f)["Visualization Manager"]["Displays"]}
        check(displays.get("/trussseg/segmented", {}).get("Channel Name") == "pred" and "/trussseg/structure" in displays,
              "the rviz config shows ~segmented coloured by pred and ~structure")
        out = subprocess.run(roslaunch[:1] + ["--nodes"] + roslaunch[1:] + ["rviz:=true"], env=launch_env,
                             capture_output=True, text=True, timeout=60)
        check(out.returncode == 0 and "/trussseg_rviz" in out.stdout.split(), f"rviz:=true adds rviz: {out.stdout} {out.stderr}")
        with open(os.path.join(sys.argv[2], "ros", "config", "sample.yaml")) as f:
            check(sorted(yaml.safe_load(f)) == sorted(params), "the sample config lists every parameter")
        out = subprocess.run(roslaunch[:1] + ["--dump-params"] + roslaunch[1:] + ["mode:=hybrid", "no_return:=zero",
                             "votes:=3", "threshold:=0.5"], env=launch_env, capture_output=True, text=True, timeout=60)
        dumped = yaml.safe_load(out.stdout) if out.returncode == 0 else {}
        check({k: dumped.get("/trussseg/" + k) for k in ("mode", "no_return", "votes", "threshold", "method")} ==
              {"mode": "hybrid", "no_return": "zero", "votes": 3, "threshold": "0.5", "method": "analytical"},
              f"launch arguments reach the node's parameters: {out.stdout} {out.stderr}")
        out = subprocess.run([node_exe, "__name:=typo_node", "_moed:=hybrid", "_method:=learned"], env=core.env,
                             capture_output=True, text=True, timeout=60)
        text = out.stdout + out.stderr
        check(out.returncode == 2 and "unknown parameter ~moed" in text and "~model: required" in text,
              f"an unknown private parameter is warned about: {text}")
        rel = core.start([node_exe, "__name:=rel_node", "_input:=/rel/points", "_config:=configs/analytical/hybrid.yaml"],
                         "rel_node", env=launch_env, cwd=scratch)
        want = "method analytical/" + os.path.join(build, "ros", "share", "trussseg", "configs", "analytical", "hybrid.yaml")
        try:
            harness.wait_for(lambda: want in core.log("rel_node") or rel.poll() is not None, 30, "the start-up line")
        except TimeoutError:
            pass
        check(want in core.log("rel_node") and rel.poll() is None,
              f"a relative ~config is found in the package, and the method logged: {core.log('rel_node')}")
        harness.Roscore._kill(rel)

        run("rosparam", "load", os.path.join(sys.argv[2], "ros", "config", "sample.yaml"), "/trussseg", env=core.env)
        node = core.start([node_exe, "__name:=trussseg", "_input:=/test/points", *node_params], "node")
        os.environ.update({k: core.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_HOME", "ROS_LOG_DIR")})
        import rospy  # noqa: E402  (after the environment names our roscore)
        from sensor_msgs.msg import PointCloud2  # noqa: E402

        rospy.init_node("trussseg_node_test", anonymous=True, disable_signals=True)
        received = {"segmented": [], "structure": []}
        cv = threading.Condition()

        def keep(topic):
            def cb(msg):
                with cv:
                    received[topic].append(msg)
                    cv.notify_all()
            return cb

        pub = rospy.Publisher("/test/points", PointCloud2, queue_size=10)
        subs = [rospy.Subscriber("/trussseg/" + t, PointCloud2, keep(t), queue_size=10) for t in received]
        from visualization_msgs.msg import MarkerArray  # noqa: E402
        face_arrays = []

        def keep_faces(msg):
            with cv:
                face_arrays.append(msg)
                cv.notify_all()
        subs.append(rospy.Subscriber("/trussseg/faces", MarkerArray, keep_faces, queue_size=10))
        harness.wait_for(lambda: pub.get_num_connections() >= 1 and all(s.get_num_connections() >= 1 for s in subs)
                         or node.poll() is not None, 30, "the node to connect")
        check(node.poll() is None, "the node is running:\n" + core.log("node"))
        variant = ("learned/" + method[method.index("--model") + 1] + ":votes=1") if learned_run else "analytical/improved"
        check(f"trussseg_node: method {variant}, no returns auto" in core.log("node"), f"the method logged: {core.log('node')}")

        def send_and_receive(msg, what):
            """Publishes msg and returns (segmented, structure) with its stamp, or (None, None) after 20 s."""
            pub.publish(msg)
            def arrived():
                return all(any(m.header.stamp == msg.header.stamp for m in received[t]) for t in received)
            with cv:
                ok = cv.wait_for(arrived, timeout=20)
            check(ok, f"{what}: the node answered on both topics")
            if not ok:
                return None, None
            return tuple(next(m for m in received[t] if m.header.stamp == msg.header.stamp) for t in received)

        def dropped_lines():
            return [line for line in core.log("node").splitlines() if "dropped cloud" in line]

        def check_answer(i, msg, seg, struct, what):
            if seg is None:
                return
            check(seg.header.frame_id == msg.header.frame_id and seg.header.stamp == msg.header.stamp,
                  f"{what}: ~segmented keeps the header")
            check((seg.width, seg.height) == (msg.width, msg.height), f"{what}: ~segmented keeps width x height")
            got, sent = harness.cloud_array(seg), harness.cloud_array(msg)
            check("pred" in got.dtype.names and got.dtype.fields["pred"][0] == np.uint8, f"{what}: pred is UINT8")
            pred = got["pred"].reshape(-1)
            if learned_run:
                check("score" in got.dtype.names and got.dtype.fields["score"][0] == np.float32 and
                      np.array_equal(got["score"].reshape(-1), expected_score[i].reshape(-1)),
                      f"{what}: score equals `trussseg segment`'s")
            else:
                check("score" not in got.dtype.names, f"{what}: no score field for the analytical method")
            check(np.array_equal(pred, expected[i].reshape(-1)),
                  f"{what}: pred equals `trussseg segment` ({int((pred != expected[i].reshape(-1)).sum())} differ)")
            for name in sent.dtype.names:
                check(np.array_equal(got[name], sent[name], equal_nan=got[name].dtype.kind == "f"),
                      f"{what}: field {name} unchanged")
            s = harness.cloud_array(struct).reshape(-1)
            mask = expected[i].reshape(-1) == 1
            check(struct.height == 1 and s.size == mask.sum(), f"{what}: ~structure holds the {mask.sum()} structure points")
            if s.size == mask.sum():
                for c in ("x", "y", "z"):
                    check(np.array_equal(s[c], sent[c].reshape(-1)[mask]), f"{what}: ~structure {c} are the structure points'")

        stamp = iter(range(1000, 2000))
        # 1. valid clouds in three layouts
        f32 = [("x", "<f4", 0), ("y", "<f4", 4), ("z", "<f4", 8), ("label", "<u4", 12), ("", None, 16)]
        shuffled = [("reflectivity", "<f4", 0), ("z", "<f4", 4), ("label", "<u4", 8), ("x", "<f4", 16), ("y", "<f4", 20),
                    ("", None, 28)]
        scans[1] = harness.add_field(scans[1], "reflectivity", np.arange(scans[1].size, dtype=np.float32).reshape(scans[1].shape))
        f64 = [("x", "<f8", 0), ("y", "<f8", 8), ("z", "<f8", 16), ("label", "<u4", 24), ("", None, 32)]
        valid = [(0, harness.make_cloud(scans[0], f32, stamp=rospy.Time(next(stamp))), "organized float32"),
                 (1, harness.make_cloud(scans[1], shuffled, row_padding=12, stamp=rospy.Time(next(stamp))),
                  "organized, shuffled padded layout"),
                 (2, harness.make_cloud(scans[2], f64, stamp=rospy.Time(next(stamp))), "unorganized float64"),
                 (0, harness.make_cloud(ouster.from_scan(scans[0], "zero"), ouster.LAYOUT + [("", None, ouster.POINT_STEP)],
                                        stamp=rospy.Time(next(stamp))), "Ouster layout, zeros for no returns")]
        check((ouster.from_scan(scans[0], "zero")["range"] == 0).sum() > 1000, "the Ouster scan has no returns")
        for i, msg, what in valid:
            check_answer(i, msg, *send_and_receive(msg, what), what)
        # ~faces of the first cloud: a DELETEALL, then one CUBE per face of `trussseg faces`.
        with cv:
            cv.wait_for(lambda: any(a.markers and a.markers[0].header.stamp == valid[0][1].header.stamp
                                    for a in face_arrays), timeout=20)
        first = [a for a in face_arrays if a.markers and a.markers[0].header.stamp == valid[0][1].header.stamp]
        check(len(first) == 1, f"~faces answered the first cloud once ({len(first)})")
        if first:
            m = first[0].markers
            cubes = [k for k in m[1:] if k.type == k.CUBE and k.header.frame_id == valid[0][1].header.frame_id]
            check(m[0].action == m[0].DELETEALL and len(cubes) == len(m) - 1 == faces_expected,
                  f"~faces: {len(m) - 1} markers, {len(cubes)} cubes, `trussseg faces` found {faces_expected}")

        # 2. malformed clouds: one line each, nothing published, the next valid cloud is served
        def no_x():
            m = harness.make_cloud(scans[0], f32, stamp=rospy.Time(next(stamp)))
            m.fields[0].name = "q"
            return m, "no 'x' field"

        def short_step():
            m = harness.make_cloud(scans[0], f32, stamp=rospy.Time(next(stamp)))
            m.point_step = 12  # label (offset 12) now lies beyond it
            return m, "beyond point_step"

        def short_data():
            m = harness.make_cloud(scans[2], f64, stamp=rospy.Time(next(stamp)))
            m.data = m.data[:-1]
            return m, "data has"

        # (The reading of clouds does not depend on the method: the learned run skips this part.)
        for make in (no_x, short_step, short_data) if method[1] == "analytical" else ():
            bad, reason = make()
            before = len(dropped_lines())
            pub.publish(bad)
            try:
                harness.wait_for(lambda: len(dropped_lines()) > before, 20, "the node's log line")
            except TimeoutError as e:
                check(False, f"malformed ({reason}): {e}")
            lines = dropped_lines()[before:]
            check(len(lines) == 1 and reason in lines[0], f"malformed ({reason}): one log line naming it, got {lines}")
            i, msg, what = valid[0]
            msg.header.stamp = rospy.Time(next(stamp))
            seg, struct = send_and_receive(msg, f"valid cloud after a malformed one ({reason})")
            check_answer(i, msg, seg, struct, f"valid cloud after a malformed one ({reason})")
            check(not any(m.header.stamp == bad.header.stamp for t in received for m in received[t]),
                  f"malformed ({reason}): nothing published for it")
        check(node.poll() is None, "the node still runs after the malformed clouds")

        # 6. a staggered cloud (rows rolled by numpy alone) with ~pixel_shift_by_row: the destaggered
        # scan's decisions, in the staggered cloud's order (analytical run only).
        if method[1] == "analytical":
            pattern = [6, 2, -2, -6]
            def stagger(a):
                return np.stack([np.roll(row, -pattern[u % 4], axis=0) for u, row in enumerate(a)])
            stag_node = core.start([node_exe, "__name:=stag_node", "_input:=/stag/points",
                                    "_pixel_shift_by_row:=[6, 2, -2, -6]"], "stag_node")
            stag_got = []
            stag_pub = rospy.Publisher("/stag/points", PointCloud2, queue_size=1)

            def keep_stag(msg):
                with cv:
                    stag_got.append(msg)
                    cv.notify_all()
            stag_sub = rospy.Subscriber("/stag_node/segmented", PointCloud2, keep_stag, queue_size=1)
            harness.wait_for(lambda: stag_pub.get_num_connections() >= 1 and stag_sub.get_num_connections() >= 1
                             or stag_node.poll() is not None, 30, "the staggered node to connect")
            check("destaggering with 4 row shifts" in core.log("stag_node"), f"the shifts logged: {core.log('stag_node')}")
            stag_pub.publish(harness.make_cloud(stagger(scans[0]), f32, stamp=rospy.Time(next(stamp))))
            with cv:
                cv.wait_for(lambda: stag_got, timeout=20)
            if stag_got:
                pred = harness.cloud_array(stag_got[0])["pred"]
                want = stagger(expected[0])
                check(np.array_equal(pred.reshape(want.shape), want),
                      f"staggered cloud: the destaggered scan's decisions ({int((pred.reshape(want.shape) != want).sum())} differ)")
            else:
                check(False, f"staggered cloud: no answer: {core.log('stag_node')}")
            harness.Roscore._kill(stag_node)
        rospy.signal_shutdown("test done")

harness.finish("node test")
