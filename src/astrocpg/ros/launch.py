"""`astrocpg ros launch`: its own roscore on loopback, the simulator node, the CPG node and
the walk protocol, optionally robot_state_publisher (TF), RViz and a bag; everything
stopped cleanly, also when the launcher itself is told to stop.

Paced mode: `astrocpg ros drive` publishes the input-rate schedule to ``<ns>/input_rate``
on the wall clock (as an operator or an upstream sensor would). Lockstep mode: simulated time
must be exact, and an unstamped rate message cannot say which tick it belongs to, so
the launcher hands the schedule to the CPG node (``--schedule``), which applies it by
tick index; a rate arriving on the input topic would still take over from it.

Isolation: the launcher starts its own roscore, on the port of ``ROS_MASTER_URI`` if
nothing answers there, else on a free loopback port; a master it did not start is used
only when named with ``master=`` (``--master URI``). Every node binds to 127.0.0.1
unless ``ros_ip`` (``--ros-ip``) says otherwise. ROS logs (``ROS_LOG_DIR``) go to the
run's output folder, ``<out>/ros_log``.

Shutdown: SIGTERM, SIGINT or SIGHUP to the launcher stop every child (SIGINT to each
child's process group, then SIGTERM, then SIGKILL), the recorder last so the bag is
closed and indexed, then the roscore it started; the temporary folder is removed, and
the launcher exits with 128 + the signal's number after one line saying why.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

from ..lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: checking a launch's arguments needs none
    np = lazy_module("numpy")

from .master import (Roscore, check_master_uri, check_ros_ip, die_with_parent, free_port, loopback_env, master_proxy,
                     master_up, master_uri, require_rospy, stop_process_group)
from .protocol import DEFAULT_NS, RateSchedule, Topics

#: Signals that stop a launch cleanly.
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)


class LaunchInterrupted(Exception):
    """The launcher received a stop signal; its children have been (or are being) stopped."""

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


@dataclass
class LaunchResult:
    mode: str
    duration_s: float
    out_dir: Path
    exit_codes: dict = field(default_factory=dict)
    cpg: dict = field(default_factory=dict)
    sim: dict = field(default_factory=dict)
    bag: str | None = None
    bag_format: str | None = None
    wall_s: float = 0.0
    master_uri: str = ""
    master_owned: bool = False
    problems: list[str] = field(default_factory=list)
    signal: int | None = None

    @property
    def ok(self) -> bool:
        return not self.problems and self.signal is None and all(c == 0 for c in self.exit_codes.values())



@dataclass(frozen=True)
class LaunchPlan:
    """A launch's arguments, checked before anything is created or started."""

    mode: str
    duration_s: float
    seed: int
    schedule: RateSchedule
    record: Path | None
    record_format: str | None
    master: str | None
    ros_ip: str
    rviz: bool
    max_speed: float | None


def record_format_of(record: str | os.PathLike, fmt: str | None = None) -> str:
    """``ros1`` or ``ros2``: `fmt` if given, else by the file's extension (``.bag``: ROS 1,
    ``.mcap``: a ROS 2 bag, a rosbag2 directory with MCAP storage)."""
    from astrocpg.errors import AstrocpgError

    if fmt is not None:
        if fmt not in ("ros1", "ros2"):
            raise AstrocpgError(param="format", value=fmt, reason="must be ros1 or ros2")
        return fmt
    suffix = Path(record).suffix
    if suffix == ".bag":
        return "ros1"
    if suffix == ".mcap":
        return "ros2"
    raise AstrocpgError(param="record", value=str(record),
                        reason="needs the extension .bag (ROS 1) or .mcap (ROS 2), or say --format ros1|ros2")


