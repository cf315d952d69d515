"""nengo-loihi 1.1.0's emulator on the benchmark network (run by .venv-oracles/nengo/bin/python).

Reads the network description (benchmarks/emulator.py, `network_spec`) as JSON on
stdin, writes {"steps", "run_s" (one per repeat), "setup_s", "total_steps",
"spike_counts"} as JSON on stdout. After a 200-step calibration run, each of
spec["repeats"] timed runs is at least spec["min_s"] seconds of work; the spike
counts are over all total_steps steps.
Integer registers are set directly (no discretization), as in tests/oracles/nengo_runner.py.
"""
import json
import sys
import time
import warnings

import numpy as np


def weight_int(m, e):
    return m << (6 + e) if e >= 0 else (m >> -e) << 6


def main():
    spec = json.load(sys.stdin)
    t0 = time.perf_counter()
    from nengo_loihi.block import Axon, LoihiBlock, Synapse
    from nengo_loihi.builder import Model
    from nengo_loihi.emulator import EmulatorInterface
    from nengo_loihi.inputs import SpikeInput

    n, max_steps = spec["n"], spec["max_steps"]
    model = Model()
    block = LoihiBlock(n, label="net")
    c = block.compartment
    c.decay_u = np.full(n, spec["decay_u"] - 1, dtype=np.int32)  # nengo-loihi's offset 1
    c.decay_v = np.full(n, spec["decay_v"], dtype=np.int32)
    c.scale_u = c.scale_v = False
    c.vth = np.full(n, spec["vth_mant"] << 6, dtype=np.int32)
    c.bias = np.array([b << spec["bias_exp"] for b in spec["bias_mant"]], dtype=np.int32)
    c.refract_delay = np.full(n, spec["refractory"], dtype=np.int32)
    c.vmin, c.vmax = -(2**23 - 1), 2**23 - 1
    model.add_block(block)

    # recurrent synapses: one axon per presynaptic compartment
    rows = [([], []) for _ in range(n)]
    for pre, post, w, e in spec["synapses"]:
        rows[pre][0].append(weight_int(w, e))
        rows[pre][1].append(post)
    rec = Synapse(n, label="recurrent")
    rec._set_weights_indices(
        [np.array([r[0]], dtype=np.int32).reshape(1, -1) for r in rows],
        indices=[np.array([r[1]], dtype=np.int32).reshape(1, -1) for r in rows],
        weight_dtype=np.int32,
    )
    block.add_synapse(rec)
    ax = Axon(n, label="recurrent")
    ax.target = rec
    block.add_axon(ax)

    inp = SpikeInput(1, label="drive")
    for t in spec["input_spikes"]:
        if t <= max_steps:
            inp.add_spikes(int(t), np.array([0]), permanent=True)
    model.add_input(inp)
    syn_in = Synapse(1, label="drive")
    syn_in._set_weights_indices(
        [np.array([[weight_int(w, e) for _, w, e in spec["input_targets"]]], dtype=np.int32)],
        indices=[np.array([[p for p, _, _ in spec["input_targets"]]], dtype=np.int32)],
        weight_dtype=np.int32,
    )
    block.add_synapse(syn_in)
    ax_in = Axon(1, label="drive")
    ax_in.target = syn_in
    inp.add_axon(ax_in)

    EmulatorInterface.strict = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        emu = EmulatorInterface(model, seed=0)
        setup = time.perf_counter() - t0
        t1 = time.perf_counter()
        emu.run_steps(200)
        done = 200
        rate = 200 / (time.perf_counter() - t1)
        steps = max(spec["steps"], int(2.0 * spec["min_s"] * rate))
        steps = min(steps, (max_steps - done) // spec["repeats"])
        runs = []
        for _ in range(spec["repeats"]):
            t1 = time.perf_counter()
            emu.run_steps(steps)
            runs.append(time.perf_counter() - t1)
            done += steps
    counts = emu.compartment.spike_count.astype(int).tolist()
    json.dump({"steps": steps, "run_s": runs, "setup_s": setup, "total_steps": done,
               "spike_counts": counts}, sys.stdout)


if __name__ == "__main__":
    main()
