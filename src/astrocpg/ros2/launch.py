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
Its options are one `astrocpg.ros2.config.Ros2Launch`; the process handling is
`astrocpg.ros.processes`, the ROS 1 launch's too.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..ros.processes import (LaunchInterrupted, LaunchResult, Procs, StopFlag, close_run_folder, ended, node_logs,
                             read_summaries, report, ros_log_note, run_folder, run_to_end, spawn, stop_children,
                             stop_signals, wait_ready)
from .config import Ros2Launch
from .env import require_installed, ros2_env

RECORDER_READY_S = 30.0


def _cmd(module: str, *args: str) -> list[str]:
    return [sys.executable, "-m", module, *args]


def run_launch2(config: Ros2Launch | None = None, stop: StopFlag | None = None) -> LaunchResult:
    """Run the two ROS 2 nodes (and the recorder, the live view) once, as `config` says
    (default: the command line's defaults); see the module's docstring. ``stop``: a
    `StopFlag` another thread may set to end the run. Raises AstrocpgError before anything
    starts if this machine cannot run it, LaunchInterrupted (its ``result`` attached)
    after a stop signal."""
    config = config if config is not None else Ros2Launch()
    bag_path = config.preflight()
    require_installed()
    mode, duration_s, ns, quiet = config.mode, config.duration_s, config.ns, config.quiet
    out, tmp = run_folder(config.out_dir, "astrocpg_ros2_launch_")
    ros_log = out / "ros_log"
    env = ros2_env(domain_id=config.domain_id, discovery=config.discovery, log_dir=ros_log, home=out / "ros_home")
    res = LaunchResult(mode=mode, duration_s=duration_s, out_dir=out, bag_format="ros2" if bag_path else None)
    t_start = time.monotonic()
    procs: Procs = {}
    interrupted: LaunchInterrupted | None = None
    failed = False
    log = node_logs(out, quiet)
    with stop_signals(stop) as sig:
        try:
            sig.check()
            if not quiet:
                print(f"[ros2 launch] domain {env['ROS_DOMAIN_ID']}, discovery {config.discovery}; "
                      f"{ros_log_note(out, tmp)}", flush=True)
            if bag_path is not None:
                ready = out / "record.ready"
                rec = spawn(procs, "record", _cmd("astrocpg.ros2.record", "--out", str(bag_path), "--ns", ns,
                                                  "--ready", str(ready)), env, out / "record.log")
                wait_ready(rec, ready, RECORDER_READY_S, sig, "the recorder", out / "record.log")
                res.bag = str(bag_path)
            if config.live:
                ready = out / "live.ready"
                lv = spawn(procs, "live", _cmd("astrocpg.ros2.live", "--bridge", "--ns", ns, "--host",
                                               config.live_host, "--port", str(config.live_port), "--ready",
                                               str(ready)), env, out / "live.log")
                wait_ready(lv, ready, RECORDER_READY_S, sig, "the live view", out / "live.log")
                if not quiet:
                    print(f"[ros2 launch] live view: ws://{config.live_host}:{ready.read_text().strip()} "
                          "(Foxglove: Open connection > Foxglove WebSocket)", flush=True)
            waits = [a for n in ("record", "live") if n in procs for a in ("--wait-for", f"astrocpg_{n}")]
            spawn(procs, "sim", _cmd("astrocpg.ros2", "sim", *config.sim_args(out), *waits), env, log("sim"))
            cpg_args = [*config.cpg_args(out), "--gait", config.gait, *waits]
            if config.params:
                cpg_args += ["--params", config.params]
            if config.drive == "none":
                cpg_args += config.standing_args()
            else:
                cpg_args += ["--schedule", config.rate_schedule().spec()]
            spawn(procs, "cpg", _cmd("astrocpg.ros2", "cpg", *cpg_args), env, log("cpg"))
            run_to_end(procs, res, ["cpg"], sig, "ros2 launch")
        except LaunchInterrupted as e:
            interrupted = e
        except Exception:
            failed = True  # its message may name a log in the run's folder: kept
            raise
        finally:
            stop_children(procs, res, ("cpg", "sim"), "the recorder", out / "record.log")
            interrupted = sig.interruption(interrupted)
            try:
                _finish2(res, out)
            finally:
                close_run_folder(res, tmp, failed)
                res.wall_s = time.monotonic() - t_start
    return ended(res, interrupted)


def _finish2(res: LaunchResult, out: Path) -> None:
    read_summaries(res, out)
    if res.bag is not None and not (Path(res.bag) / "metadata.yaml").exists():
        res.problems.append(f"the recorder left no metadata.yaml in {res.bag}")


def main(config: Ros2Launch) -> int:
    """`astrocpg ros2 launch`: run `config` (built by `astrocpg.ros2.cli`), say how it went."""
    return report(lambda: run_launch2(config), "astrocpg ros2 launch")
