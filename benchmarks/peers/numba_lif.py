"""The "machine limit" row: a plain, hand-written numba LIF loop of the benchmark's size.

NOT bit-accurate and no dendritic trees: integer u and v with the benchmark network's
decays (``x * (4096 - d) >> 12``, floor, no sign handling), no register wrap-around,
no voltage limits, no refractory period, no probes. It steps the same 64 compartments
and 68 synapses (weights scaled as astrocpg scales them) on the same input spike
train (read from an array of one bool a step, not generated), deposits into a two-slot buffer (every
delay of the LIF network is 0), and counts spikes: about the least work a loop over
this network can do. Its spike counts are close to astrocpg's, not equal.
Run in the main virtual environment, in-process.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _lif_run(t0, steps, du, dv, vth, bias, sptr, spost, sw, in_post, in_w, train, u, v, cur, nxt, counts):
    n = u.shape[0]
    for t in range(t0, t0 + steps):
        if train[t]:
            for k in range(in_post.shape[0]):
                nxt[in_post[k]] += in_w[k]
        for c in range(n):
            uu = ((u[c] * du) >> 12) + cur[c]
            cur[c] = 0
            u[c] = uu
            vv = ((v[c] * dv) >> 12) + uu + bias[c]
            if vv > vth:
                vv = 0
                counts[c] += 1
                for s in range(sptr[c], sptr[c + 1]):
                    nxt[spost[s]] += sw[s]
            v[c] = vv
        cur, nxt = nxt, cur
    return cur, nxt


class NumbaLif:
    """The benchmark network (``benchmarks/emulator.py: network_spec``) as a plain loop."""

    def __init__(self, spec: dict, train: np.ndarray) -> None:
        """``train``: the input, one bool a step (step t at index t - 1)."""
        n = spec["n"]
        # weight exponents 0 (weight << 6) and bias exponent 0, as in network_spec
        assert spec["bias_exp"] == 0 and all(s[3] == 0 for s in spec["synapses"])
        assert all(e == 0 for _, _, e in spec["input_targets"])
        syn = sorted(spec["synapses"])
        counts = np.zeros(n + 1, np.int64)
        for a, *_ in syn:
            counts[a + 1] += 1
        self.sptr = np.cumsum(counts)
        self.spost = np.array([b for _, b, _, _ in syn], np.int64)
        self.sw = np.array([w << 6 for _, _, w, _ in syn], np.int64)
        self.in_post = np.array([p for p, _, _ in spec["input_targets"]], np.int64)
        self.in_w = np.array([w << 6 for _, w, _ in spec["input_targets"]], np.int64)
        self.train = np.ascontiguousarray(train, dtype=np.bool_)
        max_steps = len(train)
        self.du = np.int64(4096 - spec["decay_u"])
        self.dv = np.int64(4096 - spec["decay_v"])
        self.vth = np.int64(spec["vth_mant"] << 6)
        self.bias = np.array(spec["bias_mant"], np.int64)
        self.max_steps = max_steps
        self.reset()

    def reset(self) -> None:
        n = len(self.bias)
        self.t = 0
        self.u = np.zeros(n, np.int64)
        self.v = np.zeros(n, np.int64)
        self.cur = np.zeros(n, np.int64)
        self.nxt = np.zeros(n, np.int64)
        self.counts = np.zeros(n, np.int64)

    def run(self, steps: int) -> None:
        if self.t + steps > self.max_steps:
            raise ValueError(f"steps = {steps}: the input train covers {self.max_steps - self.t} more")
        self.cur, self.nxt = _lif_run(self.t, steps, self.du, self.dv, self.vth, self.bias, self.sptr, self.spost,
                                      self.sw, self.in_post, self.in_w, self.train, self.u, self.v, self.cur,
                                      self.nxt, self.counts)
        self.t += steps
