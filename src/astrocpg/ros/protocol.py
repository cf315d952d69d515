"""Topic names and message-level input validation shared by the ROS nodes (schedules are
`astrocpg.cpg.schedule.RateSchedule`, rates are checked by `astrocpg.checks`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .. import checks
from ..checks import MAX_RATE_HZ
from ..cpg.schedule import RateSchedule
from ..defaults import ROS_INITIAL_RATE_HZ, ROS_NS
from ..errors import AstrocpgError
from .names import check_namespace

__all__ = ["DEFAULT_INITIAL_RATE_HZ", "DEFAULT_NS", "MAX_RATE_HZ", "OnceLog", "RateSchedule", "Topics", "rate_or_reason"]

DEFAULT_NS = ROS_NS
#: Rate the CPG node holds until the first valid rate arrives (the paper's sensory
#: noise level, which does not make the robot walk).
DEFAULT_INITIAL_RATE_HZ = ROS_INITIAL_RATE_HZ


def norm_ns(ns: str) -> str:
    ns = "/" + ns.strip("/")
    return "" if ns == "/" else ns


@dataclass(frozen=True)
class Topics:
    ns: str = DEFAULT_NS

    def __post_init__(self):
        object.__setattr__(self, "ns", norm_ns(check_namespace(self.ns)))

    @property
    def input_rate(self) -> str:
        return f"{self.ns}/input_rate"

    @property
    def applied_rate(self) -> str:
        return f"{self.ns}/applied_input_rate"

    @property
    def sensory_counts(self) -> str:
        return f"{self.ns}/sensory_spike_counts"

    @property
    def motor_counts(self) -> str:
        return f"{self.ns}/motor_spike_counts"

    @property
    def joint_command(self) -> str:
        return f"{self.ns}/joint_command"

    def command(self, joint: str) -> str:
        return f"{self.ns}/{joint}_position_controller/command"

    joint_states = "/joint_states"
    #: The torso's IMU (sensor_msgs/Imu): orientation and angular velocity; no accelerometer.
    imu = "/imu"

    def foot_wrench(self, leg: str) -> str:
        """A foot's load (geometry_msgs/WrenchStamped), named as a force-torque sensor broadcaster names it."""
        return f"{self.ns}/{leg}_foot/wrench"

    @property
    def obstacles(self) -> str:
        """The obstacles the danger loop avoids (visualization_msgs/MarkerArray of cylinders)."""
        return f"{self.ns}/obstacles"

    odom = "/odom"
    clock = "/clock"


def rate_or_reason(value: object) -> tuple[float | None, str | None]:
    """(rate, None) if ``value`` is a usable input rate in Hz, else (None, why): the nodes
    log and drop a bad message instead of raising. Not a rule of its own: the rule is
    `astrocpg.checks.check_rate`, the project's one rate check."""
    try:
        return checks.check_rate(value, "rate"), None
    except AstrocpgError as e:
        kind = _rate_problem(value)
        return None, f"{e} ({kind})" if kind else str(e)


def _rate_problem(value: object) -> str | None:
    """A short name of what is wrong with a rejected rate (one log line per kind)."""
    try:
        r = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return "not a number"
    if math.isnan(r):
        return "NaN"
    if math.isinf(r):
        return "infinite"
    if r < 0.0:
        return "negative"
    if r > MAX_RATE_HZ:
        return f"above {MAX_RATE_HZ:g} Hz"
    return None


class OnceLog:
    """Log each distinct problem once (and count repeats) instead of flooding."""

    def __init__(self, log):
        self._log = log
        self.counts: dict[str, int] = {}

    def __call__(self, key: str, msg: str) -> bool:
        n = self.counts.get(key, 0)
        self.counts[key] = n + 1
        if n == 0:
            self._log(msg)
            return True
        return False

    def reset(self, key: str) -> None:
        self.counts.pop(key, None)
