"""The ROS 2 (Jazzy, rclpy from wheels) nodes over a real Fast DDS graph on loopback:
lockstep equals the in-process loop, an outside rclpy node drives the robot and reads
/odom and /tf, a goal is reached, a stop signal leaves nothing behind, bad arguments are
refused before anything starts, and a Foxglove WebSocket client receives and decodes
every channel of the live view. Each test runs in a ROS domain of its own."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from typing import Callable
from pathlib import Path

import numpy as np
import pytest

from astrocpg.ros2 import env as ros2env

def _domain() -> int:
    """A domain per test process and call, away from 0 (others' default)."""
    _domain.n = getattr(_domain, "n", 0) + 1  # type: ignore[attr-defined]
    return 10 + (os.getpid() * 7 + _domain.n) % 90  # type: ignore[attr-defined]


@pytest.fixture(scope="module", autouse=True)
def ros2_installed():
    assert ros2env.installed(), ("ROS 2 Jazzy is not installed beside the venv: run "
                                 "`bash scripts/setup_ros2.sh .venv` (make ros2)")


def outside(script: str, domain: int, timeout: float) -> subprocess.Popen:
    """An rclpy process outside astrocpg's launch, in the run's domain, on loopback."""
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(script)], env=ros2env.ros2_env(domain_id=domain),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def launch_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "astrocpg.cli", "ros2", *args], capture_output=True, text=True,
                          timeout=180, env={**os.environ, "MUJOCO_GL": "egl"})


# -- lockstep is exact, and the recorder has every tick ------------------------------------
def test_lockstep_over_ros2_equals_the_in_process_loop_and_the_bag_has_every_tick(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    from astrocpg.loop import run_walk
    from astrocpg.ros.protocol import RateSchedule
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    duration = 3.0
    # At most real time: the recorder (a Python node taking 21 topics) keeps up on a loaded
    # machine; the trajectory does not depend on the pace.
    res = run_launch2(Ros2Launch(mode="lockstep", duration_s=duration, seed=3, out_dir=str(tmp_path / "run"),
                                 quiet=True, domain_id=_domain(), record=str(tmp_path / "walk.mcap"), max_speed=1.0))
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path}"
    ref = run_walk(RateSchedule.from_spec("walk", duration), duration, seed=3)
    sim, cpg = np.load(tmp_path / "run" / "sim.npz"), np.load(tmp_path / "run" / "cpg.npz")
    assert cpg["targets"].shape == ref.targets.shape == (300, 12)
    np.testing.assert_array_equal(cpg["rates"], ref.rate_hz)
    np.testing.assert_array_equal(cpg["counts"], ref.counts)
    np.testing.assert_array_equal(sim["targets"], ref.targets)  # what arrived over ROS 2
    np.testing.assert_array_equal(sim["qpos"][1:], ref.joint_positions)
    np.testing.assert_array_equal(sim["position"][1:], ref.position)
    assert ref.counts.sum() > 0 and np.ptp(ref.targets) > 0.1
    assert sim["stamp_ns"].tolist() == [k * 10_000_000 for k in range(301)]  # /clock's ticks, exact
    # The live graph's recording: every reliable topic has every tick, decoded as sent.
    bag = tmp_path / "walk"
    files = list(bag.glob("*.mcap"))
    assert (bag / "metadata.yaml").exists() and len(files) == 1
    seen: dict[str, list] = {}
    with open(files[0], "rb") as f:
        for _s, ch, _m, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            seen.setdefault(ch.topic, []).append(msg)
    assert len(seen["/hexapod/joint_command"]) == 300 and len(seen["/clock"]) == 301 and len(seen["/tf"]) == 301
    bundle = np.array([m.position for m in seen["/hexapod/joint_command"]])
    np.testing.assert_array_equal(bundle, ref.targets)
    static = {t.child_frame_id for t in seen["/tf_static"][0].transforms}
    assert seen["/robot_description"][0].data.startswith("<?xml") and {"LF_foot", "RH_foot", "torso"} <= static
    # The senses a real hexapod has (best effort, as sensor data): the IMU and each foot's load.
    imu, feet = seen["/imu"], [seen[f"/hexapod/{leg}_foot/wrench"] for leg in ("LF", "LM", "LH", "RF", "RM", "RH")]
    assert len(imu) >= 150 and all(len(f) >= 150 for f in feet)
    q = np.array([[m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z] for m in imu])
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
    stamps = {f"{m.header.stamp.sec}.{m.header.stamp.nanosec:09d}" for m in imu}
    assert len(stamps) == len(imu)  # one IMU message per tick, stamped with the tick's time
    # standing at 5 Hz in the first second: the feet carry the robot's weight, within 15 %
    load = np.array([[m.wrench.force.z for m in f[:50]] for f in feet]).sum(axis=0)
    weight = ref.weight_N
    assert abs(float(np.median(load)) - weight) < 0.15 * weight, (np.median(load), weight)


