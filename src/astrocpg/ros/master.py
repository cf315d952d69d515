"""Find or start a ROS 1 master (roscore) on loopback, and stop it cleanly.

Everything here talks to the master over its XML-RPC API with the standard library, so
it works before (and without) rospy being importable; `require_rospy` gives the one
clear message that tells how to make rospy importable.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import xmlrpc.client
from typing import IO, Any
from urllib.parse import urlparse

DEFAULT_MASTER_URI = "http://127.0.0.1:11311"
LOOPBACK_IP = "127.0.0.1"
#: Debian's ROS 1 packages the nodes need, and the desktop tools (RViz, TF, check_urdf):
#: the lists of the source repository's scripts/setup_ros.sh (a test keeps them equal).
ROS1_PACKAGES = ("ros-core", "python3-rospy", "python3-std-msgs", "python3-sensor-msgs", "python3-geometry-msgs",
                 "python3-nav-msgs", "python3-rosgraph", "python3-rosbag", "python3-rosgraph-msgs",
                 "python3-visualization-msgs")
ROS1_TOOL_PACKAGES = ("rviz", "xvfb", "ros-robot-state-publisher", "python3-tf2-ros", "liburdfdom-tools")
#: The setup of a source checkout (it installs the packages as root and links them into .venv).
SETUP_COMMAND = "bash scripts/setup_ros.sh .venv"
#: How to install ROS 1 wherever astrocpg came from (a wheel has no scripts/).
ROS1_INSTALL = f"install Debian's ROS 1, as root: `apt-get install -y {' '.join(ROS1_PACKAGES)}`"
SETUP_HINT = (
    f"rospy (ROS 1, Debian's packages) is not importable from this Python: {ROS1_INSTALL}, and run "
    "astrocpg from a virtual environment that sees Debian's packages (`python3 -m venv "
    "--system-site-packages VENV`, then `VENV/bin/pip install astrocpg`); in the source repository, "
    f"`make ros` (`{SETUP_COMMAND}`) does both."
)


#: The address this process's ROS nodes bind to and advertise: loopback unless the user
#: asked otherwise (``--ros-ip``, see `choose_ros_ip`). An inherited ROS_IP is not used.
_ros_ip: str = LOOPBACK_IP


def check_ros_ip(ip: str, param: str = "ros_ip") -> str:
    """An IP address for ROS_IP; AstrocpgError naming `param` otherwise."""
    import ipaddress

    from astrocpg.errors import AstrocpgError

    try:
        return str(ipaddress.ip_address(str(ip).strip()))
    except ValueError:
        raise AstrocpgError(param=param, value=ip, reason="is not an IP address") from None


def check_master_uri(uri: str, param: str = "master") -> str:
    """A ROS master URI, http://HOST:PORT; AstrocpgError naming `param` otherwise."""
    from astrocpg.errors import AstrocpgError

    u = urlparse(str(uri))
    try:
        port = u.port
    except ValueError:
        port = None
    if u.scheme != "http" or not u.hostname or port is None:
        raise AstrocpgError(param=param, value=uri, reason="is not a ROS master URI (http://HOST:PORT)")
    return str(uri)


def choose_ros_ip(ip: str | None) -> str:
    """Set the address for this process's nodes and the children it starts (default
    127.0.0.1). Returns it."""
    global _ros_ip
    _ros_ip = check_ros_ip(ip) if ip else LOOPBACK_IP
    return _ros_ip


def ros_ip() -> str:
    return _ros_ip


def loopback_env(env: dict | None = None, master_uri: str | None = None, ros_ip: str | None = None) -> dict:
    """Return a copy of `env` (default os.environ) set up for a loopback-only ROS graph:
    ROS_IP is `ros_ip` (default: `choose_ros_ip`'s, 127.0.0.1), never an inherited one."""
    out = dict(os.environ if env is None else env)
    out["ROS_MASTER_URI"] = master_uri or out.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI
    out["ROS_IP"] = ros_ip or _ros_ip
    out.pop("ROS_HOSTNAME", None)
    return out


def apply_loopback_env(master_uri: str | None = None) -> str:
    """Set ROS_MASTER_URI / ROS_IP in this process (before rospy.init_node)."""
    env = loopback_env(master_uri=master_uri)
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    os.environ["ROS_IP"] = env["ROS_IP"]
    os.environ.pop("ROS_HOSTNAME", None)
    return env["ROS_MASTER_URI"]


def die_with_parent() -> None:
    """For ``preexec_fn``, in a child before exec: the kernel sends it SIGTERM when the
    thread that started it ends, even if its process is killed with SIGKILL (Linux)."""
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


