"""The ROS interface against a real roscore and real rospy nodes (marker `ros`).

`make test` starts the roscore (scripts/with_roscore.sh); run alone, these tests start
one themselves on loopback. They never skip: without rospy they fail with the setup
command.
"""

from __future__ import annotations

import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import xmlrpc.client
from pathlib import Path

import numpy as np
import pytest

from astrocpg.ros.master import (Roscore, loopback_env, master_proxy, master_up,
                                 stop_process_group)

pytestmark = pytest.mark.ros
REPO = Path(__file__).resolve().parents[1]


# -- helpers (the roscore and node fixtures are in conftest.py) --------------------------
def spawn(kind: str, *args: str, log: Path, env: dict | None = None) -> subprocess.Popen:
    fh = open(log, "w")
    try:
        return subprocess.Popen([sys.executable, "-m", "astrocpg", "ros", kind, *args],
                                env=env or loopback_env(), stdout=fh, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
    finally:
        fh.close()


def wait_for(pred, timeout: float, what: str, interval: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def our_processes(marker: str = "") -> list[str]:
    """Command lines of live processes started by the ROS layer (nodes, recorder, roscore),
    only those naming `marker` (a test's folder) if given: other runs on the machine are
    not this test's."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (d / "stat").read_text().split()[2]
        except OSError:
            continue
        if state != "Z" and ("astrocpg ros" in cmd or "rosbag record" in cmd or "astrocpg_record" in cmd
                             or "roscore" in cmd or "rosmaster" in cmd) and marker in cmd:
            out.append(cmd)
    return out


def count(log: Path, text: str) -> int:
    return log.read_text(errors="replace").count(text)


# -- the two nodes walk the robot; paced timing -----------------------------------------
@pytest.fixture(scope="module")
def paced_run(roscore, tmp_path_factory):
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    out = tmp_path_factory.mktemp("paced")
    res = run_launch(Ros1Launch(mode="paced", duration_s=30.0, schedule="0:30", out_dir=str(out), quiet=True,
                                realtime=True))
    assert res.ok, f"exit codes {res.exit_codes}; logs in {out}"
    return res


def test_paced_nodes_walk_the_robot_forward(paced_run):
    sim = paced_run.sim
    x, y, _ = sim["final_position"]
    assert not sim["fallen"]
    assert x > 1.0, f"the robot moved only {x:.3f} m forward in a 30 s paced run at 30 Hz"
    assert abs(y) < 0.5 * x
    traj = np.load(paced_run.out_dir / "sim.npz")
    assert np.all(np.isfinite(traj["qpos"])) and traj["qpos"].shape[1] == 12


def test_paced_run_ticks_in_order_and_reports_its_timing(paced_run):
    """Behaviour, not speed (the figures are the rtf command's, docs/ros.md): 3000
    iterations in order, each timed, the misses counted and named, and the simulator
    applying only commanded targets, the last ones included."""
    c = paced_run.cpg
    assert c["iterations"] == c["ticks"] == 3000
    assert c["stop_reason"] == "done" and c["exit_code"] == 0 and c["mode"] == "paced"
    st = np.load(paced_run.out_dir / "cpg_stats.npz")
    assert st["exec_s"].shape == st["start_s"].shape == (3000,)
    assert np.all(np.isfinite(st["exec_s"])) and np.all(st["exec_s"] > 0)
    assert np.all(np.diff(st["start_s"]) > 0)  # one iteration after the other
    misses = c["miss_iterations"]
    assert isinstance(c["deadline_misses"], int) and len(misses) == min(c["deadline_misses"], 100)
    assert misses == sorted(set(misses)) and all(0 <= i < 3000 for i in misses)
    assert all(np.isfinite(c[k]) for k in ("p50_ms", "p99_ms", "max_ms", "real_time_factor"))
    # Every target the simulator applied was commanded (or the initial 0), and the last
    # command of each joint reached it.
    cmd = np.load(paced_run.out_dir / "cpg.npz")["targets"]
    applied = np.load(paced_run.out_dir / "sim.npz")["targets"]
    for j in range(12):
        assert np.all(np.isin(applied[:, j], np.append(cmd[:, j], 0.0))), j
        assert applied[-1, j] == cmd[-1, j], j


# -- lockstep is exact --------------------------------------------------------------------
def test_lockstep_over_ros_equals_the_in_process_loop(roscore, tmp_path):
    from astrocpg.loop import run_walk
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch
    from astrocpg.ros.protocol import RateSchedule

    duration = 4.0
    res = run_launch(Ros1Launch(mode="lockstep", duration_s=duration, schedule="walk", seed=3,
                                out_dir=str(tmp_path), quiet=True))
    assert res.ok, f"exit codes {res.exit_codes}; logs in {tmp_path}"
    ref = run_walk(RateSchedule.from_spec("walk", duration), duration, seed=3)
    sim, cpg = np.load(tmp_path / "sim.npz"), np.load(tmp_path / "cpg.npz")
    assert cpg["targets"].shape == ref.targets.shape == (400, 12)
    np.testing.assert_array_equal(cpg["rates"], ref.rate_hz)
    np.testing.assert_array_equal(cpg["counts"], ref.counts)
    np.testing.assert_array_equal(cpg["targets"], ref.targets)
    np.testing.assert_array_equal(sim["targets"], ref.targets)          # what arrived over ROS
    np.testing.assert_array_equal(sim["qpos"][1:], ref.joint_positions)  # the joint trajectory
    np.testing.assert_array_equal(sim["position"][1:], ref.position)
    assert ref.counts.sum() > 0 and np.ptp(ref.targets) > 0.1  # it did walk


# -- the start of a lockstep run -----------------------------------------------------------
def lookup_node(name: str) -> str | None:
    code, _msg, api = master_proxy(timeout=2.0).lookupNode("/astrocpg_test_lookup", name)
    return api if code == 1 else None


def lockstep_reference(duration: float, seed: int):
    from astrocpg.loop import run_walk
    from astrocpg.ros.protocol import RateSchedule

    return run_walk(RateSchedule.from_spec("walk", duration), duration, seed=seed)


@pytest.mark.parametrize("first", ["sim", "cpg"])
def test_lockstep_peer_that_starts_late_still_gives_the_exact_run(roscore, tmp_path, first):
    """The per-tick timeout (here 2 s) does not run before the peer has connected: a peer
    that starts 6 s late still gives the exact run, whichever node starts first."""
    from astrocpg.ros.protocol import RateSchedule

    duration, seed, ns = 1.0, 5, f"/late_{first}"
    logs = {k: tmp_path / f"{k}.log" for k in ("sim", "cpg")}
    args = {"sim": ["--ns", ns, "--mode", "lockstep", "--duration", str(duration), "--timeout", "2",
                    "--log", str(tmp_path / "sim.npz")],
            "cpg": ["--ns", ns, "--mode", "lockstep", "--duration", str(duration), "--timeout", "2",
                    "--seed", str(seed), "--schedule", RateSchedule.from_spec("walk", duration).spec(),
                    "--log", str(tmp_path / "cpg.npz")]}
    second = "cpg" if first == "sim" else "sim"
    procs = {first: spawn(first, *args[first], log=logs[first])}
    try:
        wait_for(lambda: count(logs[first], "lockstep mode"), 60, f"the {first} node up")
        time.sleep(6.0)
        assert procs[first].poll() is None, logs[first].read_text()
        procs[second] = spawn(second, *args[second], log=logs[second])
        codes = {k: p.wait(120) for k, p in procs.items()}
    finally:
        for p in procs.values():
            stop_process_group(p, timeout=5)
    assert codes == {"sim": 0, "cpg": 0}, (codes, logs["sim"].read_text(), logs["cpg"].read_text())
    ref = lockstep_reference(duration, seed)
    sim, cpg = np.load(tmp_path / "sim.npz"), np.load(tmp_path / "cpg.npz")
    np.testing.assert_array_equal(cpg["targets"], ref.targets)
    np.testing.assert_array_equal(sim["targets"], ref.targets)
    np.testing.assert_array_equal(sim["qpos"][1:], ref.joint_positions)
    for k, log in logs.items():
        text = log.read_text()
        assert text.count("connected to /astrocpg_") == 1 and "Traceback" not in text, (k, text)
    # Both exited cleanly, and the master forgot them (rospy alone leaves an entry).
    assert lookup_node("/astrocpg_sim") is None and lookup_node("/astrocpg_cpg") is None


def test_lockstep_peer_that_never_comes_is_a_named_startup_error(roscore, tmp_path):
    log = tmp_path / "sim.log"
    t0 = time.monotonic()
    sim = spawn("sim", "--ns", "/nopeer", "--mode", "lockstep", "--duration", "1", "--timeout", "1",
                "--startup-timeout", "4", log=log)
    try:
        code = sim.wait(60)
    finally:
        stop_process_group(sim, timeout=5)
    text = log.read_text()
    assert code == 4, text
    assert time.monotonic() - t0 > 4.0
    assert text.count("startup: the CPG node never connected within 4 s") == 1, text
    assert "/nopeer/joint_command" in text and "/clock" in text
    assert "Traceback" not in text


def tcpros_address(node_api: str, topic: str) -> tuple[str, int]:
    code, msg, proto = xmlrpc.client.ServerProxy(node_api).requestTopic("/astrocpg_test", topic, [["TCPROS"]])
    assert code == 1, msg
    return proto[1], int(proto[2])


def test_an_inbound_connection_without_a_handshake_does_not_block_the_others(node, tmp_path):
    """rospy reads each inbound handshake in its one accept thread. In CI the master's
    XML-RPC `shutdown` for a dead namesake reached a new node's TCPROS port, and no
    subscriber could connect to that node again. Such connections are dropped now."""
    rospy = node
    from std_msgs.msg import Float64

    ns = "/nohandshake"
    log = tmp_path / "cpg.log"
    cpg = spawn("cpg", "--ns", ns, "--mode", "paced", "--initial-rate", "20", log=log)
    socks, got, sub = [], [], None
    try:
        wait_for(lambda: count(log, "paced mode"), 60, "the CPG node up")
        host, port = tcpros_address(lookup_node("/astrocpg_cpg"), f"{ns}/applied_input_rate")
        http = socket.create_connection((host, port), timeout=5)
        http.sendall(b"POST /RPC2 HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/xml\r\n"
                     b"Content-Length: 180\r\n\r\n<?xml version='1.0'?><methodCall>")
        silent = socket.create_connection((host, port), timeout=5)
        socks += [http, silent]
        time.sleep(0.2)
        sub = rospy.Subscriber(f"{ns}/applied_input_rate", Float64, lambda m: got.append(m.data))
        wait_for(lambda: got, 20, "a subscriber to connect after the two bad connections")
    finally:
        if sub is not None:
            sub.unregister()
        for s_ in socks:
            s_.close()
        stop_process_group(cpg, timeout=10)
    text = log.read_text()
    assert cpg.returncode == 0, text
    assert text.count("dropped an inbound TCPROS connection") == 2, text
    assert "not a TCPROS handshake (it starts with b'POST')" in text
    assert "no complete handshake header within 3 s" in text


def test_a_dead_node_of_the_same_name_is_forgotten_not_sent_shutdown(roscore, tmp_path):
    """A node that registers under a name the master knows with another URI makes the
    master call `shutdown` on that URI. rospy leaves such an entry even after a clean exit
    (a parameter subscription). The nodes remove a dead namesake's entry first."""
    hole = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    hole.bind(("127.0.0.1", 0))
    hole.listen(8)
    port = hole.getsockname()[1]
    received: list[bytes] = []
    conns: list[socket.socket] = []

    def swallow():  # accepts and reads, never answers: what a TCPROS server does with HTTP
        while True:
            try:
                c, _ = hole.accept()
            except OSError:
                return
            conns.append(c)
            c.settimeout(0.2)
            threading.Thread(target=lambda c=c: _read_all(c, received), daemon=True).start()

    threading.Thread(target=swallow, daemon=True).start()
    fake_api = f"http://127.0.0.1:{port}/"
    m = master_proxy(timeout=2.0)
    m.subscribeParam("/astrocpg_sim", fake_api, "/rosout_disable_topics_generation")
    assert lookup_node("/astrocpg_sim") == fake_api
    log = tmp_path / "sim.log"
    sim = spawn("sim", "--ns", "/namesake", "--mode", "lockstep", "--startup-timeout", "60", log=log)
    try:
        wait_for(lambda: count(log, "lockstep mode"), 60, "the simulator up")
        new_api = lookup_node("/astrocpg_sim")
        assert new_api not in (None, fake_api)
        time.sleep(1.5)  # the master's shutdown call would be made from its thread pool by now
    finally:
        stop_process_group(sim, timeout=10)
        hole.close()
        for c in conns:
            c.close()
    text = log.read_text()
    assert sim.returncode == 0, text
    assert b"shutdown" not in b"".join(received), received
    assert text.count("removed the master's entry of an earlier /astrocpg_sim that is gone") == 1, text


def _read_all(c: socket.socket, out: list) -> None:
    while True:
        try:
            d = c.recv(4096)
        except socket.timeout:
            continue
        except OSError:
            return
        if not d:
            return
        out.append(d)


# -- launch: one command, a bag, nothing left behind ---------------------------------------
def test_launch_cli_records_a_bag_and_leaves_nothing_behind(roscore, tmp_path):
    bag = tmp_path / "walk.bag"
    # --max-speed: ROS 1 has no back-pressure, so the recorder is given a pace it keeps
    # up with even on a loaded machine (docs/ros.md).
    r = subprocess.run([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "lockstep",
                        "--duration", "2", "--max-speed", "1", "--record", str(bag), "--out", str(tmp_path / "out")],
                       env=loopback_env(), capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "robot at x=" in r.stdout
    # A master it did not start (the session's) is not used without --master.
    assert "not using it" in r.stdout
    info = subprocess.run(["rosbag", "info", "--yaml", str(bag)], capture_output=True, text=True, timeout=60)
    assert info.returncode == 0, info.stderr
    import yaml

    topics = {t["topic"]: t["messages"] for t in yaml.safe_load(info.stdout)["topics"]}
    assert topics["/hexapod/joint_command"] == 200
    assert topics["/hexapod/LF_coxa_position_controller/command"] == 200
    assert topics["/hexapod/motor_spike_counts"] == 200
    assert topics["/joint_states"] == 201 and topics["/clock"] == 201
    assert topics["/tf"] >= 201 and topics["/tf_static"] >= 1  # the simulator's and robot_state_publisher's
    assert master_up()  # the session's roscore was left alone
    time.sleep(0.3)
    port = re.search(r"ROS master started at http://[\d.]+:(\d+)", r.stdout).group(1)
    assert our_processes(str(tmp_path)) == [] and our_processes(f"-p {port} ") == []


def test_launch_starts_and_stops_its_own_roscore(tmp_path):
    """On a port where no master runs, launch starts one and stops it at the end."""
    env = dict(loopback_env(master_uri="http://127.0.0.1:11533"), TMPDIR=str(tmp_path))
    assert not master_up(env["ROS_MASTER_URI"])
    r = subprocess.run([sys.executable, "-m", "astrocpg", "ros", "launch", "--mode", "lockstep",
                        "--duration", "1"], env=env, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ROS master started" in r.stdout
    # its logs live in a folder removed at the end: not named, only how to keep them
    assert "ROS logs are kept with --out DIR" in r.stdout and "logs in" not in r.stdout, r.stdout
    assert str(tmp_path) not in r.stdout + r.stderr
    assert not master_up(env["ROS_MASTER_URI"])
    time.sleep(0.3)
    assert our_processes(str(tmp_path)) == [] and our_processes("-p 11533 ") == []
    assert list(tmp_path.iterdir()) == []  # its temporary folder removed


def test_with_roscore_script_starts_runs_and_stops(tmp_path):
    env = loopback_env(master_uri="http://127.0.0.1:11544")
    r = subprocess.run(["bash", str(REPO / "scripts" / "with_roscore.sh"), sys.executable, "-c",
                        "import os, sys; from astrocpg.ros.master import master_up; "
                        "sys.exit(7 if master_up(os.environ['ROS_MASTER_URI']) else 1)"],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 7, r.stderr  # the command's status, with a master up meanwhile
    assert not master_up(env["ROS_MASTER_URI"])


# -- bad and missing input ----------------------------------------------------------------
def test_bad_input_is_logged_once_and_handled(node, tmp_path):
    rospy = node
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    ns = "/badin"
    cpg_log, sim_log = tmp_path / "cpg.log", tmp_path / "sim.log"
    sim = spawn("sim", "--ns", ns, "--mode", "paced", log=sim_log)
    cpg = spawn("cpg", "--ns", ns, "--mode", "paced", "--initial-rate", "20", log=cpg_log)
    applied, states = [], []
    rospy.Subscriber(f"{ns}/applied_input_rate", Float64, lambda m: applied.append(m.data))
    rospy.Subscriber("/joint_states", JointState, lambda m: states.append(m))
    rate_pub = rospy.Publisher(f"{ns}/input_rate", Float64, queue_size=50)
    cmd_pub = rospy.Publisher(f"{ns}/joint_command", JointState, queue_size=50)
    try:
        wait_for(lambda: len(applied) > 20, 60, "the CPG node ticking")
        wait_for(lambda: rate_pub.get_num_connections() > 0 and cmd_pub.get_num_connections() > 0,
                 10, "connections")
        for bad in [float("nan"), float("nan"), -5.0, -5.0, float("inf"), 1e9, 1e9]:
            rate_pub.publish(Float64(bad))
            time.sleep(0.02)
        time.sleep(0.3)
        assert all(np.isfinite(applied)) and set(applied) == {20.0}  # held, never applied
        rate_pub.publish(Float64(35.0))
        wait_for(lambda: applied[-1] == 35.0, 5, "a valid rate to be applied")

        js = JointState(name=["XX_femur", "LF_coxa"], position=[1.0, 0.05])
        for _ in range(3):
            cmd_pub.publish(js)
            time.sleep(0.02)
        cmd_pub.publish(JointState(name=["LF_coxa", "LF_tibia"], position=[0.1]))  # lengths differ
        cmd_pub.publish(JointState(name=["LF_coxa"], position=[float("nan")]))
        n = len(states)
        wait_for(lambda: len(states) > n + 20, 5, "joint states to keep flowing")
        assert all(np.all(np.isfinite(m.position)) for m in states[-20:])

        # The simulator stops: the paced CPG node says so once and keeps commanding.
        sim.send_signal(signal.SIGINT)
        assert sim.wait(15) == 0
        wait_for(lambda: count(cpg_log, "stopped publishing") >= 1, 10, "the CPG node to notice")
        k = len(applied)
        time.sleep(1.5)
        assert cpg.poll() is None and len(applied) > k + 100
    finally:
        for p in (sim, cpg):
            stop_process_group(p, timeout=10)
        rate_pub.unregister()
        cmd_pub.unregister()
    assert cpg.returncode == 0
    # One log line per kind of bad rate (astrocpg.checks.check_rate names the value).
    for text in ("(rate = nan ", "(rate = -5.0 ", "(rate = inf ", "(rate = 1000000000.0 ", "stopped publishing"):
        assert count(cpg_log, text) == 1, (text, cpg_log.read_text())
    assert count(sim_log, "unknown joint 'XX_femur'") == 1, sim_log.read_text()
    assert count(sim_log, "2 names but 1 positions") == 1
    assert count(sim_log, "non-finite command for LF_coxa") == 1
    assert "Traceback" not in cpg_log.read_text() + sim_log.read_text()


@pytest.mark.parametrize("dies", ["sim", "cpg"])
def test_lockstep_peer_that_stops_is_a_clean_stop(node, tmp_path, dies):
    rospy = node
    from rosgraph_msgs.msg import Clock

    ns = f"/lsstop_{dies}"
    logs = {k: tmp_path / f"{k}.log" for k in ("sim", "cpg")}
    procs = {"sim": spawn("sim", "--ns", ns, "--mode", "lockstep", "--timeout", "2", log=logs["sim"]),
             "cpg": spawn("cpg", "--ns", ns, "--mode", "lockstep", "--timeout", "2", "--schedule", "30",
                          log=logs["cpg"])}
    ticks = []
    sub = rospy.Subscriber("/clock", Clock, lambda m: ticks.append(m.clock.to_sec()))
    other = "cpg" if dies == "sim" else "sim"
    try:
        wait_for(lambda: ticks and ticks[-1] > 1.0, 90, "the lockstep run to advance")
        procs[dies].send_signal(signal.SIGKILL)
        assert procs[other].wait(20) == 3
    finally:
        sub.unregister()
        for p in procs.values():
            stop_process_group(p, timeout=5)
    text = logs[other].read_text()
    assert text.count("stopping cleanly") == 1, text
    assert ("the simulator stopped" if dies == "sim" else "the CPG node stopped") in text
    assert "Traceback" not in text


def test_roscore_that_goes_away_stops_the_nodes_cleanly(tmp_path):
    uri = "http://127.0.0.1:11522"
    env = loopback_env(master_uri=uri)
    core = Roscore(uri).start()
    assert core.owned
    logs = {k: tmp_path / f"{k}.log" for k in ("sim", "cpg")}
    procs = {"sim": spawn("sim", "--mode", "paced", log=logs["sim"], env=env),
             "cpg": spawn("cpg", "--mode", "paced", "--initial-rate", "30", log=logs["cpg"], env=env)}
    try:
        wait_for(lambda: count(logs["cpg"], "paced mode") and count(logs["sim"], "paced mode"), 60,
                 "both nodes running")
        time.sleep(1.0)
        core.stop()
        codes = {k: p.wait(20) for k, p in procs.items()}
    finally:
        for p in procs.values():
            stop_process_group(p, timeout=5)
        core.stop()
    assert codes == {"sim": 3, "cpg": 3}, codes
    for k, log in logs.items():
        text = log.read_text()
        assert text.count("went away") == 1, (k, text)
        assert "Traceback" not in text, (k, text)
