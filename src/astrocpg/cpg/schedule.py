"""Piecewise-constant input-rate schedules, ``"0:5,20:20,40:30"`` = 5 Hz from 0 s, 20 Hz from 20 s..."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..loihi.network import NetworkError

MAX_RATE_HZ = 1000.0  # one spike per 1 ms step at most
MAX_DURATION_S = 24 * 3600.0


def check_duration(duration_s: object, max_s: float = MAX_DURATION_S) -> float:
    """A run's length in seconds: a finite number in (0, max_s]; the error names --duration."""
    try:
        d = float(duration_s)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise NetworkError(f"--duration = {duration_s!r} is not a number of seconds") from None
    if not math.isfinite(d) or d <= 0:
        raise NetworkError(f"--duration = {duration_s!r} must be a positive number of seconds")
    if d > max_s:
        raise NetworkError(f"--duration = {duration_s!r} s is more than the {max_s:g} s this command allows")
    return d


@dataclass(frozen=True)
class RateSchedule:
    """Rates in Hz, each holding from its start time (s) until the next one."""

    times_s: tuple[float, ...]
    rates_hz: tuple[float, ...]

    def __post_init__(self) -> None:
        if not self.times_s or len(self.times_s) != len(self.rates_hz):
            raise NetworkError("schedule: needs one or more time:rate pairs")
        if self.times_s[0] != 0:
            raise NetworkError(f"schedule: the first segment must start at 0 s, not {self.times_s[0]}")
        for t in self.times_s:
            if not math.isfinite(t) or t < 0:
                raise NetworkError(f"schedule: time {t!r} must be a finite, non-negative number of seconds")
        for a, b in zip(self.times_s, self.times_s[1:]):
            if not b > a:
                raise NetworkError(f"schedule: times must increase, but {b} follows {a}")
        for r in self.rates_hz:
            if not math.isfinite(r) or r < 0 or r > MAX_RATE_HZ:
                raise NetworkError(f"schedule: rate {r!r} Hz must be finite and in 0..{MAX_RATE_HZ:g}")

    @classmethod
    def parse(cls, text: str) -> "RateSchedule":
        """Parse ``"t:rate,t:rate,..."`` (seconds and Hz)."""
        times, rates = [], []
        if not isinstance(text, str) or not text.strip():
            raise NetworkError(f"schedule {text!r}: expected 't:rate,t:rate,...'")
        for part in text.split(","):
            bits = part.strip().split(":")
            if len(bits) != 2:
                raise NetworkError(f"schedule {text!r}: segment {part.strip()!r} is not 't:rate'")
            try:
                times.append(float(bits[0]))
                rates.append(float(bits[1]))
            except ValueError:
                raise NetworkError(f"schedule {text!r}: segment {part.strip()!r} has a non-number") from None
        return cls(tuple(times), tuple(rates))

    @classmethod
    def constant(cls, rate_hz: float) -> "RateSchedule":
        return cls((0.0,), (float(rate_hz),))

    def rate_at(self, t_s: float) -> float:
        r = self.rates_hz[0]
        for t0, rr in zip(self.times_s, self.rates_hz):
            if t_s >= t0:
                r = rr
        return r

    def segments(self, duration_s: float) -> list[tuple[float, float, float]]:
        """(t0, t1, rate) for each segment that starts before ``duration_s``."""
        out = []
        for k, (t0, r) in enumerate(zip(self.times_s, self.rates_hz)):
            if t0 >= duration_s:
                break
            t1 = self.times_s[k + 1] if k + 1 < len(self.times_s) else duration_s
            out.append((t0, min(t1, duration_s), r))
        return out

    def __str__(self) -> str:
        return ",".join(f"{t:g}:{r:g}" for t, r in zip(self.times_s, self.rates_hz))


#: The paper's Fig. 5 protocol: 5 Hz noise, then 20, 30 and 45 Hz, 20 s each (plus a return to 20 Hz).
FIG5_SCHEDULE = "0:5,20:20,40:30,60:45,80:20"
FIG5_DURATION_S = 100.0
