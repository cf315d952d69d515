"""Lava 0.10.0 bit-accurate Loihi 1 models as an oracle (run by .venv-oracles/lava/bin/python).

Reads a JSON list of cases on stdin (or {"cases": [...], "mode": ...}; format:
oracle_common.py), writes JSON results on stdout.

Two modes:

- "direct" (default): Lava's own process-model classes `PyLifModelBitAcc`
  (lava/proc/lif/models.py) and `PyDenseModelBitAcc` (lava/proc/dense/models.py),
  instantiated in this process, their ports replaced by in-memory stand-ins, and
  their unmodified `run_spk()` called once per time step in the order the Loihi
  protocol gives (a ring-buffer source sends step t's spikes, each Dense sends the
  activation it buffered at t - 1 and buffers step t's, the LIF receives the sum of
  all Dense outputs). All cases run side by side in one vectorized LIF (du, dv, vth
  are per-neuron arrays here; the arithmetic is Lava's). Fast: thousands of cases.
- "runtime": Lava's full runtime, `Loihi1SimCfg(select_tag="fixed_pt")`, one network
  per case: RingBuffer sources -> one Dense per input -> LIF, Monitors on u, v, s_out.
  Slow (seconds per case); used to check that "direct" is the same thing.

Each input gets its own Dense so its sign mode is pure (excitatory or inhibitory):
Lava truncates the LSB of MIXED-sign 8-bit weights, which is not what a
single-synapse case means.

Lava's LIF has no refractory period, a fixed voltage limit +-(2**23 - 1), and its
current decay register has an offset of 1 (factor 4095 - du), so effective current
decays are 1..4096 (du = decay_u - 1). Cases must respect that (refractory 1,
default vmin/vmax, decay_u >= 1); the runner refuses others. Its voltage decay has
offset 0, so the 12-bit dv register holds effective 0..4095; Lava's Python
arithmetic also accepts dv = 4096 (factor 0), which the hand-computed cases use and
the randomized ones do not. It wraps u into (-2**23, 2**23].
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from oracle_common import read_cases, write_results  # noqa: E402

VLIM = 2**23 - 1


def check_case(c: dict) -> None:
    bad = []
    if c["refractory"] != 1:
        bad.append("refractory != 1 (Lava has no refractory period)")
    if c["vmin"] != -VLIM or c["vmax"] != VLIM:
        bad.append("vmin/vmax not +-(2**23 - 1) (Lava's limits are fixed)")
    if not 1 <= c["decay_u"] <= 4096:
        bad.append("decay_u outside 1..4096 (Lava's du register has offset 1)")
    if not 0 <= c["decay_v"] <= 4096:
        bad.append("decay_v outside 0..4096")
    if bad:
        raise SystemExit("lava_runner: unsupported case %r: %s" % (c, "; ".join(bad)))


class _InPort:
    def __init__(self):
        self.value = None

    def recv(self):
        return self.value


class _OutPort:
    def __init__(self):
        self.value = None

    def send(self, x):
        self.value = np.array(x, copy=True)


def run_direct(cases: list[dict]) -> list[dict]:
    from lava.proc.dense.models import PyDenseModelBitAcc
    from lava.proc.lif.models import PyLifModelBitAcc
    from lava.utils.weightutils import SignMode

    n = len(cases)
    steps = max(c["steps"] for c in cases)

    lif = PyLifModelBitAcc({})
    lif.u = np.zeros(n, dtype=np.int32)
    lif.v = np.zeros(n, dtype=np.int32)
    lif.du = np.array([c["decay_u"] - 1 for c in cases], dtype=np.int64)
    lif.dv = np.array([c["decay_v"] for c in cases], dtype=np.int64)
    lif.bias_mant = np.array([c["bias_mant"] for c in cases], dtype=np.int16)
    lif.bias_exp = np.array([c["bias_exp"] for c in cases], dtype=np.int16)
    lif.vth = np.array([c["vth_mant"] for c in cases], dtype=np.int32)
    lif.a_in = _InPort()
    lif.s_out = _OutPort()

    # One Dense per (input slot, exponent, sign): a diagonal n x n weight matrix whose
    # nonzero entries are the members' mantissas. Each Dense row has at most one
    # nonzero weight, so Lava's sum-then-shift equals a per-synapse shift.
    groups: dict[tuple, list[tuple[int, int]]] = {}
    for i, c in enumerate(cases):
        for j, inp in enumerate(c["inputs"]):
            w, e = int(inp["weight"]), int(inp["exp"])
            if w == 0:
                continue
            sign = SignMode.EXCITATORY if w > 0 else SignMode.INHIBITORY
            groups.setdefault((j, e, sign), []).append((i, w))
    n_slots = max((len(c["inputs"]) for c in cases), default=0)
    spikes = np.zeros((n_slots, steps + 1, n), dtype=bool)  # [slot, step, case]
    for i, c in enumerate(cases):
        for j, inp in enumerate(c["inputs"]):
            for t in inp["spikes"]:
                if 1 <= t <= steps:
                    spikes[j, t, i] = True

    denses = []
    for (j, e, sign), members in groups.items():
        weights = np.zeros((n, n), dtype=np.int32)
        for i, w in members:
            weights[i, i] = w
        d = PyDenseModelBitAcc({"weight_exp": e, "num_weight_bits": 8, "sign_mode": sign})
        d.weights = weights
        d.a_buff = np.zeros(n, dtype=np.int32)
        d.num_message_bits = np.array([0])
        d.s_in = _InPort()
        d.a_out = _OutPort()
        denses.append((j, d))

    U = np.zeros((steps, n), dtype=np.int64)
    V = np.zeros((steps, n), dtype=np.int64)
    S = np.zeros((steps, n), dtype=np.int64)
    for t in range(1, steps + 1):
        lif.time_step = t
        a_in = np.zeros(n, dtype=np.int16)  # as PyInPortVectorDense.recv: sum over ports
        for j, d in denses:
            d.time_step = t
            d.s_in.value = spikes[j, t]
            d.run_spk()
            a_in = a_in + d.a_out.value
        lif.a_in.value = a_in
        lif.run_spk()
        U[t - 1] = lif.u
        V[t - 1] = lif.v
        S[t - 1] = lif.s_out.value
    return [
        {"u": U[: c["steps"], i].tolist(), "v": V[: c["steps"], i].tolist(),
         "spikes": S[: c["steps"], i].tolist(), "events": {}}
        for i, c in enumerate(cases)
    ]


def run_runtime(cases: list[dict]) -> list[dict]:
    from lava.magma.core.run_configs import Loihi1SimCfg
    from lava.magma.core.run_conditions import RunSteps
    from lava.proc.dense.process import Dense
    from lava.proc.io.source import RingBuffer
    from lava.proc.lif.process import LIF
    from lava.proc.monitor.process import Monitor

    results = []
    for c in cases:
        steps = c["steps"]
        lif = LIF(shape=(1,), du=c["decay_u"] - 1, dv=c["decay_v"], vth=c["vth_mant"],
                  bias_mant=c["bias_mant"], bias_exp=c["bias_exp"])
        keep = []
        for inp in c["inputs"]:
            data = np.zeros((1, steps), dtype=np.int32)
            for t in inp["spikes"]:
                if 1 <= t <= steps:
                    data[0, t - 1] = 1
            src = RingBuffer(data=data)
            dense = Dense(weights=np.array([[int(inp["weight"])]]), weight_exp=int(inp["exp"]),
                          num_weight_bits=8)
            src.s_out.connect(dense.s_in)
            dense.a_out.connect(lif.a_in)
            keep.append((src, dense))
        monitors = {}
        for name, target in (("u", lif.u), ("v", lif.v), ("spikes", lif.s_out)):
            m = Monitor()
            m.probe(target, steps)
            monitors[name] = (m, target)
        lif.run(condition=RunSteps(num_steps=steps), run_cfg=Loihi1SimCfg(select_tag="fixed_pt"))
        out = {}
        for name, (m, target) in monitors.items():
            data = m.get_data()
            arr = np.asarray(data[lif.name][target.name]).reshape(steps, -1)[:, 0]
            out[name] = arr.astype(np.int64).tolist()
        lif.stop()
        out["events"] = {}
        results.append(out)
    return results


def main() -> None:
    cases, opts = read_cases()
    for c in cases:
        check_case(c)
    mode = opts.get("mode", "direct")
    runner = {"direct": run_direct, "runtime": run_runtime}[mode]
    import lava

    version = getattr(lava, "__version__", None)
    if version is None:
        from importlib.metadata import version as _v

        version = _v("lava-nc")
    write_results(runner(cases) if cases else [], oracle=f"lava-nc {version} ({mode})")


if __name__ == "__main__":
    main()
