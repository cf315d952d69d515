"""The ROS tools around a run, over a real roscore (marker `ros`): the TF tree from the
simulator and Debian's robot_state_publisher read with tf2_ros, RViz under Xvfb, a ROS 2
bag of a lockstep launch, clean shutdown on a signal, loopback and isolation, and bad
arguments refused before anything starts."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from astrocpg.robot import JOINT_NAMES, LEG_NAMES
from astrocpg.ros.master import loopback_env, master_up

pytestmark = pytest.mark.ros


def wait_for(pred, timeout: float, what: str, interval: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def stamp_ns(stamp) -> int:
    return int(stamp.secs) * 1_000_000_000 + int(stamp.nsecs)


# -- TF: odom -> base_link from the simulator, the legs from robot_state_publisher ----------
@pytest.fixture(scope="module")
def tf_run(node, roscore, tmp_path_factory):
    """A 3 s lockstep launch on the session's master (--master), a tf2_ros listener and a
    record of which transforms arrived; also a ROS 2 bag of the run."""
    import tf2_ros
    from tf2_msgs.msg import TFMessage

    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    rospy = node
    buf = tf2_ros.Buffer(cache_time=rospy.Duration(3600))
    listener = tf2_ros.TransformListener(buf)
    seen: dict[str, set[int]] = {}
    lock = threading.Lock()

    def on_tf(msg):
        with lock:
            for t in msg.transforms:
                seen.setdefault(t.child_frame_id, set()).add(stamp_ns(t.header.stamp))

    sub = rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=10000)
    out = tmp_path_factory.mktemp("tf")
    res = run_launch(Ros1Launch(mode="lockstep", duration_s=3.0, schedule="0:30", seed=2, out_dir=str(out / "logs"),
                                master=roscore.uri, record=str(out / "run.mcap"), quiet=True))
    time.sleep(0.5)  # the last TF messages in flight
    sub.unregister()
    del listener
    assert res.ok, f"exit codes {res.exit_codes}, problems {res.problems}; logs in {out}"
    return res, buf, seen, out


def test_tf_reaches_every_foot_where_the_simulator_has_it(tf_run, node):
    rospy = node
    res, buf, seen, out = tf_run
    sim = np.load(out / "logs" / "sim.npz")
    stamps, feet = sim["stamp_ns"], sim["feet"]
    assert len(stamps) == 301 and feet.shape == (301, 6, 3)
    moving = [f"{leg}_{j}_link" for leg in LEG_NAMES for j in ("coxa", "tibia")]
    # Every tick the simulator published has its odom -> base_link on /tf.
    assert set(stamps.tolist()) <= seen["base_link"]
    # robot_state_publisher turns joint states into TF (its publish_frequency is set
    # above 100 Hz); compare every tick for which all of the legs' transforms arrived.
    complete = [k for k, s in enumerate(stamps) if all(int(s) in seen.get(f, ()) for f in moving)]
    assert len(complete) >= 10 and complete[-1] == len(stamps) - 1, f"{len(complete)} complete ticks"
    worst = 0.0
    for k in complete:
        for i, leg in enumerate(LEG_NAMES):
            t = buf.lookup_transform("odom", f"{leg}_foot", rospy.Time(0, int(stamps[k]))).transform.translation
            worst = max(worst, float(np.linalg.norm(np.array([t.x, t.y, t.z]) - feet[k, i])))
    assert worst < 1e-3, f"worst foot error {worst * 1e3:.3f} mm over {len(complete)} ticks"
    # the robot walked: the feet moved in odom
    assert np.linalg.norm(feet[-1] - feet[0], axis=1).max() > 0.02


def test_the_ros2_bag_of_a_lockstep_launch_is_the_in_process_walk(tf_run):
    """`ros launch --record FILE.mcap` writes a rosbag2 (MCAP) with every tick; in lockstep
    the joint states are bit for bit those of the in-process loop."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk
    from astrocpg.ros.bag2 import mcap_file

    res, _, _, out = tf_run
    assert res.bag_format == "ros2" and Path(res.bag) == out / "run"
    ref = run_walk(RateSchedule.from_spec("0:30", 3.0), 3.0, seed=2)
    js, rates = [], []
    with open(mcap_file(out / "run"), "rb") as fh:
        for _s, ch, msg, ros in make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            if ch.topic == "/joint_states":
                js.append((msg.log_time, list(ros.position)))
            elif ch.topic == "/hexapod/applied_input_rate":
                rates.append(ros.data)
    assert len(js) == len(ref.time_s) == 300
    np.testing.assert_array_equal([t for t, _ in js], np.rint(ref.time_s * 1e9).astype(np.int64))
    np.testing.assert_array_equal(np.array([p for _, p in js]), ref.joint_positions)
    np.testing.assert_array_equal(rates, ref.rate_hz)