def check_launch(mode: str = "paced", duration_s: float = 60.0, seed: int = 1, schedule: str = "walk",
                 record: str | None = None, record_format: str | None = None, master: str | None = None,
                 ros_ip: str | None = None, rviz: bool = False, max_speed: float | None = None) -> LaunchPlan:
    """Check every argument of a launch; AstrocpgError (one line naming it) on the first bad one."""
    from astrocpg.checks import check_duration, check_seed
    from astrocpg.errors import AstrocpgError

    if mode not in ("paced", "lockstep"):
        raise AstrocpgError(param="mode", value=mode, reason="must be paced or lockstep")
    duration_s = check_duration(duration_s)
    seed = check_seed(seed)
    sched = RateSchedule.from_spec(schedule, duration_s)
    rec, fmt = None, None
    if record is not None:
        fmt = record_format_of(record, record_format)
        if fmt == "ros2":
            from astrocpg.extras import require_extra

            from .bag2 import check_bag2_path

            require_extra("rosbags", "ros", "recording a ROS 2 bag", param="record")
            rec = check_bag2_path(record, param="record").resolve()
        else:
            rec = Path(record).resolve()
            if rec.is_dir():
                raise AstrocpgError(param="record", value=str(record), reason="is a folder; a ROS 1 bag is a file")
            probe = rec.parent
            while not probe.exists():
                probe = probe.parent
            if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
                raise AstrocpgError(param="record", value=str(record), reason=f"cannot be written ({probe} is not a "
                                    "writable folder)")
    elif record_format is not None:
        record_format_of("", record_format)  # checks the value
    if master is not None:
        master = check_master_uri(master)
    ip = check_ros_ip(ros_ip) if ros_ip else "127.0.0.1"
    if rviz:
        if not os.environ.get("DISPLAY"):
            raise AstrocpgError(param="rviz", value=True, reason="needs an X display and DISPLAY is not set "
                                "(without a screen: Xvfb :99 & DISPLAY=:99 astrocpg ros launch --rviz ...)")
        from .viz import rviz_cmd

        try:
            rviz_cmd()
        except RuntimeError as e:
            raise AstrocpgError(param="rviz", value=True, reason=str(e)) from None
    if max_speed is not None:
        try:
            ms = float(max_speed)
        except (TypeError, ValueError):
            ms = float("nan")
        if not math.isfinite(ms) or ms <= 0:
            raise AstrocpgError(param="max_speed", value=max_speed, reason="must be a positive, finite factor")
        if mode != "lockstep":
            raise AstrocpgError(param="max_speed", value=max_speed, reason="applies to --mode lockstep only")
        max_speed = ms
    return LaunchPlan(mode=mode, duration_s=duration_s, seed=seed, schedule=sched, record=rec, record_format=fmt,
                      master=master, ros_ip=ip, rviz=rviz, max_speed=max_speed)


def _node_cmd(kind: str, *args: str) -> list[str]:
    return [sys.executable, "-m", "astrocpg", "ros", kind, *args]


def _spawn(procs: dict[str, subprocess.Popen], name: str, cmd: list[str], env: dict,
           log_path: Path | None = None) -> subprocess.Popen:
    """Start `cmd` in its own process group and register it under `name` at once."""
    out = open(log_path, "w") if log_path else None
    try:
        proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT if out else None, start_new_session=True,
                                preexec_fn=die_with_parent)
        procs[name] = proc
        return proc
    finally:
        if out:
            out.close()


def _system_state(uri: str) -> tuple[list, list]:
    try:
        _code, _msg, (pubs, subs, _srvs) = master_proxy(uri, timeout=1.0).getSystemState("/astrocpg_launch")
        return pubs, subs
    except (OSError, xmlrpc.client.Error, ValueError, TypeError):
        return [], []


def _subscribers(topic: str, uri: str) -> list[str]:
    for t, nodes in _system_state(uri)[1]:
        if t == topic:
            return nodes
    return []


def _wait_subscribed(topic: str, node: str, timeout: float, uri: str, stop: "StopFlag",
                     proc: subprocess.Popen | None = None) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if node in _subscribers(topic, uri):
            return True
        if proc is not None and proc.poll() is not None:
            return False
        stop.sleep(0.1)
    return False