# -- an outside rclpy node drives the robot --------------------------------------------------
DRIVER = """
import json, threading, time
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data, QoSProfile
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from tf2_msgs.msg import TFMessage
from rcl_interfaces.srv import SetParameters
from rcl_interfaces.msg import Parameter, ParameterValue, ParameterType
rclpy.init()
n = rclpy.create_node("outside_driver")
odom, tf = [], []
n.create_subscription(Odometry, "/odom", lambda m: odom.append((time.monotonic(), m.pose.pose.position.x,
                      m.pose.pose.position.y)), qos_profile_sensor_data)
n.create_subscription(TFMessage, "/tf", lambda m: tf.append([(t.header.frame_id, t.child_frame_id,
                      t.transform.translation.x) for t in m.transforms]), QoSProfile(depth=100))
pub = n.create_publisher(Twist, "/hexapod/cmd_vel", 10)
cli = n.create_client(SetParameters, "/astrocpg_cpg/set_parameters")
ex = SingleThreadedExecutor(); ex.add_node(n)
spin = threading.Thread(target=ex.spin)
spin.start()
t_end = time.monotonic() + 60
while not odom and time.monotonic() < t_end:
    time.sleep(0.05)
assert cli.wait_for_service(timeout_sec=30)
def set_gait(v):
    req = SetParameters.Request(parameters=[Parameter(name="gait", value=ParameterValue(
        type=ParameterType.PARAMETER_STRING, string_value=v))])
    r = cli.call(req, timeout_sec=10).results[0]
    return [r.successful, r.reason]
bad, good = set_gait("galloping"), set_gait("tripod")
x0, n0 = odom[-1][1], len(odom)
t0 = time.monotonic()
msg = Twist(); msg.linear.x = 0.06
while time.monotonic() - t0 < DRIVE_S:
    pub.publish(msg)
    time.sleep(0.05)
print(json.dumps({"x0": x0, "odom": odom[-1], "n_odom": len(odom) - n0, "tf": tf[-1], "n_tf": len(tf),
                  "bad": bad, "good": good}), flush=True)
ex.shutdown(timeout_sec=5)  # the node's DDS participant closed: nothing left in /dev/shm
spin.join(5)
n.destroy_node()
rclpy.shutdown()
"""