# -- RViz under Xvfb ------------------------------------------------------------------------
def robot_pixels(img: np.ndarray) -> np.ndarray:
    """Pixels of the robot's legs (orange) and torso (blue), lit or shaded."""
    r, g, b = (img[..., i].astype(int) for i in range(3))
    orange = (r > 120) & (r - b > 80) & (g > 50) & (g < r)
    blue = (b > 90) & (b - r > 50) & (g < b)
    return orange | blue


def test_rviz_draws_the_robot_walking(node, roscore, tmp_path, monkeypatch):
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch
    from astrocpg.ros.viz import Xvfb, read_png, screenshot
    from rosgraph_msgs.msg import Clock

    rospy = node
    clock = {"t": -1.0}
    sub = rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__("t", m.clock.to_sec()), queue_size=10)
    result: dict = {}
    with Xvfb() as x:
        monkeypatch.setenv("DISPLAY", x.display)

        def launch():
            try:
                result["res"] = run_launch(Ros1Launch(
                    mode="lockstep", duration_s=8.0, schedule="0:30", out_dir=str(tmp_path / "run"),
                    master=roscore.uri, rviz=True, rviz_linger_s=5.0, max_speed=1.0, quiet=True))
            except BaseException as e:  # pragma: no cover - reported below
                result["error"] = e

        th = threading.Thread(target=launch, daemon=True)
        th.start()
        shots = {}
        for label, at in (("early", 1.5), ("late", 7.5)):
            wait_for(lambda: clock["t"] >= at or not th.is_alive(), 300, f"simulated time {at} s")
            assert th.is_alive(), result
            time.sleep(1.0)  # RViz draws at 30 fps
            shots[label] = read_png(screenshot(x.display, tmp_path / f"{label}.png"))
        th.join(120)
        sub.unregister()
    assert not th.is_alive() and "error" not in result, result
    res = result["res"]
    assert res.ok, f"{res.exit_codes} {res.problems}; logs in {tmp_path / 'run'}"
    early, late = shots["early"], shots["late"]
    for img in (early, late):
        assert img.shape == (768, 1024, 3)
        assert img.std() > 20, "a blank screenshot"
        assert robot_pixels(img).sum() > 500, "no robot in the picture"
    # the robot walked between the two pictures: it is drawn elsewhere
    moved = (robot_pixels(early) != robot_pixels(late)).sum()
    assert moved > 200, f"only {moved} robot pixels changed"
    ys, xs = np.nonzero(robot_pixels(early))
    ye, xe = np.nonzero(robot_pixels(late))
    assert np.hypot(xe.mean() - xs.mean(), ye.mean() - ys.mean()) > 5


