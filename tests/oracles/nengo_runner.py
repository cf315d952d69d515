"""nengo-loihi 1.1.0 emulator as an oracle (run by .venv-oracles/nengo/bin/python).

Reads a JSON list of cases on stdin (format: oracle_common.py), writes JSON results
on stdout. All cases run side by side in ONE nengo-loihi model: one LoihiBlock with
one compartment per case, its integer registers set directly (no discretization of
float parameters), one SpikeInput whose axons each carry one synapse to one case's
compartment, probes on current / voltage / spiked. The block is integer (int32), so
EmulatorInterface runs its integer code path (decay_int, overflow_signed).

Registers: nengo-loihi's current decay has offset=1 (factor 4095 - reg), so
reg = decay_u - 1 gives the effective decay_u (reg = -1 for decay_u = 0, factor 4096).

Overflow events (q0 at 21 bits + sign, current and u2 at 23 bits + sign) are counted
per case by wrapping the emulator's own overflow hook.
"""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from oracle_common import read_cases, weight_int, write_results  # noqa: E402

from nengo_loihi.block import Axon, LoihiBlock, Synapse  # noqa: E402
from nengo_loihi.builder import Model  # noqa: E402
from nengo_loihi.builder.discretize import overflow_signed  # noqa: E402
from nengo_loihi.emulator import EmulatorInterface  # noqa: E402
from nengo_loihi.inputs import SpikeInput  # noqa: E402
from nengo_loihi.probe import LoihiProbe  # noqa: E402


def run(cases: list[dict]) -> list[dict]:
    n = len(cases)
    steps = max(c["steps"] for c in cases)
    i32 = lambda key, f=lambda x: x: np.array([f(c[key]) for c in cases], dtype=np.int32)  # noqa: E731

    model = Model()
    block = LoihiBlock(n, label="cases")
    comp = block.compartment
    comp.decay_u = i32("decay_u", lambda d: d - 1)  # offset=1 in nengo-loihi
    comp.decay_v = i32("decay_v")
    comp.scale_u = False
    comp.scale_v = False
    comp.vth = i32("vth_mant", lambda m: m << 6)
    comp.bias = np.array([c["bias_mant"] << c["bias_exp"] for c in cases], dtype=np.int32)
    comp.refract_delay = i32("refractory")
    comp.vmin = i32("vmin")  # per-compartment arrays: CompartmentState copies them by slice
    comp.vmax = i32("vmax")
    comp.enable_noise[:] = False
    model.add_block(block)

    # one axon per (case, input)
    targets, weights = [], []
    for i, c in enumerate(cases):
        for inp in c["inputs"]:
            targets.append(i)
            weights.append(weight_int(int(inp["weight"]), int(inp["exp"])))
    n_axons = len(targets)
    if n_axons:
        spike_input = SpikeInput(n_axons, label="inputs")
        by_step: dict[int, list[int]] = {}
        a = 0
        for c in cases:
            for inp in c["inputs"]:
                for t in sorted(set(int(t) for t in inp["spikes"])):
                    if 1 <= t <= steps:
                        by_step.setdefault(t, []).append(a)
                a += 1
        for t, idxs in by_step.items():
            spike_input.add_spikes(t, np.array(idxs, dtype=np.int32), permanent=True)
        model.add_input(spike_input)

        synapse = Synapse(n_axons, label="synapses")
        synapse._set_weights_indices(
            [np.array([[w]], dtype=np.int32) for w in weights],
            indices=[np.array([[t]], dtype=np.int32) for t in targets],
            weight_dtype=np.int32,
        )
        block.add_synapse(synapse)
        axon = Axon(n_axons, label="axons")
        axon.target = synapse
        spike_input.add_axon(axon)

    probes = {k: LoihiProbe(target=block, key=k) for k in ("current", "voltage", "spiked")}
    for p in probes.values():
        model.add_probe(p)

    events = {name: np.zeros(n, dtype=np.int64) for name in ("q0", "current", "u2")}
    EmulatorInterface.strict = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # overflow warnings: counted below instead
        emu = EmulatorInterface(model, seed=0)
        original = emu.compartment._overflow

        def counting_overflow(x, bits, name=None):
            _, o = overflow_signed(x, bits=bits)
            if name in events:
                events[name] += o
            return original(x, bits, name=name)

        emu.compartment._overflow = counting_overflow
        emu.run_steps(steps)
        data = {k: np.asarray(emu.collect_probe_output(p)) for k, p in probes.items()}
        emu.close()

    results = []
    for i, c in enumerate(cases):
        s = c["steps"]
        results.append({
            "u": data["current"][:s, i].astype(np.int64).tolist(),
            "v": data["voltage"][:s, i].astype(np.int64).tolist(),
            "spikes": data["spiked"][:s, i].astype(np.int64).tolist(),
            "events": {f"overflow_{k}": int(v[i]) for k, v in events.items()},
        })
    return results


def main() -> None:
    cases, _opts = read_cases()
    import nengo_loihi

    write_results(run(cases) if cases else [], oracle="nengo-loihi " + nengo_loihi.__version__)


if __name__ == "__main__":
    main()
