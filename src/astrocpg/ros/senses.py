"""A CPG node's senses from the topics a real hexapod has, for ROS 1 and ROS 2 alike.

With ``--senses on`` a CPG node reads the body only from these topics (never from the
simulator's objects), so the same node drives a real robot:

| topic | message | sense |
|---|---|---|
| ``/imu`` | sensor_msgs/Imu | roll and pitch from ``orientation``, the yaw rate from ``angular_velocity`` (the IMU's own frame, REP 145) turned into the world's vertical |
| ``<ns>/<LEG>_foot/wrench`` | geometry_msgs/WrenchStamped | the foot's load: the magnitude of ``wrench.force`` (N), so a force sensor in the foot's own frame reads the same |
| ``/joint_states`` | sensor_msgs/JointState | each servo's tracking error: the node's own last command minus ``position`` (matched by name) |
| ``<ns>/obstacles`` | visualization_msgs/MarkerArray | the danger loop: each CYLINDER marker (``odom`` frame) is an obstacle at ``pose.position`` x, y of radius ``scale.x / 2``; DELETE / DELETEALL remove them |

`TopicSenses` takes the messages as the middleware hands them (the field names are the
same in ROS 1 and ROS 2; only the stamp differs, read by `stamp_ns`), keeps the latest
valid values under a lock and gives each tick a `TopicReading` with the fields of the
robot's ``Measurement`` that the senses' encoder reads (`astrocpg.cpg.senses`). The
roll, pitch and yaw rate come from the IMU by the body's own rule
(`astrocpg.robot.imu.imu_signals`), so a lockstep run over ROS feels exactly what
the in-process loop feels. A bad message (a non-finite value, a wrong length) is
dropped with a (key, text) warning for the node to log once. Nothing here imports a
ROS client library.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..anatomy import JOINTS, LEGS
from ..cpg.params import SensesParams
from ..cpg.senses import DangerSensor
from ..robot.imu import imu_signals

Warning_ = tuple[str, str] | None

#: The obstacle topic's message and the marker fields read (visualization_msgs/Marker).
OBSTACLE_TYPE = "visualization_msgs/MarkerArray"
MARKER_CYLINDER, MARKER_ADD, MARKER_DELETE, MARKER_DELETEALL = 3, 0, 2, 3
#: Nanoseconds per control tick (100 Hz): a stamp's tick is its time / 10 ms.
TICK_NS = 10_000_000


def stamp_ns(stamp: Any) -> int:
    """A message stamp in integer nanoseconds (rospy's Time or builtin_interfaces/Time)."""
    to_nsec = getattr(stamp, "to_nsec", None)
    if to_nsec is not None:
        return int(to_nsec())
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def tick_of_ns(ns: int) -> int:
    return int(round(int(ns) / TICK_NS))


@dataclass
class TopicReading:
    """One tick's senses as the encoder reads them (`astrocpg.cpg.senses.BodyReading`)."""

    foot_forces_n: np.ndarray
    tracking_error_rad: np.ndarray
    roll_rad: float
    pitch_rad: float
    yaw_rate_rad_s: float


class TopicSenses:
    """The latest IMU, foot-load, joint-state and obstacle messages, as the senses' numbers.

    ``legs`` and ``joint_names`` give the orders of the foot loads and tracking errors
    (the anatomy's). Before a topic's first message its sense is silent: no load, a level
    body, no tracking error (until every joint has been measured once)."""

    def __init__(self, joint_names: Sequence[str] = JOINTS, legs: Sequence[str] = LEGS) -> None:
        self.joint_names = tuple(joint_names)
        self.legs = tuple(legs)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        self._cond = threading.Condition()
        self.forces = np.zeros(len(self.legs))
        self.positions = np.zeros(len(self.joint_names))
        self.commanded = np.zeros(len(self.joint_names))
        self.have_positions = False  # every joint measured at least once
        self._measured: set[int] = set()
        self.roll = self.pitch = self.yaw_rate = 0.0
        self.obstacles: tuple[tuple[float, float, float], ...] = ()
        #: The tick of the latest message of each source ("imu", "joint_states", "odom", each leg).
        self.ticks: dict[str, int] = {}
        self.received: dict[str, int] = {}

    # -- messages (the middleware's threads) ----------------------------------------------
    def _seen(self, source: str, stamp: Any) -> None:
        try:
            self.ticks[source] = tick_of_ns(stamp_ns(stamp))
        except (AttributeError, TypeError, ValueError):
            pass
        self.received[source] = self.received.get(source, 0) + 1
        self._cond.notify_all()

    def on_imu(self, msg: Any, topic: str = "/imu") -> Warning_:
        q, w = msg.orientation, msg.angular_velocity
        vals = (q.w, q.x, q.y, q.z, w.x, w.y, w.z)
        if not all(math.isfinite(v) for v in vals):
            return "imu:nan", f"dropped a {topic} message with a non-finite orientation or angular velocity"
        if abs(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z - 1.0) > 1e-3:
            return "imu:norm", (f"dropped a {topic} message whose orientation is not a unit quaternion "
                                "(an IMU without orientation cannot give roll and pitch)")
        roll, pitch, yaw_rate = imu_signals(*vals)
        with self._cond:
            self.roll, self.pitch, self.yaw_rate = roll, pitch, yaw_rate
            self._seen("imu", msg.header.stamp)
        return None

    def on_wrench(self, leg: int, msg: Any, topic: str = "wrench") -> Warning_:
        f = msg.wrench.force
        if not all(math.isfinite(v) for v in (f.x, f.y, f.z)):
            return f"wrench:{leg}:nan", f"dropped a {topic} message with a non-finite force"
        load = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
        with self._cond:
            self.forces[leg] = load
            self._seen(self.legs[leg], msg.header.stamp)
        return None

    def on_joint_states(self, msg: Any, topic: str = "/joint_states") -> Warning_:
        names, pos = list(msg.name), list(msg.position)
        if len(names) != len(pos):
            return "js:len", f"dropped a {topic} message: {len(names)} names but {len(pos)} positions"
        idx, vals = [], []
        for n, q in zip(names, pos):
            i = self._index.get(n)
            if i is None:
                continue  # another joint of the robot (a gripper, a head): not a sense here
            if not math.isfinite(q):
                return f"js:nan:{n}", f"dropped a {topic} message with a non-finite position of {n}"
            idx.append(i)
            vals.append(q)
        with self._cond:
            self.positions[idx] = vals
            if not self.have_positions:  # a driver may publish its joints in several messages
                self._measured.update(idx)
                self.have_positions = len(self._measured) == len(self.joint_names)
            self._seen("joint_states", msg.header.stamp)
        return None

    def on_odom(self, msg: Any) -> None:
        """Only the odometry's tick: a lockstep danger loop waits for the tick's pose."""
        with self._cond:
            self._seen("odom", msg.header.stamp)

    def on_obstacles(self, msg: Any, topic: str = "obstacles") -> Warning_:
        """A MarkerArray: its ADD cylinders are the obstacles (the array replaces the last
        one; a DELETEALL marker clears them, DELETE markers are ignored)."""
        out: list[tuple[float, float, float]] = []
        for m in getattr(msg, "markers", ()):
            if m.action == MARKER_DELETEALL:
                out = []
                continue
            if m.action != MARKER_ADD or m.type != MARKER_CYLINDER:
                continue
            x, y, r = m.pose.position.x, m.pose.position.y, 0.5 * m.scale.x
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(r) and r > 0):
                return "obstacles:bad", (f"dropped a {topic} message: a cylinder at ({x!r}, {y!r}) of radius "
                                         f"{r!r} (scale.x / 2 must be a positive, finite number)")
            out.append((float(x), float(y), float(r)))
        with self._cond:
            self.obstacles = tuple(out)
            self.received["obstacles"] = self.received.get("obstacles", 0) + 1
            self._cond.notify_all()
        return None

    def wait_obstacles(self, timeout_s: float, stop: threading.Event | None = None) -> bool:
        """Lockstep, before tick 0, when a node publishes the obstacle topic (the simulator
        latches its world's): wait for that message, so that the world is felt from the first
        tick as in the in-process loop, whichever connection delivers first. True once in."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not self.received.get("obstacles"):
                left = deadline - time.monotonic()
                if left <= 0 or (stop is not None and stop.is_set()):
                    return False
                self._cond.wait(min(left, 0.05))
            return True

    # -- the tick (the node's ticking thread) ----------------------------------------------
    def sources(self, odom: bool = False) -> tuple[str, ...]:
        return ("imu", "joint_states", *self.legs, *(("odom",) if odom else ()))

    def wait_for(self, tick: int, timeout_s: float, stop: threading.Event | None = None,
                 odom: bool = False) -> list[str]:
        """Lockstep: wait until every source has sent its message of ``tick`` (they come on
        connections of their own, in any order). Returns the sources still missing ([] when
        all are in)."""
        deadline = time.monotonic() + timeout_s
        want = self.sources(odom)
        with self._cond:
            while True:
                missing = [s for s in want if self.ticks.get(s, -1) < tick]
                if not missing or (stop is not None and stop.is_set()):
                    return missing
                left = deadline - time.monotonic()
                if left <= 0:
                    return missing
                self._cond.wait(min(left, 0.05))

    def command(self, targets: "np.ndarray | Sequence[float]") -> None:
        """The targets the node has just commanded: the tracking errors' reference."""
        with self._cond:
            self.commanded[:] = targets

    def danger_rates(self, params: SensesParams, pose: tuple[float, float, float] | None) -> tuple[float, float]:
        """(danger_left, danger_right) for the torso's pose (x, y, heading from the odometry)
        and the obstacles last received: the in-process loop's rule (`cpg.senses.DangerSensor`)."""
        with self._cond:
            obstacles = self.obstacles
        if not obstacles or pose is None:
            return 0.0, 0.0
        return DangerSensor(obstacles, params).rates(*pose)

    def feed(self, ctl: Any, tick: int, pose: tuple[float, float, float] | None, params: SensesParams,
             wait_s: float | None = None, stop: threading.Event | None = None) -> Warning_:
        """Tick ``tick``'s senses into a controller built with senses (``feel``) and, if it has
        them, its danger inputs, from the pose (x, y, heading) and the obstacles. ``wait_s``
        (lockstep): first wait that long for the tick's messages; if some never come, the
        latest are felt and the warning says which."""
        w: Warning_ = None
        if wait_s is not None:
            missing = self.wait_for(tick, wait_s, stop, odom=bool(self.obstacles))
            if missing and not (stop is not None and stop.is_set()):
                w = "senses:late", f"no {', '.join(missing)} for tick {tick} within {wait_s:g} s; feeling the latest"
        ctl.feel(self.reading())
        if "danger_left" in getattr(ctl, "input_names", ()):
            left, right = self.danger_rates(params, pose)
            ctl.set_rates({"danger_left": left, "danger_right": right})
        return w

    def reading(self) -> TopicReading:
        """The senses now (copies)."""
        with self._cond:
            err = self.commanded - self.positions if self.have_positions else np.zeros(len(self.joint_names))
            return TopicReading(self.forces.copy(), err, self.roll, self.pitch, self.yaw_rate)


