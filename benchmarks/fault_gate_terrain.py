"""A middle coxa stuck on uneven ground: 1.5's, 1.8's and 1.9's senses side by side (docs/senses.md).

On flat ground the walk's stumbles are few; on rough ground or steps the healthy legs
stumble often, and with set 1.9 each stumble of a leg resets its error counter SE. This
checks whether the fault gate still opens there: per seed the progress along the command
from the fault (10 s) to the end over the same seed's fault-free walk with 1.5's senses
(the gate shut: 1.8's and 1.9's fault-free walks are the same), and the heading's largest
deviation from the command after the fault.

Usage: python benchmarks/fault_gate_terrain.py [--terrain rough:25] [--seeds 3] [--duration 40] [--workers 2]
"""

from __future__ import annotations

import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

#: The columns: each the paper's set with that shipped set's [senses].
SETS = ("1.5", "1.8", "1.9")
FAULT_AT_TICK = 1000  # 10 s


def one(job: tuple[str, str, str | None, int, float]) -> tuple[str, str | None, int, float, bool, float]:
    """(set, leg, seed, x progress after the fault (m), fell, heading's largest deviation (deg))."""
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.cpg.senses import senses_of
    from astrocpg.faults import FaultSchedule
    from astrocpg.loop import run_walk

    which, terrain, leg, seed, duration = job
    p = senses_of(f"astrocpg-cpg-{which}")
    kw = {"faults": FaultSchedule([f"10:stuck:{leg}_coxa"])} if leg else {}
    w = run_walk(RateSchedule.constant(35.0), duration, seed=seed, terrain=terrain, senses="on", params=p, **kw)
    h = np.unwrap(w.heading_rad)
    return (which, leg, seed, float(w.position[-1, 0] - w.position[FAULT_AT_TICK, 0]), bool(w.fell),
            math.degrees(float(np.abs(h[FAULT_AT_TICK:]).max())))


def main(argv: list[str] | None = None) -> int:
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS, check_seed
    from astrocpg.commandline import Parser, checked, count, duration, parse_script, validated

    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    ap = Parser(description=__doc__.split("\n")[0])
    ap.add_argument("--terrain", default="rough:25", action=validated("astrocpg.robot.terrain:Terrain.parse"))
    ap.add_argument("--seeds", type=count("seeds", MAX_TRIALS), default=3)
    ap.add_argument("--duration", type=duration(), default=40.0)
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    a = parse_script(ap, argv)
    if not a.duration > 10.0:
        ap.error(f"--duration ({a.duration:g} s) must be longer than 10 s (the coxa sticks at 10 s)")
    seeds = range(1, a.seeds + 1)
    jobs = [("1.5", a.terrain, None, s, a.duration) for s in seeds]
    jobs += [(wh, a.terrain, leg, s, a.duration) for wh in SETS for leg in ("LM", "RM") for s in seeds]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        res = list(ex.map(one, jobs))
    from machine import cpu_model  # benchmarks/machine.py

    free = {r[2]: r[3] for r in res if r[1] is None}
    print(f"{a.terrain}, a middle coxa stuck at 10 s; seeds 1-{a.seeds}, {a.duration:g} s walks; "
          f"{len(jobs)} runs in {time.perf_counter() - t0:.0f} s ({cpu_model()})")
    print()
    print("| stuck coxa | senses | progress of fault-free, per seed | heading's largest deviation (deg), per seed | falls |")
    print("|---|---|---|---|---|")
    for leg in ("LM", "RM"):
        for which in SETS:
            rs = [r for r in res if r[0] == which and r[1] == leg]
            print(f"| {leg} | {which} | {', '.join(f'{r[3] / free[r[2]]:.2f}' for r in rs)} | "
                  f"{', '.join(f'{r[5]:.0f}' for r in rs)} | {sum(r[4] for r in rs)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
