"""Topic names, input validation and the input-rate schedule shared by the ROS nodes."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

DEFAULT_NS = "/hexapod"
#: Highest accepted input rate: the input neurons are Poisson sources on 1 ms chip
#: steps, so a rate above 1000 Hz has no meaning (a spike probability above 1).
MAX_RATE_HZ = 1000.0
#: Rate the CPG node holds until the first valid rate arrives (the paper's sensory
#: noise level, which does not make the robot walk).
DEFAULT_INITIAL_RATE_HZ = 5.0


def norm_ns(ns: str) -> str:
    ns = "/" + ns.strip("/")
    return "" if ns == "/" else ns


@dataclass(frozen=True)
class Topics:
    ns: str = DEFAULT_NS

    def __post_init__(self):
        object.__setattr__(self, "ns", norm_ns(self.ns))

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
    odom = "/odom"
    clock = "/clock"


def check_rate(value) -> tuple[float | None, str | None]:
    """(rate, None) if `value` is a usable input rate in Hz, else (None, reason)."""
    try:
        r = float(value)
    except (TypeError, ValueError):
        return None, "not a number"
    if math.isnan(r):
        return None, "NaN"
    if math.isinf(r):
        return None, "infinite"
    if r < 0.0:
        return None, "negative"
    if r > MAX_RATE_HZ:
        return None, f"above {MAX_RATE_HZ:g} Hz"
    return r, None


class RateSchedule:
    """Piecewise-constant input rate over time: [(t_start_s, rate_hz), ...].

    Spec strings: "walk" (the paper's Fig. 5 protocol, 20/30/45 Hz over thirds of the
    duration), a constant ("30"), or "t:rate,t:rate,..." ("0:20,20:30,40:45").
    """

    def __init__(self, steps: list[tuple[float, float]]):
        if not steps:
            raise ValueError("an input schedule needs at least one step")
        steps = sorted((float(t), float(r)) for t, r in steps)
        if steps[0][0] > 0.0:
            steps.insert(0, (0.0, DEFAULT_INITIAL_RATE_HZ))
        for t, r in steps:
            ok, why = check_rate(r)
            if ok is None:
                raise ValueError(f"schedule rate {r!r} at t={t} s is {why}")
        self.steps = steps
        self._t = [t for t, _ in steps]

    @classmethod
    def walk(cls, duration_s: float = 60.0) -> "RateSchedule":
        third = duration_s / 3.0
        return cls([(0.0, 20.0), (third, 30.0), (2 * third, 45.0)])

    @classmethod
    def parse(cls, spec: str, duration_s: float = 60.0) -> "RateSchedule":
        spec = spec.strip()
        if spec == "walk":
            return cls.walk(duration_s)
        if ":" not in spec:
            return cls([(0.0, float(spec))])
        steps = []
        for part in spec.split(","):
            t, r = part.split(":")
            steps.append((float(t), float(r)))
        return cls(steps)

    def rate_at(self, t_s: float) -> float:
        i = bisect.bisect_right(self._t, t_s + 1e-12) - 1
        return self.steps[max(i, 0)][1]

    def rate_at_tick(self, k: int, period_s: float = 0.01) -> float:
        return self.rate_at(k * period_s)

    def spec(self) -> str:
        return ",".join(f"{t:g}:{r:g}" for t, r in self.steps)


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
