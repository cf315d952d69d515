"""`astrocpg gait`: the whole 64-compartment CPG under a constant input rate (the paper's Fig. 4).

Writes ``raster.png`` (BN_L, BN_R, the six BN_T and the 24 motor neurons) and
``summary.json`` (bursts of every BN, the triplet-cycle period, motor spike counts).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..cpg.analysis import Burst, find_bursts
from ..cpg.hexapod import LEGS, MOTOR_NEURONS, SENSORY, TRIPLETS, TRIPLET_OF, build_cpg
from ..cpg.params import CpgParams
from ..cpg.schedule import check_duration
from ..loihi import Emulator
from ..loihi.network import check_rate
from .burst import check_seed
from .network_summary import load_param_arg
from .outdir import prepare_outdir, save_figure, write_json

#: Default run: two gait cycles at the slowest rhythmic rate (~1 s at 20 Hz) plus start-up.
DEFAULT_DURATION_S = 3.0
MAX_DURATION_S = 3600.0  # probes of 32 trains: ~1 GB per hour of 1 ms steps
BN_PROBES = ("BN_L.S.spikes", "BN_R.S.spikes") + tuple(f"BN_T_{leg}.S.spikes" for leg in LEGS)
MOTOR_PROBES = tuple(f"{m}.spikes" for m in MOTOR_NEURONS)


def check_rate_arg(rate: object) -> float:
    return check_rate("gait", "--rate", rate)


def check_duration_arg(duration: object) -> float:
    return check_duration(duration, MAX_DURATION_S)


def triplet_cycle_ms(bn_l: list[Burst], bn_r: list[Burst], skip: int = 1) -> float | None:
    """The triplet cycle: median interval between successive burst starts of BN_L, and of
    BN_R, pooled, skipping each one's first ``skip`` bursts (start-up); None if no rhythm."""
    iv: list[float] = []
    for bursts in (bn_l, bn_r):
        starts = [b.start_ms for b in bursts[skip:]]
        iv += list(np.diff(starts).astype(float))
    return float(np.median(iv)) if iv else None


def run_gait(rate_hz: float, duration_s: float, seed: int, params: CpgParams, out: str | Path,
             plot: bool = True) -> dict[str, Any]:
    rate_hz = check_rate_arg(rate_hz)
    duration_s = check_duration_arg(duration_s)
    seed = check_seed(seed)
    outdir = prepare_outdir(out)
    step_ms = float(params["timing"]["step_ms"])
    steps = int(round(duration_s * 1000.0 / step_ms))
    net, _ = build_cpg(params, rate_hz=rate_hz, seed=seed)
    emu = Emulator(net, probes=BN_PROBES + MOTOR_PROBES)
    emu.run(steps)
    data = {k: v[0] for k, v in emu.probe_data().items()}
    bursts = {p.removesuffix(".S.spikes"): find_bursts(data[p]) for p in BN_PROBES}
    motor = {m: int(data[f"{m}.spikes"].sum()) for m in MOTOR_NEURONS}
    summary: dict[str, Any] = {
        "rate_hz": rate_hz,
        "duration_s": duration_s,
        "steps": steps,
        "step_ms": step_ms,
        "seed": seed,
        "params_version": params.version,
        "cycle_period_ms": triplet_cycle_ms(bursts["BN_L"], bursts["BN_R"]),
        "bn_l_bursts": [[b.start_ms, b.end_ms] for b in bursts["BN_L"]],
        "bn_r_bursts": [[b.start_ms, b.end_ms] for b in bursts["BN_R"]],
        "bn_t_bursts": {leg: [[b.start_ms, b.end_ms] for b in bursts[f"BN_T_{leg}"]] for leg in LEGS},
        "motor_spikes": int(sum(motor.values())),
        "motor_spikes_per_neuron": motor,
    }
    if plot:
        summary["figure"] = "raster.png"
        _plot(outdir / "raster.png", data, bursts, steps, step_ms, summary)
    write_json(outdir / "summary.json", summary)
    return summary


