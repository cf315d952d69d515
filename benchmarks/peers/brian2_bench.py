"""Brian2 on the benchmark network (run by .venv-oracles/brian2/bin/python).

Usage: brian2_bench.py TARGET < spec.json, TARGET "cpp_standalone" or "numpy".
A float (not bit-accurate) current-based LIF with the same size, connectivity,
decays and input train; its spike counts only show that it is active. Timing:
cpp_standalone reports the binary's own main-loop time (code generation and
compilation reported separately as set-up); numpy times a second run() call after a
short first one that does the code generation.
"""
import json
import sys
import tempfile
import time

import numpy as np


def build(spec, b2, steps):
    ms = b2.ms
    n = spec["n"]
    fu, fv = spec["decay_u"] / 4096.0, spec["decay_v"] / 4096.0
    eqs = """
    du/dt = -fu * u / (1*ms) : 1
    dv/dt = (-fv * v + u + bias) / (1*ms) : 1
    bias : 1
    """
    G = b2.NeuronGroup(n, eqs, threshold="v > vth", reset="v = 0", method="euler",
                       namespace={"fu": fu, "fv": fv, "vth": float(spec["vth_mant"] << 6)})
    G.bias = np.array([b << spec["bias_exp"] for b in spec["bias_mant"]], dtype=float)

    def wint(m, e):
        return float(m << (6 + e) if e >= 0 else (m >> -e) << 6)

    pre = np.array([s[0] for s in spec["synapses"]])
    post = np.array([s[1] for s in spec["synapses"]])
    S = b2.Synapses(G, G, "w : 1", on_pre="u_post += w")
    S.connect(i=pre, j=post)
    S.w = np.array([wint(s[2], s[3]) for s in spec["synapses"]])
    times = np.array([t for t in spec["input_spikes"] if t <= steps], dtype=float)
    # Brian's step k (0-based) at time k*dt; astrocpg's step t -> Brian time (t - 1) ms
    P = b2.SpikeGeneratorGroup(1, np.zeros(len(times), dtype=int), (times - 1) * ms)
    Sin = b2.Synapses(P, G, "w : 1", on_pre="u_post += w")
    Sin.connect(i=np.zeros(len(spec["input_targets"]), dtype=int),
                j=np.array([p for p, _, _ in spec["input_targets"]]))
    Sin.w = np.array([wint(w, e) for _, w, e in spec["input_targets"]])
    M = b2.SpikeMonitor(G, record=False)
    # an explicit Network that holds every object (the magic network only keeps weak references)
    return b2.Network(G, S, P, Sin, M), M


def main():
    target = sys.argv[1]
    spec = json.load(sys.stdin)
    steps = spec["steps"]
    t0 = time.perf_counter()
    import brian2 as b2

    b2.prefs.logging.console_log_level = "WARNING"
    b2.defaultclock.dt = 1 * b2.ms
    out = {"steps": steps}
    if target == "cpp_standalone":
        d = tempfile.mkdtemp(prefix="astrocpg_brian2_")
        b2.set_device("cpp_standalone", directory=d, build_on_run=False)
        net, M = build(spec, b2, steps)
        net.run(steps * b2.ms)
        b2.device.build(directory=d, compile=True, run=False)
        out["setup_s"] = time.perf_counter() - t0
        t1 = time.perf_counter()
        b2.device.run(directory=d, with_output=False, run_args=[])
        out["binary_wall_s"] = time.perf_counter() - t1
        out["run_s"] = float(b2.device._last_run_time)
        out["spike_counts"] = np.asarray(M.count[:]).astype(int).tolist()
    elif target == "numpy":
        b2.prefs.codegen.target = "numpy"
        net, M = build(spec, b2, steps + 20)
        net.run(20 * b2.ms)  # code generation, excluded
        out["setup_s"] = time.perf_counter() - t0
        t1 = time.perf_counter()
        net.run(steps * b2.ms)
        out["run_s"] = time.perf_counter() - t1
        out["spike_counts"] = np.asarray(M.count[:]).astype(int).tolist()
    else:
        raise SystemExit(f"unknown target {target!r}")
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
