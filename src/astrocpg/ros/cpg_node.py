"""`astrocpg ros cpg`: the spiking CPG as a ROS 1 node.

Each tick runs the controller's tick (T_epoch = 10 emulator steps, the SNIP's spike
counts read once), and publishes

* one std_msgs/Float64 per joint on ``<ns>/<joint>_position_controller/command``
  (the ros_control convention: a Gazebo or hardware robot is driven unchanged);
* the same 12 targets as one stamped sensor_msgs/JointState on ``<ns>/joint_command``
  (stamp = the tick's time; the lockstep handshake uses it);
* the 24 motor-neuron spike counts of the tick, std_msgs/Int32MultiArray on
  ``<ns>/motor_spike_counts`` (order in the ``<ns>/motor_names`` parameter);
* the input rate it applied, std_msgs/Float64 on ``<ns>/applied_input_rate``.

Paced, the tick's timed part ends with the bundle (the message the simulator applies);
the other 14 messages go out right after it, once the iteration's clock has stopped
(`astrocpg.ros.cpg_core.CpgOutputs`). Lockstep, every topic is published in the tick,
the bundle last (it releases the simulator's step).

It subscribes to the input rate (std_msgs/Float64, Hz) on ``<ns>/input_rate`` and,
optionally, to sensory spike counts (std_msgs/Int32MultiArray) on
``<ns>/sensory_spike_counts``: the spikes the sensory neurons fired during the last
tick, turned into an equivalent rate (sum of the counts / tick length) when no rate
arrives on the rate topic.

Gaits and steering: the node runs the multi-gait CPG (`astrocpg.cpg.gaits.GaitController`; with
gait tripod, straight and forward it gives the paper's network's spikes exactly) and
also takes a velocity: geometry_msgs/Twist on ``<ns>/cmd_vel`` (``linear.x`` m/s to the
drive rate and direction through the measured speed curve, ``angular.z`` rad/s to the
turn: `astrocpg.cpg.commands.command_from_velocity`; below the slowest walking speed the
drive is the 5 Hz noise level and the astrocyte stops the robot) and the gait as
std_msgs/String on ``<ns>/gait`` (tripod, tetrapod, wave or auto). A velocity sets the
rate like a message on the rate topic; the command takes effect at the next tick.

Walking to a target: a goal, geometry_msgs/PointStamped on ``<ns>/goal`` (x, y in the ``odom``
frame), makes the node walk there by itself: every tick the target sensor
(`astrocpg.cpg.sensing.TargetSensor`, the parameter set's [sensing] mapping) turns the
distance and bearing from the latest nav_msgs/Odometry pose on ``/odom`` into the drive
rate and the turn; within ``sensing.stop_m`` of the goal the drive is the 5 Hz noise
level and the robot stops. A new goal replaces it (a planner sends waypoints this way);
a cmd_vel message cancels it.

Senses (``--senses on|all|LIST``): the CPG built with its sense inputs, reflex circuits
and the danger loop, fed each tick from the robot's own topics only (sensor_msgs/Imu on
``/imu``, geometry_msgs/WrenchStamped on ``<ns>/<LEG>_foot/wrench``, /joint_states against
its own commands, visualization_msgs/MarkerArray on ``<ns>/obstacles``:
`astrocpg.ros.senses`), so the same node drives a real robot.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from .cpg_core import CpgCore, CpgOutputs, Liveness, TickOut, realtime_thread, run_paced
from .node import (STARTUP_GRACE_S, NodeBase, make_publisher, wait_connections,
                   wait_for_subscribers)
from .protocol import DEFAULT_INITIAL_RATE_HZ, DEFAULT_NS, Topics
from .timing import PERIOD_S, PacedClock, TickMailbox, tick_of_stamp

if TYPE_CHECKING:
    from .senses import TopicSenses


class CpgNode(NodeBase):
    def __init__(self, ns: str = DEFAULT_NS, mode: str = "paced", duration_s: float = 0.0,
                 seed: int = 1, params_path: str | None = None, schedule: str | None = None,
                 initial_rate: float = DEFAULT_INITIAL_RATE_HZ, timeout_s: float = 10.0,
                 stats_path: str | None = None, log_path: str | None = None,
                 sim_stale_s: float = 1.0, name: str = "astrocpg_cpg",
                 startup_timeout_s: float = STARTUP_GRACE_S, realtime: bool = False, senses: str = "off"):
        if mode not in ("paced", "lockstep"):
            raise ValueError(f"mode must be paced or lockstep, got {mode!r}")
        # Build (and JIT-compile) the controller before joining the graph; the inputs'
        # rules (rate, sensory counts, cmd_vel, gait, goal) are shared with ROS 2.
        from ..cpg.senses import SensesConfig

        cfg = SensesConfig.parse(senses)  # with senses, the danger loop's inputs too (<ns>/obstacles)
        self.core = CpgCore(seed, params_path, initial_rate, schedule, duration_s, log=bool(log_path),
                            controller_options=dict(senses=cfg, danger=True) if cfg.on else None)
        self.inputs = self.core.inputs
        super().__init__(name)
        rospy = self.rospy
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, Int32MultiArray

        self.mode = mode
        self.topics = Topics(ns)
        self.n_ticks = self.core.n_ticks
        self.timeout_s = timeout_s
        self.startup_timeout_s = startup_timeout_s
        self.stats_path, self.log_path = stats_path, log_path
        self.realtime = realtime
        self.joint_names = self.core.joint_names
        self.motor_names = self.core.motor_names
        self.sim_alive = Liveness(sim_stale_s)

        latch = mode == "lockstep"
        self.pub_cmd = [make_publisher(rospy, self.topics.command(j), Float64, latch)
                        for j in self.joint_names]
        self.pub_bundle = make_publisher(rospy, self.topics.joint_command, JointState, latch)
        self.pub_counts = make_publisher(rospy, self.topics.motor_counts, Int32MultiArray)
        self.pub_applied = make_publisher(rospy, self.topics.applied_rate, Float64)
        self._all_pubs = [*self.pub_cmd, self.pub_bundle, self.pub_counts, self.pub_applied]
        rospy.set_param(f"{self.topics.ns}/motor_names", list(self.motor_names))
        rospy.set_param(f"{self.topics.ns}/joint_names", list(self.joint_names))

        self.outputs = CpgOutputs.with_messages(self.pub_cmd, self.pub_bundle, self.pub_counts, self.pub_applied,
                                                self.joint_names, self.motor_names, paced=self.mode == "paced")

        self.clock_box = TickMailbox()
        rospy.Subscriber(self.topics.input_rate, Float64, self._on_rate, queue_size=10)
        from geometry_msgs.msg import Twist
        from std_msgs.msg import String

        self.cmd_vel_topic, self.gait_topic = f"{self.topics.ns}/cmd_vel", f"{self.topics.ns}/gait"
        rospy.Subscriber(self.cmd_vel_topic, Twist, self._on_cmd_vel, queue_size=10)
        rospy.Subscriber(self.gait_topic, String, self._on_gait, queue_size=10)
        rospy.Subscriber(self.topics.sensory_counts, Int32MultiArray, self._on_sensory, queue_size=10)
        from geometry_msgs.msg import PointStamped
        from nav_msgs.msg import Odometry

        self.goal_topic = f"{self.topics.ns}/goal"
        rospy.Subscriber(self.goal_topic, PointStamped, self._on_goal, queue_size=10)
        self._Odometry = Odometry
        self._odom_raw: object | None = None  # the latest /odom, undecoded
        rospy.Subscriber(self.topics.odom, rospy.AnyMsg, self._on_odom, queue_size=1)
        self._Clock = Clock
        self.sub_clock = rospy.Subscriber(self.topics.clock, Clock, self._on_clock, queue_size=10)
        self.senses: "TopicSenses | None" = None  # with --senses
        if self.core.ctl.link is None:
            # Only its liveness matters here: AnyMsg skips deserialising 100 messages a second.
            rospy.Subscriber(self.topics.joint_states, rospy.AnyMsg, self._on_state, queue_size=1)
        else:
            self._subscribe_senses(rospy, JointState)

        self.clock = PacedClock()
        self.wall_start: float | None = None
        self.wall_end: float | None = None

    def _subscribe_senses(self, rospy: Any, JointState: Any) -> None:
        """The senses from the robot's own topics only (`astrocpg.ros.senses`): /imu, each
        foot's wrench, /joint_states (also the simulator's liveness) and <ns>/obstacles."""
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import Imu
        from visualization_msgs.msg import MarkerArray

        from .senses import TopicSenses

        t, s = self.topics, TopicSenses(self.joint_names)
        self.senses = s
        self.core.feel_from(s, self.timeout_s if self.mode == "lockstep" else None, self.stop, self._warn)

        def js(msg: Any) -> None:
            self.sim_alive.seen()
            self._warn(s.on_joint_states(msg, t.joint_states))

        rospy.Subscriber(t.joint_states, JointState, js, queue_size=1)
        rospy.Subscriber(t.imu, Imu, lambda m: self._warn(s.on_imu(m, t.imu)), queue_size=1)
        for i, leg in enumerate(s.legs):
            rospy.Subscriber(t.foot_wrench(leg), WrenchStamped,
                             lambda m, i=i, n=t.foot_wrench(leg): self._warn(s.on_wrench(i, m, n)), queue_size=1)
        rospy.Subscriber(t.obstacles, MarkerArray, lambda m: self._warn(s.on_obstacles(m, t.obstacles)),
                         queue_size=1)

    # -- callbacks (rospy's threads) ----------------------------------------------------
    def _warn(self, w) -> None:
        if w is not None:
            self.warn_once(w[0], f"{self.name}: {w[1]}")

    def _on_rate(self, msg) -> None:
        self._warn(self.inputs.on_rate(msg.data, self.topics.input_rate))

    def _on_cmd_vel(self, msg) -> None:
        self._warn(self.inputs.on_cmd_vel(msg.linear.x, msg.angular.z, self.cmd_vel_topic))

    def _on_gait(self, msg) -> None:
        self._warn(self.inputs.on_gait(msg.data, self.gait_topic))

    def _on_goal(self, msg) -> None:
        self._warn(self.inputs.on_goal(msg.point.x, msg.point.y, self.goal_topic))
        if self._odom_raw is not None and self.inputs.wants_pose():
            self._read_pose(self._odom_raw)

    def _on_odom(self, raw) -> None:
        # Decoded only while a goal steers: 100 undecoded messages a second cost the
        # ticking thread almost nothing in interpreter time.
        self._odom_raw = raw
        if self.inputs.wants_pose() or self.senses is not None:  # (the danger loop reads the pose)
            self._read_pose(raw)

    def _read_pose(self, raw) -> None:
        msg = self._Odometry().deserialize(raw._buff)
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.inputs.on_pose(p.x, p.y, q.w, q.x, q.y, q.z)
        if self.senses is not None:
            self.senses.on_odom(msg)  # the pose of its tick is in (a lockstep danger loop waits for it)

    def _on_sensory(self, msg) -> None:
        self._warn(self.inputs.on_sensory(msg.data, self.topics.sensory_counts))

    def _on_clock(self, msg) -> None:
        self.clock_box.put(tick_of_stamp(msg.clock), msg)

    def _resubscribe_clock(self) -> None:
        self.sub_clock.unregister()
        self.sub_clock = self.rospy.Subscriber(self.topics.clock, self._Clock, self._on_clock, queue_size=10)

    def _on_state(self, _msg) -> None:
        self.sim_alive.seen()

    # -- the tick -------------------------------------------------------------------------
    def tick(self, k: int, stamp) -> TickOut:
        out = self.core.step(k)
        self.outputs.publish(out, stamp)
        return out

    def _check_sim(self) -> None:
        change = self.sim_alive.check()
        if change == "stale":
            self.rospy.logwarn(f"{self.name}: the simulator stopped publishing {self.topics.joint_states} "
                               f"(nothing for {self.sim_alive.stale_s:g} s); still commanding")
        elif change == "resumed":
            self.rospy.loginfo(f"{self.name}: {self.topics.joint_states} resumed")

    def run_paced(self) -> None:
        realtime_thread(self.realtime, lambda m: self.rospy.loginfo(f"{self.name}: {m}"))
        now = self.rospy.Time.now
        self.wall_start, self.wall_end = run_paced(self.clock, self.stop, self.n_ticks,
                                                   lambda k: self.tick(k, now()),
                                                   self.outputs.after_tick, self._check_sim)

    def run_lockstep(self) -> None:
        deadline = self.start_lockstep("the simulator", self.pub_bundle, self.topics.clock,
                                       lambda: self.sub_clock, self._resubscribe_clock)
        if deadline is None:
            return
        if self.senses is not None:
            topic = self.rospy.resolve_name(self.topics.obstacles)
            if any(name == topic for name, _ in self.rospy.get_published_topics()):
                if not self.senses.wait_obstacles(max(deadline - time.monotonic(), 1.0), self.stop):
                    self.rospy.logwarn(f"{self.name}: startup: {topic} has a publisher but sent nothing; "
                                       "walking without obstacles until it does")
        k = 0
        self.wall_start = time.monotonic()
        while not self.stop.is_set() and (self.n_ticks is None or k < self.n_ticks):
            # The simulator publishes tick 0 once it has seen us connected (and waited
            # for its own recorder): still the startup phase.
            msg = self.await_peer_tick(self.clock_box, k, deadline, self.topics.clock, "the simulator")
            if msg is None:
                break
            t = time.perf_counter()
            self.tick(k, msg.clock)
            dt = time.perf_counter() - t
            self.clock.stats.record(time.monotonic() - self.wall_start, dt, 0.0, dt > PERIOD_S)
            k += 1
        self.wall_end = time.monotonic()

    def before_paced(self) -> None:
        # Paced: the robot may come later (open loop until then); give subscribers a
        # moment to connect so the first ticks are not lost.
        wait_for_subscribers(self.pub_bundle, 1, 2.0, self.stop)
        wait_connections(self._all_pubs, self.name, 5.0, self.stop)

    @property
    def ticks_done(self) -> int:
        return self.core.ticks_done

    def summary(self) -> dict:
        return {**self.base_summary(self.ticks_done), **self.outputs.summary()}

    def write_outputs(self) -> None:
        self.core.write_outputs(self.stats_path, self.log_path, self.clock, self.summary())


def main(args) -> int:
    node = CpgNode(ns=args.ns, mode=args.mode, duration_s=args.duration, seed=args.seed,
                   params_path=args.params, schedule=args.schedule, initial_rate=args.initial_rate,
                   timeout_s=args.timeout, stats_path=args.stats, log_path=args.log,
                   startup_timeout_s=args.startup_timeout, realtime=args.realtime,
                   senses=getattr(args, "senses", "off"))
    return node.run()
