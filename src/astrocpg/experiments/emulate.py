"""`astrocpg emulate`: run a TOML network, write its probes as CSV and a plot."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Sequence

import numpy as np

from ..loihi import Emulator, NetworkError, load_network
from .outdir import prepare_outdir, save_figure


def run_emulate(net_path: str, steps: int, probes: Sequence[str], out: str, plot: bool = True) -> Path:
    """Check everything, then step; returns the CSV path."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
        raise NetworkError(f"--steps = {steps!r} must be a non-negative integer")
    net = load_network(net_path)
    if not probes:
        probes = [f"{n}.v" for n in net.compartments] + [
            f"{n}.spikes" for n, c in net.compartments.items() if c.threshold == "spike"
        ]
    emu = Emulator(net, probes=probes)
    outdir = prepare_outdir(out)
    emu.run(steps)
    data = emu.probe_data()
    csv_path = outdir / "probes.csv"
    with csv_path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", *probes])
        cols = [data[p][0] for p in probes]
        for k in range(steps):
            w.writerow([k + 1, *(int(c[k]) for c in cols)])
    if plot:
        _plot(outdir / "probes.png", probes, data, steps, Path(net_path).name)
    return csv_path


def _plot(path: Path, probes: Sequence[str], data: dict[str, np.ndarray], steps: int, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(probes)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.6 * n + 0.6), sharex=True, squeeze=False)
    t = np.arange(1, steps + 1)
    for ax, p in zip(axes[:, 0], probes):
        y = data[p][0]
        if p.endswith((".spikes", ".flag")):
            ax.vlines(t[y > 0], 0, 1, lw=0.8)
            ax.set_yticks([])
        else:
            ax.plot(t, y, lw=0.8)
        ax.set_ylabel(p, rotation=0, ha="right", fontsize=8)
    axes[-1, 0].set_xlabel("step (1 step = 1 ms)")
    fig.suptitle(title)
    save_figure(fig, path)
