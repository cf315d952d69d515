"""`astrocpg ros launch`: its own roscore on loopback, the simulator node, the CPG node and
the walk protocol, optionally robot_state_publisher (TF), RViz and a bag; everything
stopped cleanly, also when the launcher itself is told to stop.

Its options are one `astrocpg.ros.config.Ros1Launch`, checked when it is built:
``run_launch(Ros1Launch(mode="lockstep", duration_s=4.0))``.

Paced mode: `astrocpg ros drive` publishes the input-rate schedule to ``<ns>/input_rate``
on the wall clock (as an operator or an upstream sensor would). Lockstep mode: simulated time
must be exact, and an unstamped rate message cannot say which tick it belongs to, so
the launcher hands the schedule to the CPG node (``--schedule``), which applies it by
tick index; a rate arriving on the input topic would still take over from it.

Isolation: the launcher starts its own roscore, on the port of ``ROS_MASTER_URI`` if
nothing answers there, else on a free loopback port; a master it did not start is used
only when named with ``master=`` (``--master URI``). Every node binds to 127.0.0.1
unless ``ros_ip`` (``--ros-ip``) says otherwise. ROS logs (``ROS_LOG_DIR``) go to the
run's output folder, ``<out>/ros_log``; without one, to a temporary folder that is removed
after the run unless it failed (`astrocpg.ros.processes.close_run_folder`).

Shutdown (`astrocpg.ros.processes`): SIGTERM, SIGINT or SIGHUP to the launcher stop every
child (SIGINT to each child's process group, then SIGTERM, then SIGKILL), the recorder
last so the bag is closed and indexed, then the roscore it started; a temporary folder
is removed, and the launcher exits with 128 + the signal's number after one line saying why.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import threading
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: checking a launch's arguments needs none
    np = lazy_module("numpy")

from .config import Ros1Launch
from .master import ROS1_INSTALL, Roscore, free_port, loopback_env, master_proxy, master_up, master_uri, require_rospy
from .processes import (LaunchInterrupted, LaunchResult, Procs, StopFlag, close_run_folder, ended, node_logs,
                        read_summaries, report, ros_log_note, run_folder, run_to_end, spawn, stop_children,
                        stop_signals, wait_proc)
from .protocol import Topics

__all__ = ["LaunchInterrupted", "LaunchResult", "Ros1Launch", "StopFlag", "main", "run_launch", "run_ticks"]


def _node_cmd(kind: str, *args: str) -> list[str]:
    return [sys.executable, "-m", "astrocpg", "ros", kind, *args]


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


def _choose_master(config: Ros1Launch, log_dir: Path) -> tuple[Roscore, str | None]:
    """The master of the run and a note for the user: ``--master`` if given (it must
    answer), else a roscore of our own (on ROS_MASTER_URI's port if nothing answers there,
    else on a free loopback port)."""
    from astrocpg.errors import AstrocpgError

    if config.master is not None:
        if not master_up(config.master, timeout=2.0):
            raise AstrocpgError(param="master", value=config.master, reason="does not answer as a ROS master")
        return Roscore(config.master), None
    from urllib.parse import urlparse

    env_uri = master_uri()
    port = urlparse(env_uri).port or 11311
    note = None
    ip = config.bind_ip
    if master_up(env_uri, timeout=1.0):
        note = (f"a ROS master that this launch did not start answers at {env_uri}; not using it "
                f"(say --master {env_uri} to)")
        port = free_port(ip)
    return Roscore(f"http://{ip}:{port}", reuse=False, log_dir=str(log_dir), ros_ip=ip), note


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


def run_launch(config: Ros1Launch | None = None, stop: StopFlag | None = None) -> LaunchResult:
    """Run the two nodes (and the tools asked for) once, as `config` says (default: the
    command line's defaults); see the module's docstring. ``stop``: a `StopFlag` another
    thread may set to end the run. Raises AstrocpgError before anything starts if this
    machine cannot run it (no rospy, no display for RViz, a bag that cannot be written),
    LaunchInterrupted (its ``result`` attached) after a stop signal."""
    config = config if config is not None else Ros1Launch()
    bag_path = config.preflight()
    require_rospy()
    mode, duration_s, sched = config.mode, config.duration_s, config.rate_schedule()
    bag_format = config.bag_format()
    topics = Topics(config.ns)
    out, tmp = run_folder(config.out_dir, "astrocpg_launch_")
    ros_log = out / "ros_log"
    res = LaunchResult(mode=mode, duration_s=duration_s, out_dir=out, bag_format=bag_format)
    t_start = time.monotonic()
    procs: Procs = {}
    saved_sim_time = None
    set_sim_time = False
    core: Roscore | None = None
    interrupted: LaunchInterrupted | None = None
    failed = False
    quiet = config.quiet
    node_log = node_logs(out, quiet)
    with stop_signals(stop) as sig:
        try:
            sig.check()
            core, note = _choose_master(config, ros_log)
            if note and not quiet:
                print(f"[launch] {note}", flush=True)
            core.start()
            sig.check()
            uri = core.uri
            res.master_uri, res.master_owned = uri, core.owned
            env = loopback_env(master_uri=uri, ros_ip=config.bind_ip)
            env["ROS_LOG_DIR"] = str(ros_log)
            env["ROS_HOME"] = str(out / "ros_home")  # rospack's cache, nothing in ~/.ros
            ip_args = ["--ros-ip", config.bind_ip]
            if not quiet:
                print(f"[launch] ROS master {'started' if core.owned else 'given'} at {uri}; "
                      f"{ros_log_note(out, tmp)}", flush=True)
            # Our nodes never read rospy's clock in lockstep (they stamp by tick index), and
            # the recorder stamps receipt by wall time; /use_sim_time must be off for both.
            saved_sim_time = _get_param(uri, "/use_sim_time")
            if saved_sim_time:
                _set_param(uri, "/use_sim_time", False)
                set_sim_time = True
            if config.tf or config.rviz:
                from astrocpg.robot.urdf import robot_description

                from .viz import state_publisher_cmd

                _set_param(uri, "/robot_description", robot_description())
                spawn(procs, "state_publisher", state_publisher_cmd(), env, out / "state_publisher.log")
                if config.rviz:
                    spawn(procs, "command_state_publisher",
                          state_publisher_cmd("astrocpg_command_state_publisher", topics.joint_command,
                                              _command_prefix()), env, out / "command_state_publisher.log")

            if bag_path is not None and bag_format == "ros1":
                exe = shutil.which("rosbag")
                if exe is None:
                    raise RuntimeError(f"rosbag not found: {ROS1_INSTALL}")
                bag_path.parent.mkdir(parents=True, exist_ok=True)
                rec_topics = [topics.input_rate, topics.applied_rate, topics.motor_counts, topics.joint_command,
                              topics.joint_states, topics.odom, topics.clock, "/tf", "/tf_static",
                              *[topics.command(j) for j in _joint_names()]]
                rec = spawn(procs, "record", [exe, "record", "-O", str(bag_path), "__name:=astrocpg_record",
                                              *rec_topics], env, out / "record.log")
                if not _wait_subscribed(topics.joint_command, "/astrocpg_record", 15.0, uri, sig, rec):
                    raise RuntimeError(f"rosbag record did not start; see {out / 'record.log'}")
            if bag_path is not None:
                res.bag = str(bag_path)

            if config.rviz:
                from .viz import rviz_cmd

                rv = spawn(procs, "rviz", rviz_cmd(), env, out / "rviz.log")
                if not _wait_subscribed(topics.odom, "/astrocpg_rviz", 60.0, uri, sig, rv):
                    raise RuntimeError(f"RViz did not start (no /odom subscription within 60 s); see {out / 'rviz.log'}")

            sim_args = [*config.sim_args(out), *ip_args]
            if config.rviz:
                sim_args += ["--command-tf"]
            spawn(procs, "sim", _node_cmd("sim", *sim_args), env, node_log("sim"))
            cpg_args = [*config.cpg_args(out), *ip_args]
            if config.drive == "none":
                cpg_args += config.standing_args()
            elif mode == "lockstep":
                cpg_args += ["--schedule", sched.spec()]
            else:
                cpg_args += ["--initial-rate", str(sched.rate_at(0.0))]
            spawn(procs, "cpg", _node_cmd("cpg", *cpg_args), env, node_log("cpg"))
            if mode == "paced" and config.drive != "none":
                spawn(procs, "drive", _node_cmd("drive", "--ns", config.ns, "--schedule", sched.spec(),
                                                "--duration", "0", *ip_args), env, node_log("drive"))
            run_to_end(procs, res, ["cpg", "drive"], sig, "launch")
            if config.rviz and "rviz" in procs:
                linger = config.rviz_linger_s
                if not quiet:
                    print("[launch] the run is over; RViz stays open "
                          + ("until it is closed (or Ctrl-C)" if linger is None else f"for {linger:g} s"), flush=True)
                wait_proc(procs["rviz"], None if linger is None else max(linger, 0.0), sig)
        except LaunchInterrupted as e:
            interrupted = e
        except Exception:
            failed = True  # its message may name a log in the run's folder: kept
            raise
        finally:
            stop_children(procs, res, ("cpg", "sim", "drive"), "rosbag record", out / "record.log")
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
                if not core.owned and (config.tf or config.rviz):
                    _delete_param(core.uri, "/robot_description")
                # The master stops while the bag is checked (or written).
                stopper = threading.Thread(target=core.stop, daemon=True)
                stopper.start()
            interrupted = sig.interruption(interrupted)
            try:
                _finish(res, out, bag_path, bag_format)
            finally:
                if stopper is not None:
                    stopper.join()
                close_run_folder(res, tmp, failed)
                res.wall_s = time.monotonic() - t_start
    return ended(res, interrupted)


def _finish(res: LaunchResult, out: Path, bag_path: Path | None, bag_format: str | None) -> None:
    """After every process is stopped: read the nodes' summaries, check or write the bag."""
    read_summaries(res, out)
    if bag_path is None:
        return
    if bag_format == "ros1":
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
        write_bag2(run_ticks(out), bag_path, urdf=robot_description())
    except (OSError, ValueError) as e:
        res.problems.append(f"the ROS 2 bag could not be written: {e}")


def _command_prefix() -> str:
    from .viz import COMMAND_PREFIX

    return COMMAND_PREFIX


def _joint_names() -> tuple[str, ...]:
    from astrocpg.robot import JOINT_NAMES

    return tuple(JOINT_NAMES)


def main(config: Ros1Launch) -> int:
    """`astrocpg ros launch`: run `config` (built by `astrocpg.ros.cli`), say how it went."""
    return report(lambda: run_launch(config), "astrocpg ros launch")
