"""`astrocpg ros2 sim`: the MuJoCo hexapod as a ROS 2 node, with the ROS 1 node's topics.

It steps the body as the ROS 1 simulator node does (the latest targets set, 10 ms of
physics), and publishes sensor_msgs/JointState on ``/joint_states``, nav_msgs/Odometry on
``/odom`` (frame ``odom``, child ``base_link``, twist in the body frame), tf2_msgs/TFMessage
on ``/tf`` (``odom -> base_link`` and every leg joint from the URDF's kinematics: ROS 2
has no robot_state_publisher wheel, so the simulator does its part), the fixed feet on
``/tf_static`` and the URDF on ``/robot_description`` (std_msgs/String, transient local,
as robot_state_publisher offers it in ROS 2), the senses (``/imu``, ``<ns>/<LEG>_foot/wrench``:
`astrocpg.ros.senses`), with ``--obstacle`` the world's cylinders on ``<ns>/obstacles``
(visualization_msgs/MarkerArray, transient local), and in lockstep, where it owns time,
rosgraph_msgs/Clock on ``/clock``. Commands: ``<ns>/<joint>_position_controller/command``
(Float64) and the stamped bundle ``<ns>/joint_command``. Its log (``--log``) has the keys
of the ROS 1 simulator's.
"""

from __future__ import annotations

import time

import numpy as np

from ..ros.protocol import DEFAULT_NS, OnceLog, Topics
from ..ros.sim_core import SimBody
from ..ros.timing import PERIOD_S, tick_to_nsec
from . import qos
from .node import STARTUP_GRACE_S, Node2Base, stamp, stamp_ns, tick_of

ODOM_FRAME = "odom"


def _quat(m: np.ndarray) -> tuple[float, float, float, float]:
    from ..robot.urdf import matrix_to_quat

    w, x, y, z = matrix_to_quat(m[:3, :3])
    return float(w), float(x), float(y), float(z)


