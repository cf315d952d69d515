"""The kernel as it was before issue 13 (commit f9d99db), kept verbatim as a reference.

tests/test_kernel_equivalence.py steps random networks in both this kernel and the
library's and requires identical traces, spike counts and state. Only the imports,
numba's on-disk cache (off) and the ring length (computed here, as the old
compile_network did: the longest delay + 2) differ from the original; the stepping
code and the Emulator's bookkeeping are unchanged.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from astrocpg.loihi.compile import CompiledNetwork, compile_network
from astrocpg.loihi.kernel import poisson_key, poisson_threshold
from astrocpg.loihi.network import Network, NetworkError

import numpy as np
from numba import njit, prange

from astrocpg.loihi.compile import (
    C_BIAS,
    C_DU,
    C_DV,
    C_GATE,
    C_MODE,
    C_OP,
    C_REFR,
    C_VALUE,
    C_VMAX,
    C_VMIN,
    C_VTH,
    MODE_SPIKE,
    OP_CODES,
)
from astrocpg.loihi.registers import Q_BITS, U_BITS

OP_ADD = OP_CODES["add"]
OP_PASS = OP_CODES["pass"]
OP_BLOCK = OP_CODES["block"]
OP_OR = OP_CODES["or"]
OP_AND = OP_CODES["and"]

PROBE_U, PROBE_V, PROBE_SPIKES, PROBE_FLAG = 0, 1, 2, 3
PROBE_KINDS = {"u": PROBE_U, "v": PROBE_V, "spikes": PROBE_SPIKES, "flag": PROBE_FLAG}

_QM = np.int64(1 << Q_BITS)
_UM = np.int64(1 << U_BITS)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


@njit(inline="always")
def splitmix64(x: np.uint64) -> np.uint64:
    """SplitMix64 finalizer: a well-mixed 64-bit hash, identical in numpy and numba."""
    z = x + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@njit(inline="always")
def _decay(x: np.int64, f: np.int64) -> np.int64:
    if x >= 0:
        return (x * f) >> 12
    return -(((-x) * f) >> 12)


@njit(inline="always")
def _wrap(x: np.int64, m: np.int64) -> np.int64:
    return ((x + m) & (2 * m - 1)) - m


def _step_batch(
    n_steps, t0, cp, dptr, didx, sptr, stab, ring,
    u, v, ref, buf,
    is_pois, pkey, pthr, in_ptr, in_steps, in_cur,
    counts, pr_idx, pr_kind, pr_out,
):  # pragma: no cover - compiled
    B, N = u.shape
    M = is_pois.shape[0]
    P = pr_idx.shape[0]
    for b in prange(B):
        flag = np.zeros(N, dtype=np.bool_)
        spk = np.zeros(N, dtype=np.bool_)
        vout = np.zeros(N, dtype=np.int64)
        for k in range(n_steps):
            t = t0 + k + 1
            slot = t % ring
            # 1. inputs
            for m in range(M):
                fire = False
                if is_pois[m]:
                    thr = pthr[b, m]
                    if thr > np.uint64(0):
                        h = splitmix64(pkey[b, m] ^ np.uint64(t))
                        fire = (h >> np.uint64(11)) < thr
                else:
                    c = in_cur[b, m]
                    if c < in_ptr[b * M + m + 1] and in_steps[c] == t:
                        fire = True
                        in_cur[b, m] = c + 1
                if fire:
                    for s in range(sptr[N + m], sptr[N + m + 1]):
                        buf[b, (t + 1 + stab[s, 2]) % ring, stab[s, 0]] += stab[s, 1]
            # 2. compartments, children first
            for c in range(N):
                q = _wrap(buf[b, slot, c], _QM)
                buf[b, slot, c] = 0
                uu = _wrap(_decay(u[b, c], cp[c, C_DU]) + q, _UM)
                u[b, c] = uu
                u2 = _wrap(uu + cp[c, C_BIAS], _UM)
                op = cp[c, C_OP]
                j = np.int64(0)
                if op == OP_ADD:
                    for d in range(dptr[c], dptr[c + 1]):
                        j += vout[didx[d]]
                elif op == OP_PASS:
                    if flag[cp[c, C_GATE]]:
                        j = vout[cp[c, C_VALUE]]
                elif op == OP_BLOCK:
                    if not flag[cp[c, C_GATE]]:
                        j = vout[cp[c, C_VALUE]]
                vv = _decay(v[b, c], cp[c, C_DV]) + u2 + j
                if vv < cp[c, C_VMIN]:
                    vv = cp[c, C_VMIN]
                elif vv > cp[c, C_VMAX]:
                    vv = cp[c, C_VMAX]
                refractory = ref[b, c] > 0
                if refractory:
                    vv = 0
                cond = vv > cp[c, C_VTH]
                if op == OP_OR:
                    for d in range(dptr[c], dptr[c + 1]):
                        cond = cond or flag[didx[d]]
                elif op == OP_AND:
                    for d in range(dptr[c], dptr[c + 1]):
                        cond = cond and flag[didx[d]]
                fired = False
                if cp[c, C_MODE] == MODE_SPIKE:
                    if cond and not refractory:
                        fired = True
                        vv = 0
                        ref[b, c] = cp[c, C_REFR]
                    if ref[b, c] > 0:
                        ref[b, c] -= 1
                    cond = fired
                flag[c] = cond
                spk[c] = fired
                vout[c] = vv
                v[b, c] = vv
                if fired:
                    counts[b, c] += 1
                    for s in range(sptr[c], sptr[c + 1]):
                        buf[b, (t + 1 + stab[s, 2]) % ring, stab[s, 0]] += stab[s, 1]
            # 3. probes
            for p in range(P):
                c = pr_idx[p]
                kind = pr_kind[p]
                if kind == PROBE_U:
                    pr_out[b, k, p] = u[b, c]
                elif kind == PROBE_V:
                    pr_out[b, k, p] = v[b, c]
                elif kind == PROBE_SPIKES:
                    pr_out[b, k, p] = 1 if spk[c] else 0
                else:
                    pr_out[b, k, p] = 1 if flag[c] else 0


step_serial = njit(nogil=True)(_step_batch)
step_parallel = njit(nogil=True, parallel=True)(_step_batch)



#: Batches at least this large are stepped in parallel over copies.
PARALLEL_MIN_BATCH = 8


class ReferenceEmulator:
    """Step a network; probe it; count spikes per epoch.

    ``seeds`` gives each Poisson input one seed per copy (default: the input's seed
    plus the copy index); ``spikes`` gives an explicit input one spike list per copy
    (default: the description's list for every copy); ``rates`` one rate per copy.
    """

    def __init__(
        self,
        net: Network | CompiledNetwork,
        *,
        batch: int = 1,
        probes: Sequence[str] = (),
        seeds: Mapping[str, Sequence[int]] | None = None,
        spikes: Mapping[str, Sequence[Sequence[int]]] | None = None,
        rates: Mapping[str, float | Sequence[float]] | None = None,
        parallel: bool | None = None,
    ) -> None:
        if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
            raise NetworkError(f"emulator: batch = {batch!r} must be a positive integer")
        self.net = net if isinstance(net, CompiledNetwork) else compile_network(net)
        # the ring length of the old kernel: the longest delay + 2
        self._ring = int(self.net.syn_tab[:, 2].max()) + 2 if len(self.net.syn_tab) else 2
        self.batch = batch
        c = self.net
        B, N, M = batch, c.n, len(c.input_names)
        self._probe_names = tuple(probes)
        pidx, pkind = [], []
        for p in self._probe_names:
            name, _, kind = str(p).rpartition(".")
            if kind not in PROBE_KINDS or not name:
                raise NetworkError(
                    f"probe {p!r}: must be NAME.u, NAME.v, NAME.spikes or NAME.flag"
                )
            pidx.append(c.index(name))
            pkind.append(PROBE_KINDS[kind])
        self._pr_idx = np.array(pidx, dtype=np.int64)
        self._pr_kind = np.array(pkind, dtype=np.int64)

        specs = [c.network.inputs[n] for n in c.input_names]
        self._is_pois = np.array([s.poisson for s in specs], dtype=np.bool_)
        for label, m in (("seeds", seeds), ("spikes", spikes), ("rates", rates)):
            for name in m or {}:
                if name not in c.network.inputs:
                    raise NetworkError(f"emulator: {label} names unknown input {name!r}")
        self._pkey = np.zeros((B, M), dtype=np.uint64)
        self._pthr = np.zeros((B, M), dtype=np.uint64)
        self._rates = np.zeros((B, M), dtype=np.float64)
        explicit: dict[tuple[int, int], tuple[int, ...]] = {}
        for j, s in enumerate(specs):
            if s.poisson:
                sd = list((seeds or {}).get(s.name, [s.seed + b for b in range(B)]))
                if len(sd) != B:
                    raise NetworkError(
                        f"emulator: seeds[{s.name!r}] has {len(sd)} entries for batch = {B}"
                    )
                for b in range(B):
                    if isinstance(sd[b], bool) or not isinstance(sd[b], (int, np.integer)) or not 0 <= sd[b] < 2**63:
                        raise NetworkError(f"emulator: seeds[{s.name!r}][{b}] = {sd[b]!r} is not a seed in 0..2**63-1")
                    self._pkey[b, j] = poisson_key(int(sd[b]))
                self._set_rate_col(j, (rates or {}).get(s.name, s.rate_hz))
            else:
                if (seeds or {}).get(s.name) is not None or (rates or {}).get(s.name) is not None:
                    raise NetworkError(f"emulator: input {s.name!r} has explicit spikes, not a rate")
                per = (spikes or {}).get(s.name)
                if per is not None and len(per) != B:
                    raise NetworkError(
                        f"emulator: spikes[{s.name!r}] has {len(per)} lists for batch = {B}"
                    )
                for b in range(B):
                    explicit[(b, j)] = (
                        s.spikes  # type: ignore[assignment]
                        if per is None
                        else tuple(sorted(int(x) for x in per[b]))
                    )
        # Explicit spikes in CSR, one row per (copy, input); Poisson inputs have empty rows.
        rows = [explicit.get((b, j), ()) for b in range(B) for j in range(M)]
        self._in_ptr = np.zeros(B * M + 1, dtype=np.int64)
        np.cumsum([len(r) for r in rows], out=self._in_ptr[1:])
        self._in_steps = np.array([x for r in rows for x in r], dtype=np.int64)
        self._parallel = (B >= PARALLEL_MIN_BATCH) if parallel is None else bool(parallel)
        self._kernel = step_parallel if self._parallel else step_serial
        self._counts = np.zeros((B, N), dtype=np.int64)
        self.reset()

    # -- state -------------------------------------------------------------------
    def reset(self) -> None:
        """Back to step 0: zero state, empty synapses, inputs rewound, probes cleared."""
        B, N, M = self.batch, self.net.n, len(self.net.input_names)
        self.t = 0
        self.u = np.zeros((B, N), dtype=np.int64)
        self.v = np.zeros((B, N), dtype=np.int64)
        self._ref = np.zeros((B, N), dtype=np.int64)
        self._buf = np.zeros((B, self._ring, N), dtype=np.int64)
        self._in_cur = self._in_ptr[:-1].reshape(B, M).copy() if M else np.zeros((B, 0), np.int64)
        self.total_counts = np.zeros((B, N), dtype=np.int64)
        self._chunks: list[np.ndarray] = []

    @property
    def names(self) -> tuple[str, ...]:
        """Compartment names in index order (the order of `run_epoch`'s counts)."""
        return self.net.names

    def index(self, name: str) -> int:
        return self.net.index(name)

    def _set_rate_col(self, j: int, rate: float | Sequence[float] | np.ndarray) -> None:
        name = self.net.input_names[j]
        arr = np.asarray(rate, dtype=object)
        if arr.ndim > 1 or (arr.ndim == 1 and arr.shape[0] != self.batch):
            raise NetworkError(
                f"input {name!r}: {arr.shape[0] if arr.ndim == 1 else arr.shape} rates given for batch = {self.batch}"
            )
        arr = np.broadcast_to(arr, (self.batch,))
        for b in range(self.batch):
            r = float(arr[b])  # the library checks rates; the reference is given valid ones
            self._rates[b, j] = r
            self._pthr[b, j] = poisson_threshold(r)

    def set_rate(self, name: str, rate_hz: float | Sequence[float] | np.ndarray) -> None:
        """Change a Poisson input's rate from the next step on (scalar or one per copy)."""
        if name not in self.net.input_names:
            raise NetworkError(f"set_rate: no input named {name!r}")
        j = self.net.input_names.index(name)
        if not self._is_pois[j]:
            raise NetworkError(f"set_rate: input {name!r} has explicit spikes, not a rate")
        self._set_rate_col(j, rate_hz)

    def rates(self, name: str) -> np.ndarray:
        return self._rates[:, self.net.input_names.index(name)].copy()

    # -- stepping ----------------------------------------------------------------
    def _step(self, steps: int, counts: np.ndarray) -> np.ndarray:
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
            raise NetworkError(f"steps = {steps!r} must be a non-negative integer")
        steps = int(steps)
        P = len(self._pr_idx)
        out = np.zeros((self.batch, steps if P else 0, P), dtype=np.int64)
        c = self.net
        self._kernel(
            steps, self.t, c.cparams, c.dend_ptr, c.dend_idx, c.syn_ptr, c.syn_tab, self._ring,
            self.u, self.v, self._ref, self._buf,
            self._is_pois, self._pkey, self._pthr, self._in_ptr, self._in_steps, self._in_cur,
            counts, self._pr_idx, self._pr_kind, out,
        )
        self.t += steps
        if P and steps:
            self._chunks.append(out)
        return out

    def run(self, steps: int) -> None:
        """Advance ``steps`` steps, recording probes and accumulating spike counts."""
        self._step(steps, self.total_counts)

    def run_epoch(self, t_epoch: int) -> np.ndarray:
        """The SNIP: run ``t_epoch`` steps, return each compartment's spike count, (B, N) int64."""
        self._counts[:] = 0
        self._step(t_epoch, self._counts)
        self.total_counts += self._counts
        return self._counts.copy()

    def probe_data(self) -> dict[str, np.ndarray]:
        """Every probe's trace so far, ``{name: (batch, steps) int64}``; step k at column k-1."""
        if not self._probe_names:
            return {}
        allp = (
            np.concatenate(self._chunks, axis=1)
            if self._chunks
            else np.zeros((self.batch, 0, len(self._probe_names)), dtype=np.int64)
        )
        return {p: allp[:, :, i] for i, p in enumerate(self._probe_names)}
