"""`astrocpg ros launch`: a roscore on loopback (unless one answers), the simulator node,
the CPG node and the walk protocol, optionally a bag; everything stopped cleanly.

Paced mode: `astrocpg ros drive` publishes the input-rate schedule to ``<ns>/input_rate``
on the wall clock (as an operator or an upstream sensor would). Lockstep mode: simulated time
must be exact, and an unstamped rate message cannot say which tick it belongs to, so
the launcher hands the schedule to the CPG node (``--schedule``), which applies it by
tick index; a rate arriving on the input topic would still take over from it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from dataclasses import dataclass, field
from pathlib import Path

from .master import Roscore, loopback_env, master_proxy, master_uri, require_rospy, stop_process_group
from .protocol import DEFAULT_NS, RateSchedule, Topics


@dataclass
class LaunchResult:
    mode: str
    duration_s: float
    out_dir: Path
    exit_codes: dict = field(default_factory=dict)
    cpg: dict = field(default_factory=dict)
    sim: dict = field(default_factory=dict)
    bag: str | None = None
    wall_s: float = 0.0

    @property
    def ok(self) -> bool:
        return all(c == 0 for c in self.exit_codes.values())


def _node_cmd(kind: str, *args: str) -> list[str]:
    return [sys.executable, "-m", "astrocpg.ros", kind, *args]


def _spawn(cmd: list[str], env: dict, log_path: Path | None = None) -> subprocess.Popen:
    out = open(log_path, "w") if log_path else None
    try:
        return subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT if out else None, start_new_session=True)
    finally:
        if out:
            out.close()


def _subscribers(topic: str) -> list[str]:
    try:
        code, _, (_pubs, subs, _srvs) = master_proxy(timeout=1.0).getSystemState("/astrocpg_launch")
    except (OSError, xmlrpc.client.Error):
        return []
    for t, nodes in subs:
        if t == topic:
            return nodes
    return []


def _wait_subscribed(topic: str, node: str, timeout: float, proc: subprocess.Popen | None = None) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if node in _subscribers(topic):
            return True
        if proc is not None and proc.poll() is not None:
            return False
        time.sleep(0.1)
    return False


def _set_param(name: str, value) -> None:
    master_proxy(timeout=2.0).setParam("/astrocpg_launch", name, value)


def _get_param(name: str):
    code, _, value = master_proxy(timeout=2.0).getParam("/astrocpg_launch", name)
    return value if code == 1 else None


def _delete_param(name: str) -> None:
    try:
        master_proxy(timeout=2.0).deleteParam("/astrocpg_launch", name)
    except (OSError, xmlrpc.client.Error):
        pass


def run_launch(mode: str = "paced", duration_s: float = 60.0, ns: str = DEFAULT_NS, seed: int = 1,
               schedule: str = "walk", record: str | None = None, out_dir: str | None = None,
               quiet: bool = False, extra_cpg_args: tuple = ()) -> LaunchResult:
    if mode not in ("paced", "lockstep"):
        raise ValueError(f"mode must be paced or lockstep, got {mode!r}")
    if not duration_s or duration_s <= 0:
        raise ValueError("--duration must be positive")
    require_rospy()
    sched = RateSchedule.from_spec(schedule, duration_s)
    topics = Topics(ns)
    tmp = None
    if out_dir is None:
        tmp = tempfile.mkdtemp(prefix="astrocpg_launch_")
        out = Path(tmp)
    else:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
    res = LaunchResult(mode=mode, duration_s=duration_s, out_dir=out)
    t_start = time.monotonic()

    core = Roscore()
    procs: dict[str, subprocess.Popen] = {}
    saved_sim_time = None
    set_sim_time = False
    try:
        core.start()
        env = loopback_env(master_uri=core.uri)
        os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP")})
        if not quiet:
            print(f"[launch] ROS master {'started' if core.owned else 'found'} at {core.uri}", flush=True)
        # Our nodes never read rospy's clock in lockstep (they stamp by tick index), and
        # the recorder stamps receipt by wall time; /use_sim_time must be off for both.
        saved_sim_time = _get_param("/use_sim_time")
        if saved_sim_time:
            _set_param("/use_sim_time", False)
            set_sim_time = True

        if record:
            exe = shutil.which("rosbag")
            if exe is None:
                raise RuntimeError("rosbag not found; run `bash scripts/setup_ros.sh .venv`")
            bag = Path(record).resolve()
            bag.parent.mkdir(parents=True, exist_ok=True)
            rec_topics = [topics.input_rate, topics.applied_rate, topics.motor_counts, topics.joint_command,
                          topics.joint_states, topics.odom, topics.clock,
                          *[topics.command(j) for j in _joint_names()]]
            procs["record"] = _spawn([exe, "record", "-O", str(bag), "__name:=astrocpg_record", *rec_topics],
                                     env, out / "record.log")
            if not _wait_subscribed(topics.joint_command, "/astrocpg_record", 15.0, procs["record"]):
                raise RuntimeError(f"rosbag record did not start; see {out / 'record.log'}")
            res.bag = str(bag)

        sim_args = ["--ns", ns, "--mode", mode, "--log", str(out / "sim.npz")]
        # Paced: the simulator runs until stopped (it starts before the CPG node has
        # compiled its network); lockstep: exactly the run's ticks.
        sim_args += ["--duration", str(duration_s if mode == "lockstep" else 0)]
        procs["sim"] = _spawn(_node_cmd("sim", *sim_args), env, None if not quiet else out / "sim.log")
        cpg_args = ["--ns", ns, "--mode", mode, "--duration", str(duration_s), "--seed", str(seed),
                    "--stats", str(out / "cpg_stats.json"), "--log", str(out / "cpg.npz"), *extra_cpg_args]
        if mode == "lockstep":
            cpg_args += ["--schedule", sched.spec()]
        else:
            cpg_args += ["--initial-rate", str(sched.rate_at(0.0))]
        procs["cpg"] = _spawn(_node_cmd("cpg", *cpg_args), env, None if not quiet else out / "cpg.log")

        if mode == "paced":
            procs["drive"] = _spawn(_node_cmd("drive", "--ns", ns, "--schedule", sched.spec(), "--duration", "0"),
                                    env, None if not quiet else out / "drive.log")
        limit = time.monotonic() + max(120.0, 5 * duration_s)
        while procs["cpg"].poll() is None and time.monotonic() < limit:
            time.sleep(0.05)
        if procs["cpg"].poll() is None:
            print("[launch] the CPG node did not finish in time; stopping it", file=sys.stderr)
        res.exit_codes["cpg"] = stop_process_group(procs.pop("cpg"), timeout=5.0)
        if "drive" in procs:
            res.exit_codes["drive"] = stop_process_group(procs.pop("drive"), timeout=5.0)
        if mode == "lockstep":
            try:
                procs["sim"].wait(30.0)
            except subprocess.TimeoutExpired:
                pass
        res.exit_codes["sim"] = stop_process_group(procs.pop("sim"), timeout=5.0)
    finally:
        for name in ("cpg", "drive", "sim"):
            if name in procs:
                res.exit_codes[name] = stop_process_group(procs.pop(name), timeout=3.0)
        if "record" in procs:
            rc = stop_process_group(procs.pop("record"), timeout=10.0)
            res.exit_codes["record"] = 0 if rc in (0, -2, 130, 1) else rc  # SIGINT is its normal stop
        if set_sim_time:
            try:
                if saved_sim_time is None:
                    _delete_param("/use_sim_time")
                else:
                    _set_param("/use_sim_time", saved_sim_time)
            except (OSError, xmlrpc.client.Error):
                pass
        core.stop()
    res.wall_s = time.monotonic() - t_start
    for name, fn in (("cpg", out / "cpg_stats.json"), ("sim", out / "sim.json")):
        if fn.exists():
            setattr(res, name, json.loads(fn.read_text()))
    if res.bag and not Path(res.bag).exists():
        res.exit_codes["record"] = 1
    return res


def _joint_names() -> tuple[str, ...]:
    from astrocpg.robot import JOINT_NAMES

    return tuple(JOINT_NAMES)


def main(args) -> int:
    res = run_launch(mode=args.mode, duration_s=args.duration, ns=args.ns, seed=args.seed,
                     schedule=args.schedule, record=args.record, out_dir=args.out)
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
        print(f"[launch] bag: {res.bag}")
    if args.out:
        print(f"[launch] logs in {res.out_dir}")
    else:
        shutil.rmtree(res.out_dir, ignore_errors=True)
    if not res.ok:
        print(f"[launch] exit codes: {res.exit_codes}", file=sys.stderr)
        return 1
    return 0
