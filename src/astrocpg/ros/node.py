"""What both nodes share: rospy start-up on loopback, signals, the master watchdog, and
the start of a lockstep run (the peer connected both ways before the first tick)."""

from __future__ import annotations

import signal
import socket
import struct
import sys
import threading
import time

from ..defaults import ROS_STARTUP_GRACE_S
from .master import (apply_loopback_env, forget_dead_node, master_proxy, master_up, require_rospy,
                     unsubscribe_params)
from .protocol import OnceLog
from .timing import PERIOD_S, PacedClock

#: Exit status of a node that stopped cleanly because a peer or the master went away.
EXIT_PEER_LOST = 3
#: Exit status of a lockstep node whose peer never connected within the startup grace.
EXIT_NO_PEER = 4
#: Seconds a lockstep node waits for its peer to connect and send its first tick.
STARTUP_GRACE_S = ROS_STARTUP_GRACE_S
#: Seconds after which a subscription that has not connected to the registered peer is
#: dropped and made again (a new connection and handshake).
RESUBSCRIBE_S = 5.0
#: Seconds an inbound TCPROS connection gets to send its whole handshake header.
HANDSHAKE_TIMEOUT_S = 3.0
#: Larger than any TCPROS handshake header: a length above it is not TCPROS (an HTTP
#: request reads as 0x54534f50, "POST", about 1.4 GB).
MAX_HEADER_BYTES = 1 << 20


def _await_handshake(sock, timeout_s: float) -> str | None:
    """Wait until the whole TCPROS handshake header is in `sock`'s receive buffer (read
    with MSG_PEEK, so rospy reads it as usual); None then, else why not. The socket is
    left in blocking mode, as rospy expects it."""
    deadline = time.monotonic() + timeout_s
    need, sized = 4, False
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return f"no complete handshake header within {timeout_s:g} s"
            sock.settimeout(remaining)
            data = sock.recv(need, socket.MSG_PEEK)
            if not data:
                return None  # closed by the peer: rospy reports it
            if not sized and len(data) >= 4:
                (size,) = struct.unpack("<I", data[:4])
                if size > MAX_HEADER_BYTES:
                    return f"not a TCPROS handshake (it starts with {data[:4]!r})"
                need, sized = 4 + size, True
            if sized and len(data) >= need:
                return None
            time.sleep(0.002)  # part of the header so far
    except socket.timeout:
        return f"no complete handshake header within {timeout_s:g} s"
    except OSError as e:
        return str(e)
    finally:
        try:
            sock.settimeout(None)
        except OSError:
            pass


def guard_tcpros_handshakes(timeout_s: float = HANDSHAKE_TIMEOUT_S) -> bool:
    """Keep one bad inbound connection from blocking every later one.

    rospy accepts TCPROS connections in one thread and reads each handshake header there
    with a blocking socket (rospy.impl.tcpros_base.TCPServer.run), so a connection that
    never sends a complete header, e.g. an HTTP request sent to a port that an earlier
    node's XML-RPC server had, stops this node's publishers from ever getting another
    subscriber. This makes the accept thread first wait, at most `timeout_s`, for the
    whole header, and drop a connection that does not send one (its sender, if it is a
    ROS subscriber, connects again). Call before rospy.init_node (which starts the
    server). Returns False where rospy's internals differ (nothing changed)."""
    try:
        from rospy.impl import tcpros_base

        cls = tcpros_base.TCPROSServer
        original = cls._tcp_server_callback
    except (ImportError, AttributeError):  # pragma: no cover - another rospy
        return False
    if getattr(original, "_astrocpg_guarded", False):
        return True

    def _tcp_server_callback(self, sock, client_addr):
        why = _await_handshake(sock, timeout_s)
        if why is not None:
            try:
                import rospy

                rospy.logwarn(f"dropped an inbound TCPROS connection from {client_addr[0]}:{client_addr[1]}: {why}")
                sock.close()
            except Exception:  # pragma: no cover - shutting down
                pass
            return
        original(self, sock, client_addr)

    setattr(_tcp_server_callback, "_astrocpg_guarded", True)
    cls._tcp_server_callback = _tcp_server_callback
    return True


