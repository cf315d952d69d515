"""The CPG node's senses over ROS 1: read from the topics a real hexapod has (/imu, the
feet's WrenchStamped, /joint_states, <ns>/obstacles) and nothing else, they make the same
run as the in-process loop, tick for tick, and the robot climbs the riser it stops at
without them, or turns away from an obstacle (a real roscore and real rospy nodes; marker
`ros`). The conversion itself (astrocpg.ros.senses) is tested on real message objects."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

from astrocpg.cpg.commands import Command
from astrocpg.cpg.gaits import GaitController
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import DangerSensor, senses_params
from astrocpg.loop import SenseInput, run_walk
from astrocpg.loop.core import InputBase
from astrocpg.loop.senses import DangerInput


class SensorInput(InputBase):
    """The senses fed from the body's own sensors (`Hexapod.body_signals`: the IMU site's
    orientation and gyro, the feet's contact sensors, the tracking errors): what the
    simulator node publishes, read in-process. (`SenseInput` reads the loop's
    ``Measurement``, whose roll and pitch are the torso's pose at the end of the tick.)"""

    def start(self, loop, n_ticks) -> None:
        self.loop = loop
        loop.controller.link.encoder.reset()

    def update(self, k, m, rates) -> None:
        self.loop.controller.link.feel(self.loop.body.body_signals())


def in_process(duration: float, seed: int, senses: str, terrain: str = "flat", obstacles: tuple[str, ...] = (),
               source: str = "sensors"):
    """What the ROS launch runs, in one process: the multi-gait CPG (tripod, 35 Hz), with its
    senses fed from the body's sensors (or, ``source="measurement"``, as `run_walk` feeds them)."""
    on = senses != "off"
    ctl = GaitController(seed=seed, senses=senses, danger=on)
    ctl.set_command(Command(rate_hz=35.0))
    inputs: list = [SensorInput() if source == "sensors" else SenseInput()] if on else []
    if obstacles:
        obs = [tuple(float(v) for v in o.split(",")) for o in obstacles]
        inputs.append(DangerInput(DangerSensor(obs, senses_params(None))))
    return run_walk(RateSchedule.constant(35), duration, seed=seed, terrain=terrain, controller=ctl,
                    inputs=inputs, obstacles=list(obstacles) or None)


def assert_same_run(out: Path, ref, n: int) -> None:
    sim, cpg = np.load(out / "sim.npz"), np.load(out / "cpg.npz")
    assert cpg["targets"].shape == ref.targets.shape == (n, 12)
    np.testing.assert_array_equal(cpg["counts"], ref.counts)
    np.testing.assert_array_equal(cpg["targets"], ref.targets)
    np.testing.assert_array_equal(sim["position"][1:], ref.position)
    log = (out / "cpg.log").read_text(errors="replace") if (out / "cpg.log").exists() else ""
    assert "feeling the latest" not in log  # every tick's senses came in time, tick 0's too


# -- over a real roscore ------------------------------------------------------------------
@pytest.mark.ros
def test_senses_over_ros_climb_the_riser_the_open_loop_stops_at(roscore, tmp_path):
    """steps:40, 8 s: with its senses from the topics the node climbs the first 40 mm
    riser (x beyond 0.25 m), tick for tick as the in-process loop fed from the same
    sensors, and about as far as `run_walk`'s senses take it; senses off, the robot stays
    in front of the riser (x < 0.16 m)."""
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    res = run_launch(Ros1Launch(mode="lockstep", duration_s=8.0, schedule="35", seed=1, out_dir=str(tmp_path),
                                quiet=True, terrain="steps:40", senses="on"))
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path}"
    ref = in_process(8.0, 1, "on", terrain="steps:40")
    assert_same_run(tmp_path, ref, 800)
    x = float(np.load(tmp_path / "sim.npz")["position"][-1, 0])
    assert x > 0.25, f"senses on over ROS: x {x:.3f} m after 8 s on steps:40"
    walk = in_process(8.0, 1, "on", terrain="steps:40", source="measurement")
    assert walk.position[-1, 0] > 0.25 and abs(x - walk.position[-1, 0]) < 0.1, (x, walk.position[-1])
    off = in_process(8.0, 1, "off", terrain="steps:40")
    assert off.position[-1, 0] < 0.16, off.position[-1]


@pytest.mark.ros
def test_an_obstacle_on_the_topic_turns_the_robot_away(roscore, tmp_path):
    """An obstacle of the simulated world, published on <ns>/obstacles (MarkerArray): the
    danger loop turns the robot away from it (clockwise: one dead ahead counts as left),
    the same run as in-process."""
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    ob = "0.9,0,0.15"
    res = run_launch(Ros1Launch(mode="lockstep", duration_s=5.0, schedule="35", seed=1, out_dir=str(tmp_path),
                                quiet=True, senses="on", obstacles=(ob,)))
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path}"
    ref = in_process(5.0, 1, "on", obstacles=(ob,))
    assert_same_run(tmp_path, ref, 500)
    heading = float(np.load(tmp_path / "sim.npz")["heading"][-1])
    assert heading < -0.3, f"heading {heading:.3f} rad after 5 s with an obstacle 0.9 m ahead"


