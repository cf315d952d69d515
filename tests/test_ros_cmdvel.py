"""Issue 9 item 6: an outside rospy node drives the robot over cmd_vel (marker `ros`).

`astrocpg ros launch --drive none` starts the CPG and simulator nodes with no built-in
input; this test process is the outside node: it publishes geometry_msgs/Twist on
``<ns>/cmd_vel`` (0.06 m/s, then 0.06 m/s with angular.z 0.3) over a real roscore and
reads nav_msgs/Odometry on ``/odom``. Run under `bash scripts/with_roscore.sh`, or alone
(the fixture then starts a roscore on loopback and the launch uses it: ``master=``).
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from astrocpg.ros.protocol import DEFAULT_NS

pytestmark = pytest.mark.ros

STRAIGHT_S = 12.0  # simulated seconds of 0.06 m/s straight ahead, then the turn
RUN_S = 30.0


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def test_cmd_vel_from_an_outside_node_walks_forward_then_turns_counter_clockwise(rospy_node, tmp_path):
    rospy, core = rospy_node
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    odom: list[tuple[float, float, float, float]] = []  # (stamp s, x, y, yaw)
    rospy.Subscriber("/odom", Odometry, lambda m: odom.append(
        (m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y, _yaw(m.pose.pose.orientation))),
        queue_size=200)
    pub = rospy.Publisher(f"{DEFAULT_NS}/cmd_vel", Twist, queue_size=10)
    stop = threading.Event()
    phases: list[tuple[float, str]] = []

    def publish() -> None:
        """10 Hz: straight until STRAIGHT_S of odometry have passed, then turning."""
        msg = Twist()
        while not stop.is_set():
            turning = len(odom) > 1 and odom[-1][0] - odom[0][0] >= STRAIGHT_S
            if turning and (not phases or phases[-1][1] != "turn"):
                phases.append((odom[-1][0], "turn"))
            msg.linear.x = 0.06
            msg.angular.z = 0.3 if turning else 0.0
            pub.publish(msg)
            time.sleep(0.1)

    th = threading.Thread(target=publish, daemon=True)
    th.start()
    try:
        res = run_launch(Ros1Launch(mode="paced", duration_s=RUN_S, out_dir=str(tmp_path / "run"), quiet=True,
                                    drive="none", master=core.uri))
    finally:
        stop.set()
        th.join(2.0)
    assert res.ok, f"exit codes {res.exit_codes}; problems {res.problems}; logs in {tmp_path / 'run'}"
    assert not res.sim["fallen"]
    assert phases, f"the turn phase never began ({len(odom)} odometry messages)"
    a = np.array(odom)
    t_turn = phases[0][0]
    straight = a[a[:, 0] < t_turn]
    turn = a[a[:, 0] >= t_turn + 2.0]  # after the turn has taken hold
    dx = straight[-1, 1] - straight[0, 1]
    assert dx > 0.25, f"moved only {dx:.3f} m forward in {STRAIGHT_S:g} s of cmd_vel 0.06 m/s"
    assert abs(np.unwrap(straight[:, 3])[-1] - straight[0, 3]) < 0.3
    dyaw = np.unwrap(turn[:, 3])
    rate = (dyaw[-1] - dyaw[0]) / (turn[-1, 0] - turn[0, 0])
    assert rate > 0.08, f"yaw rate {rate:.3f} rad/s under angular.z 0.3 (counter-clockwise expected)"
    print(f"cmd_vel over ROS: {dx:.3f} m forward in the straight phase, {rate:.3f} rad/s of yaw in the turn")