def _wait_proc(proc: subprocess.Popen, timeout: float | None, stop: "StopFlag") -> None:
    """Wait for `proc` to end (at most `timeout` s, None: no limit); LaunchInterrupted on a signal."""
    deadline = None if timeout is None else time.monotonic() + timeout
    while proc.poll() is None and (deadline is None or time.monotonic() < deadline):
        stop.sleep(0.05)


def _set_param(uri: str, name: str, value) -> None:
    master_proxy(uri, timeout=2.0).setParam("/astrocpg_launch", name, value)


def _get_param(uri: str, name: str):
    code, _, value = master_proxy(uri, timeout=2.0).getParam("/astrocpg_launch", name)
    return value if code == 1 else None


def _delete_param(uri: str, name: str) -> None:
    try:
        master_proxy(uri, timeout=2.0).deleteParam("/astrocpg_launch", name)
    except (OSError, xmlrpc.client.Error):
        pass


class StopFlag:
    """The first stop signal received (its number), and an event set by it.

    The signal handler only records; the launcher acts on it at its own waiting points
    (`check`, `sleep`), never in the middle of starting or waiting for a process (an
    exception raised from a handler inside `subprocess` can leave its locks held)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.event = threading.Event()

    def set(self, signum: int) -> None:
        if self.signum is None:
            self.signum = signum
        self.event.set()

    def check(self) -> None:
        """Raise LaunchInterrupted if a stop signal has arrived."""
        if self.signum is not None:
            raise LaunchInterrupted(self.signum)

    def sleep(self, seconds: float) -> None:
        """Sleep up to `seconds`; LaunchInterrupted at once on a stop signal."""
        self.event.wait(seconds)
        self.check()


@contextmanager
def stop_signals(flag: StopFlag | None = None) -> Iterator[StopFlag]:
    """While inside, SIGTERM/SIGINT/SIGHUP set the flag (in the main thread; elsewhere
    nothing is installed) instead of their default action."""
    flag = flag if flag is not None else StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    old = {s: signal.signal(s, lambda signum, _frame: flag.set(signum)) for s in STOP_SIGNALS}
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _stop_all(procs: dict[str, subprocess.Popen], names: list[str], timeout: float) -> dict[str, int | None]:
    """Stop these children at the same time (each: SIGINT to its group, then SIGTERM, SIGKILL)."""
    codes: dict[str, int | None] = {}
    todo = [(n, procs.pop(n)) for n in names if n in procs]

    def stop(n: str, p: subprocess.Popen) -> None:
        codes[n] = stop_process_group(p, timeout=timeout)

    threads = [threading.Thread(target=stop, args=item, daemon=True) for item in todo]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return codes


def _choose_master(plan: LaunchPlan, log_dir: Path) -> tuple[Roscore, str | None]:
    """The master of the run and a note for the user: ``--master`` if given (it must
    answer), else a roscore of our own (on ROS_MASTER_URI's port if nothing answers there,
    else on a free loopback port)."""
    from astrocpg.errors import AstrocpgError

    if plan.master is not None:
        if not master_up(plan.master, timeout=2.0):
            raise AstrocpgError(param="master", value=plan.master, reason="does not answer as a ROS master")
        return Roscore(plan.master), None
    from urllib.parse import urlparse

    env_uri = master_uri()
    port = urlparse(env_uri).port or 11311
    note = None
    if master_up(env_uri, timeout=1.0):
        note = (f"a ROS master that this launch did not start answers at {env_uri}; not using it "
                f"(say --master {env_uri} to)")
        port = free_port(plan.ros_ip)
    return Roscore(f"http://{plan.ros_ip}:{port}", reuse=False, log_dir=str(log_dir), ros_ip=plan.ros_ip), note


def _bag_readable(path: Path) -> str | None:
    """None if `rosbag info` can read the ROS 1 bag at `path`, else why not."""
    if Path(str(path) + ".active").exists():
        return f"{path}.active was left: the recorder did not close the bag"
    if not path.exists():
        return f"no bag at {path}"
    exe = shutil.which("rosbag")
    if exe is None:
        return "rosbag not found"
    r = subprocess.run([exe, "info", str(path)], capture_output=True, text=True, timeout=60,
                       stdin=subprocess.DEVNULL)
    return None if r.returncode == 0 else f"`rosbag info {path}` failed: {r.stderr.strip()[-200:]}"


@dataclass
class _RunTicks:
    """A launch's per-tick log (from the nodes' logs), in astrocpg.loop.WalkLog's convention:
    entry k is the state after the physics tick k."""

    time_s: np.ndarray
    position: np.ndarray
    heading_rad: np.ndarray
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    orientation_wxyz: np.ndarray
    targets: np.ndarray
    rate_hz: np.ndarray


def run_ticks(out: Path) -> _RunTicks:
    """The run's ticks from the simulator's and the CPG node's logs in `out`."""
    sim = np.load(out / "sim.npz")
    n = len(sim["targets"])
    rates = np.load(out / "cpg.npz")["rates"] if (out / "cpg.npz").exists() else np.zeros(0)
    rate = np.full(n, np.nan)
    m = min(n, len(rates))
    rate[:m] = rates[:m]
    if 0 < m < n:
        rate[m:] = rates[m - 1]
    return _RunTicks(time_s=sim["time_s"][1:n + 1], position=sim["position"][1:n + 1],
                     heading_rad=sim["heading"][1:n + 1], joint_positions=sim["qpos"][1:n + 1],
                     joint_velocities=sim["qvel"][1:n + 1], orientation_wxyz=sim["quat"][1:n + 1],
                     targets=sim["targets"][:n], rate_hz=rate)


