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
from urllib.parse import urlparse

DEFAULT_MASTER_URI = "http://127.0.0.1:11311"
LOOPBACK_IP = "127.0.0.1"
SETUP_COMMAND = "bash scripts/setup_ros.sh .venv"
SETUP_HINT = (
    "rospy (ROS 1, Debian's packages) is not importable from this Python. Run "
    f"`{SETUP_COMMAND}` (or `make ros`) from the repository root: as root it installs "
    "Debian's ROS 1 packages with apt-get and links them into the virtual environment; "
    "otherwise it prints the apt-get command to run."
)


def loopback_env(env: dict | None = None, master_uri: str | None = None) -> dict:
    """Return a copy of `env` (default os.environ) set up for a loopback-only ROS graph."""
    out = dict(os.environ if env is None else env)
    out["ROS_MASTER_URI"] = master_uri or out.get("ROS_MASTER_URI") or DEFAULT_MASTER_URI
    out["ROS_IP"] = out.get("ROS_IP") or LOOPBACK_IP
    out.pop("ROS_HOSTNAME", None)
    return out


def apply_loopback_env(master_uri: str | None = None) -> str:
    """Set ROS_MASTER_URI / ROS_IP in this process (before rospy.init_node)."""
    env = loopback_env(master_uri=master_uri)
    os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
    os.environ["ROS_IP"] = env["ROS_IP"]
    os.environ.pop("ROS_HOSTNAME", None)
    return env["ROS_MASTER_URI"]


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


def master_proxy(uri: str | None = None, timeout: float = 1.0) -> xmlrpc.client.ServerProxy:
    return xmlrpc.client.ServerProxy(uri or master_uri(), transport=_TimeoutTransport(timeout))


def master_up(uri: str | None = None, timeout: float = 1.0) -> bool:
    """True if a ROS master answers at `uri`."""
    try:
        code, _msg, _pid = master_proxy(uri, timeout).getPid("/astrocpg_probe")
        return code == 1
    except (OSError, xmlrpc.client.Error, socket.timeout):
        return False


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

    def __init__(self, uri: str | None = None, startup_timeout: float = 15.0):
        self.uri = uri or master_uri()
        self.startup_timeout = startup_timeout
        self.proc: subprocess.Popen | None = None
        self.log_path: str | None = None
        self._log_file = None

    @property
    def owned(self) -> bool:
        return self.proc is not None

    def start(self) -> "Roscore":
        if master_up(self.uri):
            return self
        exe = shutil.which("roscore")
        if exe is None:
            raise RuntimeError("roscore not found. " + SETUP_HINT)
        port = urlparse(self.uri).port or 11311
        env = loopback_env(master_uri=self.uri)
        fd, self.log_path = tempfile.mkstemp(prefix=f"astrocpg_roscore_{port}_", suffix=".log")
        self._log_file = os.fdopen(fd, "w")
        self.proc = subprocess.Popen(
            [exe, "-p", str(port)], env=env, stdout=self._log_file, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True,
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
        if self.log_path and os.path.exists(self.log_path):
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
