"""What both nodes share: rospy start-up on loopback, signals, the master watchdog."""

from __future__ import annotations

import signal
import sys
import threading
import time

from .master import apply_loopback_env, master_up, require_rospy
from .protocol import OnceLog
from .timing import PERIOD_S

#: Exit status of a node that stopped cleanly because a peer or the master went away.
EXIT_PEER_LOST = 3


class NodeBase:
    """rospy node with a stop event set by SIGINT/SIGTERM or by the master going away."""

    def __init__(self, name: str, master_grace_s: float = 2.0, anonymous: bool = False):
        self.rospy = require_rospy()
        self.master_uri = apply_loopback_env()
        self.stop = threading.Event()
        self.stop_reason: str | None = None
        self.exit_code = 0
        if not master_up(self.master_uri, timeout=2.0):
            raise RuntimeError(
                f"no ROS master answers at {self.master_uri}; start one with "
                "`bash scripts/with_roscore.sh CMD` or `astrocpg ros launch`"
            )
        # Our own signal handling: stop the loop, then shut rospy down in order.
        self.rospy.init_node(name, anonymous=anonymous, disable_signals=True)
        self.name = self.rospy.get_name()
        self.warn_once = OnceLog(self.rospy.logwarn)
        self.err_once = OnceLog(self.rospy.logerr)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._on_signal)
        self._grace = master_grace_s
        self._watch = threading.Thread(target=self._watch_master, daemon=True)
        self._watch.start()

    def _on_signal(self, signum, _frame):
        self.request_stop(f"signal {signal.Signals(signum).name}")

    def request_stop(self, reason: str, code: int = 0) -> None:
        if not self.stop.is_set():
            self.stop_reason = reason
            self.exit_code = code
            self.stop.set()

    def _watch_master(self) -> None:
        lost_since = None
        while not self.stop.wait(0.5):
            if master_up(self.master_uri, timeout=0.5):
                if lost_since is not None:
                    self.rospy.loginfo(f"{self.name}: the ROS master answers again")
                lost_since = None
                continue
            now = time.monotonic()
            if lost_since is None:
                lost_since = now
                self.warn_once("master", f"{self.name}: the ROS master at {self.master_uri} does not answer")
            elif now - lost_since > self._grace:
                msg = (f"{self.name}: the ROS master at {self.master_uri} went away "
                       f"(no answer for {self._grace:g} s); stopping cleanly")
                print(msg, file=sys.stderr, flush=True)
                self.request_stop("ROS master went away", EXIT_PEER_LOST)
                return

    # -- the run, shared by the CPG and simulator nodes ----------------------------------
    # Subclasses set mode, n_ticks, wall_start, wall_end, clock and implement
    # run_paced, run_lockstep, write_outputs and ticks_run.
    def before_paced(self) -> None:
        """Hook: anything to wait for before the first paced tick (default: nothing)."""

    def run(self) -> int:
        self.rospy.loginfo(f"{self.name}: {self.mode} mode, "
                           f"{'until stopped' if self.n_ticks is None else f'{self.n_ticks} ticks'}")
        try:
            if self.mode == "paced":
                self.before_paced()
                self.run_paced()
            else:
                self.run_lockstep()
        finally:
            self.write_outputs()
        return self.shutdown()

    def base_summary(self, ticks: int) -> dict:
        """Iteration statistics of the run so far, with mode, ticks and how it stopped."""
        wall = (self.wall_end - self.wall_start) if (self.wall_start and self.wall_end) else None
        s = self.clock.stats.summary(sim_time_s=ticks * PERIOD_S, wall_time_s=wall)
        s.update(mode=self.mode, ticks=ticks, stop_reason=self.stop_reason or "done", exit_code=self.exit_code)
        return s

    def shutdown(self) -> int:
        self.stop.set()
        reason = self.stop_reason or "done"
        try:
            self.rospy.signal_shutdown(reason)
        except Exception:  # pragma: no cover - rospy shutting down without a master
            pass
        return self.exit_code


def make_publisher(rospy, topic: str, msg_type, latch: bool = False):
    """A synchronous publisher (queue_size=None): publish() writes to the sockets in the
    calling thread. Measured here, 13 messages a tick take about 0.7 ms this way and
    1.8 ms through rospy's per-connection queue threads (GIL hand-offs)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy warns on queue_size=None; it is deliberate
        return rospy.Publisher(topic, msg_type, queue_size=None, latch=latch)


def registered_subscribers(topic: str, exclude: str = "") -> list[str]:
    from .master import master_proxy

    try:
        _code, _msg, (_pubs, subs, _srvs) = master_proxy(timeout=1.0).getSystemState("/astrocpg")
    except Exception:
        return []
    for t, nodes in subs:
        if t == topic:
            return [n for n in nodes if n != exclude]
    return []


def wait_connections(pubs, own_name: str, timeout: float, stop: threading.Event) -> bool:
    """Wait until every subscriber registered at the master for each publisher's topic
    is connected to it (so that the first messages of a run are not lost)."""
    deadline = time.monotonic() + timeout
    while not stop.is_set():
        pending = [p for p in pubs
                   if p.get_num_connections() < len(registered_subscribers(p.resolved_name, own_name))]
        if not pending:
            return True
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return False


def wait_for_subscribers(pub, n: int, timeout: float, stop: threading.Event) -> bool:
    """Wait until `pub` has at least n subscribers connected."""
    deadline = time.monotonic() + timeout
    while pub.get_num_connections() < n:
        if stop.is_set() or time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True