def run_launch(mode: str = "paced", duration_s: float = 60.0, ns: str = DEFAULT_NS, seed: int = 1,
               schedule: str = "walk", record: str | None = None, out_dir: str | None = None,
               quiet: bool = False, extra_cpg_args: tuple = (), *, record_format: str | None = None,
               master: str | None = None, ros_ip: str | None = None, tf: bool = True, rviz: bool = False,
               rviz_linger_s: float | None = 0.0, max_speed: float | None = None,
               realtime: bool = False, stop: StopFlag | None = None, drive: str = "schedule",
               terrain: str | None = None, terrain_seed: int = 1, senses: str = "off",
               obstacles: tuple[str, ...] = ()) -> LaunchResult:
    """Run the two nodes (and the tools asked for) once; see the module's docstring.

    ``record``: FILE.bag (ROS 1, recorded live by ``rosbag record``) or FILE.mcap / any
    name with ``record_format="ros2"`` (a rosbag2 directory written from the nodes' logs
    after the run). ``tf``: robot_state_publisher with the URDF as ``/robot_description``.
    ``rviz``: RViz with the shipped configuration (needs DISPLAY); ``rviz_linger_s``:
    seconds RViz stays open after the run (None: until it is closed). ``max_speed``
    (lockstep): at most this many times real time. ``realtime``: SCHED_FIFO for the CPG
    node's ticking thread (paced). ``drive="none"``: no drive node and no schedule; the
    CPG node starts at the 5 Hz noise level (standing) and any outside node drives it on
    ``<ns>/cmd_vel``, ``<ns>/gait`` or ``<ns>/input_rate``. Raises AstrocpgError on a bad argument before anything
    starts, LaunchInterrupted (its ``result`` attached) after a stop signal.
    """
    if drive not in ("schedule", "none"):
        from astrocpg.errors import AstrocpgError

        raise AstrocpgError(param="drive", value=drive, reason="is not one of schedule, none", who="ros launch")
    plan = check_launch(mode, duration_s, seed, schedule, record, record_format, master, ros_ip, rviz, max_speed)
    if terrain is not None:
        from astrocpg.checks import check_seed
        from astrocpg.robot.terrain import Terrain

        Terrain.parse(terrain)
        check_seed(terrain_seed, param="terrain_seed")
    from .senses import check_senses_args

    senses, obstacles = check_senses_args(senses, obstacles)
    require_rospy()
    sched, duration_s, mode = plan.schedule, plan.duration_s, plan.mode
    topics = Topics(ns)
    tmp = None
    if out_dir is None:
        tmp = tempfile.mkdtemp(prefix="astrocpg_launch_")
        out = Path(tmp)
    else:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
    ros_log = out / "ros_log"
    res = LaunchResult(mode=mode, duration_s=duration_s, out_dir=out, bag_format=plan.record_format)
    t_start = time.monotonic()
    procs: dict[str, subprocess.Popen] = {}
    saved_sim_time = None
    set_sim_time = False
    core: Roscore | None = None
    interrupted: LaunchInterrupted | None = None
    with stop_signals(stop) as sig:
        try:
            sig.check()
            core, note = _choose_master(plan, ros_log)
            if note and not quiet:
                print(f"[launch] {note}", flush=True)
            core.start()
            sig.check()
            uri = core.uri
            res.master_uri, res.master_owned = uri, core.owned
            env = loopback_env(master_uri=uri, ros_ip=plan.ros_ip)
            env["ROS_LOG_DIR"] = str(ros_log)
            env["ROS_HOME"] = str(out / "ros_home")  # rospack's cache, nothing in ~/.ros
            ip_args = ("--ros-ip", plan.ros_ip)
            if not quiet:
                print(f"[launch] ROS master {'started' if core.owned else 'given'} at {uri}; "
                      f"ROS logs in {ros_log}", flush=True)
            # Our nodes never read rospy's clock in lockstep (they stamp by tick index), and
            # the recorder stamps receipt by wall time; /use_sim_time must be off for both.
            saved_sim_time = _get_param(uri, "/use_sim_time")
            if saved_sim_time:
                _set_param(uri, "/use_sim_time", False)
                set_sim_time = True
            if tf or rviz:
                from astrocpg.robot.urdf import robot_description

                from .viz import state_publisher_cmd

                _set_param(uri, "/robot_description", robot_description())
                _spawn(procs, "state_publisher", state_publisher_cmd(), env, out / "state_publisher.log")
                if rviz:
                    _spawn(procs, "command_state_publisher",
                           state_publisher_cmd("astrocpg_command_state_publisher", topics.joint_command,
                                               _command_prefix()), env, out / "command_state_publisher.log")

            if plan.record is not None and plan.record_format == "ros1":
                exe = shutil.which("rosbag")
                if exe is None:
                    raise RuntimeError("rosbag not found; run `bash scripts/setup_ros.sh .venv`")
                bag = plan.record
                bag.parent.mkdir(parents=True, exist_ok=True)
                rec_topics = [topics.input_rate, topics.applied_rate, topics.motor_counts, topics.joint_command,
                              topics.joint_states, topics.odom, topics.clock, "/tf", "/tf_static",
                              *[topics.command(j) for j in _joint_names()]]
                rec = _spawn(procs, "record", [exe, "record", "-O", str(bag), "__name:=astrocpg_record", *rec_topics],
                             env, out / "record.log")
                if not _wait_subscribed(topics.joint_command, "/astrocpg_record", 15.0, uri, sig, rec):
                    raise RuntimeError(f"rosbag record did not start; see {out / 'record.log'}")
                res.bag = str(bag)
            elif plan.record is not None:
                res.bag = str(plan.record)

            if rviz:
                from .viz import rviz_cmd

                rv = _spawn(procs, "rviz", rviz_cmd(), env, out / "rviz.log")
                if not _wait_subscribed(topics.odom, "/astrocpg_rviz", 60.0, uri, sig, rv):
                    raise RuntimeError(f"RViz did not start (no /odom subscription within 60 s); see {out / 'rviz.log'}")

            sim_args = ["--ns", ns, "--mode", mode, "--log", str(out / "sim.npz"), *ip_args]
            # Paced: the simulator runs until stopped (it starts before the CPG node has
            # compiled its network); lockstep: exactly the run's ticks.
            sim_args += ["--duration", str(duration_s if mode == "lockstep" else 0)]
            if plan.max_speed is not None:
                sim_args += ["--max-speed", str(plan.max_speed)]
            if rviz:
                sim_args += ["--command-tf"]
            if terrain is not None:
                sim_args += ["--terrain", terrain, "--terrain-seed", str(terrain_seed)]
            sim_args += [a for ob in obstacles for a in ("--obstacle", ob)]
            _spawn(procs, "sim", _node_cmd("sim", *sim_args), env, None if not quiet else out / "sim.log")
            cpg_args = ["--ns", ns, "--mode", mode, "--duration", str(duration_s), "--seed", str(plan.seed),
                        "--stats", str(out / "cpg_stats.json"), "--log", str(out / "cpg.npz"), *ip_args,
                        "--senses", senses, *extra_cpg_args]
            if realtime:
                cpg_args += ["--realtime"]
            if drive == "none":
                from astrocpg.cpg.commands import NOISE_HZ

                cpg_args += ["--initial-rate", str(NOISE_HZ)]
            elif mode == "lockstep":
                cpg_args += ["--schedule", sched.spec()]
            else:
                cpg_args += ["--initial-rate", str(sched.rate_at(0.0))]
            cpg = _spawn(procs, "cpg", _node_cmd("cpg", *cpg_args), env, None if not quiet else out / "cpg.log")

            if mode == "paced" and drive != "none":
                _spawn(procs, "drive", _node_cmd("drive", "--ns", ns, "--schedule", sched.spec(), "--duration", "0",
                                                 *ip_args), env, None if not quiet else out / "drive.log")
            _wait_proc(cpg, max(120.0, 5 * duration_s), sig)
            if cpg.poll() is None:
                print("[launch] the CPG node did not finish in time; stopping it", file=sys.stderr)
            res.exit_codes.update(_stop_all(procs, ["cpg", "drive"], 10.0))
            if mode == "lockstep" and "sim" in procs:
                _wait_proc(procs["sim"], 30.0, sig)
            res.exit_codes.update(_stop_all(procs, ["sim"], 10.0))
            if rviz and "rviz" in procs:
                if not quiet:
                    print("[launch] the run is over; RViz stays open "
                          + ("until it is closed (or Ctrl-C)" if rviz_linger_s is None else f"for {rviz_linger_s:g} s"),
                          flush=True)
                _wait_proc(procs["rviz"], None if rviz_linger_s is None else max(rviz_linger_s, 0.0), sig)
        except LaunchInterrupted as e:
            interrupted = e
        finally:
            # Everything at once, the recorder last (so it sees the last messages and
            # closes the bag), then the master.
            for name, rc in _stop_all(procs, [n for n in procs if n != "record"], 5.0).items():
                if name in ("cpg", "sim", "drive", "record"):
                    res.exit_codes[name] = rc
            if "record" in procs:
                rc = _stop_all(procs, ["record"], 10.0)["record"]
                res.exit_codes["record"] = 0 if rc in (0, -signal.SIGINT, 128 + signal.SIGINT) else rc
                if rc not in (0, -signal.SIGINT, 128 + signal.SIGINT):
                    res.problems.append(f"rosbag record exited with status {rc}; see {out / 'record.log'}")
            if set_sim_time and core is not None:
                try:
                    if saved_sim_time is None:
                        _delete_param(core.uri, "/use_sim_time")
                    else:
                        _set_param(core.uri, "/use_sim_time", saved_sim_time)
                except (OSError, xmlrpc.client.Error):
                    pass
            stopper = None
            if core is not None:
                if not core.owned and (tf or rviz):
                    _delete_param(core.uri, "/robot_description")
                # The master stops while the bag is checked (or written).
                stopper = threading.Thread(target=core.stop, daemon=True)
                stopper.start()
            if sig.signum is not None and interrupted is None:
                interrupted = LaunchInterrupted(sig.signum)
            try:
                _finish(res, out, plan, interrupted)
            finally:
                if stopper is not None:
                    stopper.join()
                if tmp is not None:
                    shutil.rmtree(tmp, ignore_errors=True)
                res.wall_s = time.monotonic() - t_start
    if interrupted is not None:
        res.signal = interrupted.signum
        interrupted.result = res  # type: ignore[attr-defined]
        raise interrupted
    return res


