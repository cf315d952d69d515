"""`astrocpg ros2 cpg`: the spiking CPG as a ROS 2 node, with the ROS 1 node's topics.

Each tick runs the controller (T_epoch = 10 emulator steps, the SNIP's counts read
once) and publishes one std_msgs/Float64 per joint on
``<ns>/<joint>_position_controller/command``, the 12 targets as one stamped
sensor_msgs/JointState on ``<ns>/joint_command``, the 24 motor neurons' counts
(std_msgs/Int32MultiArray) on ``<ns>/motor_spike_counts`` and the applied rate on
``<ns>/applied_input_rate``. Inputs, with the rules shared with ROS 1
(`astrocpg.ros.inputs.CpgInputs`): ``<ns>/input_rate``, ``<ns>/sensory_spike_counts``,
``<ns>/cmd_vel`` (Twist), ``<ns>/gait`` (String), ``<ns>/goal`` (PointStamped) with the
pose from ``/odom``; with ``--senses`` the body's senses from ``/imu``,
``<ns>/<LEG>_foot/wrench``, ``/joint_states`` and ``<ns>/obstacles`` only (`astrocpg.ros.senses`).
ROS 2 parameters: ``seed``, ``params``, ``mode``, ``duration``,
``schedule`` (read at start), ``gait`` and ``input_rate`` (also at run time, checked:
a bad value is refused with its reason).
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING, Any

from ..ros.cpg_core import CpgCore, CpgOutputs, Liveness, TickOut, realtime_thread, run_paced
from ..ros.protocol import DEFAULT_INITIAL_RATE_HZ, DEFAULT_NS, Topics
from ..ros.timing import PERIOD_S, PacedClock, TickMailbox, tick_to_nsec
from . import qos
from .node import STARTUP_GRACE_S, Node2Base, stamp, tick_of

if TYPE_CHECKING:
    from ..ros.senses import TopicSenses


class Cpg2Node(Node2Base):
    def __init__(self, ns: str = DEFAULT_NS, mode: str = "paced", duration_s: float = 0.0, seed: int = 1,
                 params_path: str | None = None, schedule: str | None = None,
                 initial_rate: float = DEFAULT_INITIAL_RATE_HZ, gait: str = "tripod", timeout_s: float = 10.0,
                 startup_timeout_s: float = STARTUP_GRACE_S, stats_path: str | None = None,
                 log_path: str | None = None, realtime: bool = False, name: str = "astrocpg_cpg",
                 wait_for: tuple[str, ...] = (), senses: str = "off"):
        from ..cpg.senses import SensesConfig

        # The controller, its inputs' rules and the log, as the ROS 1 node has them; with
        # senses, the danger loop's inputs too (<ns>/obstacles).
        cfg = SensesConfig.parse(senses)
        self.core = CpgCore(seed, params_path, initial_rate, schedule, duration_s, gait, log=bool(log_path),
                            controller_options=dict(senses=cfg, danger=True) if cfg.on else None)
        self.inputs = self.core.inputs
        initial_rate, gait = self.core.initial_rate, self.core.gait
        super().__init__(name, overrides=dict(seed=int(seed), params=params_path or "", mode=mode,
                                              duration=float(duration_s), schedule=schedule or "",
                                              gait=gait, input_rate=float(initial_rate)),
                         use_sim_time=(mode == "lockstep"),
                         middleware_fifo=5 if realtime and mode == "paced" else None)
        node = self.node
        self.mode = str(self.param("mode", mode))
        self.param("seed", int(seed))
        self.param("params", params_path or "")
        self.param("duration", float(duration_s))
        self.param("schedule", schedule or "")
        self.param("gait", gait)
        self.param("input_rate", float(initial_rate))
        self.topics = Topics(ns)
        self.n_ticks = self.core.n_ticks
        self.timeout_s, self.startup_timeout_s = timeout_s, startup_timeout_s
        self.stats_path, self.log_path, self.realtime = stats_path, log_path, realtime
        self.wait_for = tuple(wait_for)
        self.joint_names, self.motor_names = self.core.joint_names, self.core.motor_names
        node.declare_parameter("joint_names", list(self.joint_names))
        node.declare_parameter("motor_names", list(self.motor_names))
        node.add_on_set_parameters_callback(self._on_set_parameters)

        from geometry_msgs.msg import PointStamped, Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, Int32MultiArray, String

        t = self.topics
        cmd_q = qos.handshake() if self.mode == "lockstep" else qos.reliable()
        self.pub_cmd = [node.create_publisher(Float64, t.command(j), qos.reliable()) for j in self.joint_names]
        self.pub_bundle = node.create_publisher(JointState, t.joint_command, cmd_q)
        self.pub_counts = node.create_publisher(Int32MultiArray, t.motor_counts, qos.reliable())
        self.pub_applied = node.create_publisher(Float64, t.applied_rate, qos.reliable())
        self.pubs = [*self.pub_cmd, self.pub_bundle, self.pub_counts, self.pub_applied]
        self.cmd_vel_topic, self.gait_topic, self.goal_topic = f"{t.ns}/cmd_vel", f"{t.ns}/gait", f"{t.ns}/goal"
        node.create_subscription(Float64, t.input_rate, lambda m: self._warn(self.inputs.on_rate(m.data, t.input_rate)),
                                 qos.reliable())
        node.create_subscription(Twist, self.cmd_vel_topic, lambda m: self._warn(
            self.inputs.on_cmd_vel(m.linear.x, m.angular.z, self.cmd_vel_topic)), qos.reliable())
        node.create_subscription(String, self.gait_topic, lambda m: self._warn(
            self.inputs.on_gait(m.data, self.gait_topic)), qos.reliable())
        node.create_subscription(Int32MultiArray, t.sensory_counts, lambda m: self._warn(
            self.inputs.on_sensory(m.data, t.sensory_counts)), qos.reliable())
        node.create_subscription(PointStamped, self.goal_topic, self._on_goal, qos.reliable())
        self._Odometry = Odometry
        self._odom_raw: bytes | None = None  # the latest /odom, undecoded
        self.senses: "TopicSenses | None" = None  # with --senses
        # with senses in lockstep the simulator's body topics are reliable and latched: the
        # node waits for each tick's, tick 0's too
        body_q = qos.latched() if self.mode == "lockstep" and cfg.on else qos.sensor_data()
        node.create_subscription(Odometry, t.odom, self._on_odom, body_q, raw=True)
        self.sim_alive = Liveness(1.0)
        if cfg.on:
            self._subscribe_senses(body_q)
        elif self.mode == "paced":  # only its liveness matters: the simulator's stop is logged
            node.create_subscription(JointState, t.joint_states, lambda _m: self.sim_alive.seen(),
                                     qos.sensor_data(), raw=True)
        self.clock_box = TickMailbox()
        self.sub_clock = node.create_subscription(Clock, t.clock, lambda m: self.clock_box.put(tick_of(m.clock), m),
                                                  qos.handshake())

        self.outputs = CpgOutputs.with_messages(self.pub_cmd, self.pub_bundle, self.pub_counts, self.pub_applied,
                                                self.joint_names, self.motor_names, paced=self.mode == "paced")
        self.clock = PacedClock()
        self.python_threads: int | None = None

    # -- callbacks (the executor's thread) ----------------------------------------------------
    def _warn(self, w) -> None:
        if w is not None:
            self.warn_once(w[0], f"{self.name}: {w[1]}")

    def _on_odom(self, raw: bytes) -> None:
        # Decoded only while a goal steers (as the ROS 1 node does), or for the danger loop.
        self._odom_raw = raw
        if self.inputs.wants_pose() or self.senses is not None:
            self._read_pose(raw)

    def _read_pose(self, raw: bytes) -> None:
        from rclpy.serialization import deserialize_message

        m = deserialize_message(raw, self._Odometry)
        p, q = m.pose.pose.position, m.pose.pose.orientation
        self.inputs.on_pose(p.x, p.y, q.w, q.x, q.y, q.z)
        if self.senses is not None:
            self.senses.on_odom(m)  # the pose of its tick is in (a lockstep danger loop waits for it)

    def _subscribe_senses(self, body_q: Any) -> None:
        """The senses from the robot's own topics only (`astrocpg.ros.senses`): /imu, each
        foot's wrench, /joint_states (also the simulator's liveness) and <ns>/obstacles."""
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import Imu, JointState
        from visualization_msgs.msg import MarkerArray

        from ..ros.senses import TopicSenses

        node, t = self.node, self.topics
        s = self.senses = TopicSenses(self.joint_names)
        self.core.feel_from(s, self.timeout_s if self.mode == "lockstep" else None, self.stop, self._warn)

        def js(m: Any) -> None:
            self.sim_alive.seen()
            self._warn(s.on_joint_states(m, t.joint_states))

        node.create_subscription(JointState, t.joint_states, js, body_q)
        node.create_subscription(Imu, t.imu, lambda m: self._warn(s.on_imu(m, t.imu)), body_q)
        for i, leg in enumerate(s.legs):
            node.create_subscription(WrenchStamped, t.foot_wrench(leg), lambda m, i=i, n=t.foot_wrench(leg):
                                     self._warn(s.on_wrench(i, m, n)), body_q)
        node.create_subscription(MarkerArray, t.obstacles, lambda m: self._warn(s.on_obstacles(m, t.obstacles)),
                                 qos.latched())

    def _on_goal(self, m) -> None:
        self._warn(self.inputs.on_goal(m.point.x, m.point.y, self.goal_topic))
        if self._odom_raw is not None and self.inputs.wants_pose():
            self._read_pose(self._odom_raw)

    def _check_sim(self) -> None:
        """Paced: say once that the simulator stopped publishing (and when it resumes);
        the CPG node keeps commanding, open loop."""
        change = self.sim_alive.check()
        if change == "stale":
            self.log.warning(f"{self.name}: the simulator stopped publishing {self.topics.joint_states} "
                             f"(nothing for {self.sim_alive.stale_s:g} s); still commanding")
        elif change == "resumed":
            self.log.info(f"{self.name}: {self.topics.joint_states} resumed")

    def _on_set_parameters(self, params: list) -> Any:
        """Run-time changes: ``gait`` and ``input_rate`` act as a message on their topic
        would; the others are read at start and refused here."""
        from rcl_interfaces.msg import SetParametersResult

        for p in params:
            if p.name == "gait":
                w = self.inputs.on_gait(str(p.value), "the gait parameter")
            elif p.name == "input_rate":
                w = self.inputs.on_rate(p.value, "the input_rate parameter")
            elif p.name == "use_sim_time":
                w = None
            else:
                return SetParametersResult(successful=False, reason=f"{p.name} is read at start only")
            if w is not None:
                return SetParametersResult(successful=False, reason=w[1])
        return SetParametersResult(successful=True)

    # -- the tick ---------------------------------------------------------------------------
    def tick(self, k: int, stamp) -> TickOut:
        out = self.core.step(k)
        self.outputs.publish(out, stamp)
        if k == 1:  # the Python threads a tick could wait for (paced: this one only)
            self.python_threads = threading.active_count()
        return out

    def run_paced(self) -> None:
        realtime_thread(self.realtime, lambda m: self.log.info(f"{self.name}: {m}"))
        # A moment for subscribers to match so that the first ticks are not lost.
        t_end = time.monotonic() + 2.0
        while time.monotonic() < t_end and self.pub_bundle.get_subscription_count() < 1 and not self.stop.is_set():
            self.stop.wait(0.02)
        self.wait_others()
        ros_clock = self.node.get_clock()
        self.take_over_spinning()
        self.wall_start, self.wall_end = run_paced(self.clock, self.stop, self.n_ticks,
                                                   lambda k: self.tick(k, ros_clock.now().to_msg()),
                                                   self.outputs.after_tick, self._check_sim, idle=self.spin_for)

    def run_lockstep(self) -> None:
        if not self.wait_matched("the simulator", self.pub_bundle, self.sub_clock, self.startup_timeout_s):
            return
        if self.senses is not None:  # a world with obstacles is felt from tick 0 (TopicSenses.wait_obstacles)
            topic = self.node.resolve_topic_name(self.topics.obstacles)
            if self.node.count_publishers(topic) > 0 and not self.senses.wait_obstacles(self.startup_timeout_s,
                                                                                         self.stop):
                self.node.get_logger().warning(f"startup: {topic} has a publisher but sent nothing; "
                                               "walking without obstacles until it does")
        k = 0
        self.wall_start = time.monotonic()
        while not self.stop.is_set() and (self.n_ticks is None or k < self.n_ticks):
            timeout = self.startup_timeout_s if k == 0 else self.timeout_s
            msg = self.await_peer(self.clock_box, k, self.topics.clock, "the simulator", timeout)
            if msg is None:
                break
            t = time.perf_counter()
            self.tick(k, stamp(tick_to_nsec(k)))
            dt = time.perf_counter() - t
            self.clock.stats.record(time.monotonic() - self.wall_start, dt, 0.0, dt > PERIOD_S)
            k += 1
        self.wall_end = time.monotonic()
        time.sleep(0.2)  # the last command stays up for late readers

    @property
    def ticks_done(self) -> int:
        return self.core.ticks_done

    def summary(self) -> dict:
        return {**self.base_summary(self.ticks_done), **self.outputs.summary(),
                "python_threads_while_ticking": self.python_threads}

    def write_outputs(self) -> None:
        self.core.write_outputs(self.stats_path, self.log_path, self.clock, self.summary())


def main(args) -> int:
    node = Cpg2Node(ns=args.ns, mode=args.mode, duration_s=args.duration, seed=args.seed, params_path=args.params,
                    schedule=args.schedule, initial_rate=args.initial_rate, gait=args.gait, timeout_s=args.timeout,
                    startup_timeout_s=args.startup_timeout, stats_path=args.stats, log_path=args.log,
                    realtime=args.realtime, wait_for=tuple(args.wait_for or ()),
                    senses=getattr(args, "senses", "off"))
    return node.run()
