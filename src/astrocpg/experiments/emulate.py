"""`astrocpg emulate` / `astrocpg.emulate()`: run a network file, keep its probes (CSV and a plot)."""

from __future__ import annotations

import argparse
import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence  # Any: the API reference reads the inherited summary field here

import numpy as np

from ..checks import check_count, check_flag, check_names, check_path
from ..loihi import Emulator, Network, load_network
from ..docpages import doc
from ..errors import AstrocpgError
from ..loihi.emulator import PROBE_KINDS
from ..loihi.network import check_steps
from .outdir import pyplot, save_figure
from .results import ExperimentResult

#: The most steps one command runs (probe memory grows with steps x probes).
MAX_STEPS = 100_000_000


@dataclass(kw_only=True)
class EmulateResult(ExperimentResult):
    """Every probe's trace (``traces[probe]``, one value per step, steps numbered from 1)."""

    traces: dict[str, np.ndarray]
    probes: tuple[str, ...]
    title: str
    plot: bool = True
    files = ("probes.csv", "probes.png")

    def write_files(self, outdir: Path) -> None:
        steps = self.summary["steps"]
        with (outdir / "probes.csv").open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["step", *self.probes])
            cols = [self.traces[p] for p in self.probes]
            for k in range(steps):
                w.writerow([k + 1, *(int(c[k]) for c in cols)])
        if self.plot:
            _plot(outdir / "probes.png", self.probes, self.traces, steps, self.title)


def default_probes(net: Network) -> list[str]:
    """Every compartment's v, and the spikes of those that spike."""
    return [f"{n}.v" for n in net.compartments] + [
        f"{n}.spikes" for n, c in net.compartments.items() if c.threshold == "spike"
    ]


def _some(names: Iterable[str], n: int = 6) -> str:
    """The first few names, for a message."""
    names = list(names)
    return ", ".join(names[:n]) + (f", ... ({len(names)} in all)" if len(names) > n else "")


def emulate(network: Network | str | Path, steps: int, *, probe: Sequence[str] | None = None,
            plot: bool = True) -> EmulateResult:
    """Step a network (or a TOML file of one) ``steps`` times and keep its probes; writes nothing."""
    if not isinstance(network, Network):
        network = check_path(network, "network", who="emulate")
    plot = check_flag(plot, "plot", who="emulate")
    probe = None if probe is None else check_names(probe, "probe", who="emulate")
    net = network if isinstance(network, Network) else load_network(network)
    if not net.compartments and not isinstance(network, Network):  # an empty file: say which
        raise AstrocpgError(param="network", value=str(network), who="emulate",
                            reason=f"has no compartments (no [compartment.NAME] table; {doc('network-format')})")
    title = "network" if isinstance(network, Network) else Path(network).name
    probes = tuple(probe) if probe else tuple(default_probes(net))
    for i, p in enumerate(probe or ()):  # the user's probes, named by the option before the chip sees them
        if p in (probe or ())[:i]:
            raise AstrocpgError(param="probe", value=p, who="emulate", reason="is named twice: each probe once")
        name, _, kind = p.rpartition(".")
        if kind not in PROBE_KINDS or not name:
            raise AstrocpgError(param="probe", value=p, who="emulate",
                                reason=f"must be NAME.{', NAME.'.join(PROBE_KINDS)}")
        if name not in net.compartments:
            raise AstrocpgError(param="probe", value=p, who="emulate",
                                reason=f"names no compartment of the network ({_some(net.compartments)})")
    emu = Emulator(net, probes=probes)
    # the memory the traces need first (a huge count is refused stating it), then the cap
    check_steps(steps, n_probes=len(probes))
    steps = check_count(steps, "steps", 0, MAX_STEPS, who="emulate")
    emu.run(steps)
    traces = {p: v[0] for p, v in emu.probe_data().items()}
    summary = {"network": title, "steps": steps, "probes": list(probes),
               "spikes": {p: int(traces[p].sum()) for p in probes if p.endswith(".spikes")}}
    return EmulateResult(summary=summary, traces=traces, probes=probes, title=title, plot=plot)


def _plot(path: Path, probes: Sequence[str], data: dict[str, np.ndarray], steps: int, title: str) -> None:
    plt = pyplot()
    n = len(probes)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.6 * n + 0.6), sharex=True, squeeze=False)
    t = np.arange(1, steps + 1)
    for ax, p in zip(axes[:, 0], probes):
        y = data[p]
        if p.endswith((".spikes", ".flag")):
            ax.vlines(t[y > 0], 0, 1, lw=0.8)
            ax.set_yticks([])
        else:
            ax.plot(t, y, lw=0.8)
        ax.set_ylabel(p, rotation=0, ha="right", fontsize=8)
    axes[-1, 0].set_xlabel("step (1 step = 1 ms)")
    fig.suptitle(title)
    save_figure(fig, path)


def _cmd(a: argparse.Namespace) -> int:
    r = emulate(a.network, a.steps, probe=a.probe, plot=not a.no_plot)
    out = r.save(a.out)
    print(f"wrote {out / 'probes.csv'}" + ("" if a.no_plot else f" and {out / 'probes.png'}"))
    return 0
