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
    net, conns = build_cpg(params)
    lines = [
        f"parameter set: {params.version}",
        f"compartments: {len(net.compartments)}",
        f"connections: {len(conns)} (paper: {PAPER_CONNECTIONS}; the 2 extra are the BN_L/BN_R "
        "burst handovers, see docs/cpg.md)",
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


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("network", help="print the CPG's compartment and connection counts and every connection")
    p.add_argument("--summary", action="store_true", help="print the summary (the default and only view)")
    p.add_argument("--params", metavar="FILE", help="a TOML parameter set (default: the package's)")
    p.add_argument("--gaits", action="store_true",
                   help="the multi-gait network instead (docs/gaits.md): compartments, synapses, Loihi 1 cores, rings")
    p.set_defaults(func=run_network)
