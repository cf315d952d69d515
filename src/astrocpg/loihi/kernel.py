"""The stepping kernel: one Loihi 1 time step after another, in integer arithmetic.

Per step t (numbered from 1) and batch copy b:

1. every input that spikes at t deposits its synapses' weights into the ring
   buffer slot of step t + 1 + delay;
2. compartments are updated in index order (children before parents), each:
   ``u = wrap24(decay(u, du) + wrap22(I))``, ``v = clip(decay(v, dv) + wrap24(u + bias) + J)``,
   where I is what arrived for step t and J what the dendritic join passes;
   v is held at 0 while refractory; the join decides whether the compartment
   fires (``v > vth``, combined with its dendrites' flags by OR/AND);
   a spiking compartment that fires resets v to 0, starts its refractory period
   and deposits its synapses for step t + 1 + delay; a pass compartment only
   hands its v and flag to its parent.

The same function is compiled twice: serial (one network, lowest call overhead)
and parallel over batch copies (numba prange), which give identical results.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from .compile import (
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
from .registers import Q_BITS, U_BITS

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


step_serial = njit(cache=True, nogil=True)(_step_batch)
step_parallel = njit(cache=True, nogil=True, parallel=True)(_step_batch)


def poisson_key(seed: int) -> np.uint64:
    """The per-input key mixed with the step number to draw that step's uniform."""
    with np.errstate(over="ignore"):
        x = np.uint64(seed) + _GOLDEN
        x = (x ^ (x >> np.uint64(30))) * _MIX1
        x = (x ^ (x >> np.uint64(27))) * _MIX2
        return x ^ (x >> np.uint64(31))


def poisson_threshold(rate_hz: float) -> np.uint64:
    """Spike when the top 53 bits of the step's hash fall below ``p * 2**53``, p = rate * 1 ms."""
    return np.uint64(int(rate_hz / 1000.0 * float(1 << 53)))


def poisson_train_reference(seed: int, rate_hz: float, steps: np.ndarray) -> np.ndarray:
    """The same Poisson train in plain numpy (for tests and for other simulators)."""
    key = poisson_key(seed)
    x = key ^ steps.astype(np.uint64)
    with np.errstate(over="ignore"):
        z = x + _GOLDEN
        z = (z ^ (z >> np.uint64(30))) * _MIX1
        z = (z ^ (z >> np.uint64(27))) * _MIX2
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)) < poisson_threshold(rate_hz)
