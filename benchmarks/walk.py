"""Benchmark: a 60 s closed-loop walk; real-time factor and where the time goes.

    python benchmarks/walk.py [--duration 60] [--rate 40]

Prints the real-time factor (simulated s per wall s) and the split between the
emulator (T_epoch steps + the SNIP read), the decoder and the physics. The peer
is MuJoCo alone driven with the same recorded targets in the same run, i.e. the
cost of the body without the spiking controller.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import TICK_S, run_walk
from astrocpg.robot import Hexapod


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=40.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    run_walk(RateSchedule.constant(a.rate), 1.0, seed=a.seed)  # JIT warm-up
    log = run_walk(RateSchedule.constant(a.rate), a.duration, seed=a.seed)
    # Peer: the physics alone, replaying the same targets.
    hx = Hexapod()
    hx.reset()
    t0 = time.perf_counter()
    for q in log.targets:
        hx.set_targets(q)
        hx.advance(TICK_S)
        hx.measure()
    phys_only = time.perf_counter() - t0
    ticks = len(log.time_s)
    print(f"closed loop, {a.duration:g} s at {a.rate:g} Hz, {ticks} ticks of {TICK_S * 1e3:g} ms")
    print(f"{'part':<22}{'wall s':>10}{'us/tick':>10}{'share':>8}")
    for k, v in log.timing_s.items():
        print(f"{k[:-2]:<22}{v:>10.3f}{v / ticks * 1e6:>10.1f}{v / log.wall_s:>8.0%}")
    print(f"{'total':<22}{log.wall_s:>10.3f}{log.wall_s / ticks * 1e6:>10.1f}")
    print()
    print(f"{'system':<40}{'real-time factor':>18}")
    print(f"{'astrocpg closed loop (CPG + MuJoCo)':<40}{log.real_time_factor:>18.1f}")
    print(f"{'MuJoCo alone, same targets':<40}{log.duration_s / phys_only:>18.1f}")
    print(f"ratio closed loop / physics alone: {phys_only / log.wall_s:.2f}")
    print(f"distance walked: {log.position[-1, 0] - log.position[0, 0]:.2f} m, fell: {bool(np.any(log.fallen))}")


if __name__ == "__main__":
    main()
