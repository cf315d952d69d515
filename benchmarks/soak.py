"""Soak: an hour of simulated walking in process, at 30 Hz and at 20 Hz.

A benchmark, not a test. Each rate runs in its own fresh process (so that its
resident memory is its own) through the loop of `astrocpg.loop.run_walk`
(`ClosedLoop`: the CPG on the emulator, one SNIP read per 10 ms tick, the decoder, the
MuJoCo hexapod). `run_walk`'s recorder keeps ~0.8 kB of log per tick (280 MB for an
hour), so the soak's recorder keeps only what it measures, in arrays allocated and
touched before the first tick; resident memory then grows only if the loop itself leaks.

Checked, per rate:
- no fall in the hour;
- the cycle period (`astrocpg.measures.cycle_period_s`: the median interval between
  lift onsets of each leg's tibia, pooled over the six legs) and the body-frame speed
  (`measures.body_frame_speed`) of the last 10 minutes within 5 % of the first 10;
- resident memory (VmRSS) at the end less than 20 MB above its value after the
  first simulated minute (the JIT-compiled kernels and MuJoCo's buffers are warm).

    .venv/bin/python benchmarks/soak.py                 # 60 min at 30 and 20 Hz
    .venv/bin/python benchmarks/soak.py --minutes 12    # a quick look

Writes ``results/soak/soak.json`` (``--out``) and prints a table. The 30-minute
lockstep ROS soak is benchmarks/ros_soak.py (docs/reliability.md).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from astrocpg.cpg.params import TICK_S

WINDOW_MIN = 10.0


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


class SoakRecorder:
    """What the soak keeps of each tick, in arrays allocated and written before the first."""

    def __init__(self, n: int) -> None:
        from astrocpg.anatomy import JOINTS

        self.pos = np.full((n, 2), np.nan)
        self.head = np.full(n, np.nan)
        self.fallen = np.ones(n, dtype=bool)
        self.feet = np.full(n, -1, dtype=np.int8)
        self.targets = np.ones((n, len(JOINTS)))
        self.nonfinite = 0
        self.per_min = int(round(60 / TICK_S))
        self.rss: list[tuple[float, float]] = [(0.0, rss_mb())]

    def record(self, k: int, m: Any, rates: Any, targets: np.ndarray, counts: np.ndarray) -> None:
        self.pos[k] = m.position[:2]
        self.head[k] = m.heading_rad
        self.fallen[k] = m.fallen
        self.feet[k] = m.n_feet_down
        self.targets[k] = targets
        if not (math.isfinite(m.position[0]) and math.isfinite(m.heading_rad)):
            self.nonfinite += 1
        if (k + 1) % self.per_min == 0:
            self.rss.append(((k + 1) * TICK_S / 60.0, rss_mb()))


def soak(rate_hz: float, minutes: float, seed: int = 1) -> dict[str, Any]:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from astrocpg import measures
    from astrocpg.cpg.controller import CpgController
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import ClosedLoop, RateInput
    from astrocpg.robot import Hexapod

    n = int(round(minutes * 60 / TICK_S))
    ctl = CpgController(None, seed=seed)
    hx = Hexapod()
    hx.reset()
    rec = SoakRecorder(n)
    loop = ClosedLoop(ctl, hx, [RateInput(RateSchedule.constant(rate_hz))], recorder=rec)
    loop.run(n)
    wall = loop.wall_s
    fallen, feet, rss, nonfinite = rec.fallen, rec.feet, rec.rss, rec.nonfinite
    t = (np.arange(n) + 1) * TICK_S
    h = np.unwrap(rec.head)

    def window(a: float, b: float) -> dict[str, float]:
        sel = np.flatnonzero((t > a) & (t <= b))
        sel = np.concatenate([[sel[0] - 1], sel]) if sel[0] > 0 else sel
        period = measures.cycle_period_s(rec.targets[sel])
        return {"from_min": a / 60, "to_min": b / 60,
                "speed_m_s": measures.body_frame_speed(t[sel], rec.pos[sel], rec.head[sel]),
                "cycle_period_s": math.nan if period is None else period,
                "heading_change_deg": float(np.degrees(h[sel][-1] - h[sel][0])),
                "ticks_fewer_than_3_feet": int((feet[sel] < 3).sum())}

    w = min(WINDOW_MIN * 60, float(t[-1]))
    first, last = window(0.0, w), window(t[-1] - w, t[-1])
    rss_ref = rss[1][1] if len(rss) > 1 else rss[0][1]
    out = {
        "rate_hz": rate_hz, "minutes": minutes, "seed": seed, "ticks": n,
        "fell": bool(fallen.any()), "first_fall_min": float(t[np.argmax(fallen)] / 60) if fallen.any() else None,
        "non_finite_ticks": nonfinite,
        "distance_along_heading_m": measures.body_frame_speed(t, rec.pos, rec.head) * float(t[-1] - t[0]),
        "first_10_min": first, "last_10_min": last,
        "speed_change": last["speed_m_s"] / first["speed_m_s"] - 1 if first["speed_m_s"] else math.nan,
        "cycle_change": last["cycle_period_s"] / first["cycle_period_s"] - 1,
        "rss_mb_start": rss[0][1], "rss_mb_after_1_min": rss_ref, "rss_mb_end": rss[-1][1],
        "rss_growth_mb": rss[-1][1] - rss_ref, "rss_mb_per_min": rss,
        "ticks_fewer_than_3_feet": int((feet < 3).sum()),
        "wall_s": wall, "real_time_factor": n * TICK_S / wall,
    }
    out["ok"] = bool(not out["fell"] and nonfinite == 0 and abs(out["speed_change"]) < 0.05
                     and abs(out["cycle_change"]) < 0.05 and out["rss_growth_mb"] < 20)
    return out


def main(argv: list[str] | None = None) -> int:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.split("\n")[0])
    ap.add_argument("--rates", default="30,20", help="comma-separated input rates (Hz)")
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2, help="rates run in parallel processes")
    ap.add_argument("--out", default="results/soak")
    a = ap.parse_args(argv)
    # every value checked before the first walk: a bad one is one line and exit status 2
    from astrocpg.checks import MAX_DURATION_S, MAX_WORKERS, check_rate, check_seed
    from astrocpg.errors import AstrocpgError
    from astrocpg.experiments.outdir import check_outdir

    try:
        rates = [check_rate(float(r), param="--rates") for r in a.rates.split(",")]
    except ValueError:  # (AstrocpgError is one too)
        ap.error(f"--rates = {a.rates!r}: must be input rates in Hz, comma-separated, each in 0..1000 (e.g. 30,20)")
    if not (math.isfinite(a.minutes) and 1 <= a.minutes <= MAX_DURATION_S / 60):
        ap.error(f"--minutes = {a.minutes:g}: must be 1..{MAX_DURATION_S / 60:g} (the memory is measured from "
                 "the first simulated minute on)")
    try:
        check_seed(a.seed, param="--seed")
        check_outdir(a.out)
    except AstrocpgError as e:
        ap.error(e.render(e.param if e.param != "out" else "--out", who=False))
    if not 1 <= a.workers <= MAX_WORKERS:
        ap.error(f"--workers = {a.workers}: must be 1..{MAX_WORKERS}")
    if a.minutes < 2 * WINDOW_MIN:
        print(f"note: --minutes {a.minutes:g} < {2 * WINDOW_MIN:g}: the first and last windows overlap",
              file=sys.stderr)
    with ProcessPoolExecutor(max(1, min(a.workers, len(rates)))) as ex:
        res = list(ex.map(soak, rates, [a.minutes] * len(rates), [a.seed] * len(rates)))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "soak.json").write_text(json.dumps(res, indent=1))
    print("| rate | minutes | fell | speed first/last 10 min (cm/s) | change | cycle first/last (s) | change "
          "| RSS after 1 min -> end (MB) | growth | ticks < 3 feet | real-time factor | ok |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in res:
        f, l_ = r["first_10_min"], r["last_10_min"]
        print(f"| {r['rate_hz']:g} Hz | {r['minutes']:g} | {r['fell']} | {100 * f['speed_m_s']:.2f} / "
              f"{100 * l_['speed_m_s']:.2f} | {100 * r['speed_change']:+.1f} % | {f['cycle_period_s']:.3f} / "
              f"{l_['cycle_period_s']:.3f} | {100 * r['cycle_change']:+.1f} % | {r['rss_mb_after_1_min']:.0f} -> "
              f"{r['rss_mb_end']:.0f} | {r['rss_growth_mb']:+.1f} | {r['ticks_fewer_than_3_feet']} | "
              f"{r['real_time_factor']:.0f} | {r['ok']} |")
    return 0 if all(r["ok"] for r in res) else 1


if __name__ == "__main__":
    sys.exit(main())
