"""The part of the ROS 2 CPG and simulator nodes that is the same for both: rclpy set up
with an executor spinning in its own thread (the callbacks), the ticking loop in the
main thread, a stop event set by SIGINT/SIGTERM/SIGHUP, the lockstep start-up (the peer
matched both ways before tick 0) and the per-tick wait for the peer. A paced loop takes
the callbacks over (`take_over_spinning`, `spin_for`): they then run in its waits, and
the process has one Python thread while it ticks."""

from __future__ import annotations

import signal
import sys
import threading
import time
from typing import Any

from ..defaults import ROS_STARTUP_GRACE_S as STARTUP_GRACE_S
from ..ros.cpg_core import set_fifo
from ..ros.protocol import OnceLog
from ..ros.timing import PERIOD_S, PacedClock, TickMailbox

EXIT_PEER_LOST = 3
EXIT_STARTUP = 4


def stamp(ns: int) -> Any:
    """builtin_interfaces/Time of integer nanoseconds (exact, as the tick index needs)."""
    from builtin_interfaces.msg import Time

    sec, nsec = divmod(int(ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def stamp_ns(t: Any) -> int:
    return int(t.sec) * 1_000_000_000 + int(t.nanosec)


def tick_of(t: Any) -> int:
    return int(round(stamp_ns(t) / (PERIOD_S * 1e9)))


class Node2Base:
    """An rclpy node with a stop event; subclasses implement run_paced, run_lockstep,
    write_outputs and summary."""

    mode: str
    n_ticks: int | None
    clock: PacedClock
    pubs: list = []
    wait_for: tuple[str, ...] = ()  # node names to see in the graph before tick 0

    def __init__(self, name: str, overrides: dict[str, Any] | None = None, use_sim_time: bool = False,
                 middleware_fifo: int | None = None):
        """``middleware_fifo``: SCHED_FIFO at this priority for the calling thread before
        rclpy starts, so that every thread the middleware starts (Fast DDS's receive and
        event threads) inherits it: a normal-priority thread preempted while it holds a
        lock the real-time ticking thread's publish needs would stall that tick."""
        if middleware_fifo is not None:
            set_fifo(middleware_fifo)
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions

        self.rclpy = rclpy
        self.stop = threading.Event()
        self.stop_reason: str | None = None
        self.exit_code = 0
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        params = [Parameter(k, value=v) for k, v in (overrides or {}).items() if v is not None]
        params.append(Parameter("use_sim_time", value=bool(use_sim_time)))
        self.node = rclpy.create_node(name, parameter_overrides=params)
        self.name = self.node.get_fully_qualified_name()
        self.log = self.node.get_logger()
        self.warn_once = OnceLog(self.log.warning)
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, self._on_signal)
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self._spin = threading.Thread(target=self._spin_loop, daemon=True)
        self._handover = threading.Event()  # set: the spinning thread ends, the ticking thread spins
        self.wall_start: float | None = None
        self.wall_end: float | None = None

    def start_spinning(self) -> None:
        self._spin.start()

    def _spin_loop(self) -> None:
        from rclpy.executors import ExternalShutdownException

        try:
            while self.rclpy.ok() and not self.stop.is_set() and not self._handover.is_set():
                self.executor.spin_once(timeout_sec=0.01)
        except ExternalShutdownException:
            pass

    def take_over_spinning(self) -> None:
        """From now on the calling thread runs the callbacks (`spin_for`): the spinning thread
        ends. A paced loop calls it before tick 0: a second Python thread that holds the
        interpreter lock when a tick wakes (running a callback) delays the tick, and on a
        busy machine a preempted holder delays it by whole scheduler slices."""
        self._handover.set()
        if self._spin.is_alive():
            self._spin.join()

    def spin_for(self, timeout_s: float) -> None:
        """Run the callbacks that are ready, waiting up to `timeout_s` for one (`PacedClock.wait_next`'s idle)."""
        from rclpy.executors import ExternalShutdownException

        try:
            self.executor.spin_once(timeout_sec=timeout_s)
        except ExternalShutdownException:
            self.request_stop("rclpy shut down")

    def _on_signal(self, signum, _frame) -> None:
        self.request_stop(f"signal {signal.Signals(signum).name}")

    def request_stop(self, reason: str, code: int = 0) -> None:
        if not self.stop.is_set():
            self.stop_reason, self.exit_code = reason, code
            self.stop.set()

    def param(self, name: str, default: Any) -> Any:
        """Declare a ROS 2 parameter (its start value from the overrides) and return it."""
        return self.node.declare_parameter(name, default).value

    # -- lockstep ---------------------------------------------------------------------------
    def wait_matched(self, peer: str, pub: Any, sub: Any, grace_s: float) -> bool:
        """Until the peer is matched both ways (it subscribes to `pub`, publishes to `sub`),
        then up to 5 s for every other subscriber the graph knows (a recorder) to match."""
        deadline = time.monotonic() + grace_s
        while not self.stop.is_set():
            if pub.get_subscription_count() >= 1 and sub.get_publisher_count() >= 1:
                break
            if time.monotonic() > deadline:
                what = []
                if pub.get_subscription_count() < 1:
                    what.append(f"nothing subscribes to {pub.topic_name}")
                if sub.get_publisher_count() < 1:
                    what.append(f"nothing publishes {sub.topic_name}")
                msg = f"{self.name}: {peer} did not connect within {grace_s:g} s ({'; '.join(what)})"
                print(msg, file=sys.stderr, flush=True)
                self.log.error(msg)
                self.request_stop("peer never connected", EXIT_STARTUP)
                return False
            self.stop.wait(0.02)
        if self.stop.is_set():
            return False
        self.wait_others()
        return not self.stop.is_set()

    def wait_others(self, timeout_s: float = 10.0) -> None:
        """Before tick 0: up to `timeout_s` for the nodes named in `wait_for` (a recorder, the
        live view) to appear in the graph, then for every subscriber the graph knows to be
        matched to our publishers, so that they see the whole run."""
        deadline = time.monotonic() + timeout_s
        while not self.stop.is_set() and time.monotonic() < deadline:
            if set(self.wait_for) <= set(self.node.get_node_names()):
                break
            self.stop.wait(0.05)
        else:
            if not self.stop.is_set():
                missing = set(self.wait_for) - set(self.node.get_node_names())
                self.log.warning(f"{self.name}: {', '.join(sorted(missing))} not seen in {timeout_s:g} s; going on")
        while not self.stop.is_set() and time.monotonic() < deadline + 5.0:
            if all(p.get_subscription_count() >= self.node.count_subscribers(p.topic_name) for p in self.pubs):
                break
            self.stop.wait(0.02)

    def await_peer(self, box: TickMailbox, k: int, topic: str, peer: str, timeout_s: float):
        """The peer's message of tick k, or None (stop requested: timeout or out of step)."""
        try:
            msg = box.wait_for(k, timeout_s, self.stop)
        except LookupError as e:
            self.log.error(f"{self.name}: out of step on {topic}: {e}")
            self.request_stop("out of step", EXIT_PEER_LOST)
            return None
        if msg is None and not self.stop.is_set():
            text = f"{self.name}: nothing from {peer} on {topic} for {timeout_s:g} s at tick {k}; stopping"
            print(text, file=sys.stderr, flush=True)
            self.log.error(text)
            self.request_stop("peer lost", EXIT_PEER_LOST)
        return msg

    # -- the run ------------------------------------------------------------------------------
    def run_paced(self) -> None:
        raise NotImplementedError

    def run_lockstep(self) -> None:
        raise NotImplementedError

    def write_outputs(self) -> None:
        raise NotImplementedError

    def base_summary(self, ticks: int) -> dict:
        wall = (self.wall_end - self.wall_start) if (self.wall_start and self.wall_end) else None
        s = self.clock.stats.summary(sim_time_s=ticks * PERIOD_S, wall_time_s=wall)
        s.update(mode=self.mode, ticks=ticks, stop_reason=self.stop_reason or "done", exit_code=self.exit_code,
                 middleware="ROS 2 Jazzy (rclpy, Fast DDS)")
        return s

    def run(self) -> int:
        self.start_spinning()
        self.log.info(f"{self.name}: {self.mode} mode, "
                      f"{'until stopped' if self.n_ticks is None else f'{self.n_ticks} ticks'}")
        try:
            if self.mode == "paced":
                self.run_paced()
            else:
                self.run_lockstep()
        finally:
            self.write_outputs()
            self.stop.set()
            if self._spin.is_alive():
                self._spin.join(2.0)
            try:
                self.executor.shutdown(timeout_sec=1.0)
                self.node.destroy_node()
            finally:
                if self.rclpy.ok():
                    self.rclpy.shutdown()
        return self.exit_code