def test_an_outside_rclpy_node_drives_with_cmd_vel_and_reads_odom_and_tf(tmp_path):
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    from astrocpg.ros.processes import LaunchInterrupted, StopFlag

    dom, drive_s = _domain(), 10.0
    res: dict = {}
    stop = StopFlag()

    def launch() -> None:
        try:
            res["r"] = run_launch2(Ros2Launch(mode="paced", duration_s=60.0, drive="none",
                                              out_dir=str(tmp_path / "run"), quiet=True, domain_id=dom), stop=stop)
        except LaunchInterrupted as e:  # stopped once the outside node is done
            res["r"] = e.result  # type: ignore[attr-defined]

    t = threading.Thread(target=launch)
    t.start()
    p = outside(DRIVER.replace("DRIVE_S", str(drive_s)), dom, 120)
    out, err = p.communicate(timeout=150)
    stop.set(signal.SIGINT)
    t.join(60)
    assert p.returncode == 0, err[-3000:]
    r = res["r"]
    assert r.exit_codes.get("cpg") in (0, None) and r.exit_codes.get("sim") in (0, None) and not r.problems, \
        f"{r.exit_codes}; logs in {tmp_path}"
    d = json.loads(out.strip().splitlines()[-1])
    dx = d["odom"][1] - d["x0"]
    assert dx > 0.2, f"moved {dx:.3f} m in {drive_s:g} s of cmd_vel 0.06 m/s"
    assert abs(d["odom"][2]) < 0.1
    assert d["n_odom"] > 0.3 * drive_s * 100  # best effort: most of the 100 Hz stream arrives on loopback
    frames = {(a, b) for a, b, _x in d["tf"]}
    assert ("odom", "base_link") in frames and len(frames) == 13
    tf_x = [x for a, b, x in d["tf"] if (a, b) == ("odom", "base_link")][0]
    assert abs(tf_x - d["odom"][1]) < 0.05  # the TF tree's torso is the odometry's
    assert d["bad"][0] is False and "galloping" in d["bad"][1] and d["good"] == [True, ""]
    # paced, the callbacks (cmd_vel, the parameters above) ran in the ticking thread's waits:
    # no second Python thread to hold the interpreter lock when a tick wakes
    assert r.cpg["python_threads_while_ticking"] == 1, r.cpg


GOAL = """
import time, rclpy
from geometry_msgs.msg import PointStamped
rclpy.init(); n = rclpy.create_node("outside_goal")
pub = n.create_publisher(PointStamped, "/hexapod/goal", 10)
m = PointStamped(); m.header.frame_id = "odom"; m.point.x, m.point.y = GX, GY
t0 = time.monotonic()
try:
    while time.monotonic() - t0 < 60:
        pub.publish(m); time.sleep(0.1)
except KeyboardInterrupt:  # SIGINT from the test: close the participant, leave nothing behind
    pass
n.destroy_node()
rclpy.shutdown()
"""


def test_a_goal_from_an_outside_node_is_reached(tmp_path):
    from astrocpg.cpg.sensing import sensing_params
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    dom = _domain()
    gx, gy = 0.3, 0.1
    p = outside(GOAL.replace("GX", str(gx)).replace("GY", str(gy)), dom, 90)
    try:
        time.sleep(1.0)
        res = run_launch2(Ros2Launch(mode="lockstep", duration_s=14.0, drive="none", out_dir=str(tmp_path / "run"),
                                     quiet=True, domain_id=dom))
    finally:
        p.send_signal(signal.SIGINT)
        p.wait(10)
    assert res.ok, f"{res.exit_codes}; logs in {tmp_path}"
    pos = np.load(tmp_path / "run" / "sim.npz")["position"]
    dist = np.hypot(pos[:, 0] - gx, pos[:, 1] - gy)
    stop_m = sensing_params(None).stop_m
    assert dist[0] > 0.3 and dist.min() < stop_m + 0.03, f"closest {dist.min():.3f} m (stop at {stop_m} m)"
    assert dist[-1] < stop_m + 0.05  # and it stays there


