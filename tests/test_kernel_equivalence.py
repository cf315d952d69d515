"""The kernel against the kernel as it was before issue 13 (tests/reference_kernel.py).

The rewrite for speed must change nothing but the speed: on random networks (trees
of every join op, pass and spike compartments, delays up to the maximum, Poisson and
explicit inputs, clipping, wrap-around of the input and current registers, long
refractory periods) every probe trace, the spike counts and the final state of the
library's Emulator equal the reference's, in batch mode (serial and parallel
kernels), with the run split into uneven pieces and through `run_epoch`; also the
paper's CPG and the benchmark's LIF network, and compiled registers changed on a
live emulator between calls.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from reference_kernel import ReferenceEmulator

from astrocpg.cpg.hexapod import SENSORY, build_cpg
from astrocpg.loihi import CompiledNetwork, Emulator, Join, Network, compile_network
from astrocpg.loihi.compile import C_VMAX, C_VTH

OPS = ("add", "pass", "block", "or", "and")


def random_network(seed: int) -> Network:
    """A random network: a forest of binary trees, recurrent synapses, mixed inputs."""
    rng = np.random.default_rng(seed)
    net = Network()
    n = int(rng.integers(2, 40))
    free: list[str] = []  # compartments without a parent yet
    big = rng.random() < 0.3  # large weights and biases: registers wrap around
    for i in range(n):
        name = f"c{i}"
        regs = dict(
            decay_u=int(rng.choice([0, 4096, int(rng.integers(0, 4097))])),
            decay_v=int(rng.choice([0, 4096, int(rng.integers(0, 4097))])),
            vth_mant=int(rng.integers(0, 4000 if not big else 131072)),
            bias_mant=int(rng.integers(-300, 300)) if not big else int(rng.integers(-4096, 4096)),
            bias_exp=int(rng.integers(0, 8 if big else 3)),
            refractory=int(rng.choice([1, 1, 2, int(rng.integers(1, 64))])),
            threshold=str(rng.choice(["spike", "pass"], p=[0.6, 0.4])),
        )
        if rng.random() < 0.25:
            regs["vmin"] = -int(rng.integers(0, 2**23))
            regs["vmax"] = int(rng.integers(0, 2**23))
        join = None
        if free and rng.random() < 0.5:
            op = str(rng.choice(OPS))
            k = 2 if op in ("pass", "block") else int(rng.integers(1, 3))
            if len(free) >= k:
                kids = [free.pop(int(rng.integers(0, len(free)))) for _ in range(k)]
                join = (
                    Join(op, gate=kids[0], value=kids[1])
                    if op in ("pass", "block")
                    else Join(op, dendrites=tuple(kids))
                )
        net.add_compartment(name, join=join, **regs)
        free.append(name)
    names = list(net.compartments)
    inputs = []
    for j in range(int(rng.integers(0, 4))):
        iname = f"in{j}"
        if rng.random() < 0.6:
            net.add_input(iname, rate_hz=float(rng.choice([0.0, 1000.0, rng.uniform(0, 600)])),
                          seed=int(rng.integers(0, 2**63)))
        else:
            steps = sorted({int(x) for x in rng.integers(1, 3000, int(rng.integers(0, 200)))})
            net.add_input(iname, spikes=steps)
        inputs.append(iname)
    for _ in range(int(rng.integers(0, 3 * n + 4))):
        pre = str(rng.choice(names + inputs)) if inputs else str(rng.choice(names))
        posts = list({str(x) for x in rng.choice(names, int(rng.integers(1, 4)))})
        w = [int(rng.integers(-255, 256)) for _ in posts]
        delay = int(rng.choice([0, 0, 1, int(rng.integers(0, 63))]))
        net.add_synapse(pre, posts, w, exp=int(rng.integers(-8, 8) if big else rng.integers(-2, 4)), delay=delay)
    return net


def all_probes(net: Network | CompiledNetwork) -> list[str]:
    names = net.names if isinstance(net, CompiledNetwork) else list(net.compartments)
    return [f"{n}.{k}" for n in names for k in ("u", "v", "spikes", "flag")]


def assert_same(a: Emulator, r: ReferenceEmulator, what: str) -> None:
    pa, pr = a.probe_data(), r.probe_data()
    assert pa.keys() == pr.keys()
    for k in pa:
        assert np.array_equal(pa[k], pr[k]), f"{what}: probe {k} differs"
    assert np.array_equal(a.total_counts, r.total_counts), f"{what}: spike counts differ"
    assert np.array_equal(a.u, r.u) and np.array_equal(a.v, r.v), f"{what}: final state differs"
    assert a.t == r.t


def run_both(net, batch, pieces, parallel=None, **kw) -> tuple[Emulator, ReferenceEmulator]:
    probes = all_probes(net)
    a = Emulator(net, batch=batch, probes=probes, parallel=parallel, **kw)
    r = ReferenceEmulator(net, batch=batch, probes=probes, parallel=parallel, **kw)
    for i, n in enumerate(pieces):
        if i % 2:
            ca, cr = a.run_epoch(n), r.run_epoch(n)
            assert np.array_equal(ca, cr)
        else:
            a.run(n)
            r.run(n)
    return a, r


@pytest.mark.parametrize("seed", range(60))
def test_random_networks_serial_and_parallel(seed):
    net = random_network(seed)
    rng = np.random.default_rng(1000 + seed)
    pieces = [int(x) for x in rng.integers(0, 400, 6)] + [1, 0, 1500]
    batch = int(rng.integers(1, 5))
    for parallel in (False, True):
        a, r = run_both(net, batch, pieces, parallel=parallel)
        assert_same(a, r, f"seed {seed}, batch {batch}, parallel={parallel}")


@pytest.mark.parametrize("seed", range(6))
def test_random_networks_batch_per_copy_inputs(seed):
    """A batch of 9 (the parallel kernel by default) with per-copy seeds, rates and spikes."""
    net = random_network(500 + seed)
    rng = np.random.default_rng(seed)
    B = 9
    kw: dict = {"seeds": {}, "rates": {}, "spikes": {}}
    for name, inp in net.inputs.items():
        if inp.poisson:
            kw["seeds"][name] = [int(x) for x in rng.integers(0, 2**63, B)]
            kw["rates"][name] = [float(x) for x in rng.uniform(0, 800, B)]
        else:
            kw["spikes"][name] = [sorted({int(x) for x in rng.integers(1, 2500, 50)}) for _ in range(B)]
    a, r = run_both(net, B, [700, 33, 1800], **kw)
    assert_same(a, r, f"batch seed {seed}")
    # set_rate between calls
    for name, inp in net.inputs.items():
        if inp.poisson:
            a.set_rate(name, 300.0)
            r.set_rate(name, 300.0)
    a.run(500)
    r.run(500)
    assert_same(a, r, f"batch seed {seed} after set_rate")


def test_cpg_network_bit_identical():
    net, _ = build_cpg(rate_hz=40.0, seed=3)
    seeds = {SENSORY: [3, 4, 5]}
    a, r = run_both(net, 3, [5000, 10, 4990], seeds=seeds)
    assert_same(a, r, "CPG at 40 Hz")
    assert a.total_counts.sum() > 0


def test_benchmark_lif_network_bit_identical():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import emulator as bench  # benchmarks/emulator.py

    net = bench.lif_network(bench.network_spec(max_steps=6000))
    a, r = run_both(net, 2, [3000, 3000])
    assert_same(a, r, "benchmark LIF network")
    assert a.total_counts.sum() > 0


def test_registers_changed_on_a_live_emulator():
    """The kernels read the compiled arrays at every call: a register changed between
    calls (as a fault injector does) acts from the next call on, in both alike."""
    net, _ = build_cpg(rate_hz=45.0, seed=1)
    c = compile_network(net)
    probes = all_probes(c)
    a = Emulator(c, batch=2, probes=probes)
    r = ReferenceEmulator(c, batch=2, probes=probes)
    a.run(3000)
    r.run(3000)
    cp = c.cparams.copy()
    for name in ("BN_L.S", "F_C_LF"):
        cp[c.index(name), C_VTH] = 2**23 - 1  # silenced: never above threshold
    cp[c.index("BN_R.CI"), C_VMAX] = 0
    a.net = dataclasses.replace(c, cparams=cp)
    r.net = dataclasses.replace(c, cparams=cp)
    a.run(3000)
    r.run(3000)
    assert_same(a, r, "registers changed at step 3000")


@pytest.mark.parametrize("vth", [2**23, 2**31 + 5, 2**62])
def test_threshold_beyond_32_bits_never_fires(vth):
    """The kernel holds registers in 32 bits; a threshold above any 24-bit voltage (how a
    fault silences a compartment) is saturated, so it still means "never fires", as in
    the 64-bit reference kernel."""
    net, _ = build_cpg(rate_hz=45.0, seed=2)
    c = compile_network(net)
    cp = c.cparams.copy()
    silenced = [c.index(n) for n in ("F_C_LF", "F_T_RM", "F_T_LF")]  # no OR join: nothing else fires them
    cp[silenced, C_VTH] = vth
    c2 = dataclasses.replace(c, cparams=cp)
    probes = all_probes(c2)
    a, r = Emulator(c2, probes=probes), ReferenceEmulator(c2, probes=probes)
    a.run(4000)
    r.run(4000)
    assert_same(a, r, f"thresholds at {vth}")
    assert a.total_counts[0, silenced].sum() == 0 and a.total_counts.sum() > 0
