"""What a CPG node does every tick, whatever middleware carries it (ROS 1 or ROS 2).

`CpgCore` builds the controller (and ticks a throw-away copy once, so the first real
tick is not a JIT compile), keeps the inputs' rules (`astrocpg.ros.inputs.CpgInputs`),
runs one tick into plain lists (`TickOut`) and writes the node's stats and log files.
`CpgOutputs` publishes a tick over either middleware: paced, the timed iteration ends
with the joint command bundle and the other messages follow once its clock has
stopped. `run_paced` is the paced loop both nodes run: the iteration on absolute
deadlines, the garbage collector kept off it. `Liveness` says once when a peer's topic
goes quiet and when it resumes. Nothing here imports a ROS client library.
"""

from __future__ import annotations

import gc
import json
import os
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .inputs import CpgInputs
from .timing import PERIOD_S, PacedClock


@dataclass(frozen=True)
class TickOut:
    """One tick's output, as the lists a message takes."""

    k: int
    targets: list[float]  # joint targets (rad), in the controller's joint order
    counts: list[int]     # motor-neuron spike counts of the tick, in its motor order
    rate: float           # the input rate applied (Hz)


class CpgCore:
    """The controller, its inputs and the per-tick log of a CPG node."""

    def __init__(self, seed: int = 1, params_path: str | None = None, initial_rate: float = 30.0,
                 schedule: str | None = None, duration_s: float = 0.0, gait: str = "tripod",
                 log: bool = False, controller_options: dict | None = None):
        """``controller_options``: more keyword arguments of the `GaitController` (and of
        its warm-up copy)."""
        from ..checks import check_rate
        from ..cpg.commands import check_gait
        from ..cpg.gaits import GaitController
        from ..cpg.params import load_params
        from ..cpg.schedule import RateSchedule
        from ..cpg.sensing import TargetSensor, sensing_params

        initial_rate = check_rate(initial_rate, param="initial_rate")  # AstrocpgError names it
        gait = check_gait(gait)
        params = load_params(params_path) if params_path else None
        opts = dict(controller_options or {})
        self.ctl = GaitController(params=params, seed=seed, **opts)
        tmp = GaitController(params=params, seed=seed, **opts)
        for _ in range(3):
            tmp.tick(30.0)
        del tmp
        self.initial_rate, self.gait = initial_rate, gait
        sched = RateSchedule.from_spec(schedule, duration_s or 60.0) if schedule else None
        self.inputs = CpgInputs(initial_rate, TargetSensor(sensing_params(params)), sched)
        if gait != "tripod":
            self.inputs.on_gait(gait, "the gait parameter")
        self.joint_names = tuple(self.ctl.joint_names)
        self.motor_names = tuple(self.ctl.motor_names)
        self.n_ticks = int(round(duration_s / PERIOD_S)) if duration_s and duration_s > 0 else None
        self.log = log
        self._log_targets: list[list[float]] = []
        self._log_counts: list[list[int]] = []
        self._log_rates: list[float] = []
        self.ticks_done = 0
        self.senses: Any = None  # a `ros.senses.TopicSenses`, with --senses
        self._senses_wait: tuple[float | None, threading.Event | None] = (None, None)
        self._warn: Callable[[Any], None] = lambda w: None

    def feel_from(self, senses: Any, wait_s: float | None, stop: threading.Event | None,
                  warn: Callable[[Any], None]) -> None:
        """From now on every tick first feeds ``senses`` (a `ros.senses.TopicSenses`: the body read
        from its topics) into the chip, after waiting up to ``wait_s`` for the tick's messages
        (lockstep; None: paced, the latest), and tells it the tick's targets afterwards (the
        tracking errors' reference); ``warn`` gets its warnings."""
        from ..cpg.senses import senses_params

        self.senses, self._senses_wait, self._warn = senses, (wait_s, stop), warn
        self._senses_p = senses_params(self.ctl.params)

    def step(self, k: int) -> TickOut:
        """Tick k: the inputs' rate and command, the senses (with `feel_from`), the
        controller's tick, the log."""
        rate, cmd = self.inputs.for_tick(k)
        if cmd is not None:
            self.ctl.set_command(cmd)
        if self.senses is not None:
            self._warn(self.senses.feed(self.ctl, k, self.inputs.pose, self._senses_p, *self._senses_wait))
        out = self.ctl.tick(rate)
        if self.senses is not None:
            self.senses.command(out.targets)
        r = TickOut(k, np.asarray(out.targets, dtype=np.float64).tolist(), np.asarray(out.counts).tolist(),
                    float(rate))
        if self.log:
            self._log_targets.append(r.targets)
            self._log_counts.append(r.counts)
            self._log_rates.append(r.rate)
        self.ticks_done = k + 1
        return r

    def write_outputs(self, stats_path: str | None, log_path: str | None, clock: PacedClock, summary: dict) -> None:
        """``stats_path``: the summary (JSON) and each iteration's times (.npz beside it);
        ``log_path``: each tick's targets, counts and rate (.npz)."""
        if stats_path:
            p = Path(stats_path)
            p.parent.mkdir(parents=True, exist_ok=True)
            np.savez(p.with_suffix(".npz"), **clock.stats.arrays())
            p.write_text(json.dumps(summary, indent=2))
        if log_path:
            p = Path(log_path)
            p.parent.mkdir(parents=True, exist_ok=True)
            np.savez(p, targets=np.asarray(self._log_targets, dtype=np.float64).reshape(-1, len(self.joint_names)),
                     counts=np.asarray(self._log_counts, dtype=np.int64).reshape(-1, len(self.motor_names)),
                     rates=np.asarray(self._log_rates, dtype=np.float64), joint_names=np.asarray(self.joint_names),
                     motor_names=np.asarray(self.motor_names))


