"""`astrocpg burst` / `astrocpg.burst()`: the paper's Fig. 3 protocol on one bursting neuron.

One BN (the ``triplet_bn`` parameters) under a seeded Poisson input: 5 Hz for
0-0.5 s, 40 Hz for 0.5-3.5 s, 5 Hz after, 4 s in all. The rate changes with
`Emulator.set_rate` at the segment boundaries. The result holds the five
compartments' traces; ``save`` writes ``fig3.png`` and ``summary.json``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..checks import MIN_DURATION_S, check_duration, check_seed
from ..cpg.analysis import find_bursts
from ..cpg.bursting import BurstingNeuron, add_bursting_neuron
from ..cpg.params import CpgParams
from ..cpg.schedule import RateSchedule
from ..defaults import BURST_MAX_DURATION_S, FIG3_DURATION_S
from ..loihi import Emulator, Network
from ..loihi.registers import threshold
from .outdir import pyplot, save_figure
from .results import ExperimentResult, resolve_params

FIG3_SCHEDULE = "0:5,0.5:40,3.5:5"
#: The longest protocol run: the schedule's last rate (5 Hz) held for the rest of the run.
MAX_BURST_DURATION_S = BURST_MAX_DURATION_S
INPUT = "sensory"
BN_NAME = "BN"
#: Probes of the Fig. 3 plot, top to bottom (AM.flag gives the crossing time).
PROBES = ("BN.S.spikes", "BN.IN.spikes", "BN.CI.v", "BN.CI.u", "BN.Inp.v", "BN.AM.v", "BN.AM.flag")


def single_bn_network(params: CpgParams, seed: int, rate_hz: float = 0.0) -> tuple[Network, BurstingNeuron]:
    """One triplet BN driven by one Poisson input through the input section's weights."""
    inp = params.input
    net = Network()
    net.add_input(INPUT, rate_hz=rate_hz, seed=seed)
    bn = add_bursting_neuron(net, BN_NAME, params.triplet_bn)
    net.add_synapse(INPUT, [bn.Inp], inp.w_inp, exp=inp.exp)
    net.add_synapse(INPUT, [bn.AM], inp.w_am, exp=inp.exp)
    return net, bn


def run_schedule(emu: Emulator, name: str, schedule: RateSchedule, duration_s: float, step_ms: float = 1.0) -> int:
    """Step ``emu`` through ``schedule`` (rate set at each boundary); returns the steps run."""
    steps_done = 0
    for t0, t1, rate in schedule.segments(duration_s):
        emu.set_rate(name, rate)
        end = int(round(t1 * 1000.0 / step_ms))
        emu.run(end - steps_done)
        steps_done = end
    return steps_done


def first_flag_ms(flag: np.ndarray, step_ms: float = 1.0) -> float | None:
    """Time (ms) of the first step whose flag is set (probe column k = step k + 1)."""
    on = np.nonzero(np.asarray(flag))[0]
    return None if on.size == 0 else float((on[0] + 1) * step_ms)


@dataclass(kw_only=True)
class BurstResult(ExperimentResult):
    """Fig. 3: the traces of one BN's compartments (``traces[probe]``, one value per 1 ms step)."""

    traces: dict[str, np.ndarray]
    params: CpgParams
    schedule: RateSchedule
    files = ("fig3.png",)

    def write_files(self, outdir: Path) -> None:
        _plot(outdir / "fig3.png", self)


def burst(*, seed: int = 0, params: CpgParams | str | Path | None = None,
          duration_s: float = FIG3_DURATION_S) -> BurstResult:
    """Run the Fig. 3 protocol on one bursting neuron; writes nothing.

    ``duration_s`` longer than the figure's 4 s holds the final 5 Hz, to see bursting end."""
    seed = check_seed(seed)
    duration_s = check_duration(duration_s, MAX_BURST_DURATION_S, min_s=MIN_DURATION_S, who="burst")
    p = resolve_params(params)
    schedule = RateSchedule.parse(FIG3_SCHEDULE)
    step_ms = p.timing.step_ms
    net, _ = single_bn_network(p, seed, schedule.rates_hz[0])
    emu = Emulator(net, probes=PROBES)
    steps = run_schedule(emu, INPUT, schedule, duration_s, step_ms)
    data = {k: v[0] for k, v in emu.probe_data().items()}
    bursts = find_bursts(data["BN.S.spikes"])
    summary: dict[str, Any] = {
        "bursts": [b.as_dict() for b in bursts],
        "am_crossing_ms": first_flag_ms(data["BN.AM.flag"], step_ms),
        "schedule": str(schedule),
        "schedule_units": "t_s:rate_hz",
        "duration_s": duration_s,
        "steps": steps,
        "step_ms": step_ms,
        "seed": seed,
        "params_version": p.version,
        "s_spikes": int(data["BN.S.spikes"].sum()),
        "in_spikes": int(data["BN.IN.spikes"].sum()),
        "figure": "fig3.png",
    }
    return BurstResult(summary=summary, traces=data, params=p, schedule=schedule)


def _plot(path: Path, r: BurstResult) -> None:
    plt = pyplot()
    data, summary, schedule = r.traces, r.summary, r.schedule
    tb = r.params.triplet_bn
    steps, step_ms = summary["steps"], summary["step_ms"]
    t = np.arange(1, steps + 1) * step_ms / 1000.0
    fig, axes = plt.subplots(6, 1, figsize=(9, 10), sharex=True)
    rows = [
        ("S spikes", "BN.S.spikes", None),
        ("IN spikes", "BN.IN.spikes", None),
        ("CI v", "BN.CI.v", threshold(tb.ci.vth_mant)),
        ("CI u", "BN.CI.u", None),
        ("Inp v", "BN.Inp.v", None),
        ("AM v", "BN.AM.v", threshold(tb.am.vth_mant)),
    ]
    for ax, (label, key, vth) in zip(axes, rows):
        y = data[key]
        if key.endswith(".spikes"):
            ax.vlines(t[y > 0], 0, 1, lw=0.5, color="k")
            ax.set_yticks([])
        else:
            ax.plot(t, y, lw=0.7, color="k")
            if vth is not None:
                ax.axhline(vth, color="red", ls=":", lw=1.2, label="threshold")
                ax.legend(loc="upper right", fontsize=7)
        ax.set_ylabel(label, rotation=0, ha="right", fontsize=9)
        for t0 in schedule.times_s[1:]:
            ax.axvline(t0, color="0.6", lw=0.6, ls="--")
    if summary["am_crossing_ms"] is not None:
        axes[-1].axvline(summary["am_crossing_ms"] / 1000.0, color="tab:blue", lw=0.8, ls="-.")
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(0, steps * step_ms / 1000.0)
    fig.suptitle(
        f"Bursting neuron, Fig. 3 protocol ({schedule} Hz), seed {summary['seed']}: "
        f"{bursts_counted(len(summary['bursts']))}",
        fontsize=10,
    )
    save_figure(fig, path)


def bursts_counted(n: int) -> str:
    """``0 bursts``, ``1 burst``, ``6 bursts``."""
    return f"{n} burst{'' if n == 1 else 's'}"


def _cmd(a: argparse.Namespace) -> int:
    r = burst(seed=a.seed, params=a.params, duration_s=a.duration)
    out = r.save(a.out)
    s = r.summary
    print(f"wrote {out / 'summary.json'} and fig3.png: {bursts_counted(len(s['bursts']))}, "
          + (f"AM crossed at {s['am_crossing_ms']} ms" if s["am_crossing_ms"] is not None
             else "AM never crossed its threshold"))
    return 0
