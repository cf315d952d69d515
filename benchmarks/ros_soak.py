"""Soak over ROS: a 30-minute lockstep run of the two nodes on a real roscore.

A benchmark, not a test. `astrocpg.ros.launch.run_launch` starts its own roscore on
loopback, the CPG node and the simulator node in lockstep (the simulator owns time;
every tick waits for its peer), for ``--minutes`` of simulated time at a constant rate.
Then the same walk runs in process (`astrocpg.loop.run_walk`), and the two are compared
tick for tick.

Checked:
- both nodes exit 0 (a stall, a per-tick timeout or a lost peer ends a lockstep node
  with a non-zero status, and the launch reports it);
- every tick arrived: the simulator logged ``minutes * 6000`` ticks of targets;
- the trajectory is the in-process one bit for bit (targets over ROS, joint angles,
  torso position), so nothing was dropped, repeated or reordered in 30 minutes.

    .venv/bin/python benchmarks/ros_soak.py               # 30 min of simulated time
    .venv/bin/python benchmarks/ros_soak.py --minutes 2   # a quick look

Writes ``results/ros_soak/ros_soak.json`` (``--out``) and prints the figures.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np


def check_minutes(minutes: float) -> float:
    """``--minutes``: finite, more than 0, at most the longest run a command takes (24 h)."""
    import math

    from astrocpg.checks import MAX_DURATION_S
    from astrocpg.errors import AstrocpgError

    if not (math.isfinite(minutes) and 0.0 < minutes <= MAX_DURATION_S / 60.0):
        raise AstrocpgError(param="minutes", value=minutes,
                            reason=f"must be a positive, finite number of minutes (at most {MAX_DURATION_S / 60:g})")
    return minutes


def check_outdir_text(text: str) -> str:
    """``--out``: a folder that can be made and written (`astrocpg.experiments.outdir.check_outdir`)."""
    from astrocpg.experiments.outdir import check_outdir

    check_outdir(text)
    return text


def main(argv: list[str] | None = None) -> int:
    from astrocpg.checks import check_rate, check_seed
    from astrocpg.commandline import Parser, checked, parse_script

    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before
    # the roscore, the nodes or any walk (the output folder too: it is written after 30 minutes)
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=checked(float, check_minutes), default=30.0,
                    help="minutes of simulated time (default: 30)")
    ap.add_argument("--rate", type=checked(float, check_rate, param="rate"), default=30.0,
                    help="constant sensory rate (Hz; default: 30)")
    ap.add_argument("--seed", type=checked(int, check_seed, param="seed"), default=1)
    ap.add_argument("--out", default="results/ros_soak", type=checked(str, check_outdir_text),
                    help="output folder (default: results/ros_soak)")
    a = parse_script(ap, argv)

    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk
    from astrocpg.ros.config import Ros1Launch
    from astrocpg.ros.launch import run_launch

    out = Path(a.out)
    duration = a.minutes * 60.0
    t0 = time.perf_counter()
    res = run_launch(Ros1Launch(mode="lockstep", duration_s=duration, schedule=f"{a.rate:g}", seed=a.seed,
                                out_dir=str(out / "launch"), quiet=True, tf=False))
    ros_wall = time.perf_counter() - t0
    t1 = time.perf_counter()
    ref = run_walk(RateSchedule.constant(a.rate), duration, seed=a.seed)
    local_wall = time.perf_counter() - t1

    summary: dict[str, object] = {"minutes": a.minutes, "rate_hz": a.rate, "seed": a.seed, "launch_ok": res.ok,
                                  "exit_codes": res.exit_codes, "problems": list(res.problems),
                                  "ros_wall_s": round(ros_wall, 1), "in_process_wall_s": round(local_wall, 1)}
    if res.ok:
        sim = np.load(out / "launch" / "sim.npz")
        n = int(round(duration / 0.01))
        summary["ticks_expected"] = n
        summary["ticks_arrived"] = int(sim["targets"].shape[0])
        summary["targets_identical"] = bool(np.array_equal(sim["targets"], ref.targets))
        summary["joints_identical"] = bool(np.array_equal(sim["qpos"][1:], ref.joint_positions))
        summary["position_identical"] = bool(np.array_equal(sim["position"][1:], ref.position))
        summary["distance_m"] = float(ref.position[-1, 0] - ref.position[0, 0])
        summary["fell"] = ref.fell
        summary["ros_real_time_factor"] = round(duration / ros_wall, 1)
    out.mkdir(parents=True, exist_ok=True)
    (out / "ros_soak.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    for k, v in sorted(summary.items()):
        print(f"{k:>22}: {v}")
    good = res.ok and summary.get("ticks_arrived") == summary.get("ticks_expected") and all(
        summary.get(k) for k in ("targets_identical", "joints_identical", "position_identical"))
    print("verdict:", "no stall, every tick, the in-process trajectory bit for bit" if good else "FAILED")
    return 0 if good else 1


if __name__ == "__main__":
    raise SystemExit(main())