def _finish(res: LaunchResult, out: Path, plan: LaunchPlan, interrupted: LaunchInterrupted | None) -> None:
    """After every process is stopped: read the nodes' summaries, check or write the bag."""
    for name, fn in (("cpg", out / "cpg_stats.json"), ("sim", out / "sim.json")):
        if fn.exists():
            setattr(res, name, json.loads(fn.read_text()))
    if plan.record is None:
        return
    if plan.record_format == "ros1":
        if res.bag is not None:
            why = _bag_readable(Path(res.bag))
            if why:
                res.problems.append(why)
                res.exit_codes["record"] = res.exit_codes.get("record") or 1
        return
    if not (out / "sim.npz").exists():
        res.problems.append("no simulator log: the ROS 2 bag was not written")
        return
    from astrocpg.robot.urdf import robot_description

    from .bag2 import write_bag2

    try:
        write_bag2(run_ticks(out), plan.record, urdf=robot_description())
    except (OSError, ValueError) as e:
        res.problems.append(f"the ROS 2 bag could not be written: {e}")


def _command_prefix() -> str:
    from .viz import COMMAND_PREFIX

    return COMMAND_PREFIX


def _joint_names() -> tuple[str, ...]:
    from astrocpg.robot import JOINT_NAMES

    return tuple(JOINT_NAMES)


