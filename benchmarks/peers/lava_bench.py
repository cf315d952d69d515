"""Lava 0.10.0 bit-accurate (Loihi1SimCfg fixed_pt) on the benchmark network.

Run by .venv-oracles/lava/bin/python. Reads the network description as JSON on
stdin, writes {"steps", "run_s" (one per repeat), "setup_s", "total_steps",
"spike_counts"} on stdout. The first run call (a few steps: process start-up, channel
set-up) is timed as set-up; a 100-step calibration run follows, then spec["repeats"]
timed runs of at least spec["min_s"] seconds of work each (counts over all steps). Lava's LIF has one du, dv and
vth per process (the benchmark network is homogeneous in them) and no refractory
period (the benchmark uses refractory 1). Weights are even mantissas of one
exponent, so Lava's mixed-sign LSB truncation changes nothing.
"""
import json
import sys
import time

import numpy as np


def main():
    spec = json.load(sys.stdin)
    t0 = time.perf_counter()
    from lava.magma.core.run_configs import Loihi1SimCfg
    from lava.magma.core.run_conditions import RunSteps
    from lava.proc.dense.process import Dense
    from lava.proc.io.source import RingBuffer
    from lava.proc.lif.process import LIF
    from lava.proc.monitor.process import Monitor

    n, warm = spec["n"], spec.get("warmup_steps", 5)
    total = spec["max_steps"]
    exps = {e for *_, e in spec["synapses"]} | {e for *_, e in spec["input_targets"]}
    assert len(exps) == 1 and spec["refractory"] == 1 and spec["bias_exp"] == 0, "see docstring"
    (exp,) = exps
    lif = LIF(shape=(n,), du=spec["decay_u"] - 1, dv=spec["decay_v"], vth=spec["vth_mant"],
              bias_mant=np.array(spec["bias_mant"]), bias_exp=0)
    W = np.zeros((n, n), dtype=np.int32)
    for pre, post, w, _ in spec["synapses"]:
        W[post, pre] += w
    rec = Dense(weights=W, weight_exp=exp, num_weight_bits=8)
    lif.s_out.connect(rec.s_in)
    rec.a_out.connect(lif.a_in)
    data = np.zeros((1, total), dtype=np.int32)
    for t in spec["input_spikes"]:
        if t <= total:
            data[0, t - 1] = 1
    src = RingBuffer(data=data)
    Win = np.zeros((n, 1), dtype=np.int32)
    for post, w, _ in spec["input_targets"]:
        Win[post, 0] += w
    din = Dense(weights=Win, weight_exp=exp, num_weight_bits=8)
    src.s_out.connect(din.s_in)
    din.a_out.connect(lif.a_in)
    mon = Monitor()
    mon.probe(lif.s_out, total)
    cfg = Loihi1SimCfg(select_tag="fixed_pt")
    lif.run(condition=RunSteps(num_steps=warm), run_cfg=cfg)
    setup = time.perf_counter() - t0
    t1 = time.perf_counter()
    lif.run(condition=RunSteps(num_steps=100), run_cfg=cfg)
    done = warm + 100
    rate = 100 / (time.perf_counter() - t1)
    steps = max(spec["steps"], int(2.0 * spec["min_s"] * rate))
    steps = min(steps, (total - done) // spec["repeats"])
    runs = []
    for _ in range(spec["repeats"]):
        t1 = time.perf_counter()
        lif.run(condition=RunSteps(num_steps=steps), run_cfg=cfg)
        runs.append(time.perf_counter() - t1)
        done += steps
    s = np.asarray(mon.get_data()[lif.name]["s_out"]).reshape(total, n)[:done]
    lif.stop()
    json.dump({"steps": steps, "run_s": runs, "setup_s": setup, "total_steps": done,
               "spike_counts": s.sum(axis=0).astype(int).tolist()}, sys.stdout)


if __name__ == "__main__":
    main()