class Sim2Node(SimBody, Node2Base):
    def __init__(self, ns: str = DEFAULT_NS, mode: str = "paced", duration_s: float = 0.0, timeout_s: float = 10.0,
                 hold_s: float = 0.5, log_path: str | None = None, startup_timeout_s: float = STARTUP_GRACE_S,
                 max_speed: float | None = None, terrain: str | None = None, terrain_seed: int = 1,
                 name: str = "astrocpg_sim", wait_for: tuple[str, ...] = (), obstacles: tuple[str, ...] = ()):
        from ..robot import LEG_NAMES
        from ..robot.urdf import BASE_LINK, robot_description, urdf_joints

        self.init_body(terrain, terrain_seed, obstacles)
        super().__init__(name, overrides=dict(mode=mode, duration=float(duration_s), hold=float(hold_s),
                                              terrain=self.terrain, max_speed=float(max_speed or 0.0)))
        node = self.node
        self.mode = str(self.param("mode", mode))
        for k, v in (("duration", float(duration_s)), ("hold", float(hold_s)), ("terrain", self.terrain),
                     ("max_speed", float(max_speed or 0.0))):
            self.param(k, v)
        self.topics = Topics(ns)
        self.timeout_s, self.startup_timeout_s = timeout_s, startup_timeout_s
        self.wait_for = tuple(wait_for)
        # The targets the command topics set, the hold rule and the log (shared with ROS 1).
        self.init_ticks(self.mode, duration_s, hold_s, log_path, max_speed, self.topics.joint_command)
        self.err_once = OnceLog(self.log.error)

        from geometry_msgs.msg import TransformStamped
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, String
        from tf2_msgs.msg import TFMessage

        self.urdf = robot_description()
        _root, joints = urdf_joints(self.urdf)
        self._moving = [(j, self._index[j.name]) for j in joints if j.type != "fixed"]
        fixed = [j for j in joints if j.type == "fixed"]
        t = self.topics
        # In lockstep the body's topics are reliable and keep their last message for a reader
        # that matches late: a CPG node with senses waits for each tick's, tick 0's included
        # (a best-effort reader, the recorder, still matches them).
        body_q = qos.latched() if self.mode == "lockstep" else qos.sensor_data()
        self.pub_js = node.create_publisher(JointState, t.joint_states, body_q)
        self.pub_odom = node.create_publisher(Odometry, t.odom, body_q)
        self.pub_tf = node.create_publisher(TFMessage, "/tf", qos.tf())
        self.pub_static = node.create_publisher(TFMessage, "/tf_static", qos.latched())
        self.pub_desc = node.create_publisher(String, "/robot_description", qos.latched())
        self.pub_clock = node.create_publisher(Clock, t.clock, qos.handshake()) if self.mode == "lockstep" else None
        # The senses a real hexapod has: the torso's IMU and each foot's load (docs/ros2.md).
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import Imu

        self.pub_imu = node.create_publisher(Imu, t.imu, body_q)
        self.pub_feet = [node.create_publisher(WrenchStamped, t.foot_wrench(leg), body_q)
                         for leg in LEG_NAMES]
        self._imu = Imu()
        self._imu.header.frame_id = "torso"
        self._imu.linear_acceleration_covariance[0] = -1.0  # REP 145: no accelerometer
        self._wrenches = [WrenchStamped() for _ in LEG_NAMES]
        for w, leg in zip(self._wrenches, LEG_NAMES):
            w.header.frame_id = ODOM_FRAME  # the contact's normal force, as z of the world frame
        self.pubs = [p for p in (self.pub_js, self.pub_odom, self.pub_tf, self.pub_imu, *self.pub_feet,
                                 self.pub_clock) if p is not None]
        self.pub_desc.publish(String(data=self.urdf))
        if self.hx.obstacles:
            # what a perception system would report: the world's obstacles (transient local)
            from visualization_msgs.msg import Marker, MarkerArray

            from ..ros.senses import obstacle_markers

            self.pub_obstacles = node.create_publisher(MarkerArray, t.obstacles, qos.latched())
            self.pub_obstacles.publish(obstacle_markers(MarkerArray, Marker, self.hx.obstacles, stamp(0)))
        s0 = stamp(0)
        self._TransformStamped = TransformStamped
        self.pub_static.publish(TFMessage(transforms=[self._tf(s0, j.parent, j.child, j.origin) for j in fixed]))

        self._js = JointState()
        self._js.name = list(self.joint_names)
        self._odom = Odometry()
        self._odom.header.frame_id = ODOM_FRAME
        self._odom.child_frame_id = BASE_LINK
        self._BASE = BASE_LINK
        self._TFMessage = TFMessage
        # One TFMessage, its transforms updated in place each tick: odom -> base_link, then each leg joint.
        self._tf_base = self._tf(s0, ODOM_FRAME, BASE_LINK, np.eye(4))
        self._tfs = [self._tf_base]
        self._tfs += [self._tf(s0, j.parent, j.child, j.origin) for j, _i in self._moving]
        self._tf_msg = TFMessage(transforms=self._tfs)
        self._clock_msg = Clock()
        if self.mode == "paced":  # lockstep applies the stamped bundle only: no callback per joint per tick
            for i, j in enumerate(self.joint_names):
                node.create_subscription(Float64, t.command(j), lambda m, i=i: self._on_joint_cmd(m, i),
                                         qos.reliable())
        self.sub_bundle = node.create_subscription(
            JointState, t.joint_command, self._on_bundle, qos.handshake() if self.mode == "lockstep" else qos.reliable())

    def _tf(self, st, parent: str, child: str, m: np.ndarray):
        ts = self._TransformStamped()
        ts.header.stamp, ts.header.frame_id, ts.child_frame_id = st, parent, child
        tr, rot = ts.transform.translation, ts.transform.rotation
        tr.x, tr.y, tr.z = float(m[0, 3]), float(m[1, 3]), float(m[2, 3])
        rot.w, rot.x, rot.y, rot.z = _quat(m)
        return ts

    # -- commands (the executor's thread) --------------------------------------------------
    def _warn(self, warnings) -> None:
        for key, text in warnings:
            self.warn_once(key, f"{self.name}: {text}")

    def _on_joint_cmd(self, msg, i: int) -> None:
        self._warn(self.inbox.on_joint(i, msg.data))

    def _on_bundle(self, msg) -> None:
        self._warn(self.inbox.on_bundle(tick_of(msg.header.stamp), msg.name, msg.position))

    # -- state ------------------------------------------------------------------------------
    def publish_state(self, st) -> None:
        m, qpos, qvel, quat = self.fill_state(st)
        self.pub_js.publish(self._js)
        self.pub_odom.publish(self._odom)
        self.pub_imu.publish(self._imu)
        for pub, w in zip(self.pub_feet, self._wrenches):
            pub.publish(w)
        for ts, (j, i) in zip(self._tfs[1:], self._moving):
            m4 = j.transform(float(qpos[i]))
            ts.header.stamp = st
            tr, rot = ts.transform.translation, ts.transform.rotation
            tr.x, tr.y, tr.z = float(m4[0, 3]), float(m4[1, 3]), float(m4[2, 3])
            rot.w, rot.x, rot.y, rot.z = _quat(m4)
        self._tf_msg.transforms = self._tfs
        self.pub_tf.publish(self._tf_msg)
        if self.pub_clock is not None:
            self._clock_msg.clock = st
            self.pub_clock.publish(self._clock_msg)  # last: in lockstep it releases the CPG's tick
        self.note_state(m, qpos, qvel, quat, stamp_ns(st))

    def say(self, level: str, text: str) -> None:
        (self.log.warning if level == "warning" else self.log.info)(text)

    def run_paced(self) -> None:
        clk = self.clock
        ros_clock = self.node.get_clock()
        self.wait_others()
        clk.start()
        self.wall_start = time.monotonic()
        self.publish_state(ros_clock.now().to_msg())
        while not self.stop.is_set() and (self.n_ticks is None or self.tick_index < self.n_ticks):
            if not clk.wait_next(self.stop):
                break
            t = clk.begin()
            self.step(self.inbox.latest())
            self.publish_state(ros_clock.now().to_msg())
            clk.end(t)
            if self.tick_index % 10 == 0:
                self._check_commands()
        self.wall_end = time.monotonic()

    def run_lockstep(self) -> None:
        assert self.pub_clock is not None
        if not self.wait_matched("the CPG node", self.pub_clock, self.sub_bundle, self.startup_timeout_s):
            return
        self.wall_start = anchor = time.monotonic()
        self.publish_state(stamp(0))
        while not self.stop.is_set() and (self.n_ticks is None or self.tick_index < self.n_ticks):
            k = self.tick_index
            timeout = self.startup_timeout_s if k == 0 else self.timeout_s
            parsed = self.await_peer(self.inbox.box, k, self.topics.joint_command, "the CPG node", timeout)
            if parsed is None:
                break
            if self.max_speed is not None:  # never ahead of max_speed x real time, and no burst after a delay
                ahead = (k + 1) * PERIOD_S / self.max_speed - (time.monotonic() - anchor)
                if ahead > 0 and self.stop.wait(ahead):
                    break
                if ahead < 0:
                    anchor += -ahead  # re-anchor: late ticks are not made up by running faster
            t = time.perf_counter()
            self.step(self.inbox.apply(parsed))
            self.publish_state(stamp(tick_to_nsec(self.tick_index)))
            dt = time.perf_counter() - t
            self.clock.stats.record(time.monotonic() - self.wall_start, dt, 0.0, dt > PERIOD_S)
        self.wall_end = time.monotonic()
        time.sleep(0.2)  # the latched final state stays up a moment for late readers


def main(args) -> int:
    node = Sim2Node(ns=args.ns, mode=args.mode, duration_s=args.duration, timeout_s=args.timeout, hold_s=args.hold,
                    log_path=args.log, startup_timeout_s=args.startup_timeout, max_speed=args.max_speed,
                    terrain=args.terrain, terrain_seed=args.terrain_seed, wait_for=tuple(args.wait_for or ()),
                    obstacles=tuple(getattr(args, "obstacle", None) or ()))
    return node.run()
