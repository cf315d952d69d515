"""What a CPG node does with its inputs, whatever carries them (ROS 1 or ROS 2).

The input rate, sensory spike counts, a velocity (cmd_vel), a gait, a goal and the pose
arrive on the middleware's threads as plain numbers; `CpgInputs` checks them, keeps the
latest valid ones under a lock and, once per tick, says which rate and command the
controller runs with. A rejected message returns a (key, text) warning for the node to
log once; nothing here imports a ROS client library.
"""

from __future__ import annotations

import threading
from dataclasses import replace

import numpy as np

from ..cpg.commands import Command, auto_gait, check_gait, command_from_velocity
from ..cpg.schedule import RateSchedule
from ..cpg.sensing import TargetSensor
from ..errors import AstrocpgError
from .protocol import rate_or_reason
from .timing import PERIOD_S

Warning_ = tuple[str, str] | None


def yaw_of(w: float, x: float, y: float, z: float) -> float:
    """Heading (rad) of a unit quaternion, about the vertical axis."""
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


class CpgInputs:
    """The latest valid inputs of a CPG node and the rule that turns them into each
    tick's rate and command (topic rate, else sensory counts, else the schedule, else the
    initial rate; a goal overrides them through the target sensor; cmd_vel cancels a goal)."""

    def __init__(self, initial_rate: float, sensor: TargetSensor, schedule: RateSchedule | None = None):
        self._lock = threading.Lock()
        self.rate = initial_rate          # the last valid rate from the topic (held)
        self.topic_rate_seen = False
        self.sensory_rate: float | None = None
        self.schedule = schedule
        self.sensor = sensor
        self.gait = "tripod"
        self.twist: tuple[float, float] | None = None  # the last valid cmd_vel (linear.x, angular.z)
        self.cmd = Command(rate_hz=initial_rate)
        self.cmd_dirty = True             # set_command at the next tick (the controller is not thread-safe)
        self.auto_gait: str | None = None
        self.goal: tuple[float, float] | None = None   # odom frame
        self.pose: tuple[float, float, float] | None = None  # (x, y, yaw) from /odom
        self.goal_cmd: Command | None = None

    # -- messages (the middleware's threads) ----------------------------------------------
    def on_rate(self, value: float, topic: str) -> Warning_:
        rate, why = rate_or_reason(value)
        if rate is None:
            return f"rate:{why}", f"rejected input rate {value!r} on {topic} ({why}); holding {self.rate:g} Hz"
        with self._lock:
            self.rate, self.topic_rate_seen = rate, True
        return None

    def on_cmd_vel(self, x: float, z: float, topic: str) -> Warning_:
        with self._lock:
            gait = self.gait
        try:
            cmd = command_from_velocity(x, z, gait=gait)
        except AstrocpgError as e:
            return f"cmd_vel:{e.param}", f"rejected cmd_vel on {topic} ({e}); holding the last command"
        with self._lock:
            self.twist = (float(x), float(z))
            self.cmd, self.cmd_dirty = cmd, True
            self.rate, self.topic_rate_seen = cmd.rate_hz, True
            self.goal, self.goal_cmd = None, None  # a velocity cancels a goal
        return None

    def on_gait(self, value: str, topic: str) -> Warning_:
        try:
            gait = check_gait(value)
        except AstrocpgError as e:
            return "gait", f"rejected gait {value!r} on {topic} ({e.reason}); keeping {self.gait}"
        with self._lock:
            self.gait = gait
            if self.twist is not None:
                self.cmd = command_from_velocity(*self.twist, gait=gait)
                self.rate, self.topic_rate_seen = self.cmd.rate_hz, True
            else:
                self.cmd = replace(self.cmd, gait=gait)
            self.cmd_dirty = True
        return None

    def on_goal(self, x: float, y: float, topic: str) -> Warning_:
        x, y = float(x), float(y)
        if not (np.isfinite(x) and np.isfinite(y)):
            return "goal", f"rejected goal ({x!r}, {y!r}) on {topic} (not finite)"
        with self._lock:
            self.goal = (x, y)
        return None

    def wants_pose(self) -> bool:
        """Whether a goal is set: only then does the pose from /odom steer (a node may
        leave the 100 messages a second undecoded until then)."""
        return self.goal is not None

    def on_pose(self, x: float, y: float, qw: float, qx: float, qy: float, qz: float) -> None:
        yaw = yaw_of(qw, qx, qy, qz)
        with self._lock:
            self.pose = (float(x), float(y), yaw)

    def on_sensory(self, counts, topic: str) -> Warning_:
        data = np.asarray(counts, dtype=float)
        if data.size == 0 or not np.all(np.isfinite(data)) or np.any(data < 0):
            return "sensory", (f"rejected sensory spike counts {list(counts)[:8]!r} on {topic} "
                               "(empty, negative or not finite)")
        rate, why = rate_or_reason(float(data.sum()) / PERIOD_S)
        if rate is None:
            return "sensory-rate", f"rejected sensory spike counts: equivalent rate is {why}"
        with self._lock:
            self.sensory_rate = rate
        return None

    # -- the tick (the ticking thread) ----------------------------------------------------
    def current_rate(self, k: int) -> float:
        """The rate for tick k: the topic's last valid rate, else the sensory counts'
        equivalent rate, else the schedule, else the initial rate."""
        with self._lock:
            if self.topic_rate_seen:
                return self.rate
            if self.sensory_rate is not None:
                return self.sensory_rate
        if self.schedule is not None:
            return self.schedule.rate_at_tick(k, PERIOD_S)
        return self.rate

    def _goal_command(self) -> Command | None:
        with self._lock:
            goal, pose, gait = self.goal, self.pose, self.gait
        if goal is None or pose is None:
            return None
        return self.sensor.command_to(pose[0], pose[1], pose[2], goal[0], goal[1], gait=gait)

    def for_tick(self, k: int) -> tuple[float, Command | None]:
        """(rate, command) for tick k; the command is None when the controller's current
        one still holds (``set_command`` only on a change)."""
        goal_cmd = self._goal_command()
        if goal_cmd is not None:  # the target sensor drives (rate and turn) toward the goal
            rate = goal_cmd.rate_hz
            with self._lock:
                self.rate, self.topic_rate_seen = rate, True  # held if the goal is cancelled
                if goal_cmd != self.goal_cmd:
                    self.cmd, self.cmd_dirty, self.goal_cmd = goal_cmd, True, goal_cmd
        else:
            rate = self.current_rate(k)
        with self._lock:
            cmd, dirty, self.cmd_dirty = self.cmd, self.cmd_dirty, False
        if cmd.gait == "auto" and auto_gait(rate) != self.auto_gait:
            dirty = True  # gait=auto follows whatever rate is applied (topic, sensory or schedule)
        if not dirty:
            return rate, None
        self.auto_gait = auto_gait(rate)
        return rate, replace(cmd, rate_hz=rate)