def test_senses_over_ros2_climb_the_riser_as_in_process(tmp_path):
    """The same over ROS 2 (rclpy nodes, Fast DDS on loopback, a domain of its own): the
    lockstep run with senses from /imu, the feet's WrenchStamped and /joint_states is the
    in-process one, tick for tick, and climbs past the first riser."""
    import os

    from astrocpg.ros2 import env as ros2env
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    assert ros2env.installed(), "ROS 2 Jazzy is not installed beside the venv: run `make ros2`"
    domain = 10 + (os.getpid() * 7 + 3) % 90
    res = run_launch2(Ros2Launch(mode="lockstep", duration_s=8.0, schedule="35", seed=2, out_dir=str(tmp_path),
                                 quiet=True, terrain="steps:40", senses="on", domain_id=domain))
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path}"
    ref = in_process(8.0, 2, "on", terrain="steps:40")
    assert_same_run(tmp_path, ref, 800)
    x = float(np.load(tmp_path / "sim.npz")["position"][-1, 0])
    assert x > 0.25, f"senses on over ROS 2: x {x:.3f} m after 8 s on steps:40"


def test_an_obstacle_over_ros2_turns_the_robot_away_as_in_process(tmp_path):
    """The obstacle run over ROS 2: the simulator's transient-local MarkerArray is felt from
    the first tick (the CPG node waits for it before tick 0 when the topic has a publisher),
    so the lockstep run is the in-process one, tick for tick."""
    import os

    from astrocpg.ros2 import env as ros2env
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.launch import run_launch2

    assert ros2env.installed(), "ROS 2 Jazzy is not installed beside the venv: run `make ros2`"
    ob = "0.9,0,0.15"
    domain = 10 + (os.getpid() * 7 + 5) % 90
    res = run_launch2(Ros2Launch(mode="lockstep", duration_s=5.0, schedule="35", seed=1, out_dir=str(tmp_path),
                                 quiet=True, senses="on", obstacles=(ob,), domain_id=domain))
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path}"
    assert_same_run(tmp_path, in_process(5.0, 1, "on", obstacles=(ob,)), 500)
    assert float(np.load(tmp_path / "sim.npz")["heading"][-1]) < -0.3


# -- the conversion, on real message objects ------------------------------------------------
def _ros1_msgs():
    try:
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import Imu, JointState
        from visualization_msgs.msg import Marker, MarkerArray
    except ImportError:
        pytest.fail("ROS 1's message packages are missing: run `make ros` (scripts/setup_ros.sh)", pytrace=False)
    return Imu, WrenchStamped, JointState, Marker, MarkerArray


class _Stamp:
    def __init__(self, ns: int) -> None:
        self.ns = ns

    def to_nsec(self) -> int:
        return self.ns


def test_imu_message_gives_the_bodys_roll_pitch_and_yaw_rate():
    """The IMU site's orientation and gyro as a sensor_msgs/Imu: the same roll, pitch and
    yaw rate as the body's own IMU rule (`Hexapod.imu`), on a tilted, moving body (bank:10)."""
    from astrocpg.robot import Hexapod
    from astrocpg.ros.senses import TopicSenses

    Imu, *_ = _ros1_msgs()
    hx = Hexapod(terrain="bank:10")
    hx.reset()
    rng = np.random.default_rng(4)
    s = TopicSenses()
    for _ in range(20):
        hx.set_targets(rng.uniform(-0.3, 0.3, 12))
        hx.advance(0.01)
        q, g = hx.imu_raw()
        m = Imu()
        m.orientation.w, m.orientation.x, m.orientation.y, m.orientation.z = q.tolist()
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = g.tolist()
        assert s.on_imu(m) is None
        r = s.reading()
        assert (r.roll_rad, r.pitch_rad, r.yaw_rate_rad_s) == hx.imu()
    assert abs(r.roll_rad) > 0.1  # the bank tilts it: the test is not of a level body


def test_bad_messages_are_dropped_with_a_warning_naming_the_topic():
    from astrocpg.ros.senses import TopicSenses

    Imu, WrenchStamped, JointState, Marker, MarkerArray = _ros1_msgs()
    s = TopicSenses()
    m = Imu()
    m.orientation.w = float("nan")
    key, text = s.on_imu(m, "/imu")
    assert key == "imu:nan" and "/imu" in text
    m = Imu()  # all zeros: an IMU without orientation
    assert s.on_imu(m, "/imu")[0] == "imu:norm"
    w = WrenchStamped()
    w.wrench.force.z = float("inf")
    assert "/hexapod/LF_foot/wrench" in s.on_wrench(0, w, "/hexapod/LF_foot/wrench")[1]
    js = JointState(name=["LF_coxa"], position=[])
    assert s.on_joint_states(js)[0] == "js:len"
    ma = MarkerArray(markers=[Marker(type=Marker.CYLINDER, action=Marker.ADD)])  # scale 0: no radius
    assert s.on_obstacles(ma, "/hexapod/obstacles")[0] == "obstacles:bad"
    r = s.reading()  # nothing was taken: the senses are still silent
    assert not r.foot_forces_n.any() and not r.tracking_error_rad.any() and r.roll_rad == 0.0