def _resolved(name: str) -> str:
    try:
        import rosgraph.names

        return rosgraph.names.ns_join(rosgraph.names.get_ros_namespace(), name)
    except Exception:  # pragma: no cover
        return "/" + name.lstrip("/")


class NodeBase:
    """rospy node with a stop event set by SIGINT/SIGTERM/SIGHUP or by the master going away.

    Subclasses set the attributes declared below and implement run_paced, run_lockstep
    and write_outputs."""

    mode: str
    n_ticks: int | None
    wall_start: float | None
    wall_end: float | None
    clock: PacedClock
    timeout_s: float
    startup_timeout_s: float
    _all_pubs: list

    def __init__(self, name: str, master_grace_s: float = 2.0, anonymous: bool = False):
        self.rospy = require_rospy()
        self.master_uri = apply_loopback_env()
        self.stop = threading.Event()
        self.stop_reason: str | None = None
        self.exit_code = 0
        if not master_up(self.master_uri, timeout=2.0):
            raise RuntimeError(
                f"no ROS master answers at {self.master_uri}: start one (`roscore`, Debian's ros-core), "
                "or run `astrocpg ros launch`, which starts its own"
            )
        guard_tcpros_handshakes()
        # A dead node of the same name still known to the master would be sent `shutdown`
        # on its old XML-RPC port when we register (see forget_dead_node).
        self._port_guard: socket.socket | None
        earlier, self._port_guard = (("absent", None) if anonymous
                                     else forget_dead_node(_resolved(name), self.master_uri))
        # Our own signal handling: stop the loop, then shut rospy down in order.
        self.rospy.init_node(name, anonymous=anonymous, disable_signals=True)
        self.name = self.rospy.get_name()
        self.node_uri = self.rospy.get_node_uri()
        self.warn_once = OnceLog(self.rospy.logwarn)
        self.err_once = OnceLog(self.rospy.logerr)
        if earlier == "forgotten":
            self.rospy.loginfo(f"{self.name}: removed the master's entry of an earlier {self.name} that is gone")
        elif earlier == "stale":
            self.rospy.logwarn(f"{self.name}: the master keeps an entry of an earlier {self.name} that is gone")
        elif earlier == "alive":
            self.rospy.logwarn(f"{self.name}: another node named {self.name} was running; the master stops it")
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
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

    def run_paced(self) -> None:
        raise NotImplementedError

    def run_lockstep(self) -> None:
        raise NotImplementedError

    def write_outputs(self) -> None:
        raise NotImplementedError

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

    # -- the start of a lockstep run -------------------------------------------------------
    def connect_peer(self, peer: str, pub, in_topic: str, get_sub, resubscribe,
                     grace_s: float = STARTUP_GRACE_S, retry_s: float = RESUBSCRIBE_S) -> bool:
        """Wait until the peer is connected both ways: a node that subscribes to `pub`'s
        topic and publishes `in_topic` has completed its TCPROS handshake with `pub`, and
        our subscription `get_sub()` to `in_topic` has completed its handshake with it.

        The per-tick timeout does not run meanwhile; this phase has its own grace period.
        If the peer is registered but our subscription has not connected to it after
        `retry_s`, the subscription is made again (`resubscribe()`). After `grace_s`, the
        node stops with an error naming what never connected (exit status 4). True once
        connected; False if stopped."""
        out_topic = pub.resolved_name
        t0 = time.monotonic()
        deadline, retry_at = t0 + grace_s, t0 + retry_s
        pubs_of: dict[str, set[str]] = {}
        subs_of: dict[str, set[str]] = {}
        peers: set[str] = set()
        out_ok: set[str] = set()
        in_ok: set[str] = set()
        while not self.stop.is_set():
            pubs_of, subs_of = system_state()
            peers = (subs_of.get(out_topic, set()) & pubs_of.get(in_topic, set())) - {self.name}
            out_ok = connected_subscribers(pub) & peers
            in_ok = connected_publishers(get_sub()) & peers
            both = out_ok & in_ok
            now = time.monotonic()
            if both:
                self.rospy.loginfo(f"{self.name}: connected to {', '.join(sorted(both))} ({peer}) "
                                   f"after {now - t0:.1f} s")
                return True
            if not peers or in_ok:
                retry_at = now + retry_s
            elif now >= retry_at:
                self.rospy.logwarn(f"{self.name}: our {in_topic} subscription has not connected to "
                                   f"{', '.join(sorted(peers))} in {retry_s:g} s; subscribing again")
                resubscribe()
                retry_at = now + retry_s
            if now >= deadline:
                break
            self.stop.wait(0.1)
        if self.stop.is_set():
            return False
        if not peers:
            what = (f"no node subscribes to {out_topic} and publishes {in_topic} (registered: "
                    f"{out_topic} subscribers {sorted(subs_of.get(out_topic, ()))}, "
                    f"{in_topic} publishers {sorted(pubs_of.get(in_topic, ()))})")
        else:
            what = "; ".join(
                f"{p}: {'connected' if p in out_ok else 'NOT connected'} to our {out_topic}, "
                f"our {in_topic} subscription {'connected' if p in in_ok else 'NOT connected'} to it"
                for p in sorted(peers))
        msg = f"{self.name}: startup: {peer} never connected within {grace_s:g} s: {what}; stopping"
        self.rospy.logerr(msg)
        self.request_stop(f"{peer} never connected", EXIT_NO_PEER)
        return False

    def connect_others(self, pubs, timeout: float) -> None:
        """Give every other registered subscriber (a recorder) up to `timeout` to connect
        before the first tick, so that it gets the whole run; go on without one that does
        not (a registration left by a node that is gone never connects), and say so."""
        for topic, node in wait_connections(pubs, self.name, timeout, self.stop):
            self.warn_once(f"unconnected:{topic}:{node}",
                           f"{self.name}: {node} is registered for {topic} but did not connect "
                           f"within {timeout:g} s; starting without it")

    def start_lockstep(self, peer: str, pub, in_topic: str, get_sub, resubscribe) -> float | None:
        """The startup of a lockstep run, with its own grace period: the peer connected
        both ways (it takes `pub`, we take its `in_topic`), then a moment for a recorder.
        Returns the startup deadline (tick 0 may wait until then), or None if the peer
        never connected (the node is then stopping, with the reason logged)."""
        deadline = time.monotonic() + self.startup_timeout_s
        if not self.connect_peer(peer, pub, in_topic, get_sub, resubscribe, self.startup_timeout_s):
            return None
        self.connect_others(self._all_pubs, min(15.0, max(deadline - time.monotonic(), 1.0)))
        return deadline

    def await_peer_tick(self, box, k: int, deadline: float, topic: str, peer: str):
        """The peer's message for lockstep tick k, or None after a stop request.

        Tick 0 may still wait out the startup grace (until `deadline`); later ticks wait
        `timeout_s`. A peer that moved past k, or that sends nothing, stops this node
        with a message naming the topic and the tick."""
        timeout = max(self.timeout_s, deadline - time.monotonic()) if k == 0 else self.timeout_s
        try:
            msg = box.wait_for(k, timeout, self.stop)
        except LookupError as e:
            self.rospy.logerr(f"{self.name}: lockstep out of step: {e}; stopping")
            self.request_stop("out of step", EXIT_PEER_LOST)
            return None
        if msg is None and not self.stop.is_set():
            if k == 0:
                m = (f"{self.name}: startup: connected to {peer}, but no {topic} for tick 0 "
                     f"within {timeout:.3g} s; stopping")
                self.request_stop(f"no first tick from {peer}", EXIT_NO_PEER)
            else:
                m = f"{self.name}: no {topic} for tick {k} within {timeout:g} s: {peer} stopped; stopping cleanly"
                self.request_stop(f"{peer} stopped", EXIT_PEER_LOST)
            self.rospy.logerr(m)
        return msg

    def shutdown(self) -> int:
        self.stop.set()
        reason = self.stop_reason or "done"
        try:
            self.rospy.signal_shutdown(reason)  # unregisters our topics and services
        except Exception:  # pragma: no cover - rospy shutting down without a master
            pass
        # ... and rospy's own parameter subscription, so the master forgets this node:
        # a later node of the same name is then not preceded by a stale entry.
        unsubscribe_params(self.name, self.node_uri, uri=self.master_uri)
        if self._port_guard is not None:
            self._port_guard.close()
            self._port_guard = None
        return self.exit_code


