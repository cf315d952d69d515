"""`astrocpg network --summary`: the CPG's compartments and neuron-level connections, and
with ``--senses`` the reflexes' circuits beside it (each reflex's compartments, read off
the network built with that reflex alone, so the list cannot drift from the builders)."""

from __future__ import annotations

import argparse
from typing import TextIO

from ..cpg.hexapod import Connection, build_cpg
from ..cpg.params import CpgParams
from ..docpages import doc
from .results import resolve_params

#: The connection count the paper reports for its Fig. 2C network.
PAPER_CONNECTIONS = 68


def summary_text(params: CpgParams) -> str:
    from ..cpg.controller import CpgController

    net, conns = build_cpg(params)
    n = len(conns)
    note = (f"the 2 extra are the BN_L/BN_R burst handovers, see {doc('cpg')}" if n == PAPER_CONNECTIONS + 2 else
            f"with the 2 BN_L/BN_R burst handovers {PAPER_CONNECTIONS + 2}; this set "
            f"{'leaves out' if n < PAPER_CONNECTIONS + 2 else 'adds'} {abs(n - PAPER_CONNECTIONS - 2)}: "
            "see its file's opening comment")
    whole = CpgController(params).emulator.net.n  # with what the controller adds beside it (SG, SP), senses off
    lines = [
        f"parameter set: {params.version}",
        f"compartments: {len(net.compartments)}"
        + (f" (the controller runs {whole}: this set adds {whole - len(net.compartments)} beside the CPG; "
           "--senses adds the reflexes' circuits)" if whole != len(net.compartments) else ""),
        f"connections: {n} (paper: {PAPER_CONNECTIONS}; {note})",
        f"compartment-level synapses: {sum(c.synapses for c in conns)}",
        "",
        f"{'#':>3}  {'pre':<14} {'post':<14} sign  role",
    ]
    lines += [_row(k, c) for k, c in enumerate(conns, 1)]
    return "\n".join(lines)


def senses_text(params: CpgParams, senses: str, gaits: bool = False) -> str:
    """The network with ``senses``: its size beside the CPG's, and each reflex's compartments
    by kind (a kind per leg counted once, "x6")."""
    from ..cpg.controller import CpgController
    from ..cpg.gaits import GaitController
    from ..cpg.reflex_figures import network_size
    from ..cpg.senses import SensesConfig

    cfg = SensesConfig.parse(senses)
    if not cfg.on:
        return ""
    cls = GaitController if gaits else CpgController

    def names(spec: "str | None") -> list[str]:
        return list(cls(params, senses=spec).emulator.net.network.compartments)

    size = network_size(params, cfg, gaits=gaits)
    off = set(names(None))
    lines = ["", f"with --senses {cfg} ({', '.join(cfg.reflexes)}): {size['compartments']} compartments "
             f"({size['compartments'] - len(off)} beside the controller's {len(off)}), {size['synapses']} "
             f"compartment-level synapses, {size['sense_inputs']} sense inputs, {size['loihi1_cores']} Loihi 1 "
             f"core{'s' if size['loihi1_cores'] != 1 else ''}"]
    seen = set(off)
    for reflex in cfg.reflexes:
        own = [n for n in names(reflex) if n not in seen]
        seen.update(own)
        lines.append(f"  {reflex:<9} {len(own):>3}: {_kinds(own)}")
    rest = [n for n in names(str(cfg)) if n not in seen]
    if rest:
        lines.append(f"  {'together':<9} {len(rest):>3}: {_kinds(rest)} (built only beside another reflex)")
    return "\n".join(lines)


def _kinds(names: list[str]) -> str:
    """``LW_LF, LW_LM, ..., HL`` -> ``LW x6, HL``: compartment kinds in build order."""
    from ..anatomy import LEGS

    counts: dict[str, int] = {}
    for n in names:
        head, _, leg = n.rpartition("_")
        kind = head if head and leg in LEGS else n
        counts[kind] = counts.get(kind, 0) + 1
    return ", ".join(k if c == 1 else f"{k} x{c}" for k, c in counts.items())


def _row(k: int, c: Connection) -> str:
    return f"{k:>3}  {c.pre:<14} {c.post:<14} {c.sign:^4}  {c.role}"


def run_network(a: argparse.Namespace, out: TextIO | None = None) -> int:
    params = resolve_params(a.params)
    if getattr(a, "gaits", False):
        from ..cpg.gaits import gait_summary_text

        print(gait_summary_text(params) + senses_text(params, a.senses, gaits=True), file=out)
        return 0
    print(summary_text(params) + senses_text(params, a.senses), file=out)
    return 0