def obstacle_markers(marker_array_cls: Any, marker_cls: Any, obstacles: Sequence[Any], stamp: Any,
                     frame: str = "odom", height_m: float = 0.2) -> Any:
    """The world's obstacles (``robot.Obstacle`` or (x, y, r)) as the MarkerArray the CPG
    node reads on ``<ns>/obstacles`` (and RViz draws): one CYLINDER per obstacle, standing
    on the ground. ``marker_array_cls`` / ``marker_cls``: visualization_msgs' classes of the
    ROS version at hand."""
    out = marker_array_cls()
    for k, ob in enumerate(obstacles):
        x, y, r = (ob.x, ob.y, ob.r) if hasattr(ob, "r") else ob
        m = marker_cls()
        m.header.frame_id, m.header.stamp = frame, stamp
        m.ns, m.id, m.type, m.action = "obstacles", k, MARKER_CYLINDER, MARKER_ADD
        m.pose.position.x, m.pose.position.y, m.pose.position.z = float(x), float(y), 0.5 * height_m
        m.pose.orientation.w = 1.0
        m.scale.x = m.scale.y = 2.0 * float(r)
        m.scale.z = height_m
        m.color.r, m.color.g, m.color.b, m.color.a = 0.9, 0.3, 0.1, 0.8
        out.markers.append(m)
    return out

