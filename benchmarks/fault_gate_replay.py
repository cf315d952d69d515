"""The fault gate's SE arithmetic replayed on the host over recorded walks (docs/senses.md, set 1.9).

Each walk runs 1.8's senses with the gate's flag cut off (``w_fault = w_fault_hind = 0``):
SE counts the coxa errors on the chip but feeds nothing, so the walk is 1.5's spike for
spike, and every tick's full spike counts (SE, ST, the motor neurons) are kept. The host
then replays FL / FR (each SE spike of a front or middle coxa adds 4096, v loses 1/4096 a
step, the flag opens above 10240) with each rule that drops an SE spike, and reports when
the gate would first open: on steps:40 (no servo fails: it should stay shut) and after a
coxa sticks at 10 s (it should open). A rule ``ST<W`` drops an SE spike when the same leg's
ST (the elevator's stumble) has fired in the W ticks (10 ms each) before it.

Usage: python benchmarks/fault_gate_replay.py [--steps-seeds 20] [--stuck-seeds 5] [--workers 2]
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

LEGS = ("LF", "LM", "LH", "RF", "RM", "RH")
#: 1.8's [senses] with the gate's flag inputs cut off (SE observed only).
OBSERVE = {"w_fault": 0, "w_fault_hind": 0}
FAULT_TICK = 1000  # the coxa sticks at 10 s
DECAY_TICK = (4095 / 4096) ** 10  # FL / FR's decay over one tick's ten steps
SPIKE, OPEN = 4096, 10240  # w_fault << 6; fault_memory's vth_mant << 6


def record(job: tuple[str, str, str | None, int, float]) -> dict[str, Any]:
    """One walk's SE and ST spikes per tick and leg (runs in a worker process)."""
    from astrocpg.cpg.controller import CpgController
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.cpg.senses import SensesConfig, senses_of, with_senses
    from astrocpg.faults import FaultSchedule
    from astrocpg.loop import ClosedLoop, FaultInput, RateInput, SenseInput, WalkRecorder
    from astrocpg.robot import Hexapod

    name, terrain, fault, seed, duration = job
    params = with_senses(senses_of("astrocpg-cpg-1.8"), {f"senses.{k}": v for k, v in OBSERVE.items()})
    ticks: list[np.ndarray] = []

    class Counting(CpgController):
        def step(self) -> np.ndarray:
            c = super().step()
            assert self.link is not None
            ticks.append(self.link.counts.copy())
            return c

    ctl = Counting(params, seed=seed, senses=SensesConfig.parse("on"))
    hx = Hexapod(terrain=terrain, terrain_seed=seed)
    hx.reset()
    n = int(round(duration / 0.01))
    inputs: list[Any] = [RateInput(RateSchedule.constant(35.0)), SenseInput()]
    if fault:
        inputs.append(FaultInput(FaultSchedule([fault]), duration))
    ClosedLoop(ctl, hx, inputs, recorder=WalkRecorder(hx, n, len(ctl.motor_names))).run(n)
    c = np.array(ticks)
    idx = ctl.emulator.index
    return {"name": name, "seed": seed,
            "se": np.stack([c[:, idx(f"SE_{leg}")] for leg in LEGS], 1),
            "st": np.stack([c[:, idx(f"ST_{leg}")] for leg in LEGS], 1)}


def first_open(run: dict[str, Any], window: int) -> dict[str, int]:
    """The tick at which FL / FR would first open (-1: never), SE spikes dropped when the
    leg's ST fired in the ``window`` ticks before (0: none dropped, 1.8's gate)."""
    se, st = run["se"].astype(float), run["st"]
    n = len(se)
    if window:
        cs = np.vstack([np.zeros((1, 6)), np.cumsum(st, axis=0)])
        k = np.arange(n)
        recent = cs[k + 1] - cs[np.maximum(0, k + 1 - window)]
        se = se * (recent == 0)
    out = {}
    for side in "LR":
        cols = [j for j, leg in enumerate(LEGS) if leg[0] == side and leg[1] != "H"]
        v, opened = 0.0, -1
        for k, s in enumerate(se[:, cols].sum(axis=1)):
            v = v * DECAY_TICK + SPIKE * s
            if v > OPEN:
                opened = k
                break
        out[side] = opened
    return out


def main(argv: list[str] | None = None) -> int:
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS, check_seed
    from astrocpg.commandline import Parser, checked, count, duration, parse_script

    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    ap = Parser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps-seeds", type=count("steps_seeds", MAX_TRIALS), default=20)
    ap.add_argument("--stuck-seeds", type=count("stuck_seeds", MAX_TRIALS), default=5)
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    a = parse_script(ap, argv)
    jobs = [("steps:40", "steps:40", None, s, 60.0) for s in range(1, a.steps_seeds + 1)]
    jobs += [(f"stuck:{leg}_coxa", "flat", f"10:stuck:{leg}_coxa", s, 40.0)
             for leg in LEGS if leg[1] != "H" for s in range(1, a.stuck_seeds + 1)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        runs = list(ex.map(record, jobs))
    from machine import cpu_model  # benchmarks/machine.py

    print(f"{len(runs)} walks (1.5's, SE observed) in {time.perf_counter() - t0:.0f} s ({cpu_model()}); "
          f"steps:40 seeds 1-{a.steps_seeds}, 60 s; stuck front and middle coxae at 10 s, seeds 1-{a.stuck_seeds}, 40 s")
    print()
    print("| SE spike dropped when | steps:40: walks on which the gate opens | stuck coxa: gate open after (s), per seed |")
    print("|---|---|---|")
    for window in (0, 10, 20, 50):
        opened = sum(1 for r in runs if r["name"] == "steps:40" and max(first_open(r, window).values()) >= 0)
        stuck = []
        for leg in ("LF", "LM", "RF", "RM"):
            ts = []
            for r in runs:
                if r["name"] == f"stuck:{leg}_coxa":
                    t = first_open(r, window)[leg[0]]
                    ts.append("never" if t < 0 else f"{(t - FAULT_TICK) / 100:.1f}")
            stuck.append(f"{leg} {', '.join(ts)}")
        rule = "never (1.8)" if window == 0 else f"its leg's ST fired in the {10 * window} ms before"
        print(f"| {rule} | {opened}/{a.steps_seeds} | {'; '.join(stuck)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