def free_port(host: str = LOOPBACK_IP) -> int:
    """A TCP port that nothing listens on at `host` right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def master_uri() -> str:
    return os.environ.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout: float):
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host):
        conn = super().make_connection(host)
        conn.timeout = self._timeout
        return conn


def master_proxy(uri: str | None = None, timeout: float = 1.0) -> Any:
    """An XML-RPC proxy of the ROS master (or of a node's API at `uri`).

    Typed ``Any``: the ROS master API is dynamically typed (each call returns a
    ``[code, message, value]`` list whose value depends on the call)."""
    return xmlrpc.client.ServerProxy(uri or master_uri(), transport=_TimeoutTransport(timeout))


def master_up(uri: str | None = None, timeout: float = 1.0) -> bool:
    """True if a ROS master answers at `uri`."""
    try:
        code, _msg, _pid = master_proxy(uri, timeout).getPid("/astrocpg_probe")
        return code == 1
    except (OSError, xmlrpc.client.Error, socket.timeout):
        return False


#: Parameters that rospy subscribes to by itself (rospy.impl.rosout reads this one with
#: get_param_cached at the first log line) and never unsubscribes from. While such a
#: subscription stands, the master keeps the node's entry after a clean exit.
ROSPY_CACHED_PARAMS = ("/rosout_disable_topics_generation",)


def unsubscribe_params(node: str, node_api: str, keys=ROSPY_CACHED_PARAMS, uri: str | None = None) -> None:
    """End `node`'s parameter subscriptions at the master, so that once its topics and
    services are unregistered the master forgets the node entirely."""
    try:
        m = master_proxy(uri, timeout=1.0)
        multi = xmlrpc.client.MultiCall(m)
        for key in keys:
            multi.unsubscribeParam(node, node_api, key)
        multi()
    except (OSError, xmlrpc.client.Error, socket.timeout):
        pass


def node_answers(api: str, timeout: float = 1.0) -> bool:
    """True if a ROS node's XML-RPC server answers at `api`."""
    try:
        code, _msg, _pid = master_proxy(api, timeout).getPid("/astrocpg_probe")
        return code == 1
    except (OSError, xmlrpc.client.Error, socket.timeout, ValueError):
        return False


def hold_port(host: str, port: int) -> socket.socket | None:
    """Bind (never listen on) host:port, so that no server of this process is given that
    port and a connection to it is refused at once; None if something is bound there."""
    try:
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    except OSError:
        return None
    try:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # past TIME_WAIT, not past a listener
        s.bind((host, port))
        return s
    except OSError:
        s.close()
        return None


def forget_dead_node(node: str, uri: str | None = None, probe_timeout: float = 1.0):
    """Before a node registers under the name `node`: if the master still has an entry for
    that name whose XML-RPC server is gone, remove the entry on its behalf.

    Why: when a node registers under a name the master knows with another XML-RPC URI,
    the master calls `shutdown` on the old URI. If the old node is dead and the kernel has
    given its port to the new node's TCPROS server, that HTTP request lands on rospy's
    single-threaded TCPROS accept loop, which reads "POST" as a 1.4 GB header length and
    waits for it: no subscriber can connect to the new node for its whole life.

    Returns (state, guard): state is "absent", "alive" (a live node of that name answers;
    the master will shut it down, as ROS does), "forgotten", "stale" (an entry is left) or
    "unknown" (the master did not answer);
    guard is a socket holding the old port (see `hold_port`) or None. Keep the guard open
    for the node's life: the kernel then cannot give the old port to the new node.
    """
    caller = "/astrocpg_startup"
    guard = None
    try:
        m = master_proxy(uri, timeout=2.0)
        code, _msg, api = m.lookupNode(caller, node)
        if code != 1 or not api:
            return "absent", None
        u = urlparse(api)
        guard = hold_port(u.hostname, u.port) if u.hostname and u.port else None
        # Bound: nothing listens there, so the old node is gone; else ask it.
        if guard is None and node_answers(api, probe_timeout):
            return "alive", None
        _code, _msg, (pubs, subs, srvs) = m.getSystemState(caller)
        multi = xmlrpc.client.MultiCall(m)
        for topic, nodes in pubs:
            if node in nodes:
                multi.unregisterPublisher(node, topic, api)
        for topic, nodes in subs:
            if node in nodes:
                multi.unregisterSubscriber(node, topic, api)
        for srv, nodes in srvs:
            if node in nodes:
                c, _m, srv_api = m.lookupService(caller, srv)
                if c == 1:
                    multi.unregisterService(node, srv, srv_api)
        for key in ROSPY_CACHED_PARAMS:
            multi.unsubscribeParam(node, api, key)
        multi()
        code, _msg, _api = m.lookupNode(caller, node)
        return ("stale" if code == 1 else "forgotten"), guard
    except (OSError, xmlrpc.client.Error, socket.timeout, ValueError, TypeError):
        return "unknown", guard


def require_rospy():
    """Import rospy or raise RuntimeError with the setup command."""
    try:
        import rospy  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the machine
        raise RuntimeError(SETUP_HINT) from exc
    return rospy


class Roscore:
    """A roscore on loopback: reuse one that answers, else start one (and own it).

    >>> with Roscore() as core:   # doctest: +SKIP
    ...     core.uri
    """

    def __init__(self, uri: str | None = None, startup_timeout: float = 15.0, reuse: bool = True,
                 log_dir: str | None = None, ros_ip: str | None = None):
        self.uri = uri or master_uri()
        self.ros_ip = ros_ip
        self.startup_timeout = startup_timeout
        self.reuse = reuse
        self.log_dir = log_dir
        self.proc: subprocess.Popen | None = None
        self.log_path: str | None = None
        self._log_file: IO[str] | None = None
        self._keep_log = False

    @property
    def owned(self) -> bool:
        return self.proc is not None

    def start(self) -> "Roscore":
        if master_up(self.uri):
            if not self.reuse:
                raise RuntimeError(f"a ROS master that this command did not start answers at {self.uri}")
            return self
        exe = shutil.which("roscore")
        if exe is None:
            raise RuntimeError("roscore not found. " + SETUP_HINT)
        port = urlparse(self.uri).port or 11311
        env = loopback_env(master_uri=self.uri, ros_ip=self.ros_ip)
        if self.log_dir:
            env["ROS_LOG_DIR"] = self.log_dir
            env["ROS_HOME"] = os.path.join(os.path.dirname(self.log_dir.rstrip("/")), "ros_home")
        if self.log_dir:
            os.makedirs(self.log_dir, exist_ok=True)
            self.log_path = os.path.join(self.log_dir, "roscore.log")
            self._log_file = open(self.log_path, "w")
            self._keep_log = True
        else:
            fd, self.log_path = tempfile.mkstemp(prefix=f"astrocpg_roscore_{port}_", suffix=".log")
            self._log_file = os.fdopen(fd, "w")
            self._keep_log = False
        self.proc = subprocess.Popen(
            [exe, "-p", str(port)], env=env, stdout=self._log_file, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True, preexec_fn=die_with_parent,
        )
        deadline = time.monotonic() + self.startup_timeout
        while time.monotonic() < deadline:
            if master_up(self.uri, timeout=0.5):
                return self
            if self.proc.poll() is not None:
                tail = self._log_tail()
                self.proc = None
                raise RuntimeError(f"roscore exited while starting:\n{tail}")
            time.sleep(0.1)
        self.stop()
        raise RuntimeError(f"roscore did not answer at {self.uri} within {self.startup_timeout} s")

    def _log_tail(self, n: int = 20) -> str:
        if self.log_path is None:
            return ""
        try:
            with open(self.log_path) as fh:
                return "".join(fh.readlines()[-n:])
        except OSError:
            return ""

    def stop(self, timeout: float = 5.0) -> None:
        """Stop the roscore this object started (never one it found running)."""
        proc, self.proc = self.proc, None
        if proc is not None:
            stop_process_group(proc, timeout=timeout)
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
        if self.log_path and os.path.exists(self.log_path) and not self._keep_log:
            os.unlink(self.log_path)
            self.log_path = None

    def __enter__(self) -> "Roscore":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def stop_process_group(proc: subprocess.Popen, timeout: float = 5.0, first=signal.SIGINT) -> int | None:
    """Stop a child started with start_new_session=True, and everything in its group.

    Sends `first` (SIGINT: ROS tools shut down cleanly on it) to the group, waits up to
    `timeout`, then SIGTERM, then SIGKILL. Returns the child's exit status.
    """
    pgid = proc.pid
    for sig, wait_s in ((first, timeout), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
        if proc.poll() is not None:
            break
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(wait_s)
        except subprocess.TimeoutExpired:
            continue
    # The leader is gone. What it left in its group (e.g. `rosbag record`'s C++ recorder,
    # still closing the bag after the SIGINT) gets `timeout` seconds to finish before
    # SIGKILL: killing it early would leave a half-written FILE.bag.active behind.
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except (ProcessLookupError, PermissionError):
            break
        time.sleep(0.05)
    else:
        try:
            os.killpg(pgid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    try:
        return proc.wait(1.0)
    except subprocess.TimeoutExpired:  # pragma: no cover
        return None
