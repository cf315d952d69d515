"""Issue 10 item 5: a goal on ``<ns>/goal`` walks the robot there over ROS (marker `ros`).

`astrocpg ros launch --drive none` starts the CPG and simulator nodes with no input of
their own; this test process plays the planner: it publishes a geometry_msgs/PointStamped
goal on ``<ns>/goal`` over a real roscore and reads nav_msgs/Odometry on ``/odom``. The
CPG node's target sensor turns distance and bearing into the drive rate and the turn;
near the goal the drive falls to the 5 Hz noise level and the robot stops. Run under
`bash scripts/with_roscore.sh`, or alone (the fixture then starts a roscore on loopback).
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from astrocpg.ros.protocol import DEFAULT_NS

pytestmark = pytest.mark.ros

GOAL = (0.45, 0.25)  # 0.52 m away, 29 degrees to the left of the start heading
RUN_S = 30.0


def test_goal_from_an_outside_node_is_reached_and_the_robot_stops(rospy_node, tmp_path):
    rospy, core = rospy_node
    from geometry_msgs.msg import PointStamped
    from nav_msgs.msg import Odometry

    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    odom: list[tuple[float, float, float]] = []  # (stamp s, x, y)
    rospy.Subscriber("/odom", Odometry, lambda m: odom.append(
        (m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y)), queue_size=200)
    pub = rospy.Publisher(f"{DEFAULT_NS}/goal", PointStamped, queue_size=10)
    stop = threading.Event()

    def publish() -> None:
        """The planner: the same goal at 2 Hz (a late subscriber still gets it)."""
        msg = PointStamped()
        msg.header.frame_id = "odom"
        msg.point.x, msg.point.y = GOAL
        while not stop.is_set():
            pub.publish(msg)
            time.sleep(0.5)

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
    a = np.array(odom)
    assert len(a) > 100, f"only {len(a)} odometry messages"
    d = np.hypot(a[:, 1] - GOAL[0], a[:, 2] - GOAL[1])
    assert d.min() < 0.15, f"closest approach {d.min():.3f} m to the goal {GOAL}"
    assert d[-1] < 0.15, f"ended {d[-1]:.3f} m from the goal"
    late = a[a[:, 0] > a[-1, 0] - 3.0]  # the last 3 s: standing at the goal
    moved = math.hypot(late[-1, 1] - late[0, 1], late[-1, 2] - late[0, 2])
    assert moved < 0.02, f"still moving near the goal: {moved:.3f} m in the last 3 s"
    print(f"goal over ROS: closest {d.min():.3f} m, final {d[-1]:.3f} m, {moved * 1000:.1f} mm in the last 3 s")