def test_loads_tracking_errors_and_obstacles_from_their_messages():
    from astrocpg.anatomy import JOINTS
    from astrocpg.ros.senses import TopicSenses, obstacle_markers

    Imu, WrenchStamped, JointState, Marker, MarkerArray = _ros1_msgs()
    s = TopicSenses()
    w = WrenchStamped()
    w.wrench.force.x, w.wrench.force.y, w.wrench.force.z = 3.0, 0.0, 4.0  # a sensor in the foot's own frame
    s.on_wrench(2, w)
    assert s.reading().foot_forces_n.tolist() == [0, 0, 5.0, 0, 0, 0]
    # No tracking error before a full joint state; then commanded minus measured, by name,
    # whatever the message's order, other joints of the robot ignored.
    cmd = np.linspace(-0.5, 0.5, 12)
    s.command(cmd)
    assert not s.reading().tracking_error_rad.any()
    pos = np.linspace(0.1, 0.2, 12)
    s.on_joint_states(JointState(name=list(JOINTS[:6]), position=[0.0] * 6))  # a driver's first half
    assert not s.reading().tracking_error_rad.any()
    order = list(reversed(range(12)))
    s.on_joint_states(JointState(name=[JOINTS[i] for i in order] + ["gripper"],
                                 position=[pos[i] for i in order] + [9.0]))
    np.testing.assert_array_equal(s.reading().tracking_error_rad, cmd - pos)
    # the obstacles as the simulator publishes them, back as (x, y, r); DELETEALL clears
    ma = obstacle_markers(MarkerArray, Marker, [(1.5, -0.2, 0.15), (3.0, 0.5, 0.4)], _Stamp(0))
    assert s.on_obstacles(ma) is None and s.obstacles == ((1.5, -0.2, 0.15), (3.0, 0.5, 0.4))
    left, right = s.danger_rates(senses_params(None), (0.9, 0.0, 0.0))
    assert right > 0 and left == 0  # the first one, 0.45 m away, is to the right of the heading
    s.on_obstacles(MarkerArray(markers=[Marker(action=Marker.DELETEALL)]))
    assert s.obstacles == () and s.danger_rates(senses_params(None), (0.9, 0.0, 0.0)) == (0.0, 0.0)


def test_lockstep_waits_for_every_source_of_the_tick():
    """The tick's messages come on connections of their own, in any order: ``wait_for``
    returns once each has its message of the tick, and names those that never came."""
    from astrocpg.ros.senses import TopicSenses

    Imu, WrenchStamped, JointState, *_ = _ros1_msgs()
    s = TopicSenses()
    stamp = _Stamp(30_000_000)  # tick 3
    missing = s.wait_for(3, 0.05)
    assert set(missing) == {"imu", "joint_states", "LF", "LM", "LH", "RF", "RM", "RH"}

    def send() -> None:
        time.sleep(0.05)
        for leg in range(6):
            w = WrenchStamped()
            w.header.stamp = stamp
            s.on_wrench(leg, w)
        js = JointState(name=[], position=[])
        js.header.stamp = stamp
        s.on_joint_states(js)
        m = Imu()
        m.orientation.w = 1.0
        m.header.stamp = stamp
        s.on_imu(m)

    t = threading.Thread(target=send)
    t0 = time.monotonic()
    t.start()
    assert s.wait_for(3, 5.0) == []
    assert time.monotonic() - t0 < 2.0
    t.join()
    assert s.wait_for(4, 0.05) != []  # the next tick's are not in


def test_a_launchs_senses_and_obstacles_become_the_nodes_flags(tmp_path):
    from astrocpg.errors import AstrocpgError
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros2.config import Ros2Launch

    for cls in (Ros1Launch, Ros2Launch):
        c = cls(senses="heading,elevator", obstacles=["1.5,0,0.15", "3,1,0.2"])
        assert c.senses == "elevator,heading"
        cpg, sim = c.cpg_args(tmp_path), c.sim_args(tmp_path)
        assert cpg[cpg.index("--senses") + 1] == "elevator,heading"
        assert [sim[i + 1] for i, a in enumerate(sim) if a == "--obstacle"] == ["1.5,0.0,0.15", "3.0,1.0,0.2"]
        d = cls()  # the defaults: the nodes' command lines as without senses
        assert "--senses" not in d.cpg_args(tmp_path) and "--obstacle" not in d.sim_args(tmp_path)
        for bad, name in (({"senses": "wings"}, "senses"), ({"obstacles": ["1,0"]}, "obstacles"),
                          ({"obstacles": "1,0,0.1"}, "obstacles")):
            with pytest.raises(AstrocpgError) as e:
                cls(**bad)
            assert e.value.param == name, (bad, e.value)
