"""Discretize a network description into the flat integer arrays the kernel steps.

Compartments are renumbered so that every child comes before its parent: the
kernel then updates them in index order and a parent sees its children's values
of the same step. All structural checks happen here, before any step runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import registers as R
from .network import JOIN_OPS, Network, NetworkError

# Columns of CompiledNetwork.cparams.
C_DU, C_DV, C_VTH, C_BIAS, C_REFR, C_VMIN, C_VMAX, C_MODE, C_OP, C_GATE, C_VALUE = range(11)
N_CPARAMS = 11
MODE_SPIKE, MODE_PASS = 0, 1
OP_NONE = 0
OP_CODES = {op: i + 1 for i, op in enumerate(JOIN_OPS)}  # add=1 pass=2 block=3 or=4 and=5
MAX_DENDRITES = 2  # Loihi's dendritic trees are binary


@dataclass(frozen=True)
class CompiledNetwork:
    """A network as integer arrays, in update order (children before parents).

    The arrays are read-only: to change registers (e.g. a fault), make a new one with
    ``dataclasses.replace(net, cparams=changed_copy)``.
    """

    names: tuple[str, ...]
    input_names: tuple[str, ...]
    cparams: np.ndarray  # (N, N_CPARAMS) int64
    dend_ptr: np.ndarray  # (N + 1,) int64: children of compartment c are dend_idx[ptr[c]:ptr[c+1]]
    dend_idx: np.ndarray
    syn_ptr: np.ndarray  # (N + M + 1,) int64: synapses of source s (compartments, then inputs)
    syn_tab: np.ndarray  # (S, 3) int64: post index, scaled weight, delay
    ring: int  # length of the synaptic ring buffer (max delay + 2)
    network: Network

    @property
    def n(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise NetworkError(f"no compartment named {name!r}") from None


def _update_order(net: Network) -> list[str]:
    """Children before parents; raises on unknown dendrites, two parents or cycles."""
    parent: dict[str, str] = {}
    for name, c in net.compartments.items():
        if c.join is None:
            continue
        kids = c.join.children
        if len(kids) > MAX_DENDRITES:
            raise NetworkError(
                f"compartment {name!r}: join names {len(kids)} dendrites {list(kids)}; "
                f"Loihi's dendritic trees are binary (at most {MAX_DENDRITES})"
            )
        for k in kids:
            if k not in net.compartments:
                where = "an input" if k in net.inputs else "unknown"
                raise NetworkError(
                    f"compartment {name!r}: join names {k!r}, which is {where} "
                    f"(dendrites must be compartments)"
                )
            if k in parent:
                raise NetworkError(
                    f"compartment {k!r} has two parents: {parent[k]!r} and {name!r}"
                )
            parent[k] = name
    # Cycle check: follow parents from every node.
    for start in net.compartments:
        seen = [start]
        node = start
        while node in parent:
            node = parent[node]
            if node in seen:
                cyc = " -> ".join(seen[seen.index(node):] + [node])
                raise NetworkError(f"dendrite cycle: {cyc}")
            seen.append(node)
    order: list[str] = []
    done: set[str] = set()

    def visit(n: str) -> None:
        if n in done:
            return
        j = net.compartments[n].join
        if j is not None:
            for k in j.children:
                visit(k)
        done.add(n)
        order.append(n)

    for n in net.compartments:  # roots first in declaration order, each tree post-order
        if n not in parent:
            visit(n)
    return order


def compile_network(net: Network) -> CompiledNetwork:
    """Check ``net`` as a whole and lay it out for the kernel."""
    if not net.compartments:
        raise NetworkError("the network has no compartments")
    order = _update_order(net)
    idx = {n: i for i, n in enumerate(order)}
    N = len(order)
    cp = np.zeros((N, N_CPARAMS), dtype=np.int64)
    dptr = np.zeros(N + 1, dtype=np.int64)
    didx: list[int] = []
    for i, n in enumerate(order):
        c = net.compartments[n]
        cp[i, C_DU] = R.DECAY_MAX - c.decay_u
        cp[i, C_DV] = R.DECAY_MAX - c.decay_v
        cp[i, C_VTH] = R.threshold(c.vth_mant)
        cp[i, C_BIAS] = R.bias(c.bias_mant, c.bias_exp)
        cp[i, C_REFR] = c.refractory
        cp[i, C_VMIN] = c.vmin
        cp[i, C_VMAX] = c.vmax
        cp[i, C_MODE] = MODE_SPIKE if c.threshold == "spike" else MODE_PASS
        cp[i, C_GATE] = -1
        cp[i, C_VALUE] = -1
        if c.join is not None:
            cp[i, C_OP] = OP_CODES[c.join.op]
            if c.join.op in ("pass", "block"):
                cp[i, C_GATE] = idx[str(c.join.gate)]
                cp[i, C_VALUE] = idx[str(c.join.value)]
            didx.extend(idx[k] for k in c.join.children)
        dptr[i + 1] = len(didx)

    input_names = tuple(net.inputs)
    src = {**idx, **{n: N + j for j, n in enumerate(input_names)}}
    per_src: list[list[tuple[int, int, int]]] = [[] for _ in range(N + len(input_names))]
    max_delay = 0
    for s in net.synapses:
        who = f"synapse {s.pre!r} -> {list(s.post)!r}"
        if s.pre not in src:
            raise NetworkError(f"{who}: pre = {s.pre!r} is no compartment or input")
        for p, w in zip(s.post, s.weight):
            if p not in idx:
                where = "an input (inputs receive no synapses)" if p in net.inputs else "unknown"
                raise NetworkError(f"{who}: post {p!r} is {where}")
            per_src[src[s.pre]].append((idx[p], R.scaled_weight(w, s.exp), s.delay))
        max_delay = max(max_delay, s.delay)
    sptr = np.zeros(len(per_src) + 1, dtype=np.int64)
    rows: list[tuple[int, int, int]] = []
    for k, lst in enumerate(per_src):
        rows.extend(lst)
        sptr[k + 1] = len(rows)
    tab = np.array(rows, dtype=np.int64).reshape(-1, 3)
    didx_arr = np.array(didx, dtype=np.int64)
    for arr in (cp, dptr, didx_arr, sptr, tab):  # a CompiledNetwork is immutable, its arrays too
        arr.flags.writeable = False
    return CompiledNetwork(
        names=tuple(order),
        input_names=input_names,
        cparams=cp,
        dend_ptr=dptr,
        dend_idx=didx_arr,
        syn_ptr=sptr,
        syn_tab=tab,
        ring=max_delay + 2,
        network=net,
    )
