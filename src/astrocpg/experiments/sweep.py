"""`astrocpg sweep`: the paper's Fig. 6, mean walking speed per input rate over many trials."""

from __future__ import annotations

import argparse
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

from ..cpg.schedule import RateSchedule
from ..loihi.network import NetworkError, check_rate
from ..cpg.schedule import check_duration
from .outdir import prepare_outdir, save_figure, write_json
from .walk import BODY_LENGTH_M


def parse_rates(text: str) -> list[float]:
    """``"20:50:5"`` (start:stop:step, stop included) or ``"20,30,45"``."""
    try:
        if ":" in text:
            a, b, s = (float(x) for x in text.split(":"))
            if s <= 0 or b < a:
                raise ValueError
            rates = list(np.round(np.arange(a, b + s / 2, s), 9))
        else:
            rates = [float(x) for x in text.split(",")]
    except ValueError:
        raise NetworkError(f"--rates {text!r}: expected start:stop:step (step > 0) or a list r1,r2,...") from None
    if not rates:
        raise NetworkError(f"--rates {text!r} names no rate")
    return [check_rate("--rates", "rate", r) for r in rates]


def _trial(rate: float, seed: int, duration: float) -> tuple[float, int, float, bool, int]:
    from ..loop import run_walk

    log = run_walk(RateSchedule.constant(rate), duration, seed=seed)
    speed = float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)
    unsupported = int((log.foot_contacts.sum(axis=1) < 3).sum())
    return rate, seed, speed, log.fell, unsupported


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="mean speed per input rate over trials (Fig. 6)")
    p.add_argument("--rates", default="20:50:5", help="start:stop:step in Hz, or r1,r2,...")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--duration", type=float, default=60.0, help="seconds per trial")
    p.add_argument("--seed", type=int, default=1, help="trial k of every rate uses seed + k")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", default="results/sweep")
    p.set_defaults(func=_main)


def _main(a: argparse.Namespace) -> int:
    rates = parse_rates(a.rates)
    if a.trials < 1:
        raise NetworkError(f"--trials = {a.trials} must be >= 1")
    if a.workers < 1:
        raise NetworkError(f"--workers = {a.workers} must be >= 1")
    duration = check_duration(a.duration)
    out = prepare_outdir(a.out)
    summary = sweep(rates, a.trials, duration, a.seed, a.workers, out)
    for r, m in zip(summary["rates_hz"], summary["mean_speed_m_s"]):
        print(f"{r:5g} Hz: {100 * m:6.2f} cm/s")
    print(f"results in {out}")
    return 0


def sweep(rates: list[float], trials: int, duration: float, seed: int, workers: int, out: Path) -> dict[str, Any]:
    from tqdm import tqdm

    from ..loop import TICK_S

    jobs = [(r, seed + k, duration) for r in rates for k in range(trials)]
    results: dict[tuple[float, int], tuple[float, bool, int]] = {}
    # Workers are spawned, not forked: a fork of a process that already runs threads
    # (numba's thread pool, rospy, a user's own) can crash or deadlock the child.
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as ex:
        futs = [ex.submit(_trial, *j) for j in jobs]
        for f in tqdm(as_completed(futs), total=len(futs), unit="trial", desc="sweep"):
            r, s, v, fell, unsupported = f.result()
            results[(r, s)] = (v, fell, unsupported)
    speeds = np.array([[results[(r, seed + k)][0] for k in range(trials)] for r in rates])
    falls = sum(fell for _, fell, _ in results.values())
    # Support: ticks (of all trials at a rate) with fewer than three loaded feet.
    unsupported = [sum(results[(r, seed + k)][2] for k in range(trials)) for r in rates]
    summary = {
        "rates_hz": rates,
        "trials": trials,
        "duration_s": duration,
        "seed": seed,
        "mean_speed_m_s": speeds.mean(axis=1).tolist(),
        "min_speed_m_s": speeds.min(axis=1).tolist(),
        "max_speed_m_s": speeds.max(axis=1).tolist(),
        "mean_speed_body_lengths_s": (speeds.mean(axis=1) / BODY_LENGTH_M).tolist(),
        "trial_speeds_m_s": speeds.tolist(),
        "falls": int(falls),
        "ticks_with_fewer_than_3_feet_down": unsupported,
        "ticks_per_rate": trials * int(round(duration / TICK_S)),
    }
    write_json(out / "summary.json", summary)
    with (out / "speeds.csv").open("w") as f:
        f.write("rate_hz,trial,seed,mean_speed_m_s,ticks_with_fewer_than_3_feet_down\n")
        for i, r in enumerate(rates):
            for k in range(trials):
                f.write(f"{r:g},{k},{seed + k},{speeds[i, k]:.6f},{results[(r, seed + k)][2]}\n")
    _plot(out / "sweep.png", summary)
    return summary


def _plot(path: Path, s: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = np.array(s["rates_hz"])
    m, lo, hi = (100 * np.array(s[k]) for k in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s"))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.errorbar(r, m, yerr=[m - lo, hi - m], fmt="o-", capsize=4)
    ax.set_xlabel("input rate (Hz)")
    ax.set_ylabel("mean speed (cm/s)")
    ax.set_title(f"{s['trials']} trials of {s['duration_s']:g} s per rate (bars: min-max)")
    save_figure(fig, path)
