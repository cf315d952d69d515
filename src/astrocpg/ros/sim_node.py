"""`astrocpg ros sim`: the MuJoCo hexapod as a ROS 1 node.

Subscribes to the ros_control command topics ``<ns>/<joint>_position_controller/command``
(std_msgs/Float64, one per joint) and to the stamped bundle ``<ns>/joint_command``
(sensor_msgs/JointState, names + positions, any subset of the joints). Publishes
sensor_msgs/JointState on ``/joint_states`` (position, velocity, actuator effort),
nav_msgs/Odometry on ``/odom`` (frame ``odom``, child ``base_link``, twist in the body
frame), the senses a real hexapod has (sensor_msgs/Imu on ``/imu``: the IMU site's
orientation and gyro; each foot's contact force as geometry_msgs/WrenchStamped on
``<ns>/<LEG>_foot/wrench``, frame ``odom``, the normal force as z; with ``--obstacle``
the world's cylinders as a latched visualization_msgs/MarkerArray on ``<ns>/obstacles``), the same pose as tf2_msgs/TFMessage ``odom -> base_link`` on ``/tf`` (with the URDF
and robot_state_publisher, the TF tree reaches every foot) and, in lockstep mode where it
owns time, rosgraph_msgs/Clock on ``/clock``. Its log (``--log``) keeps each foot's centre
in the world (``odom``) frame per tick, to check the TF tree against.
"""

from __future__ import annotations

import time


from .node import STARTUP_GRACE_S, NodeBase, make_publisher
from .protocol import DEFAULT_NS, Topics
from .sim_core import SimBody
from .timing import PERIOD_S, stamp_for_tick, tick_of_stamp

#: The TF topic: the simulator publishes ``odom -> base_link`` there.
TF_TOPIC = "/tf"