# -- isolation and shutdown ---------------------------------------------------------------------
def _children_of(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


def _orphans(segments: set[Path]) -> set[Path]:
    """The Fast DDS segments (and their lock files) among ``segments`` that no live process
    has open or mapped: left behind. A segment of another program's live participant on
    this machine (its nodes share /dev/shm with the test's) is not the launch's to remove."""
    held: set[str] = set()
    for proc in Path("/proc").glob("[0-9]*"):
        try:
            held.update(line.split(None, 5)[5].strip() for line in (proc / "maps").read_text().splitlines()
                        if "/dev/shm/" in line)
            held.update(os.readlink(fd) for fd in (proc / "fd").iterdir())
        except (OSError, IndexError):  # gone meanwhile, or not ours to read
            continue
    return {s for s in segments if s.exists() and str(s) not in held}


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_stop_signal_stops_every_child_closes_the_bag_and_keeps_logs_in_the_run(tmp_path, sig):
    out = tmp_path / "run"
    shm = set(Path("/dev/shm").glob("fastrtps_*")) if Path("/dev/shm").is_dir() else set()
    p = subprocess.Popen([sys.executable, "-m", "astrocpg.cli", "ros2", "launch", "--duration", "60", "--out", str(out),
                          "--record", str(tmp_path / "walk.mcap"), "--domain-id", str(_domain())],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "MUJOCO_GL": "egl"})
    deadline = time.monotonic() + 90
    kids: set[int] = set()
    while time.monotonic() < deadline and not ((out / "ros_log").is_dir() and len(kids) >= 3):
        kids |= set(_children_of(p.pid))  # the recorder, the simulator, the CPG node
        assert p.poll() is None, p.communicate()[1]
        time.sleep(0.2)
    time.sleep(3.0)  # the nodes are ticking
    p.send_signal(sig)
    _out, err = p.communicate(timeout=40)
    assert p.returncode == 128 + sig, err
    assert f"stopped by {signal.Signals(sig).name}" in err and "bag closed" in err and "Traceback" not in err
    assert len(kids) >= 3
    assert not [k for k in kids if Path(f"/proc/{k}").exists()], "a child outlived the launch"
    if Path("/dev/shm").is_dir():  # nor a DDS shared-memory segment that no live process holds
        left = _orphans(set(Path("/dev/shm").glob("fastrtps_*")) - shm)
        assert not left, (sorted(p.name for p in left), err)
    assert (tmp_path / "walk" / "metadata.yaml").exists()
    logs = list((out / "ros_log").rglob("*"))
    assert any(f.is_file() for f in logs), "no ROS 2 log under the run's folder"


def test_bad_arguments_are_refused_before_anything_starts(tmp_path):
    out = tmp_path / "never"
    for args, flag in ((["launch", "--duration", "nan"], "--duration"),
                       (["launch", "--domain-id", "300"], "--domain-id"),
                       (["launch", "--record", str(tmp_path / "x.bag")], "--record"),
                       (["launch", "--mode", "paced", "--max-speed", "2"], "--max-speed"),
                       (["launch", "--gait", "gallop"], "--gait"),
                       (["launch", "--schedule", "0:-5"], "schedule"),
                       (["launch", "--live", "--live-host", "not-an-ip"], "--live-host"),
                       (["cpg", "--initial-rate", "inf"], "--initial-rate"),
                       (["sim", "--terrain", "lava"], "--terrain"),
                       (["launch", "--mode", "lockstep", "--duration", "2", "--ns", "bad name"],
                        "--ns = 'bad name' is not a ROS namespace"),
                       (["cpg", "--ns", "/robot/2d"], "--ns = '/robot/2d'"),
                       (["sim", "--ns", "a b"], "--ns = 'a b'"),
                       (["rtf", "--out", str(out), "--ns", "9lives"], "--ns = '9lives'")):
        r = launch_cli(*args, *(["--out", str(out)] if args[0] == "launch" else []))
        assert r.returncode == 2, (args, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and flag in lines[0] and r.stdout == "", (args, r.stderr)
        assert not out.exists()


# -- the live view --------------------------------------------------------------------------------
def foxglove_client(port: int, seconds: float, until: Callable[[dict[str, list]], bool] | None = None,
                    clock: dict | None = None) -> dict[str, list]:
    """Subscribe to every advertised channel and decode what arrives (ROS 2 CDR), for
    `seconds` or, with ``until``, until it says enough has arrived (at most `seconds`);
    ``clock["s"]``: how long it listened after subscribing."""
    import asyncio
    import struct

    import websockets
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)

    async def run() -> dict[str, list]:
        got: dict[str, list] = {}
        sub: dict[int, dict] = {}
        async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                                      max_size=None) as ws:
            end = time.monotonic() + seconds
            t_sub = None
            while time.monotonic() < end:
                if until is not None and t_sub is not None and until(got):
                    break
                try:
                    m = await asyncio.wait_for(ws.recv(), 0.5)
                except asyncio.TimeoutError:
                    continue
                if isinstance(m, str):
                    j = json.loads(m)
                    if j.get("op") == "advertise":
                        subs = []
                        for c in j["channels"]:
                            assert c["encoding"] == "cdr" and c["schemaEncoding"] == "ros2msg", c
                            sid = len(sub) + 1
                            sub[sid] = c
                            got.setdefault(c["topic"], [])
                            subs.append({"id": sid, "channelId": c["id"]})
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                        t_sub = time.monotonic() if t_sub is None else t_sub
                elif m[0] == 1:  # message data: opcode, subscription id, log time, payload
                    sid = struct.unpack_from("<I", m, 1)[0]
                    c = sub[sid]
                    got[c["topic"]].append(ts.deserialize_cdr(bytes(m[13:]), c["schemaName"]))
            if clock is not None:
                clock["s"] = time.monotonic() - (t_sub if t_sub is not None else end - seconds)
        return got

    return asyncio.run(run())