class Liveness:
    """Whether a topic that should arrive steadily has gone quiet for more than `stale_s`:
    `check` returns "stale" once when it goes quiet and "resumed" once when it is back."""

    def __init__(self, stale_s: float):
        self.stale_s = stale_s
        self.last: float | None = None
        self.quiet = False

    def seen(self) -> None:
        self.last = time.monotonic()

    def check(self) -> str | None:
        last = self.last
        if last is None:
            return None
        stale = time.monotonic() - last > self.stale_s
        if stale and not self.quiet:
            self.quiet = True
            return "stale"
        if not stale and self.quiet:
            self.quiet = False
            return "resumed"
        return None


def realtime_thread(realtime: bool, info: Callable[[str], None], priority: int = 10) -> None:
    """For a paced run's ticking thread: a short GIL switch interval (another thread hands
    the interpreter back within 0.5 ms, not 5 ms) and, only if asked and where permitted,
    the SCHED_FIFO real-time policy at `priority`."""
    sys.setswitchinterval(0.0005)
    if realtime:
        info(set_fifo(priority) or "ticking thread runs SCHED_FIFO")


def set_fifo(priority: int) -> str | None:
    """SCHED_FIFO at `priority` for the calling thread; None, or why not."""
    if not hasattr(os, "sched_setscheduler"):
        return "no real-time scheduling on this system; normal priority"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as e:
        return f"no real-time scheduling ({e}); normal priority"
    return None