# -- clean shutdown on a signal, loopback, isolation ------------------------------------------
def descendants(pid: int) -> dict[int, str]:
    """Live descendants of `pid` (pid -> command line), through every process group."""
    children: dict[int, list[int]] = {}
    cmd: dict[int, str] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            fields = stat[stat.rindex(")") + 2:].split()
            if fields[0] == "Z":
                continue
            children.setdefault(int(fields[1]), []).append(int(d.name))
            cmd[int(d.name)] = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except (OSError, ValueError):
            continue
    out, todo = {}, [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out[c] = cmd.get(c, "")
            todo.append(c)
    return out


def alive(pid: int) -> bool:
    try:
        return (Path("/proc") / str(pid) / "stat").read_text().split(") ")[1][0] != "Z"
    except (OSError, IndexError):
        return False


def listening_sockets(pid: int) -> list[str]:
    """Local addresses (hex IP) of each TCP socket `pid` listens on, one entry a socket."""
    out: list[str] = []
    inodes = set()
    try:
        for fd in (Path("/proc") / str(pid) / "fd").iterdir():
            m = re.match(r"socket:\[(\d+)\]", os.readlink(fd))
            if m:
                inodes.add(m.group(1))
    except OSError:
        return out
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:
                out.append(f[1].rsplit(":", 1)[0])
    return out


def listening_addresses(pids) -> set[str]:
    """Local addresses (hex IP) of the TCP sockets these processes listen on."""
    inodes = set()
    for pid in pids:
        try:
            for fd in (Path("/proc") / str(pid) / "fd").iterdir():
                m = re.match(r"socket:\[(\d+)\]", os.readlink(fd))
                if m:
                    inodes.add(m.group(1))
        except OSError:
            continue
    addrs = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:  # LISTEN
                addrs.add(f[1].rsplit(":", 1)[0])
    return addrs


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_a_signal_stops_a_recording_launch_and_leaves_nothing(roscore, tmp_path, sig):
    bag = tmp_path / "walk.bag"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    # An inherited ROS_IP of a LAN address and a master at ROS_MASTER_URI that the launch
    # did not start: neither is used.
    env = dict(loopback_env(master_uri=roscore.uri), ROS_IP="10.255.255.1", TMPDIR=str(tmp))
    out = open(tmp_path / "launch.out", "w")
    p = subprocess.Popen([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "paced", "--duration", "120",
                          "--schedule", "0:30", "--record", str(bag)], env=env, stdout=out, stderr=subprocess.STDOUT,
                         stdin=subprocess.DEVNULL)
    out.close()
    try:
        text = lambda: (tmp_path / "launch.out").read_text(errors="replace")  # noqa: E731
        wait_for(lambda: "ROS master started" in text() or p.poll() is not None, 120, "the launch's roscore")
        m = re.search(r"ROS master started at (http://[\d.]+:(\d+))", text())
        assert m, text()
        uri, port = m.group(1), int(m.group(2))
        assert port != int(roscore.uri.rstrip("/").rsplit(":", 1)[1]), "it used a master it did not start"
        assert "not using it" in text()
        active = Path(str(bag) + ".active")
        wait_for(lambda: (active.exists() and active.stat().st_size > 50_000) or p.poll() is not None, 180,
                 "the bag to fill")
        assert p.poll() is None, text()
        wanted = ("roscore", "rosmaster", "astrocpg ros sim", "astrocpg ros cpg", "astrocpg ros drive",
                  "rosbag record", "robot_state_publisher")
        wait_for(lambda: all(w in " ".join(descendants(p.pid).values()) for w in wanted) or p.poll() is not None,
                 120, f"all of {wanted}")
        assert p.poll() is None, text()
        kids = descendants(p.pid)
        # loopback: the master and every node of ours listen on 127.0.0.1 only. Debian's
        # roscpp tools (rosout, rosbag's recorder, robot_state_publisher) bind their
        # XML-RPC server to every interface (xmlrpcpp has no bind address; docs/ros.md):
        # that one socket each is the only exception.
        loop = {"0100007F", "0000000000000000FFFF00000100007F"}
        for pid, cmd in kids.items():
            addrs = listening_addresses([pid])
            if cmd.split()[0].rsplit("/", 1)[-1] in ("rosout", "record", "robot_state_publisher"):
                assert len(addrs_all := listening_sockets(pid)) >= 2 and sum(a not in loop for a in addrs_all) <= 1, \
                    (cmd, addrs_all)
            else:
                assert addrs <= loop, (cmd, addrs)
        assert master_up(uri)
        p.send_signal(sig)
        rc = p.wait(30)
    finally:
        if p.poll() is None:  # a failed check above: still stop the run
            p.terminate()
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    assert rc == 128 + sig, text()
    assert f"stopped by {signal.Signals(sig).name}" in text() and "stopped every process" in text()
    left = [f"{pid}: {c}" for pid, c in kids.items() if alive(pid)]
    assert left == [], left
    assert not master_up(uri)
    assert master_up(roscore.uri)  # the session's master is untouched
    assert not active.exists()
    info = subprocess.run(["rosbag", "info", str(bag)], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    assert "/joint_states" in info.stdout and "/tf" in info.stdout
    assert list(tmp.iterdir()) == []  # its temporary folder (and the ROS logs in it) removed


def test_sigterm_stops_ros_rtf_and_leaves_nothing(roscore, tmp_path):
    out = tmp_path / "rtf"
    log = open(tmp_path / "rtf.out", "w")
    p = subprocess.Popen([sys.executable, "-m", "astrocpg", "ros", "rtf", "--duration", "120", "--lockstep-duration", "0",
                          "--out", str(out)], env=loopback_env(master_uri=roscore.uri), stdout=log,
                         stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    log.close()
    wanted = ("roscore", "astrocpg ros sim", "astrocpg ros cpg", "astrocpg ros drive")
    try:
        wait_for(lambda: all(w in " ".join(descendants(p.pid).values()) for w in wanted) or p.poll() is not None,
                 120, f"all of {wanted}")
        assert p.poll() is None, (tmp_path / "rtf.out").read_text()
        kids = descendants(p.pid)
        p.send_signal(signal.SIGTERM)
        rc = p.wait(30)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    text = (tmp_path / "rtf.out").read_text()
    assert rc == 128 + signal.SIGTERM, text
    assert "astrocpg ros rtf: stopped by SIGTERM" in text
    assert [c for pid, c in kids.items() if alive(pid)] == [], text
    assert not (out / "summary.json").exists()
    assert master_up(roscore.uri)


def test_a_killed_launcher_still_leaves_nothing_running(roscore, tmp_path):
    """SIGKILL: the launcher cannot clean up, the kernel tells each child (PR_SET_PDEATHSIG)."""
    bag = tmp_path / "walk.bag"
    log = open(tmp_path / "launch.out", "w")
    p = subprocess.Popen([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "paced", "--duration", "120",
                          "--schedule", "0:30", "--record", str(bag), "--out", str(tmp_path / "out")],
                         env=loopback_env(master_uri=roscore.uri), stdout=log, stderr=subprocess.STDOUT,
                         stdin=subprocess.DEVNULL)
    log.close()
    wanted = ("roscore", "astrocpg ros sim", "astrocpg ros cpg", "rosbag record", "robot_state_publisher")
    try:
        wait_for(lambda: all(w in " ".join(descendants(p.pid).values()) for w in wanted) or p.poll() is not None,
                 120, f"all of {wanted}")
        active = Path(str(bag) + ".active")
        wait_for(lambda: active.exists() and active.stat().st_size > 50_000, 120, "the bag to fill")
        kids = descendants(p.pid)
    finally:
        p.kill()
        p.wait()
    wait_for(lambda: not any(alive(pid) for pid in kids), 30, "every child of the killed launcher to stop")
    wait_for(lambda: bag.exists() and not active.exists(), 30, "the recorder to close the bag")
    info = subprocess.run(["rosbag", "info", str(bag)], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    assert master_up(roscore.uri)


def test_ros_logs_go_to_the_output_folder(roscore, tmp_path):
    """(On a rough terrain: the simulator node takes --terrain.)"""
    r = subprocess.run([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "lockstep", "--duration", "0.5",
                        "--terrain", "rough:10", "--out", str(tmp_path / "out")], env=loopback_env(),
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    import json

    assert json.loads((tmp_path / "out" / "sim.json").read_text())["terrain"] == "rough:10"
    logs = list((tmp_path / "out" / "ros_log").rglob("*.log"))
    assert any(f.name == "master.log" for f in logs), logs
    assert any(f.name == "roscore.log" for f in logs), logs
    assert "held an earlier run's results" not in r.stderr
    again = subprocess.run([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "lockstep", "--duration", "0.5",
                            "--out", str(tmp_path / "out")], env=loopback_env(), capture_output=True, text=True,
                           timeout=180)
    assert again.returncode == 0, again.stdout + again.stderr
    assert json.loads((tmp_path / "out" / "sim.json").read_text())["terrain"] == "flat"  # this run's summary
    assert f"note: {str(tmp_path / 'out')!r} held an earlier run's results: this run's files replaced them" \
        in again.stderr, again.stderr  # a reused folder is said to be one, as every command's is


# -- bad arguments: one line, exit status 2, nothing started ----------------------------------
@pytest.mark.parametrize("argv, flag", [
    (["sim", "--duration", "inf"], "--duration"),
    (["sim", "--duration", "nan"], "--duration"),
    (["cpg", "--duration", "inf"], "--duration"),
    (["cpg", "--duration", "-1"], "--duration"),
    (["drive", "--duration", "nan"], "--duration"),
    (["sim", "--ros-ip", "not-an-ip"], "--ros-ip"),
    (["cpg", "--initial-rate", "nan"], "--initial-rate"),
    (["cpg", "--seed", "-3"], "--seed"),
    (["sim", "--timeout", "0"], "--timeout"),
    (["drive", "--schedule", "bogus"], "--schedule"),
    (["sim", "--terrain", "lava:3"], "--terrain"),
    (["launch", "--terrain", "slope:x"], "--terrain"),
    (["launch", "--duration", "inf"], "--duration"),
    (["launch", "--duration", "nan"], "--duration"),
    (["launch", "--record", "x.txt"], "--record"),
    (["launch", "--master", "localhost"], "--master"),
    (["launch", "--ros-ip", "300.1.1.1"], "--ros-ip"),
    (["launch", "--mode", "paced", "--max-speed", "2"], "--max-speed"),
    (["rtf", "--out", "X", "--duration", "inf"], "--duration"),
    (["launch", "--duration", "2", "--ns", "bad name"], "--ns = 'bad name' is not a ROS namespace"),
    (["cpg", "--ns", "9lives"], "--ns = '9lives'"),
    (["sim", "--ns", "a-b"], "--ns = 'a-b'"),
    (["drive", "--ns", "/a//b"], "--ns = '/a//b'"),
    (["rtf", "--out", "X", "--ns", "bad name"], "--ns = 'bad name'"),
])
def test_bad_arguments_are_one_line_and_exit_2(tmp_path, argv, flag):
    argv = [a.replace("X", str(tmp_path / "rtf")) for a in argv]
    env = dict(loopback_env(master_uri="http://127.0.0.1:11577"), TMPDIR=str(tmp_path))
    r = subprocess.run([sys.executable, "-m", "astrocpg", "ros", *argv], env=env, capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and "Traceback" not in r.stderr, r.stderr
    assert not master_up("http://127.0.0.1:11577")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_rviz_without_a_display_is_refused(tmp_path):
    env = {k: v for k, v in loopback_env(master_uri="http://127.0.0.1:11578").items() if k != "DISPLAY"}
    r = subprocess.run([sys.executable, "-m", "astrocpg", "ros", "launch", "--rviz", "--duration", "1"], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--rviz" in r.stderr and "DISPLAY" in r.stderr, r.stderr
    assert not master_up("http://127.0.0.1:11578")


def test_urdf_command_writes_the_shipped_urdf(tmp_path):
    from astrocpg.robot.urdf import URDF_PATH

    f = tmp_path / "hexapod.urdf"
    r = subprocess.run([sys.executable, "-m", "astrocpg.cli", "ros", "urdf", "--out", str(f)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f.read_text() == URDF_PATH.read_text()
    assert all(f'<joint name="{j}" type="revolute">' in f.read_text() for j in JOINT_NAMES)
