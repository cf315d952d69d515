"""`astrocpg gait` / `astrocpg.gait()`: the whole CPG under a constant input rate (the paper's Fig. 4).

The result holds the spike trains of BN_L, BN_R, the six BN_T and the 24 motor
neurons; ``save`` writes ``raster.png`` and ``summary.json`` (bursts of every BN,
the triplet-cycle period, motor spike counts).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..anatomy import LEGS, MOTOR_NEURONS, TRIPLET_OF, TRIPLETS
from ..checks import MIN_DURATION_S, check_duration, check_rate, check_seed
from ..cpg.analysis import Burst, cycle_period_ms, find_bursts
from ..cpg.hexapod import build_cpg
from ..cpg.params import CpgParams
from ..defaults import GAIT_DURATION_S, GAIT_MAX_DURATION_S
from ..loihi import Emulator
from .outdir import pyplot, save_figure
from .results import ExperimentResult, resolve_params

#: Default run: two gait cycles at the slowest rhythmic rate (~1 s at 20 Hz) plus start-up.
DEFAULT_DURATION_S = GAIT_DURATION_S
MAX_DURATION_S = GAIT_MAX_DURATION_S  # probes of 32 trains: ~1 GB per hour of 1 ms steps
BN_PROBES = ("BN_L.S.spikes", "BN_R.S.spikes") + tuple(f"BN_T_{leg}.S.spikes" for leg in LEGS)
MOTOR_PROBES = tuple(f"{m}.spikes" for m in MOTOR_NEURONS)


@dataclass(kw_only=True)
class GaitResult(ExperimentResult):
    """Fig. 4: spike trains (``trains[probe]``, one value per 1 ms step) and each BN's bursts."""

    trains: dict[str, np.ndarray]
    bursts: dict[str, list[Burst]]
    files = ("raster.png",)

    def write_files(self, outdir: Path) -> None:
        _plot(outdir / "raster.png", self.trains, self.bursts, self.summary["steps"], self.summary["step_ms"],
              self.summary)


def gait(rate_hz: float, *, duration_s: float = DEFAULT_DURATION_S, seed: int = 0,
         params: CpgParams | str | Path | None = None) -> GaitResult:
    """Run the 64-compartment CPG at a constant sensory rate; writes nothing."""
    rate_hz = check_rate(rate_hz, "rate_hz", "gait")
    duration_s = check_duration(duration_s, MAX_DURATION_S, min_s=MIN_DURATION_S, who="gait")
    seed = check_seed(seed)
    p = resolve_params(params)
    step_ms = p.timing.step_ms
    steps = int(round(duration_s * 1000.0 / step_ms))
    net, _ = build_cpg(p, rate_hz=rate_hz, seed=seed)
    emu = Emulator(net, probes=BN_PROBES + MOTOR_PROBES)
    emu.run(steps)
    data = {k: v[0] for k, v in emu.probe_data().items()}
    bursts = {k.removesuffix(".S.spikes"): find_bursts(data[k]) for k in BN_PROBES}
    motor = {m: int(data[f"{m}.spikes"].sum()) for m in MOTOR_NEURONS}
    summary: dict[str, Any] = {
        "rate_hz": rate_hz,
        "duration_s": duration_s,
        "steps": steps,
        "step_ms": step_ms,
        "seed": seed,
        "params_version": p.version,
        "cycle_period_ms": cycle_period_ms(bursts["BN_L"], bursts["BN_R"]),
        "bn_l_bursts": [[b.start_ms, b.end_ms] for b in bursts["BN_L"]],
        "bn_r_bursts": [[b.start_ms, b.end_ms] for b in bursts["BN_R"]],
        "bn_t_bursts": {leg: [[b.start_ms, b.end_ms] for b in bursts[f"BN_T_{leg}"]] for leg in LEGS},
        "motor_spikes": int(sum(motor.values())),
        "motor_spikes_per_neuron": motor,
        "figure": "raster.png",
    }
    return GaitResult(summary=summary, trains=data, bursts=bursts)


def _plot(path: Path, data: dict[str, np.ndarray], bursts: dict[str, list[Burst]], steps: int,
          step_ms: float, summary: dict[str, Any]) -> None:
    plt = pyplot()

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
    r = gait(a.rate, duration_s=a.duration, seed=a.seed, params=a.params)
    out = r.save(a.out)
    s = r.summary
    cycle = "no full cycle" if s["cycle_period_ms"] is None else f"cycle {s['cycle_period_ms']} ms"
    print(f"wrote {out / 'summary.json'} and raster.png: {cycle}, "
          f"{len(s['bn_l_bursts'])} BN_L / {len(s['bn_r_bursts'])} BN_R bursts, {s['motor_spikes']} motor spikes")
    return 0