def _plot(path: Path, data: dict[str, np.ndarray], bursts: dict[str, list[Burst]], steps: int,
          step_ms: float, summary: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colour = {"BN_L": "tab:blue", "BN_R": "tab:orange"}
    t = np.arange(1, steps + 1) * step_ms / 1000.0
    fig, (ax_bn, ax_m) = plt.subplots(2, 1, figsize=(10, 9), sharex=True, gridspec_kw={"height_ratios": [1, 3]})
    bn_rows = ["BN_L", "BN_R"] + [f"BN_T_{leg}" for leg in LEGS]
    for k, name in enumerate(bn_rows):
        trip = name if name in colour else TRIPLET_OF[name.removeprefix("BN_T_")]
        for b in bursts[name]:
            ax_bn.broken_barh([(b.start_ms / 1000.0, max(b.end_ms - b.start_ms, 1) / 1000.0)], (k - 0.4, 0.8),
                              color=colour[trip], alpha=0.35)
        y = data[f"{name}.S.spikes"]
        ax_bn.vlines(t[y > 0], k - 0.35, k + 0.35, lw=0.4, color=colour[trip])
    ax_bn.set_yticks(range(len(bn_rows)), bn_rows, fontsize=7)
    ax_bn.invert_yaxis()
    ax_bn.set_title("bursting neurons (bars: bursts)", fontsize=9)
    for k, m in enumerate(MOTOR_NEURONS):
        leg = m.rsplit("_", 1)[1]
        y = data[f"{m}.spikes"]
        ax_m.vlines(t[y > 0], k - 0.4, k + 0.4, lw=0.5, color=colour[TRIPLET_OF[leg]])
        if k % 4 == 0 and k:
            ax_m.axhline(k - 0.5, color="0.85", lw=0.5)
    ax_m.set_yticks(range(len(MOTOR_NEURONS)), MOTOR_NEURONS, fontsize=7)
    ax_m.invert_yaxis()
    ax_m.set_xlim(0, steps * step_ms / 1000.0)
    ax_m.set_xlabel("time (s)")
    legs = {bn: "+".join(TRIPLETS[bn]) for bn in TRIPLETS}
    ax_m.set_title(f"24 motor neurons (blue: BN_L triplet {legs['BN_L']}; orange: BN_R triplet {legs['BN_R']})",
                   fontsize=9)
    period = summary["cycle_period_ms"]
    fig.suptitle(
        f"CPG at {summary['rate_hz']:g} Hz, seed {summary['seed']}: triplet cycle "
        + (f"{period:.0f} ms" if period is not None else "none (no rhythm)")
        + f", {summary['motor_spikes']} motor spikes",
        fontsize=10,
    )
    save_figure(fig, path)


def _cmd(a: argparse.Namespace) -> int:
    check_rate_arg(a.rate)
    check_duration_arg(a.duration)
    check_seed(a.seed)
    params = load_param_arg(a.params)
    s = run_gait(a.rate, a.duration, a.seed, params, a.out)
    print(f"wrote {Path(a.out) / 'summary.json'} and raster.png: cycle {s['cycle_period_ms']} ms, "
          f"{len(s['bn_l_bursts'])} BN_L / {len(s['bn_r_bursts'])} BN_R bursts, {s['motor_spikes']} motor spikes")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gait", help="the whole CPG under a constant input rate (raster and summary.json)")
    p.add_argument("--rate", type=float, required=True, help="sensory Poisson rate, Hz (0..1000)")
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION_S,
                   help=f"seconds (default {DEFAULT_DURATION_S:g}: two gait cycles at 20 Hz plus start-up)")
    p.add_argument("--seed", type=int, default=0, help="Poisson input seed (default 0)")
    p.add_argument("--params", metavar="FILE", help="a TOML parameter set (default: the package's)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=_cmd)