def make_publisher(rospy, topic: str, msg_type, latch: bool = False):
    """A synchronous publisher (queue_size=None): publish() writes to the sockets in the
    calling thread. Measured here, 13 messages a tick take about 0.7 ms this way and
    1.8 ms through rospy's per-connection queue threads (GIL hand-offs)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rospy warns on queue_size=None; it is deliberate
        return rospy.Publisher(topic, msg_type, queue_size=None, latch=latch)


def system_state() -> tuple[dict, dict]:
    """({topic: publishers}, {topic: subscribers}) registered at the master (node names)."""
    try:
        _code, _msg, (pubs, subs, _srvs) = master_proxy(timeout=1.0).getSystemState("/astrocpg")
    except Exception:
        return {}, {}
    return {t: set(n) for t, n in pubs}, {t: set(n) for t, n in subs}


def connected_subscribers(pub) -> set[str]:
    """Names of the nodes whose subscription to `pub` has completed its handshake (rospy
    adds a publisher's connection only then)."""
    conns = list(getattr(getattr(pub, "impl", None), "connections", None) or ())
    return {str(c.endpoint_id) for c in conns if not getattr(c, "done", False)}


def connected_publishers(sub) -> set[str]:
    """Names of the publishers that `sub` has completed its handshake with (rospy adds a
    subscriber's connection before it connects; the header it read names the publisher)."""
    conns = list(getattr(getattr(sub, "impl", None), "connections", None) or ())
    return {str(c.callerid_pub) for c in conns
            if not getattr(c, "done", False) and getattr(c, "socket", None) is not None
            and getattr(c, "md5sum", None) is not None}


def missing_connections(pubs, own_name: str) -> list[tuple[str, str]]:
    """(topic, node) for each subscriber registered at the master for one of `pubs`'
    topics that is not connected to it."""
    _pubs, subs = system_state()
    out = []
    for p in pubs:
        want = subs.get(p.resolved_name, set()) - {own_name}
        out += [(p.resolved_name, n) for n in sorted(want - connected_subscribers(p))]
    return out


def wait_connections(pubs, own_name: str, timeout: float, stop: threading.Event) -> list[tuple[str, str]]:
    """Wait until every subscriber registered at the master for each publisher's topic
    is connected to it (so that the first messages of a run are not lost). Returns what
    is still missing ([] when all are connected)."""
    deadline = time.monotonic() + timeout
    while True:
        missing = missing_connections(pubs, own_name)
        if not missing or stop.is_set() or time.monotonic() > deadline:
            return missing
        stop.wait(0.05)


def wait_for_subscribers(pub, n: int, timeout: float, stop: threading.Event) -> bool:
    """Wait until `pub` has at least n subscribers connected."""
    deadline = time.monotonic() + timeout
    while pub.get_num_connections() < n:
        if stop.is_set() or time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True