def _print_result(res: LaunchResult, out_given: bool) -> None:
    cpg, sim = res.cpg, res.sim
    if cpg:
        print(f"[launch] CPG node: {cpg.get('ticks')} ticks, iteration p50 {cpg.get('p50_ms', float('nan')):.3f} ms, "
              f"p99 {cpg.get('p99_ms', float('nan')):.3f} ms, deadline misses {cpg.get('deadline_misses')}, "
              f"real-time factor {cpg.get('real_time_factor', float('nan')):.2f}")
    if sim:
        x, y, _ = sim.get("final_position", (float("nan"),) * 3)
        print(f"[launch] robot at x={x:.3f} m, y={y:.3f} m after {sim.get('ticks')} ticks"
              f"{' (fallen)' if sim.get('fallen') else ''}")
    if res.bag:
        print(f"[launch] bag ({'ROS 2, MCAP' if res.bag_format == 'ros2' else 'ROS 1'}): {res.bag}")
    if out_given:
        print(f"[launch] logs in {res.out_dir}")


def main(args) -> int:
    try:
        res = run_launch(mode=args.mode, duration_s=args.duration, ns=args.ns, seed=args.seed,
                         schedule=args.schedule, record=args.record, out_dir=args.out,
                         record_format=args.format, master=args.master, ros_ip=args.ros_ip,
                         rviz=args.rviz, rviz_linger_s=args.rviz_linger, max_speed=args.max_speed,
                         realtime=args.realtime, drive=getattr(args, "drive", "schedule"),
                         terrain=args.terrain, terrain_seed=args.terrain_seed, senses=args.senses,
                         obstacles=tuple(args.obstacle or ()))
    except LaunchInterrupted as e:
        r: LaunchResult | None = getattr(e, "result", None)
        left = "" if r is None or not r.problems else f"; {'; '.join(r.problems)}"
        print(f"astrocpg ros launch: {e}: stopped every process it started"
              f"{' (bag closed: ' + r.bag + ')' if r is not None and r.bag else ''}{left}", file=sys.stderr)
        return 128 + e.signum
    _print_result(res, args.out is not None)
    if not res.ok:
        why = "; ".join(res.problems) if res.problems else f"exit codes {res.exit_codes}"
        print(f"astrocpg ros launch: the run failed: {why}", file=sys.stderr)
        return 1
    return 0
