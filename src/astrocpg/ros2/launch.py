"""`astrocpg ros2 launch`: the ROS 2 simulator node, the CPG node and the walk protocol,
optionally a recorder (rosbag2, MCAP) and the live view (Foxglove WebSocket), isolated
and stopped cleanly.

The CPG node follows the input-rate schedule by its tick index in both modes (a rate, a
velocity or a goal published by anyone takes over). Isolation: discovery on loopback
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) unless ``discovery`` widens it, the domain
``domain_id`` (default: ROS_DOMAIN_ID, else 0), ROS logs (``ROS_LOG_DIR``) and
``ROS_HOME`` under the run's folder. Shutdown: SIGTERM, SIGINT or SIGHUP stop every child
(SIGINT to each one's process group, then SIGTERM, SIGKILL), the recorder last so that
the bag is closed, and the launcher exits with 128 + the signal's number after one line.
The process management is the ROS 1 launch's (`astrocpg.ros.launch`).
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..ros.launch import (LaunchInterrupted, LaunchResult, StopFlag, _print_result, _spawn, _stop_all, _wait_proc,
                          stop_signals)
from ..ros.protocol import DEFAULT_NS, RateSchedule
from .env import check_discovery, check_domain_id, require_installed, ros2_env

RECORDER_READY_S = 30.0


def check_launch2(mode: str, duration_s: float, seed: int, schedule: str, record: str | None,
                  domain_id: int | None, discovery: str, max_speed: float | None, live: bool,
                  live_host: str, live_port: int) -> dict:
    """Every argument of a launch, checked before anything starts (AstrocpgError)."""
    import math

    from ..checks import check_duration, check_seed
    from ..errors import AstrocpgError
    from ..ros.bag2 import check_bag2_path
    from ..ros.master import check_ros_ip

    if mode not in ("paced", "lockstep"):
        raise AstrocpgError(param="mode", value=mode, reason="must be paced or lockstep")
    plan: dict = dict(mode=mode, duration_s=check_duration(duration_s), seed=check_seed(seed))
    plan["schedule"] = RateSchedule.from_spec(schedule, plan["duration_s"])
    if record is not None:
        if Path(record).suffix != ".mcap":
            raise AstrocpgError(param="record", value=record, reason="needs the extension .mcap (a ROS 2 bag)")
        plan["record"] = check_bag2_path(record, param="record").resolve()
    plan["domain_id"] = None if domain_id is None else check_domain_id(domain_id)
    plan["discovery"] = check_discovery(discovery)
    if max_speed is not None:
        if not math.isfinite(max_speed) or max_speed <= 0:
            raise AstrocpgError(param="max_speed", value=max_speed, reason="must be a positive, finite factor")
        if mode != "lockstep":
            raise AstrocpgError(param="max_speed", value=max_speed, reason="applies to --mode lockstep only")
    if live:
        check_ros_ip(live_host, param="live_host")
        if not isinstance(live_port, int) or not 0 <= live_port <= 65535:
            raise AstrocpgError(param="live_port", value=live_port, reason="must be a port number 0..65535")
        from .live import require_foxglove

        require_foxglove()
    return plan


def _cmd(module: str, *args: str) -> list[str]:
    return [sys.executable, "-m", module, *args]


def run_launch2(mode: str = "paced", duration_s: float = 60.0, ns: str = DEFAULT_NS, seed: int = 1,
                schedule: str = "walk", record: str | None = None, out_dir: str | None = None, quiet: bool = False,
                *, gait: str = "tripod", params: str | None = None, drive: str = "schedule",
                domain_id: int | None = None, discovery: str = "localhost", max_speed: float | None = None,
                realtime: bool = False, terrain: str | None = None, terrain_seed: int = 1, live: bool = False,
                live_host: str = "127.0.0.1", live_port: int = 8765, stop: StopFlag | None = None,
                senses: str = "off", obstacles: tuple[str, ...] = ()) -> LaunchResult:
    """Run the two ROS 2 nodes (and the recorder, the live view) once; see the module's
    docstring. Raises AstrocpgError on a bad argument before anything starts,
    LaunchInterrupted (its ``result`` attached) after a stop signal."""
    from ..errors import AstrocpgError

    if drive not in ("schedule", "none"):
        raise AstrocpgError(param="drive", value=drive, reason="is not one of schedule, none")
    plan = check_launch2(mode, duration_s, seed, schedule, record, domain_id, discovery, max_speed, live,
                         live_host, live_port)
    if out_dir is not None and "record" in plan and Path(out_dir).resolve() == plan["record"]:
        raise AstrocpgError(param="record", value=record, reason=f"would be the run's folder {out_dir} (give "
                            "another name)")
    from ..ros.senses import check_senses_args

    senses, obstacles = check_senses_args(senses, obstacles)
    require_installed()
    duration_s, sched = plan["duration_s"], plan["schedule"]
    tmp = None
    if out_dir is None:
        tmp = tempfile.mkdtemp(prefix="astrocpg_ros2_launch_")
        out = Path(tmp)
    else:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
    ros_log = out / "ros_log"
    env = ros2_env(domain_id=plan["domain_id"], discovery=plan["discovery"], log_dir=ros_log, home=out / "ros_home")
    res = LaunchResult(mode=mode, duration_s=duration_s, out_dir=out, bag_format="ros2" if record else None)
    t_start = time.monotonic()
    procs: dict[str, subprocess.Popen] = {}
    interrupted: LaunchInterrupted | None = None
    log = (lambda n: out / f"{n}.log") if quiet else (lambda n: None)
    with stop_signals(stop) as sig:
        try:
            sig.check()
            if not quiet:
                print(f"[ros2 launch] domain {env['ROS_DOMAIN_ID']}, discovery {plan['discovery']}; "
                      f"ROS logs in {ros_log}", flush=True)
            if "record" in plan:
                ready = out / "record.ready"
                rec = _spawn(procs, "record", _cmd("astrocpg.ros2.record", "--out", str(plan["record"]), "--ns", ns,
                                                   "--ready", str(ready)), env, out / "record.log")
                deadline = time.monotonic() + RECORDER_READY_S
                while not ready.exists():
                    if rec.poll() is not None or time.monotonic() > deadline:
                        raise RuntimeError(f"the recorder did not start; see {out / 'record.log'}")
                    sig.sleep(0.05)
                res.bag = str(plan["record"])
            if live:
                ready = out / "live.ready"
                lv = _spawn(procs, "live", _cmd("astrocpg.ros2.live", "--bridge", "--ns", ns, "--host", live_host,
                                                "--port", str(live_port), "--ready", str(ready)), env, out / "live.log")
                deadline = time.monotonic() + RECORDER_READY_S
                while not ready.exists():
                    if lv.poll() is not None or time.monotonic() > deadline:
                        raise RuntimeError(f"the live view did not start; see {out / 'live.log'}")
                    sig.sleep(0.05)
                if not quiet:
                    print(f"[ros2 launch] live view: ws://{live_host}:{ready.read_text().strip()} "
                          "(Foxglove: Open connection > Foxglove WebSocket)", flush=True)
            waits = [a for n in ("record", "live") if n in procs for a in ("--wait-for", f"astrocpg_{n}")]
            sim_args = ["--ns", ns, "--mode", mode, "--log", str(out / "sim.npz"), *waits,
                        "--duration", str(duration_s if mode == "lockstep" else 0)]
            if max_speed is not None:
                sim_args += ["--max-speed", str(max_speed)]
            if terrain is not None:
                sim_args += ["--terrain", terrain, "--terrain-seed", str(terrain_seed)]
            sim_args += [a for ob in obstacles for a in ("--obstacle", ob)]
            _spawn(procs, "sim", _cmd("astrocpg.ros2", "sim", *sim_args), env, log("sim"))
            cpg_args = ["--ns", ns, "--mode", mode, "--duration", str(duration_s), "--seed", str(plan["seed"]),
                        "--gait", gait, "--stats", str(out / "cpg_stats.json"), "--log", str(out / "cpg.npz"), *waits,
                        "--senses", senses]
            if params:
                cpg_args += ["--params", params]
            if realtime:
                cpg_args += ["--realtime"]
            if drive == "none":
                from ..cpg.commands import NOISE_HZ

                cpg_args += ["--initial-rate", str(NOISE_HZ)]
            else:
                cpg_args += ["--schedule", sched.spec()]
            cpg = _spawn(procs, "cpg", _cmd("astrocpg.ros2", "cpg", *cpg_args), env, log("cpg"))
            _wait_proc(cpg, max(120.0, 5 * duration_s), sig)
            if cpg.poll() is None:
                print("[ros2 launch] the CPG node did not finish in time; stopping it", file=sys.stderr)
            res.exit_codes.update(_stop_all(procs, ["cpg"], 10.0))
            if mode == "lockstep" and "sim" in procs:
                _wait_proc(procs["sim"], 30.0, sig)
            res.exit_codes.update(_stop_all(procs, ["sim"], 10.0))
        except LaunchInterrupted as e:
            interrupted = e
        finally:
            for name, rc in _stop_all(procs, [n for n in procs if n != "record"], 5.0).items():
                if name in ("cpg", "sim"):
                    res.exit_codes[name] = rc
            if "record" in procs:
                rc = _stop_all(procs, ["record"], 10.0)["record"]
                clean = rc in (0, -signal.SIGINT, 128 + signal.SIGINT)
                res.exit_codes["record"] = 0 if clean else rc
                if not clean:
                    res.problems.append(f"the recorder exited with status {rc}; see {out / 'record.log'}")
            if sig.signum is not None and interrupted is None:
                interrupted = LaunchInterrupted(sig.signum)
            try:
                _finish2(res, out)
            finally:
                if tmp is not None:
                    shutil.rmtree(tmp, ignore_errors=True)
                res.wall_s = time.monotonic() - t_start
    if interrupted is not None:
        res.signal = interrupted.signum
        interrupted.result = res  # type: ignore[attr-defined]
        raise interrupted
    return res


def _finish2(res: LaunchResult, out: Path) -> None:
    import json

    for name, fn in (("cpg", out / "cpg_stats.json"), ("sim", out / "sim.json")):
        if fn.exists():
            setattr(res, name, json.loads(fn.read_text()))
    if res.bag is not None and not (Path(res.bag) / "metadata.yaml").exists():
        res.problems.append(f"the recorder left no metadata.yaml in {res.bag}")


def main(args) -> int:
    try:
        res = run_launch2(mode=args.mode, duration_s=args.duration, ns=args.ns, seed=args.seed,
                          schedule=args.schedule, record=args.record, out_dir=args.out, gait=args.gait,
                          params=args.params, drive=args.drive, domain_id=args.domain_id, discovery=args.discovery,
                          max_speed=args.max_speed, realtime=args.realtime, terrain=args.terrain,
                          terrain_seed=args.terrain_seed, live=args.live, live_host=args.live_host,
                          live_port=args.live_port, senses=args.senses, obstacles=tuple(args.obstacle or ()))
    except LaunchInterrupted as e:
        r: LaunchResult | None = getattr(e, "result", None)
        left = "" if r is None or not r.problems else f"; {'; '.join(r.problems)}"
        print(f"astrocpg ros2 launch: {e}: stopped every process it started"
              f"{' (bag closed: ' + r.bag + ')' if r is not None and r.bag else ''}{left}", file=sys.stderr)
        return 128 + e.signum
    _print_result(res, args.out is not None)
    if not res.ok:
        why = "; ".join(res.problems) if res.problems else f"exit codes {res.exit_codes}"
        print(f"astrocpg ros2 launch: the run failed: {why}", file=sys.stderr)
        return 1
    return 0

