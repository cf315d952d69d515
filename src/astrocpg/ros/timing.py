"""Two ways to keep time for the CPG and simulator nodes.

Paced
    Wall clock at 100 Hz, the paper's setting. Each node keeps absolute deadlines
    t0 + k * period on the monotonic clock (no drift), measures the execution time of
    each iteration and counts a deadline miss when an iteration ends after its deadline.
    A late iteration does not make the following ones late: the schedule re-anchors.

Lockstep
    Simulated time; the faster side waits for the slower one, so a run is exact and as
    fast as the two processes allow. The handshake, over ordinary topics:

    * the simulator owns time. At tick k it publishes its state stamped t_k = k * 10 ms
      (`/clock`, `/joint_states`, `/odom`), latched;
    * the CPG node waits for the state of tick k, runs its tick k (T_epoch emulator
      steps) and publishes the joint command bundle stamped t_k
      (`<ns>/joint_command`, sensor_msgs/JointState) besides the ros_control topics;
    * the simulator waits for the bundle stamped t_k, applies it, advances 10 ms and
      publishes the state of tick k + 1.

    Stamps are exact integers (k * 10,000,000 ns), so the tick index is recovered exactly;
    the header's seq is not used (rospy overwrites it). Duplicates and stale messages
    are ignored; a missing message for longer than the timeout stops the node cleanly.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..cpg.params import TICK_S

PERIOD_S = TICK_S  # one control tick, 10 ms (defined once, in the parameter set's timing)
PERIOD_NS = round(TICK_S * 1e9)
RATE_HZ = 1.0 / TICK_S
#: How long before a deadline the paced loop stops running other work (`PacedClock.wait_next`'s
#: ``idle``): a callback that starts just before it still ends before the tick.
IDLE_MARGIN_S = 0.001


def tick_to_nsec(k: int, period_ns: int = PERIOD_NS) -> int:
    return int(k) * int(period_ns)


def nsec_to_tick(ns: int, period_ns: int = PERIOD_NS) -> int:
    return int(round(int(ns) / period_ns))


def stamp_for_tick(k: int, period_ns: int = PERIOD_NS):
    return _time_from_ns(tick_to_nsec(k, period_ns))


def _time_from_ns(ns: int):
    import rospy

    secs, nsecs = divmod(int(ns), 1_000_000_000)
    return rospy.Time(secs, nsecs)


def tick_of_stamp(stamp, period_ns: int = PERIOD_NS) -> int:
    return nsec_to_tick(stamp.to_nsec(), period_ns)


@dataclass
class IterationStats:
    """Per-iteration execution times (seconds) and deadline bookkeeping."""

    period_s: float = PERIOD_S
    exec_s: list = field(default_factory=list)      # compute time of each iteration
    start_s: list = field(default_factory=list)     # iteration start, relative to t0
    lateness_s: list = field(default_factory=list)  # wake-up time minus scheduled time
    misses: int = 0
    miss_iterations: list = field(default_factory=list)
    t0_s: float = math.nan  # the run's t0 on the monotonic clock (time.perf_counter), to line up other logs

    def record(self, start: float, exec_time: float, lateness: float, missed: bool) -> None:
        if missed:
            self.miss_iterations.append(len(self.exec_s))
        self.start_s.append(start)
        self.exec_s.append(exec_time)
        self.lateness_s.append(lateness)
        self.misses += bool(missed)

    def summary(self, sim_time_s: float | None = None, wall_time_s: float | None = None) -> dict:
        ex = np.asarray(self.exec_s, dtype=float) * 1e3
        n = int(ex.size)
        out = {
            "iterations": n,
            "period_ms": self.period_s * 1e3,
            "p50_ms": float(np.percentile(ex, 50)) if n else math.nan,
            "p90_ms": float(np.percentile(ex, 90)) if n else math.nan,
            "p99_ms": float(np.percentile(ex, 99)) if n else math.nan,
            "max_ms": float(ex.max()) if n else math.nan,
            "mean_ms": float(ex.mean()) if n else math.nan,
            "deadline_misses": int(self.misses),
            "miss_iterations": [int(i) for i in self.miss_iterations[:100]],
        }
        late = np.asarray(self.lateness_s, dtype=float) * 1e3
        out["wakeup_lateness_p99_ms"] = float(np.percentile(late, 99)) if late.size else math.nan
        if wall_time_s is None and n:
            wall_time_s = self.start_s[-1] + self.exec_s[-1]
        if sim_time_s is None:
            sim_time_s = n * self.period_s
        out["sim_time_s"] = float(sim_time_s)
        out["wall_time_s"] = float(wall_time_s) if wall_time_s else math.nan
        out["real_time_factor"] = (float(sim_time_s / wall_time_s) if wall_time_s else math.nan)
        # The paper's RTF = t_exec / t_wc with t_wc = 10 ms per iteration, averaged.
        out["paper_rtf_texec_over_twc"] = float(ex.mean() / (self.period_s * 1e3)) if n else math.nan
        return out

    def arrays(self) -> dict:
        return {
            "exec_s": np.asarray(self.exec_s),
            "start_s": np.asarray(self.start_s),
            "lateness_s": np.asarray(self.lateness_s),
            "t0_s": np.float64(self.t0_s),
        }


class PacedClock:
    """Absolute-deadline pacing on the monotonic clock.

    >>> clk = PacedClock(100.0)
    >>> for k in range(3):
    ...     clk.wait_next()          # sleeps until t0 + k * 10 ms
    ...     t = clk.begin()
    ...     ...                      # the iteration's work
    ...     clk.end(t)
    """

    def __init__(self, rate_hz: float = RATE_HZ, spin_s: float = 0.0003):
        self.period = 1.0 / rate_hz
        self.spin_s = spin_s
        self.stats = IterationStats(period_s=self.period)
        self.t0: float | None = None
        self.k = 0
        self._scheduled = 0.0

    def start(self) -> None:
        self.t0 = self.stats.t0_s = time.perf_counter()
        self.k = 0

    def wait_next(self, stop: threading.Event | None = None,
                  idle: Callable[[float], None] | None = None) -> bool:
        """Sleep until the next deadline; False if `stop` was set meanwhile.

        ``idle(timeout_s)``: work that may fill the wait (a middleware's callbacks), called
        with at most the time left until `IDLE_MARGIN_S` before the deadline; it may return
        early and is then called again. The last margin is slept and spun as without it."""
        if self.t0 is None:
            self.start()
        target = self._t0() + self.k * self.period
        while True:
            now = time.perf_counter()
            remaining = target - now
            if stop is not None and stop.is_set():
                return False
            if remaining <= 0:
                break
            if idle is not None and remaining > IDLE_MARGIN_S:
                idle(min(remaining - IDLE_MARGIN_S, 0.05))
            elif remaining > self.spin_s + 0.001:
                time.sleep(min(remaining - self.spin_s, 0.05))
            elif remaining > self.spin_s:
                time.sleep(remaining - self.spin_s)
            # else: a short busy wait for the last fraction of a millisecond
        self._scheduled = target
        return True

    def _t0(self) -> float:
        if self.t0 is None:
            raise RuntimeError("PacedClock: start() was not called")
        return self.t0

    def begin(self) -> float:
        return time.perf_counter()

    def end(self, t_begin: float) -> float:
        t_end = time.perf_counter()
        deadline = self._scheduled + self.period
        missed = t_end > deadline
        t0 = self._t0()
        self.stats.record(t_begin - t0, t_end - t_begin, t_begin - self._scheduled, missed)
        self.k += 1
        if missed:
            # Re-anchor: the next iteration starts at the next free slot, not in a burst.
            behind = int((t_end - t0) / self.period)
            self.k = max(self.k, behind + 1)
        return t_end - t_begin


class TickMailbox:
    """Thread-safe store of the newest message per tick, for the lockstep handshake."""

    def __init__(self):
        self._cond = threading.Condition()
        self._latest_tick = -1
        self._msgs: dict[int, object] = {}

    def put(self, tick: int, msg) -> bool:
        """Store `msg` for `tick`; False (ignored) if it is older than the newest."""
        with self._cond:
            if tick < self._latest_tick:
                return False
            self._latest_tick = tick
            self._msgs[tick] = msg
            for old in [t for t in self._msgs if t < tick - 4]:
                del self._msgs[old]
            self._cond.notify_all()
            return True

    @property
    def latest_tick(self) -> int:
        with self._cond:
            return self._latest_tick

    def wait_for(self, tick: int, timeout: float, stop: threading.Event | None = None):
        """The message of exactly `tick`; None on timeout or stop.

        Raises LookupError if the other side has moved past `tick` (out of step)."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                if tick in self._msgs:
                    return self._msgs[tick]
                if self._latest_tick > tick:
                    raise LookupError(f"expected tick {tick}, the other side is at {self._latest_tick}")
                remaining = deadline - time.monotonic()
                if remaining <= 0 or (stop is not None and stop.is_set()):
                    return None
                self._cond.wait(min(remaining, 0.1))