def test_the_ros2_launch_live_view_serves_every_channel_to_a_foxglove_client(tmp_path):
    from astrocpg.ros2.live import channel_types
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    port = 20000 + os.getpid() % 20000
    res: dict = {}
    t = threading.Thread(target=lambda: res.update(r=run_launch2(Ros2Launch(
        mode="lockstep", duration_s=12.0, max_speed=1.0, schedule="30", out_dir=str(tmp_path / "run"), quiet=True,
        domain_id=_domain(), live=True, live_port=port))))
    t.start()
    ready = tmp_path / "run" / "live.ready"
    deadline = time.monotonic() + 60
    while not ready.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    listened: dict = {}
    # until every channel has spoken, 100 commands came and a raster shows a spike (the motor
    # neurons spike at 30 Hz), however slowly a loaded machine runs the lockstep
    got = foxglove_client(port, 90.0, lambda g: bool(g) and all(g.values()) and len(g["/hexapod/joint_command"]) >= 100
                          and any(i.data.any() for i in g["/hexapod/spike_raster"]), listened)
    t.join(120)
    assert res["r"].ok, res["r"].exit_codes
    assert set(got) == set(channel_types("/hexapod")), set(got)
    assert all(got[c] for c in got), {c: len(v) for c, v in got.items()}
    n = len(got["/hexapod/joint_command"])
    assert 100 <= n <= 100 * listened["s"] + 30, (n, listened)  # never ahead of real time (max speed 1)
    assert got["/robot_description"][0].data.startswith("<?xml")
    assert {t.child_frame_id for t in got["/tf"][-1].transforms} >= {"base_link", "LF_coxa_link", "RH_tibia_link"}
    img = got["/hexapod/spike_raster"][-1]
    assert (img.height, img.width, img.encoding) == (24, 200, "mono8")
    assert any(i.data.reshape(24, 200).max(axis=1).sum() > 0 for i in got["/hexapod/spike_raster"])
    assert len(got["/hexapod/motor_spike_counts"][-1].data) == 24
    assert list(got["/joint_states"][-1].name)[:2] == ["LF_coxa", "LF_tibia"]


