"""Brian2 on the benchmark network (run by .venv-oracles/brian2/bin/python).

Usage: brian2_bench.py TARGET < spec.json, TARGET "cpp_build" or "numpy".
A float (not bit-accurate) current-based LIF with the same size, connectivity,
decays and input train; its spike counts only show that it is active.
cpp_build generates and compiles the cpp_standalone program for spec["steps"] steps
and prints its directory (benchmarks/emulator.py runs the binary once per round and
reads the binary's own main-loop time from results/last_run_info.txt). numpy runs a
short first run() (code generation, excluded), a 1,000-step calibration, then
spec["repeats"] timed run() calls of at least spec["min_s"] seconds each.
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
    t0 = time.perf_counter()
    import brian2 as b2

    b2.prefs.logging.console_log_level = "WARNING"
    b2.defaultclock.dt = 1 * b2.ms
    if target == "cpp_build":
        # Code generation and compilation only; benchmarks/emulator.py runs the binary
        # itself, once per round, and reads the binary's own main-loop time.
        steps = spec["steps"]
        d = tempfile.mkdtemp(prefix="astrocpg_brian2_")
        b2.set_device("cpp_standalone", directory=d, build_on_run=False)
        net, M = build(spec, b2, steps)
        net.run(steps * b2.ms)
        b2.device.build(directory=d, compile=True, run=False)
        out = {"steps": steps, "setup_s": time.perf_counter() - t0, "directory": d}
    elif target == "numpy":
        b2.prefs.codegen.target = "numpy"
        max_steps = spec["max_steps"]
        net, M = build(spec, b2, max_steps)
        net.run(20 * b2.ms)  # code generation, excluded
        out = {"setup_s": time.perf_counter() - t0}
        done = 20
        # calibrate: a chunk of at least min_s seconds of work
        t1 = time.perf_counter()
        net.run(1000 * b2.ms)
        done += 1000
        rate = 1000 / (time.perf_counter() - t1)
        steps = max(spec["steps"], int(2.0 * spec["min_s"] * rate))
        steps = min(steps, (max_steps - done) // spec["repeats"])
        runs = []
        for _ in range(spec["repeats"]):
            t1 = time.perf_counter()
            net.run(steps * b2.ms)
            runs.append(time.perf_counter() - t1)
            done += steps
        out.update(steps=steps, run_s=runs, total_steps=done,
                   spike_counts=np.asarray(M.count[:]).astype(int).tolist())
    else:
        raise SystemExit(f"unknown target {target!r}")
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