class CpgOutputs:
    """A CPG node's publishers and their preallocated messages, over either middleware
    (rospy's and rclpy's publishers and std_msgs/sensor_msgs messages have the same
    fields).

    Lockstep, `publish` sends every topic of a tick, the bundle (which releases the
    simulator's step) last. Paced (``paced=True``), `publish` sends the bundle only, the
    message the simulator applies, and the timed iteration ends there; `after_tick`, called
    by the same thread once the iteration's clock has stopped, sends the other 14 (the
    per-joint commands, the spike counts, the applied rate). Same thread, so no
    interpreter-lock hand-over: rospy's socket writes and the receivers' wake-ups stay
    out of the iteration, and nothing is dropped or reordered. When each tick's last
    message left, counted from the iteration's start, is kept (`done_s`); a tick whose
    messages left after its 10 ms slot is counted late."""

    def __init__(self, cmd: list, bundle, counts, applied, cmd_msgs: list, bundle_msg, counts_msg, rate_msg,
                 paced: bool = False):
        self.pub_cmd, self.pub_bundle, self.pub_counts, self.pub_applied = cmd, bundle, counts, applied
        self._f64, self._bundle, self._counts, self._rate = cmd_msgs, bundle_msg, counts_msg, rate_msg
        self.paced = paced
        self.done_s: list[float] = []
        self.late = 0

    @classmethod
    def with_messages(cls, cmd: list, bundle, counts, applied, joint_names, motor_names, paced: bool) -> "CpgOutputs":
        """The outputs with their messages made here, from the middleware's message
        classes: std_msgs Float64, Int32MultiArray and MultiArrayDimension, sensor_msgs
        JointState (both client libraries import them under these names)."""
        from std_msgs.msg import Float64, Int32MultiArray, MultiArrayDimension
        from sensor_msgs.msg import JointState

        counts_msg = Int32MultiArray()
        counts_msg.layout.dim = [MultiArrayDimension(label="motor_neuron", size=len(motor_names),
                                                     stride=len(motor_names))]
        bundle_msg = JointState()
        bundle_msg.name = list(joint_names)
        return cls(cmd, bundle, counts, applied, [Float64() for _ in joint_names], bundle_msg, counts_msg,
                   Float64(), paced=paced)

    def publish(self, out: TickOut, stamp) -> None:
        if not self.paced:
            self.secondary(out)
        b = self._bundle
        b.header.stamp = stamp
        b.position = out.targets
        self.pub_bundle.publish(b)

    def secondary(self, out: TickOut) -> None:
        """The per-joint ros_control commands, the spike counts and the applied rate."""
        for pub, m, q in zip(self.pub_cmd, self._f64, out.targets):
            m.data = q
            pub.publish(m)
        self._counts.data = out.counts
        self.pub_counts.publish(self._counts)
        self._rate.data = out.rate
        self.pub_applied.publish(self._rate)

    def after_tick(self, out: TickOut, t_begin: float) -> None:
        """Paced: the tick's other messages, after its timed part (`t_begin`: its start, perf_counter)."""
        self.secondary(out)
        dt = time.perf_counter() - t_begin
        self.done_s.append(dt)
        self.late += dt > PERIOD_S

    def summary(self) -> dict:
        if not self.paced:
            return {}
        d = np.asarray(self.done_s, dtype=float) * 1e3
        return {"all_published_p50_ms": float(np.percentile(d, 50)) if d.size else None,
                "all_published_p99_ms": float(np.percentile(d, 99)) if d.size else None,
                "all_published_max_ms": float(d.max()) if d.size else None,
                "all_published_late": int(self.late)}


#: The interpreter's thread switch interval during a paced run (Python's default: 5 ms).
PACED_SWITCH_S = 0.0005


def run_paced(clock: PacedClock, stop: threading.Event, n_ticks: int | None, tick: Callable[[int], TickOut],
              after: Callable[[TickOut, float], None] | None = None,
              every_second: Callable[[], None] | None = None,
              idle: Callable[[float], None] | None = None) -> tuple[float, float]:
    """The paced loop: tick k at t0 + k * 10 ms, timed from its wake-up to the end of
    `tick` (which publishes what the peer needs), then `after(out, t_begin)` off the
    clock (the secondary messages). The garbage collector stays off the timed path: the
    objects made before the run are frozen out of it, and a young-generation pass runs
    once a second between ticks. The interpreter lock changes hands every 0.5 ms instead of
    5 ms while it runs: a tick that wakes while another thread (a callback, the publisher
    of the secondary messages) holds the lock waits at most that long for it. ``idle``
    (`PacedClock.wait_next`'s) runs the middleware's callbacks in the ticking thread while
    it waits, so that no other thread holds the lock when a tick wakes. Returns the run's
    (wall start, wall end), monotonic."""
    gc.collect()
    gc.freeze()
    gc.disable()
    switch = sys.getswitchinterval()
    sys.setswitchinterval(PACED_SWITCH_S)
    try:
        clock.start()
        wall_start = time.monotonic()
        k = 0
        while not stop.is_set() and (n_ticks is None or k < n_ticks):
            if not clock.wait_next(stop, idle):
                break
            t = clock.begin()
            out = tick(k)
            clock.end(t)
            if after is not None:
                after(out, t)
            k += 1
            if k % 100 == 0:
                if every_second is not None:
                    every_second()
                gc.collect(0)
        return wall_start, time.monotonic()
    finally:
        sys.setswitchinterval(switch)
        gc.enable()