def test_walk_live_serves_the_in_process_run_paced_to_real_time(tmp_path):
    port = 40000 + os.getpid() % 20000
    p = subprocess.Popen([sys.executable, "-m", "astrocpg.cli", "walk", "--duration", "8", "--schedule", "0:30",
                          "--out", str(tmp_path / "walk"), "--live", "--live-port", str(port)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "MUJOCO_GL": "egl"})
    try:
        assert p.stdout is not None
        line = p.stdout.readline()
        assert "ws://127.0.0.1" in line, line
        listened: dict = {}
        # until every channel has spoken, 100 TF messages came, a raster shows a spike and
        # the torso has moved 1 cm forward, however slowly a loaded machine runs the walk
        got = foxglove_client(port, 60.0, lambda g: bool(g) and all(g.values()) and len(g["/tf"]) >= 100
                              and any(i.data.any() for i in g["/hexapod/spike_raster"])
                              and g["/odom"][-1].pose.pose.position.x - g["/odom"][0].pose.pose.position.x > 0.01,
                              listened)
    finally:
        p.communicate(timeout=60)
    assert p.returncode == 0
    from astrocpg.ros2.live import channel_types

    assert set(got) == set(channel_types("/hexapod")) and all(got[c] for c in got), {c: len(v) for c, v in got.items()}
    n = len(got["/tf"])
    assert 100 <= n <= 100 * listened["s"] + 20, (n, listened)  # paced to real time: never ahead of the wall clock
    x = [o.pose.pose.position.x for o in got["/odom"]]
    assert x[-1] > x[0] + 0.01  # it walks
    assert {r.data for r in got["/hexapod/applied_input_rate"]} == {30.0}
    img = got["/hexapod/spike_raster"][-1]
    assert (img.height, img.width) == (24, 200)
    assert any(i.data.reshape(24, 200).max(axis=1).sum() > 0 for i in got["/hexapod/spike_raster"])
    assert sum(sum(c.data) for c in got["/hexapod/motor_spike_counts"]) > 0  # the motor neurons spike at 30 Hz
    assert {t.child_frame_id for t in got["/tf"][-1].transforms} >= {"base_link", "LF_coxa_link", "RH_tibia_link"}


@pytest.mark.parametrize("host", ["8.8.8.8", "192.0.2.1"])
def test_walk_live_on_an_address_not_of_this_machine_is_one_line(tmp_path, capsys, host):
    """The live view cannot bind: one line naming --live-host, exit 2, no output folder."""
    from astrocpg.cli import main

    out = tmp_path / "never"
    assert main(["walk", "--duration", "1", "--no-progress", "--live", "--live-host", host, "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--live-host = {host!r} cannot serve the live view on port 8765" in lines[0], lines
    assert not out.exists()


def test_walk_live_on_a_port_in_use_names_the_port(tmp_path, capsys):
    """Another program holds the port (a second live view): one line naming --live-port, exit 2,
    no output folder."""
    import socket

    from astrocpg.cli import main

    import foxglove  # noqa: F401  (the test extra installs it: a missing one fails here, not skips)
    held = socket.socket()
    held.bind(("127.0.0.1", 0))
    held.listen()
    port = held.getsockname()[1]
    try:
        out = tmp_path / "never"
        assert main(["walk", "--duration", "1", "--no-progress", "--live", "--live-port", str(port),
                     "--out", str(out)]) == 2
    finally:
        held.close()
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--live-port = {port} is in use on 127.0.0.1: " in lines[0], lines
    assert not out.exists()


@pytest.mark.parametrize("mod", ["foxglove", "rosbags"])
def test_walk_live_without_the_live_extra_is_one_line(tmp_path, mod):
    """`pip install astrocpg` has no foxglove-sdk: --live names the extra and its pip command, exit 2."""
    code = ("import sys\n"
            "class Block:\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            f"        if name.split('.')[0] == {mod!r}:\n"
            "            raise ModuleNotFoundError(name)\n"
            "sys.meta_path.insert(0, Block())\n"
            "from astrocpg.cli import main\n"
            f"sys.exit(main(['walk', '--duration', '1', '--live', '--out', {str(tmp_path / 'never')!r}]))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "MUJOCO_GL": "egl"})
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "--live" in lines[0] and "pip install 'astrocpg[live]'" in lines[0], lines[0]
    assert not (tmp_path / "never").exists() and r.stdout == ""
