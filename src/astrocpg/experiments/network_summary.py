"""`astrocpg network --summary`: the CPG's compartments and neuron-level connections."""

from __future__ import annotations

import argparse
from typing import TextIO

from ..cpg.hexapod import Connection, build_cpg
from ..cpg.params import CpgParams
from .results import resolve_params

#: The connection count the paper reports for its Fig. 2C network.
PAPER_CONNECTIONS = 68


def summary_text(params: CpgParams) -> str:
    from ..cpg.controller import CpgController

    net, conns = build_cpg(params)
    n = len(conns)
    note = ("the 2 extra are the BN_L/BN_R burst handovers, see docs/cpg.md" if n == PAPER_CONNECTIONS + 2 else
            f"with the 2 BN_L/BN_R burst handovers {PAPER_CONNECTIONS + 2}; this set "
            f"{'leaves out' if n < PAPER_CONNECTIONS + 2 else 'adds'} {abs(n - PAPER_CONNECTIONS - 2)}: "
            "see its file's opening comment")
    whole = CpgController(params).emulator.net.n  # with what the controller adds beside it (SG, SP), senses off
    lines = [
        f"parameter set: {params.version}",
        f"compartments: {len(net.compartments)}"
        + (f" (the controller runs {whole}: this set adds {whole - len(net.compartments)} beside the CPG; "
           "--senses adds the reflexes' circuits, docs/senses.md)" if whole != len(net.compartments) else ""),
        f"connections: {n} (paper: {PAPER_CONNECTIONS}; {note})",
        f"compartment-level synapses: {sum(c.synapses for c in conns)}",
        "",
        f"{'#':>3}  {'pre':<14} {'post':<14} sign  role",
    ]
    lines += [_row(k, c) for k, c in enumerate(conns, 1)]
    return "\n".join(lines)


def _row(k: int, c: Connection) -> str:
    return f"{k:>3}  {c.pre:<14} {c.post:<14} {c.sign:^4}  {c.role}"


def run_network(a: argparse.Namespace, out: TextIO | None = None) -> int:
    params = resolve_params(a.params)
    if getattr(a, "gaits", False):
        from ..cpg.gaits import gait_summary_text

        print(gait_summary_text(params), file=out)
        return 0
    print(summary_text(params), file=out)
    return 0
