"""The emulator: B independent copies of one compiled network, stepped together.

It owns the state (u, v, refractory counters, the synaptic ring buffer, input
cursors), the probes, and the host side of the paper's SNIP: `run_epoch` runs
T_epoch steps and hands back per-compartment spike counts in one read.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from .compile import C_BIAS, C_DU, C_DV, C_REFR, C_VMAX, C_VMIN, CompiledNetwork, compile_network
from .kernel import (
    PACK_G,
    PACK_J,
    PACK_M,
    PACK_N,
    PACK_NIN,
    PACK_NSP,
    PACK_R,
    PACK_S,
    PROBE_KINDS,
    poisson_key,
    poisson_threshold,
    prepare,
    ring_length,
    _R_SPIKE,
    scratch,
    step_packed,
    step_parallel,
    step_serial,
)
from ..checks import check_seed
from ..errors import AstrocpgError
from .network import Network, NetworkError, check_rate, check_spike_steps, check_steps

#: Registers the kernel holds in 32 bits (the threshold is saturated instead: any value
#: above a 24-bit voltage means "never fires", see loihi.faults).
_INT32_REGISTERS = ((C_DU, "decay_u"), (C_DV, "decay_v"), (C_BIAS, "bias"), (C_REFR, "refractory"),
                    (C_VMIN, "vmin"), (C_VMAX, "vmax"))
#: Batches at least this large are stepped in parallel over copies.
PARALLEL_MIN_BATCH = 8
#: Probe traces up to this many bytes are allocated without asking for the free memory.
_SMALL_TRACES = 1 << 26


#: The most steps `Emulator.run` gives the kernel in one call (about 10-100 ms of work).
RUN_PIECE = 1 << 16

class Emulator:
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
                    try:
                        seed = check_seed(sd[b], param=f"seeds[{s.name!r}][{b}]", who="emulator")
                    except AstrocpgError as e:  # the emulator's errors are NetworkErrors
                        raise NetworkError(param=e.param, value=sd[b], reason=e.reason, who=e.who) from None
                    self._pkey[b, j] = poisson_key(seed)
                default_rate = float(s.rate_hz) if s.rate_hz is not None else 0.0
                self._set_rate_col(j, (rates or {}).get(s.name, default_rate))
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
                        else check_spike_steps(f"input {s.name!r}[{b}]", per[b])
                    )
        # Explicit spikes in CSR, one row per (copy, input); Poisson inputs have empty rows.
        rows = [explicit.get((b, j), ()) for b in range(B) for j in range(M)]
        self._in_ptr = np.zeros(B * M + 1, dtype=np.int64)
        np.cumsum([len(r) for r in rows], out=self._in_ptr[1:])
        self._in_steps = np.array([x for r in rows for x in r], dtype=np.int64)
        self._parallel = (B >= PARALLEL_MIN_BATCH) if parallel is None else bool(parallel)
        self._kernel = step_parallel if self._parallel else step_serial
        self._counts = np.zeros((B, N), dtype=np.int64)
        self._prep_net: CompiledNetwork | None = None
        self._prep: tuple[np.ndarray, ...] = ()
        self._pack_net: CompiledNetwork | None = None
        self._packs: tuple[np.ndarray, ...] = ()
        self.reset()

    # -- state -------------------------------------------------------------------
    def reset(self) -> None:
        """Back to step 0: zero state, empty synapses, inputs rewound, probes cleared."""
        B, N, M = self.batch, self.net.n, len(self.net.input_names)
        self.t = 0
        self.u = np.zeros((B, N), dtype=np.int64)
        self.v = np.zeros((B, N), dtype=np.int64)
        self._ref = np.zeros((B, N), dtype=np.int64)
        # the kernel's ring buffer: a power of two >= the longest delay + 2 (a slot is t & mask)
        self._buf = np.zeros((B, ring_length(self.net.ring), N), dtype=np.int32)
        self._in_cur = self._in_ptr[:-1].reshape(B, M).copy() if M else np.zeros((B, 0), np.int64)
        self.total_counts = np.zeros((B, N), dtype=np.int64)
        self._chunks: list[np.ndarray] = []
        self._pack_net = None  # the packed views (`epoch_counts`) are made again on its next call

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
            r = check_rate(arr[b], "rate_hz", f"input {name!r}")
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

    def input_columns(self, names: Sequence[str]) -> np.ndarray:
        """Column indices of Poisson inputs, for `set_rates_at` (checked once, by name)."""
        cols = []
        for name in names:
            if name not in self.net.input_names:
                raise NetworkError(f"set_rate: no input named {name!r}")
            j = self.net.input_names.index(name)
            if not self._is_pois[j]:
                raise NetworkError(f"set_rate: input {name!r} has explicit spikes, not a rate")
            cols.append(j)
        return np.array(cols, dtype=np.intp)

    def set_rates_at(self, cols: np.ndarray, rates_hz: np.ndarray) -> None:
        """Many Poisson inputs' rates at once (the same rate in every copy), from the next step
        on: the host's per-tick write of a sensory vector, one call instead of one per input.
        Each rate is checked as `set_rate` checks it."""
        r = np.asarray(rates_hz, dtype=np.float64)
        if r.shape != (len(cols),):
            raise NetworkError(f"set_rates_at: {r.shape} rates for {len(cols)} inputs")
        bad = ~(np.isfinite(r) & (r >= 0.0) & (r <= 1000.0))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            check_rate(r[k], "rate_hz", f"input {self.net.input_names[cols[k]]!r}")
        self._rates[:, cols] = r
        self._pthr[:, cols] = (r / 1000.0 * float(1 << 53)).astype(np.uint64)

    def rates(self, name: str) -> np.ndarray:
        return self._rates[:, self.net.input_names.index(name)].copy()

    # -- stepping ----------------------------------------------------------------
    def _step(self, steps: int, counts: np.ndarray) -> np.ndarray:
        P = len(self._pr_idx)
        # Reading the free memory costs ~40 us, more than a 10-step epoch: only ask when
        # the traces are large (the check of the value itself is always made).
        small = (not isinstance(steps, bool) and isinstance(steps, (int, np.integer))
                 and 0 <= steps and self.batch * int(steps) * P * 8 <= _SMALL_TRACES)
        steps = check_steps(steps, batch=self.batch, n_probes=P, available=_SMALL_TRACES if small else None)
        out = np.zeros((self.batch, steps if P else 0, P), dtype=np.int64)
        c = self.net
        reg, jt, gptr, gop, syn = self._prepared()
        self._kernel(
            steps, self.t, reg, jt, gptr, gop, c.syn_ptr, syn,
            self.u, self.v, self._ref, self._buf,
            self._is_pois, self._pkey, self._pthr, self._in_ptr, self._in_steps, self._in_cur,
            counts, self._pr_idx, self._pr_kind, out,
        )
        self.t += steps
        if P and steps:
            self._chunks.append(out)
        return out

    def _prepared(self) -> tuple[np.ndarray, ...]:
        """The kernel's view of ``self.net`` (kernel.prepare), made again when ``net`` is
        replaced: e.g. ``emu.net = dataclasses.replace(emu.net, cparams=new)`` changes
        registers from the next call on. The arrays read are made read-only, so an
        in-place change (which this cache would miss) raises instead."""
        c = self.net
        if self._prep_net is not c:
            for arr in (c.cparams, c.dend_ptr, c.dend_idx, c.syn_ptr, c.syn_tab):
                arr.flags.writeable = False
            # the kernel computes in 32 bits: a register the chip could not hold is refused,
            # not truncated (the threshold alone may be anything: above 24 bits is "never")
            for col, field in _INT32_REGISTERS:
                big = np.flatnonzero(np.abs(c.cparams[:, col]) >= 2**31)
                if big.size:
                    raise NetworkError(
                        f"emulator: compartment {c.names[big[0]]!r}: {field} = "
                        f"{int(c.cparams[big[0], col])} is outside the chip's range"
                    )
            self._prep = prepare(c.cparams, c.dend_ptr, c.dend_idx, c.syn_tab)
            self._prep_net = c
        return self._prep

    def run(self, steps: int) -> None:
        """Advance ``steps`` steps, recording probes and accumulating spike counts.

        A long run goes to the kernel in pieces of `RUN_PIECE` steps (the same result, bit
        for bit): Python sees Ctrl-C only between compiled calls, so a long run stays
        interruptible."""
        if not isinstance(steps, bool) and isinstance(steps, (int, np.integer)) and steps > RUN_PIECE:
            steps = check_steps(steps, batch=self.batch, n_probes=len(self._pr_idx))
            for _ in range(steps // RUN_PIECE):
                self._step(RUN_PIECE, self.total_counts)
            steps %= RUN_PIECE
        self._step(steps, self.total_counts)

    def run_epoch(self, t_epoch: int) -> np.ndarray:
        """The SNIP: run ``t_epoch`` steps, return each compartment's spike count, (B, N) int64."""
        self._counts[:] = 0
        self._step(t_epoch, self._counts)
        self.total_counts += self._counts
        return self._counts.copy()

    def epoch_counts(self, t_epoch: int, index: np.ndarray) -> np.ndarray:
        """``run_epoch(t_epoch)[0, index]``: the SNIP read of a closed loop (one copy, the
        counts of the compartments ``index``, int64), bit for bit. Without probes the
        state lives in four packed buffers that the kernel reads in one call
        (`kernel.step_packed`); the emulator's arrays (``u``, ``v``, ``total_counts``,
        ...) are views into them, made again after ``reset`` or a new ``net``."""
        if self._pack_net is not self.net:  # a new net, a reset, or never packed
            if self.batch != 1 or self._pr_idx.size:
                return self.run_epoch(t_epoch)[0, index]
            self._pack()
        if type(t_epoch) is not int or t_epoch < 0:
            t_epoch = check_steps(t_epoch)
        i32, i64, u64, bools, lay = self._packs
        out = step_packed(t_epoch, self.t, i32, i64, u64, bools, lay, index)
        self.t += t_epoch
        return out

    def epoch_packs(self) -> tuple[np.ndarray, ...] | None:
        """The buffers ``(i32, i64, u64, bools, lay)`` that `epoch_counts` steps with
        `kernel.step_packed`, for a caller that runs the epoch inside its own compiled
        call (and then adds the epoch's steps to ``t`` itself); None where `epoch_counts`
        takes the general path (a batch, probes). Packed again after ``reset`` or a new
        ``net``: ask each epoch."""
        if self._pack_net is not self.net:
            if self.batch != 1 or self._pr_idx.size:
                return None
            self._pack()
        return self._packs

    def _pack(self) -> None:
        """Copy the single copy's state and the kernel's tables into four buffers (int32,
        int64, uint64, bool) with the kernel's working arrays, and make the emulator's
        arrays views into them (`kernel.step_packed`)."""
        reg, jt, gptr, gop, syn = self._prepared()
        c = self.net
        N, M = c.n, len(c.input_names)
        si, sp, fl, cnt = scratch(N)
        spk = reg[_R_SPIKE] != 0
        i32_parts = (reg, jt, syn, self._buf, si)
        i64_parts = (gptr, gop, c.syn_ptr, self.u, self.v, self._ref, self._in_ptr, self._in_steps,
                     self._in_cur, self._counts, self.total_counts, cnt)
        b_parts = (sp, fl, spk, self._is_pois)
        i32 = np.concatenate([a.ravel() for a in i32_parts]).astype(np.int32)
        i64 = np.concatenate([a.ravel() for a in i64_parts]).astype(np.int64)
        u64 = np.concatenate([self._pkey.ravel(), self._pthr.ravel()]).astype(np.uint64)
        bools = np.concatenate([a.ravel() for a in b_parts]).astype(np.bool_)
        views: list[np.ndarray] = []
        for pack, parts in ((i32, i32_parts), (i64, i64_parts), (bools, b_parts)):
            o = 0
            for a in parts:
                views.append(pack[o:o + a.size].reshape(a.shape))
                o += a.size
        (reg, jt, syn, self._buf, _si, gptr, gop, _sp, self.u, self.v, self._ref, self._in_ptr, self._in_steps,
         self._in_cur, self._counts, self.total_counts, _cnt, _spw, _fl, _spk, self._is_pois) = views
        self._prep = (reg, jt, gptr, gop, syn)
        self._pkey = u64[:M].reshape(1, M)
        self._pthr = u64[M:].reshape(1, M)
        lay = np.zeros(8, np.int64)
        lay[PACK_N], lay[PACK_M], lay[PACK_G], lay[PACK_J] = N, M, gop.shape[0], jt.shape[0]
        lay[PACK_S], lay[PACK_R], lay[PACK_NSP], lay[PACK_NIN] = (syn.shape[1], self._buf.shape[1],
                                                                  c.syn_ptr.shape[0], self._in_steps.shape[0])
        self._packs = (i32, i64, u64, bools, lay)
        self._pack_net = c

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