class SimNode(SimBody, NodeBase):
    def __init__(self, ns: str = DEFAULT_NS, mode: str = "paced", duration_s: float = 0.0,
                 timeout_s: float = 10.0, hold_s: float = 0.5, log_path: str | None = None,
                 name: str = "astrocpg_sim", startup_timeout_s: float = STARTUP_GRACE_S,
                 max_speed: float | None = None, command_tf: bool = False, terrain: str | None = None,
                 terrain_seed: int = 1, obstacles: tuple[str, ...] = ()):
        if mode not in ("paced", "lockstep"):
            raise ValueError(f"mode must be paced or lockstep, got {mode!r}")
        self.init_body(terrain, terrain_seed, obstacles)
        super().__init__(name)
        rospy = self.rospy
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from geometry_msgs.msg import TransformStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64
        from tf2_msgs.msg import TFMessage

        self.mode = mode
        self.topics = Topics(ns)
        self.timeout_s = timeout_s
        self.startup_timeout_s = startup_timeout_s
        # The targets the command topics set, the hold rule and the log (shared with ROS 2).
        self.init_ticks(mode, duration_s, hold_s, log_path, max_speed, self.topics.joint_command)

        latch = mode == "lockstep"
        self.pub_js = make_publisher(rospy, self.topics.joint_states, JointState, latch)
        self.pub_odom = make_publisher(rospy, self.topics.odom, Odometry, latch)
        self.pub_tf = make_publisher(rospy, TF_TOPIC, TFMessage, latch)
        self.pub_clock = make_publisher(rospy, self.topics.clock, Clock, True) if latch else None
        # The senses a real hexapod has (docs/ros.md): the torso's IMU and each foot's load.
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import Imu

        from astrocpg.robot import LEG_NAMES

        self.pub_imu = make_publisher(rospy, self.topics.imu, Imu, latch)
        self.pub_feet = [make_publisher(rospy, self.topics.foot_wrench(leg), WrenchStamped, latch)
                         for leg in LEG_NAMES]
        self._imu = Imu()
        self._imu.header.frame_id = "torso"
        self._imu.linear_acceleration_covariance[0] = -1.0  # REP 145: no accelerometer
        self._wrenches = [WrenchStamped() for _ in LEG_NAMES]
        for w in self._wrenches:
            w.header.frame_id = "odom"  # the contact's normal force, as z of the world frame
        self._all_pubs = [p for p in (self.pub_js, self.pub_odom, self.pub_tf, self.pub_imu, *self.pub_feet,
                                      self.pub_clock) if p is not None]
        if self.hx.obstacles:
            # what a perception system would report: the world's obstacles, latched
            from visualization_msgs.msg import Marker, MarkerArray

            from .senses import obstacle_markers

            self.pub_obstacles = rospy.Publisher(self.topics.obstacles, MarkerArray, queue_size=1, latch=True)
            self.pub_obstacles.publish(obstacle_markers(MarkerArray, Marker, self.hx.obstacles, rospy.Time(0)))
        if command_tf:
            # The commanded pose (a robot_state_publisher on the joint commands, TF prefix
            # "command") drawn at the measured torso: one static identity transform.
            from astrocpg.ros.viz import COMMAND_PREFIX

            self.pub_tf_static = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
            ident = TransformStamped()
            ident.header.frame_id = "base_link"
            ident.child_frame_id = f"{COMMAND_PREFIX}/base_link"
            ident.transform.rotation.w = 1.0
            self.pub_tf_static.publish(TFMessage(transforms=[ident]))
        self._js = JointState()
        self._js.name = list(self.joint_names)
        self._odom = Odometry()
        self._odom.header.frame_id = "odom"
        self._odom.child_frame_id = "base_link"
        self._tf_base = TransformStamped()
        self._tf_base.header.frame_id = "odom"
        self._tf_base.child_frame_id = "base_link"
        self._tf_msg = TFMessage(transforms=[self._tf_base])
        self._clock_msg = Clock()

        for i, j in enumerate(self.joint_names):
            rospy.Subscriber(self.topics.command(j), Float64, self._on_joint_cmd, callback_args=i, queue_size=10)
        self._JointState = JointState
        self.sub_bundle = rospy.Subscriber(self.topics.joint_command, JointState, self._on_bundle, queue_size=100)

        self.wall_start: float | None = None
        self.wall_end: float | None = None

    # -- commands (rospy's threads) -------------------------------------------------------
    def _warn(self, warnings) -> None:
        for key, text in warnings:
            self.warn_once(key, f"{self.name}: {text}")

    def _on_joint_cmd(self, msg, i: int) -> None:
        self._warn(self.inbox.on_joint(i, msg.data))

    def _resubscribe_bundle(self) -> None:
        self.sub_bundle.unregister()
        self.sub_bundle = self.rospy.Subscriber(self.topics.joint_command, self._JointState, self._on_bundle,
                                                queue_size=100)

    def _on_bundle(self, msg) -> None:
        self._warn(self.inbox.on_bundle(tick_of_stamp(msg.header.stamp), msg.name, msg.position))

    # -- state ----------------------------------------------------------------------------
    def publish_state(self, stamp) -> None:
        m, qpos, qvel, quat = self.fill_state(stamp)
        self.pub_js.publish(self._js)
        self.pub_odom.publish(self._odom)
        self.pub_tf.publish(self._tf_msg)
        self.pub_imu.publish(self._imu)
        for pub, msg in zip(self.pub_feet, self._wrenches):
            pub.publish(msg)
        if self.pub_clock is not None:
            self._clock_msg.clock = stamp
            self.pub_clock.publish(self._clock_msg)
        self.note_state(m, qpos, qvel, quat, int(stamp.to_nsec()))

    def say(self, level: str, text: str) -> None:
        (self.rospy.logwarn if level == "warning" else self.rospy.loginfo)(text)

    def run_paced(self) -> None:
        clk = self.clock
        clk.start()
        self.wall_start = time.monotonic()
        self.publish_state(self.rospy.Time.now())
        while not self.stop.is_set() and (self.n_ticks is None or self.tick_index < self.n_ticks):
            if not clk.wait_next(self.stop):
                break
            t = clk.begin()
            self.step(self.inbox.latest())
            self.publish_state(self.rospy.Time.now())
            clk.end(t)
            if self.tick_index % 10 == 0:
                self._check_commands()
        self.wall_end = time.monotonic()

    def run_lockstep(self) -> None:
        deadline = self.start_lockstep("the CPG node", self.pub_clock, self.topics.joint_command,
                                       lambda: self.sub_bundle, self._resubscribe_bundle)
        if deadline is None:
            return
        self.wall_start = time.monotonic()
        self.publish_state(stamp_for_tick(0))
        while not self.stop.is_set() and (self.n_ticks is None or self.tick_index < self.n_ticks):
            k = self.tick_index
            # The CPG node ticks once it has seen us connected and waited for its own
            # recorder: tick 0 is still the startup phase.
            parsed = self.await_peer_tick(self.inbox.box, k, deadline, self.topics.joint_command, "the CPG node")
            if parsed is None:
                break
            if self.max_speed is not None:  # never ahead of max_speed x real time
                ahead = (k + 1) * PERIOD_S / self.max_speed - (time.monotonic() - self.wall_start)
                if ahead > 0 and self.stop.wait(ahead):
                    break
            t = time.perf_counter()
            self.step(self.inbox.apply(parsed))
            self.publish_state(stamp_for_tick(self.tick_index))
            dt = time.perf_counter() - t
            self.clock.stats.record(time.monotonic() - self.wall_start, dt, 0.0, dt > PERIOD_S)
        self.wall_end = time.monotonic()
        # Keep the latched final state up a moment for late readers (the recorder).
        time.sleep(0.2)


def main(args) -> int:
    node = SimNode(ns=args.ns, mode=args.mode, duration_s=args.duration, timeout_s=args.timeout,
                   hold_s=args.hold, log_path=args.log, startup_timeout_s=args.startup_timeout,
                   max_speed=args.max_speed, command_tf=args.command_tf, terrain=args.terrain,
                   terrain_seed=args.terrain_seed, obstacles=tuple(getattr(args, "obstacle", None) or ()))
    return node.run()
