"""Topic names, input validation and the input-rate schedule shared by the ROS nodes."""

from __future__ import annotations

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
    """The input-rate schedule by simulated time: the project's piecewise-constant
    `astrocpg.cpg.schedule.RateSchedule`, plus the spec strings the ROS commands take:

    * "walk": the paper's Fig. 5 protocol (5 Hz noise, then 20, 30, 45 and 20 Hz),
      compressed in time to fit the run's duration (100 s: the original times);
    * "fig5": the Fig. 5 protocol with its original times;
    * a constant ("30"), or "t:rate,t:rate,..." ("0:20,20:30,40:45").
    """

    def __init__(self, schedule):
        self.schedule = schedule

    @classmethod
    def walk(cls, duration_s: float = 60.0) -> "RateSchedule":
        from astrocpg.cpg.schedule import FIG5_DURATION_S, FIG5_SCHEDULE
        from astrocpg.cpg.schedule import RateSchedule as Sched

        base = Sched.parse(FIG5_SCHEDULE)
        scale = float(duration_s) / FIG5_DURATION_S
        return cls(Sched(tuple(t * scale for t in base.times_s), base.rates_hz))

    @classmethod
    def parse(cls, spec: str, duration_s: float = 60.0) -> "RateSchedule":
        from astrocpg.cpg.schedule import FIG5_SCHEDULE
        from astrocpg.cpg.schedule import RateSchedule as Sched
        from astrocpg.loihi.network import NetworkError

        spec = str(spec).strip()
        if spec == "walk":
            return cls.walk(duration_s)
        try:
            if spec == "fig5":
                return cls(Sched.parse(FIG5_SCHEDULE))
            if ":" not in spec:
                return cls(Sched.constant(float(spec)))
            return cls(Sched.parse(spec))
        except (NetworkError, ValueError) as e:
            raise ValueError(f"input schedule {spec!r}: {e}") from None

    @property
    def steps(self) -> list[tuple[float, float]]:
        return list(zip(self.schedule.times_s, self.schedule.rates_hz))

    def rate_at(self, t_s: float) -> float:
        return float(self.schedule.rate_at(t_s + 1e-12))

    def rate_at_tick(self, k: int, period_s: float = 0.01) -> float:
        """The rate of tick k, resolved exactly as the in-process loop does."""
        return self.rate_at(k * period_s)

    def spec(self) -> str:
        """A spec string that parses back to the same floats (repr, not %g)."""
        return ",".join(f"{t!r}:{r!r}" for t, r in self.steps)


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
