"""`astrocpg sweep` / `astrocpg.sweep()`: the paper's Fig. 6, mean walking speed per input rate.

Trials run in worker processes; trial k of every rate uses seed + k, so the result
does not depend on how many workers ran it or in which order they finished.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import check_count, check_duration, check_rate, check_seed
from ..cpg.schedule import RateSchedule
from ..errors import AstrocpgError
from ..loop import TICK_S
from .outdir import pyplot, save_figure
from .results import ExperimentResult
from .walk import BODY_LENGTH_M

DEFAULT_RATES = "20:50:5"


def parse_rates(text: str | list[float] | tuple[float, ...]) -> list[float]:
    """``"20:50:5"`` (start:stop:step, stop included), ``"20,30,45"``, or a list of rates."""
    if isinstance(text, (list, tuple)):
        rates = list(text)
    else:
        try:
            if ":" in text:
                a, b, s = (float(x) for x in text.split(":"))
                if s <= 0 or b < a:
                    raise ValueError
                rates = list(np.round(np.arange(a, b + s / 2, s), 9))
            else:
                rates = [float(x) for x in text.split(",")]
        except (ValueError, AttributeError):
            raise AstrocpgError(param="rates", value=text,
                                reason="is not start:stop:step (step > 0) or a list r1,r2,...") from None
    if not rates:
        raise AstrocpgError(param="rates", value=text, reason="names no rate")
    return [check_rate(r, "rates") for r in rates]


def _trial(rate: float, seed: int, duration: float) -> tuple[float, int, float, bool, int]:
    from ..loop import run_walk

    log = run_walk(RateSchedule.constant(rate), duration, seed=seed)
    speed = float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)
    unsupported = int((log.foot_contacts.sum(axis=1) < 3).sum())
    return rate, seed, speed, log.fell, unsupported


@dataclass(kw_only=True)
class SweepResult(ExperimentResult):
    """Fig. 6: every trial's mean speed (``speeds[rate index, trial]``) and support."""

    speeds: np.ndarray
    unsupported: np.ndarray  # ticks with fewer than 3 loaded feet, per (rate, trial)
    files = ("speeds.csv", "sweep.png")

    def write_files(self, outdir: Path) -> None:
        s = self.summary
        with (outdir / "speeds.csv").open("w") as f:
            f.write("rate_hz,trial,seed,mean_speed_m_s,ticks_with_fewer_than_3_feet_down\n")
            for i, r in enumerate(s["rates_hz"]):
                for k in range(s["trials"]):
                    f.write(f"{r:g},{k},{s['seed'] + k},{self.speeds[i, k]:.6f},{self.unsupported[i, k]}\n")
        _plot(outdir / "sweep.png", s)


def sweep(*, rates: str | list[float] = DEFAULT_RATES, trials: int = 10, duration_s: float = 60.0, seed: int = 1,
          workers: int = os.cpu_count() or 1, progress: bool = True) -> SweepResult:
    """Run ``trials`` walks of ``duration_s`` at every rate in worker processes; writes nothing."""
    from tqdm import tqdm

    rate_list = parse_rates(rates)
    trials = check_count(trials, "trials", 1, 100_000)
    duration_s = check_duration(duration_s, min_s=TICK_S, who="sweep")
    seed = check_seed(seed)
    if seed + trials - 1 > 2**63 - 1:
        raise AstrocpgError(param="seed", value=seed, reason="+ trials - 1 must stay below 2**63")
    workers = check_count(workers, "workers", 1, 1024)
    jobs = [(r, seed + k, duration_s) for r in rate_list for k in range(trials)]
    results: dict[tuple[float, int], tuple[float, bool, int]] = {}
    # Workers are spawned, not forked: a fork of a process that already runs threads
    # (numba's thread pool, rospy, a user's own) can crash or deadlock the child.
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        futs = [ex.submit(_trial, *j) for j in jobs]
        for f in tqdm(as_completed(futs), total=len(futs), unit="trial", desc="sweep", disable=not progress):
            r, s, v, fell, unsupported = f.result()
            results[(r, s)] = (v, fell, unsupported)
    speeds = np.array([[results[(r, seed + k)][0] for k in range(trials)] for r in rate_list])
    unsup = np.array([[results[(r, seed + k)][2] for k in range(trials)] for r in rate_list])
    falls = sum(fell for _, fell, _ in results.values())
    summary = {
        "rates_hz": rate_list,
        "trials": trials,
        "duration_s": duration_s,
        "seed": seed,
        "mean_speed_m_s": speeds.mean(axis=1).tolist(),
        "min_speed_m_s": speeds.min(axis=1).tolist(),
        "max_speed_m_s": speeds.max(axis=1).tolist(),
        "mean_speed_body_lengths_s": (speeds.mean(axis=1) / BODY_LENGTH_M).tolist(),
        "trial_speeds_m_s": speeds.tolist(),
        "falls": int(falls),
        # Support: ticks (of all trials at a rate) with fewer than three loaded feet.
        "ticks_with_fewer_than_3_feet_down": unsup.sum(axis=1).tolist(),
        "ticks_per_rate": trials * int(round(duration_s / TICK_S)),
    }
    return SweepResult(summary=summary, speeds=speeds, unsupported=unsup)


def _plot(path: Path, s: dict[str, Any]) -> None:
    plt = pyplot()
    r = np.array(s["rates_hz"])
    m, lo, hi = (100 * np.array(s[k]) for k in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s"))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(r, m, yerr=[m - lo, hi - m], fmt="o-", capsize=4)
    ax.set_xlabel("input rate (Hz)")
    ax.set_ylabel("mean speed (cm/s)")
    ax.set_title(f"{s['trials']} trials of {s['duration_s']:g} s per rate (bars: min-max)")
    save_figure(fig, path)


def _main(a: argparse.Namespace) -> int:
    r = sweep(rates=a.rates, trials=a.trials, duration_s=a.duration, seed=a.seed, workers=a.workers)
    out = r.save(a.out)
    for rate, m in zip(r.summary["rates_hz"], r.summary["mean_speed_m_s"]):
        print(f"{rate:5g} Hz: {100 * m:6.2f} cm/s")
    print(f"results in {out}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="mean speed per input rate over trials (Fig. 6)")
    p.add_argument("--rates", default=DEFAULT_RATES, help="start:stop:step in Hz, or r1,r2,...")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--duration", type=float, default=60.0, help="seconds per trial")
    p.add_argument("--seed", type=int, default=1, help="trial k of every rate uses seed + k")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default="results/sweep")
    p.set_defaults(func=_main)
