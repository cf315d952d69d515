"""`astrocpg walk`: the paper's Fig. 5, a hexapod walking under a schedule of input rates."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
from typing import Any

import numpy as np

from ..cpg.hexapod import LEGS, MOTOR_NEURONS
from ..cpg.params import load_params
from ..cpg.schedule import FIG5_DURATION_S, FIG5_SCHEDULE, RateSchedule
from ..cpg.schedule import check_duration
from ..loop import TICK_S, WalkLog, run_walk, segment_speeds
from .outdir import prepare_outdir, save_figure, write_json

#: Body length of the MJCF hexapod (m), for speeds in body lengths per second.
BODY_LENGTH_M = 0.22
#: Moving-average window for the speed plot (s).
SMOOTH_S = 2.0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("walk", help="walk the hexapod under an input-rate schedule (Fig. 5)")
    p.add_argument("--schedule", default=FIG5_SCHEDULE, help="'t:rate,...' seconds:Hz (default: the Fig. 5 protocol)")
    p.add_argument("--duration", type=float, default=FIG5_DURATION_S, help="seconds of simulated time")
    p.add_argument("--seed", type=int, default=1, help="seed of the sensory Poisson input")
    p.add_argument("--params", help="CPG parameter set (TOML); default: the package's")
    p.add_argument("--out", default="results/walk", help="output folder")
    p.add_argument("--video", action="store_true", help="also render video.mp4 offscreen")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=_main)


def _main(a: argparse.Namespace) -> int:
    schedule = RateSchedule.parse(a.schedule)
    duration = check_duration(a.duration)
    params = load_params(a.params) if a.params else None
    out = prepare_outdir(a.out)
    summary = walk_experiment(schedule, duration, a.seed, out, params=params, video=a.video, progress=not a.no_progress)
    segs = ", ".join(f"{s['rate_hz']:g} Hz: {100 * s['mean_speed_m_s']:.1f} cm/s" for s in summary["segments"])
    print(f"walked {summary['distance_m']:.2f} m in {duration:g} s ({segs}); fell: {summary['fell']}; "
          f"real-time factor {summary['real_time_factor']:.1f}; results in {out}")
    return 0


def walk_experiment(schedule: RateSchedule, duration: float, seed: int, out: Path, *,
                    params: Any = None, video: bool = False, progress: bool = True) -> dict[str, Any]:
    """Run, then write summary.json, ticks.csv, walk.png (and video.mp4)."""
    recorder = None
    bar = None
    if video:
        from ..robot import VideoRecorder
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=int(round(duration / TICK_S)), unit="tick", desc="walk", leave=False)

    def on_progress(done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)

    def on_tick(k: int, hx: Any) -> None:
        nonlocal recorder
        if recorder is None:
            recorder = VideoRecorder(hx, out / "video.mp4")
        recorder.capture()

    try:
        log = run_walk(schedule, duration, seed=seed, params=params,
                       on_tick=on_tick if video else None, progress=on_progress)
    finally:
        if recorder is not None:
            recorder.close()
        if bar is not None:
            bar.close()
    summary = summarize(log, schedule, seed)
    write_json(out / "summary.json", summary)
    write_ticks_csv(out / "ticks.csv", log)
    plot_walk(out / "walk.png", log, schedule)
    return summary


def summarize(log: WalkLog, schedule: RateSchedule, seed: int) -> dict[str, Any]:
    segs = segment_speeds(log, schedule)
    for s in segs:
        s["mean_speed_body_lengths_s"] = s["mean_speed_m_s"] / BODY_LENGTH_M
    p = log.position
    dx, dy = float(p[-1, 0] - p[0, 0]), float(p[-1, 1] - p[0, 1])
    feet = log.foot_contacts.sum(axis=1)
    return {
        "schedule": str(schedule),
        "seed": seed,
        "duration_s": log.duration_s,
        "segments": segs,
        "fell": log.fell,
        "distance_m": dx,
        "lateral_drift_m": dy,
        "final_heading_rad": float(log.heading_rad[-1]),
        "min_body_height_m": float(log.body_height_m.min()),
        "ticks_with_fewer_than_3_feet_down": int((feet < 3).sum()),
        "motor_spikes": int(log.counts.sum()),
        "chip_energy_estimate": log.energy,
        "body_length_m": BODY_LENGTH_M,
        "real_time_factor": log.real_time_factor,
        "timing_s": {k: round(v, 4) for k, v in log.timing_s.items()},
    }


def write_ticks_csv(path: Path, log: WalkLog) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "rate_hz", "x_m", "y_m", "z_m", "heading_rad", "forward_velocity_m_s",
                    *[f"contact_{leg}" for leg in LEGS], *[f"force_{leg}_N" for leg in LEGS], "fallen",
                    *[f"spikes_{m}" for m in MOTOR_NEURONS]])
        for k in range(len(log.time_s)):
            w.writerow([f"{log.time_s[k]:.2f}", f"{log.rate_hz[k]:g}", *(f"{v:.6f}" for v in log.position[k]),
                        f"{log.heading_rad[k]:.6f}", f"{log.forward_velocity_m_s[k]:.6f}",
                        *(int(c) for c in log.foot_contacts[k]), *(f"{v:.3f}" for v in log.foot_forces[k]),
                        int(log.fallen[k]), *(int(c) for c in log.counts[k])])


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(x) < n:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.full(len(x), np.nan)
    out[n - 1:] = (c[n:] - c[:-n]) / n
    return out


def plot_walk(path: Path, log: WalkLog, schedule: RateSchedule) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = log.time_s
    fig, ax = plt.subplots(4, 1, figsize=(10, 8), sharex=True, gridspec_kw={"height_ratios": [1, 1.4, 1.2, 1.2]})
    ax[0].step(t, log.rate_hz, where="post", color="k")
    ax[0].set_ylabel("input rate (Hz)")
    speed = np.gradient(log.position[:, 0], t)
    ax[1].plot(t, 100 * speed, lw=0.4, color="0.6", label="speed")
    ax[1].plot(t, 100 * moving_average(speed, int(SMOOTH_S / TICK_S)), "r:", lw=2, label=f"{SMOOTH_S:g} s moving average")
    ax[1].set_ylabel("forward speed (cm/s)")
    ax[1].legend(loc="upper left", fontsize=8)
    for row, kind in ((2, "F"), (3, "E")):
        names = [m for m in MOTOR_NEURONS if m.startswith(kind)]
        for i, m in enumerate(names):
            k = MOTOR_NEURONS.index(m)
            ts = t[log.counts[:, k] > 0]
            ax[row].vlines(ts, i + 0.1, i + 0.9, lw=0.5, color="tab:blue" if kind == "F" else "tab:red")
        ax[row].set_yticks(np.arange(len(names)) + 0.5)
        ax[row].set_yticklabels(names, fontsize=6)
        ax[row].set_ylabel("FMN" if kind == "F" else "EMN")
    ax[-1].set_xlabel("time (s)")
    fig.suptitle(f"walk under schedule {schedule}")
    save_figure(fig, path)
