"""Emulator benchmark: one small network in astrocpg and in its peers, side by side.

The network (`network_spec`): 64 LIF compartments with one set of decays and
threshold, per-compartment biases, 68 random recurrent synapses (seeded, even
weight mantissas, no duplicate pairs) and one Poisson input at 40 Hz onto 8
compartments. astrocpg runs 60,000 steps; the slower peers fewer (steps/s is what is
compared). Each peer runs in its own virtual environment (scripts/setup_oracles.sh)
through a script in benchmarks/peers/, gets the identical input spike train (drawn
by astrocpg's Poisson generator), and reports its own run time without set-up or
compilation (reported separately).

The bit-accurate peers (nengo-loihi's emulator, Lava fixed_pt) must also produce
the same spike counts as astrocpg over the steps they ran: the table says so.
Brian2 is a float LIF of the same shape (not bit-accurate): a speed reference only.

Usage: python benchmarks/emulator.py [--quick] [--out benchmarks/results/emulator.md]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PEERS = Path(__file__).resolve().parent / "peers"
VENVS = REPO / ".venv-oracles"

N = 64
N_SYN = 68
RATE_HZ = 40.0
INPUT_SEED = 3
REGISTERS = dict(decay_u=410, decay_v=205, vth_mant=400, bias_exp=0, refractory=1)


def network_spec(seed: int = 1, max_steps: int = 60_000) -> dict:
    """The benchmark network as plain data (what the peer scripts read)."""
    from astrocpg.loihi.kernel import poisson_train_reference

    rng = np.random.default_rng(seed)
    pairs: set[tuple[int, int]] = set()
    while len(pairs) < N_SYN:
        a, b = (int(x) for x in rng.integers(0, N, 2))
        if a != b:
            pairs.add((a, b))
    synapses = [[a, b, 2 * int(rng.integers(-20, 31)), 0] for a, b in sorted(pairs)]
    targets = [int(x) for x in rng.choice(N, 8, replace=False)]
    train = poisson_train_reference(INPUT_SEED, RATE_HZ, np.arange(1, max_steps + 1))
    return dict(
        n=N, **REGISTERS,
        bias_mant=[int(x) for x in rng.integers(0, 1401, N)],
        synapses=synapses,
        input_targets=[[t, 254, 0] for t in targets],
        input_spikes=[int(t) for t in np.nonzero(train)[0] + 1],
    )


def astrocpg_network(spec: dict, poisson: bool = True):
    from astrocpg.loihi import Network

    net = Network()
    for i in range(spec["n"]):
        net.add_compartment(
            f"n{i}", decay_u=spec["decay_u"], decay_v=spec["decay_v"], vth_mant=spec["vth_mant"],
            bias_mant=spec["bias_mant"][i], bias_exp=spec["bias_exp"], refractory=spec["refractory"],
        )
    if poisson:
        net.add_input("drive", rate_hz=RATE_HZ, seed=INPUT_SEED)
    else:
        net.add_input("drive", spikes=spec["input_spikes"])
    net.add_synapse("drive", [f"n{p}" for p, _, _ in spec["input_targets"]],
                    [w for _, w, _ in spec["input_targets"]], exp=spec["input_targets"][0][2])
    for pre, post, w, e in spec["synapses"]:
        net.add_synapse(f"n{pre}", f"n{post}", w, exp=e)
    return net


def astrocpg_counts(spec: dict, steps: int) -> list[int]:
    """Spike counts per compartment (in n0..n63 order) over ``steps`` steps."""
    from astrocpg.loihi import Emulator

    emu = Emulator(astrocpg_network(spec, poisson=False))
    emu.run(steps)
    order = [emu.index(f"n{i}") for i in range(spec["n"])]
    return [int(x) for x in emu.total_counts[0, order]]


def bench_astrocpg(spec: dict, steps: int, repeats: int = 3) -> dict:
    from astrocpg.loihi import Emulator

    net = astrocpg_network(spec)
    t0 = time.perf_counter()
    Emulator(net).run(10)  # numba compile (or cache load), excluded
    setup = time.perf_counter() - t0
    best = float("inf")
    for _ in range(repeats):
        emu = Emulator(net)
        t1 = time.perf_counter()
        emu.run(steps)
        best = min(best, time.perf_counter() - t1)
    order = [emu.index(f"n{i}") for i in range(spec["n"])]
    counts = [int(x) for x in emu.total_counts[0, order]]
    return dict(steps=steps, run_s=best, setup_s=setup, spike_counts=counts)


def bench_batch(spec: dict, batch: int, steps: int) -> dict:
    from astrocpg.loihi import Emulator

    net = astrocpg_network(spec)
    t0 = time.perf_counter()
    Emulator(net, batch=16).run(10)  # the parallel kernel's compile, excluded
    setup = time.perf_counter() - t0
    emu = Emulator(net, batch=batch)
    t1 = time.perf_counter()
    emu.run(steps)
    run = time.perf_counter() - t1
    return dict(steps=steps, batch=batch, run_s=run, setup_s=setup,
                updates_per_s=batch * spec["n"] * steps / run,
                spikes=int(emu.total_counts.sum()))


def run_peer(venv: str, script: str, spec: dict, steps: int, *args: str) -> dict:
    py = VENVS / venv / "bin" / "python"
    if not py.exists():
        return {"error": f"not installed (run scripts/setup_oracles.sh; {venv} venv missing)"}
    payload = json.dumps(dict(spec, steps=steps))
    try:
        p = subprocess.run([str(py), str(PEERS / script), *args], input=payload,
                           capture_output=True, text=True, timeout=3600)
    except subprocess.TimeoutExpired:
        return {"error": "timed out"}
    if p.returncode != 0:
        return {"error": f"failed: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}"}
    return json.loads(p.stdout.strip().splitlines()[-1])


def fmt(x: float) -> str:
    if x >= 100:
        return f"{x:,.0f}"
    if x >= 1:
        return f"{x:.1f}"
    return f"{x:.3g}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=60_000)
    ap.add_argument("--nengo-steps", type=int, default=10_000)
    ap.add_argument("--lava-steps", type=int, default=3_000)
    ap.add_argument("--brian2-numpy-steps", type=int, default=20_000)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--batch-steps", type=int, default=2_000)
    ap.add_argument("--skip", nargs="*", default=[], help="any of: nengo lava brian2")
    ap.add_argument("--quick", action="store_true", help="fewer steps everywhere")
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results" / "emulator.md")
    a = ap.parse_args(argv)
    if a.quick:
        a.nengo_steps, a.lava_steps, a.brian2_numpy_steps, a.batch_steps = 2000, 500, 5000, 300

    spec = network_spec(max_steps=max(a.steps, a.nengo_steps, a.lava_steps + 10))
    print(f"network: {spec['n']} compartments, {len(spec['synapses'])} synapses, "
          f"Poisson {RATE_HZ:g} Hz onto {len(spec['input_targets'])}; "
          f"{sum(t <= a.steps for t in spec['input_spikes'])} input spikes in {a.steps} steps",
          flush=True)

    rows: list[dict] = []
    print("astrocpg (single network) ...", flush=True)
    ours = bench_astrocpg(spec, a.steps)
    # the Poisson input equals the explicit train the peers get
    same_train = ours["spike_counts"] == astrocpg_counts(spec, a.steps)
    rows.append(dict(name="astrocpg (numba, serial)", **ours,
                     exact="yes (Poisson = explicit train)" if same_train else "NO: Poisson train differs"))

    peers = [
        ("nengo", "nengo-loihi 1.1 emulator", "nengo_bench.py", a.nengo_steps, (), True),
        ("lava", "Lava 0.10 fixed_pt (Loihi1SimCfg)", "lava_bench.py", a.lava_steps, (), True),
        ("brian2", "Brian2 cpp_standalone", "brian2_bench.py", a.steps, ("cpp_standalone",), False),
        ("brian2", "Brian2 numpy", "brian2_bench.py", a.brian2_numpy_steps, ("numpy",), False),
    ]
    for key, name, script, steps, args, exact in peers:
        if key in a.skip:
            continue
        print(f"{name} ({steps} steps) ...", flush=True)
        r = run_peer(key if key != "brian2" else "brian2", script, spec, steps, *args)
        row = dict(name=name, **r)
        if "error" not in r and exact:
            total = r["steps"] + r.get("warmup_steps", 0)
            same = r["spike_counts"] == astrocpg_counts(spec, total)
            row["exact"] = f"{'yes' if same else 'NO'} (counts over {total} steps)"
        elif "error" not in r:
            row["exact"] = "n/a (float model)"
        rows.append(row)

    print(f"astrocpg batch of {a.batch} ...", flush=True)
    batch = bench_batch(spec, a.batch, a.batch_steps)

    base = ours["steps"] / ours["run_s"]
    lines = [
        "# Emulator benchmark",
        "",
        f"{spec['n']} LIF compartments, {len(spec['synapses'])} random synapses, one Poisson input "
        f"at {RATE_HZ:g} Hz; 1 step = 1 ms. Run times exclude set-up/compilation (own column). "
        f"Machine: {os.cpu_count()} CPUs. Figures from one run, side by side.",
        "",
        "| simulator | steps run | steps/s | peer / astrocpg | astrocpg / peer | set-up s | spikes | bit-exact vs astrocpg |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['name']} | - | - | - | - | - | - | {r['error']} |")
            continue
        sps = r["steps"] / r["run_s"]
        lines.append(
            f"| {r['name']} | {r['steps']:,} | {fmt(sps)} | {sps / base:.3g} | {base / sps:.3g} | "
            f"{r['setup_s']:.1f} | {sum(r['spike_counts']):,} | {r.get('exact', '')} |"
        )
    single_updates = base * spec["n"]
    lines += [
        "",
        f"astrocpg batch mode: {batch['batch']:,} copies x {spec['n']} compartments x "
        f"{batch['steps']:,} steps in {batch['run_s']:.2f} s = "
        f"**{batch['updates_per_s']:.3g} compartment updates/s** "
        f"(single network: {single_updates:.3g}/s; {batch['updates_per_s'] / single_updates:.1f}x), "
        f"{batch['spikes']:,} spikes.",
        "",
        f"Targets: >= 1e6 steps/s single network ({'met' if base >= 1e6 else 'NOT met'}: {base:.3g}); "
        f">= 1e8 compartment updates/s batched "
        f"({'met' if batch['updates_per_s'] >= 1e8 else 'NOT met'}: {batch['updates_per_s']:.3g}).",
    ]
    text = "\n".join(lines) + "\n"
    print()
    print(text)
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(text)
        print(f"written to {a.out.relative_to(REPO) if a.out.is_relative_to(REPO) else a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
