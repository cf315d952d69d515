"""Batch mode, SNIP epochs, serial vs parallel kernels, and the Poisson generator.

The Poisson generator is checked against an independent pure-Python SplitMix64 written
here from its published definition (Steele, Lea and Flood 2014 / Vigna): the uniform of
step t of an input with seed s is ``splitmix64(splitmix64(s) ^ t) >> 11`` (53 bits), and
the input spikes when it is below ``floor(rate_hz / 1000 * 2**53)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.loihi import Emulator, Join, Network

M64 = (1 << 64) - 1


def sm64(x: int) -> int:
    z = (x + 0x9E3779B97F4A7C15) & M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return z ^ (z >> 31)


def poisson_steps(seed: int, rate_hz: float, steps: int) -> list[int]:
    key = sm64(seed)
    thr = int(rate_hz / 1000.0 * float(1 << 53))
    return [t for t in range(1, steps + 1) if (sm64(key ^ t) >> 11) < thr]


def test_splitmix64_known_values():
    # the first outputs of the SplitMix64 generator seeded with 0 (state += golden, then mix)
    assert sm64(0) == 0xE220A8397B1DCDAF
    assert sm64(0x9E3779B97F4A7C15) == 0x6E789E6AA1B965F4


def poisson_net(rate=200.0, seed=3, extra=True) -> Network:
    """A Poisson input 'p' into a relay 'r' (spikes on the step after each input spike)
    and into a small tree, so that batch copies exercise joins and recurrence too."""
    net = Network()
    net.add_compartment("r", decay_u=4096, decay_v=4096, vth_mant=1)
    if extra:
        net.add_compartment("soma", decay_u=4096, decay_v=0, vth_mant=30, refractory=3,
                            join=Join("or", dendrites=("den",)))
        net.add_compartment("den", decay_u=1000, decay_v=500, vth_mant=20, threshold="pass")
        net.add_compartment("inh", decay_u=4096, decay_v=0, vth_mant=3)
        net.add_input("q", rate_hz=80.0, seed=11)
        net.add_synapse("q", "den", 30)
        net.add_synapse("r", ["den", "soma"], [12, 5], delay=1)
        net.add_synapse("soma", "inh", 1)
        net.add_synapse("inh", "den", -120, exp=1)
    net.add_input("p", rate_hz=rate, seed=seed)
    net.add_synapse("p", "r", 100)
    return net


PROBES = ["r.spikes", "r.u", "soma.v", "soma.u", "soma.spikes", "den.v", "den.flag", "inh.v"]


def test_poisson_train_matches_independent_splitmix64():
    for seed, rate in [(0, 50.0), (3, 200.0), (2**40 + 7, 731.5)]:
        net = poisson_net(rate, seed, extra=False)
        emu = Emulator(net, probes=["r.spikes"])
        emu.run(500)
        got = (np.flatnonzero(emu.probe_data()["r.spikes"][0]) + 1).tolist()
        assert got == [t + 1 for t in poisson_steps(seed, rate, 499)]


def test_poisson_rate_statistics():
    net = poisson_net(100.0, 1, extra=False)
    emu = Emulator(net, batch=4, seeds={"p": [1, 2, 3, 4]})
    n = 20_000
    emu.run(n)
    rate = emu.total_counts[:, emu.index("r")] / n  # a relay spike per input spike
    # p = 0.1; sd of the mean over 20k steps is 0.0021; allow ~5 sd
    assert np.all(np.abs(rate - 0.1) < 0.011), rate
    # and the pooled estimate tighter
    assert abs(rate.mean() - 0.1) < 0.006


def test_rate_zero_and_1000():
    for rate, expect in [(0.0, 0), (1000.0, 99)]:
        emu = Emulator(poisson_net(rate, 1, extra=False))
        emu.run(100)
        assert emu.total_counts[0, emu.index("r")] == expect  # relay lags the input one step


def test_batch_copies_have_independent_trains():
    emu = Emulator(poisson_net(), batch=6, probes=["r.spikes"], seeds={"p": [10, 11, 12, 13, 14, 15], "q": [1] * 6})
    emu.run(1000)
    tr = emu.probe_data()["r.spikes"]
    for a in range(6):
        for b in range(a + 1, 6):
            assert not np.array_equal(tr[a], tr[b])
            # independent: coincidences close to p*p*n = 0.04 * 1000 = 40
            both = int((tr[a] & tr[b]).sum())
            assert 15 < both < 75, (a, b, both)


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_copy_equals_the_network_run_alone_with_that_seed(parallel):
    seeds_p = [3, 77, 5, 1234]
    seeds_q = [11, 12, 99, 0]
    emu = Emulator(poisson_net(), batch=4, probes=PROBES, seeds={"p": seeds_p, "q": seeds_q}, parallel=parallel)
    emu.run(700)
    batch = emu.probe_data()
    for b in range(4):
        net = poisson_net(seed=seeds_p[b])
        net.inputs.pop("q")
        net.add_input("q", rate_hz=80.0, seed=seeds_q[b])
        alone = Emulator(net, probes=PROBES)
        alone.run(700)
        one = alone.probe_data()
        for p in PROBES:
            assert np.array_equal(batch[p][b], one[p][0]), (b, p)
        assert np.array_equal(emu.total_counts[b], alone.total_counts[0])
        assert np.array_equal(emu.u[b], alone.u[0]) and np.array_equal(emu.v[b], alone.v[0])


def test_default_seeds_are_input_seed_plus_copy_index():
    emu = Emulator(poisson_net(seed=3, extra=False), batch=3, probes=["r.spikes"])
    emu.run(300)
    tr = emu.probe_data()["r.spikes"]
    for b in range(3):
        alone = Emulator(poisson_net(seed=3 + b, extra=False), probes=["r.spikes"])
        alone.run(300)
        assert np.array_equal(tr[b], alone.probe_data()["r.spikes"][0])


def test_serial_and_parallel_kernels_agree():
    res = []
    for parallel in (False, True):
        emu = Emulator(poisson_net(), batch=16, probes=PROBES, parallel=parallel,
                       rates={"p": np.linspace(10, 500, 16)})
        emu.run(300)
        c = [emu.run_epoch(10) for _ in range(5)]
        res.append((emu.probe_data(), emu.total_counts.copy(), c, emu.u.copy(), emu.v.copy()))
    (d0, t0, c0, u0, v0), (d1, t1, c1, u1, v1) = res
    for p in PROBES:
        assert np.array_equal(d0[p], d1[p])
    assert np.array_equal(t0, t1) and np.array_equal(u0, u1) and np.array_equal(v0, v1)
    assert all(np.array_equal(a, b) for a, b in zip(c0, c1))


def test_epochs_give_the_same_state_and_counts_as_one_long_run():
    a = Emulator(poisson_net(), batch=3, probes=PROBES)
    b = Emulator(poisson_net(), batch=3, probes=PROBES)
    a.run(600)
    epochs = [b.run_epoch(10) for _ in range(60)]
    assert a.t == b.t == 600
    assert np.array_equal(a.u, b.u) and np.array_equal(a.v, b.v)
    assert np.array_equal(a.total_counts, b.total_counts)
    assert np.array_equal(sum(epochs), a.total_counts)
    da, db = a.probe_data(), b.probe_data()
    for p in PROBES:
        assert np.array_equal(da[p], db[p])
        assert da[p].shape == (3, 600)
    # uneven splits too, with a delayed synapse in flight across the boundaries
    c = Emulator(poisson_net(), batch=3, probes=PROBES)
    for n in (1, 7, 0, 13, 250, 329):
        c.run(n)
    assert np.array_equal(c.v, a.v) and np.array_equal(c.total_counts, a.total_counts)


def test_a_long_run_given_to_the_kernel_in_pieces_is_one_run():
    """`Emulator.run` hands a run longer than RUN_PIECE to the kernel in pieces (so Ctrl-C is
    seen between them): the state, counts and probe traces are those of epochs of any length."""
    from astrocpg.loihi.emulator import RUN_PIECE

    n = 2 * RUN_PIECE + 7
    a = Emulator(poisson_net(), batch=2, probes=PROBES)
    b = Emulator(poisson_net(), batch=2, probes=PROBES)
    a.run(np.int64(n))
    for k in (RUN_PIECE - 3, 1000, n - RUN_PIECE - 997):
        b._step(k, b.total_counts)  # one kernel call each, none split
    assert a.t == b.t == n
    assert np.array_equal(a.u, b.u) and np.array_equal(a.v, b.v) and np.array_equal(a.total_counts, b.total_counts)
    da, db = a.probe_data(), b.probe_data()
    assert all(np.array_equal(da[p], db[p]) and da[p].shape == (2, n) for p in PROBES)


def test_run_epoch_counts_equal_probe_spike_sums():
    emu = Emulator(poisson_net(), batch=2, probes=["r.spikes", "soma.spikes", "inh.spikes"])
    for k in range(30):
        counts = emu.run_epoch(10)
        assert counts.shape == (2, emu.net.n) and np.issubdtype(counts.dtype, np.integer)
        d = emu.probe_data()
        for n in ("r", "soma", "inh"):
            assert np.array_equal(counts[:, emu.index(n)], d[f"{n}.spikes"][:, -10:].sum(axis=1)), (k, n)
    assert emu.total_counts[:, emu.index("soma")].sum() > 0


def test_set_rate_takes_effect_from_the_next_step():
    emu = Emulator(poisson_net(0.0, 1, extra=False), batch=2, probes=["r.spikes"])
    assert emu.run_epoch(50).sum() == 0
    emu.set_rate("p", 1000.0)  # spikes every step from step 51: the relay from 52
    c = emu.run_epoch(10)
    assert c[:, emu.index("r")].tolist() == [9, 9]
    emu.set_rate("p", [0.0, 1000.0])  # per copy
    c = emu.run_epoch(10)
    # copy 0: the one in flight from step 60 arrives at 61, then silence; copy 1: every step
    assert c[:, emu.index("r")].tolist() == [1, 10]
    assert emu.rates("p").tolist() == [0.0, 1000.0]


def test_explicit_spikes_per_copy():
    net = Network()
    net.add_compartment("r", decay_u=4096, decay_v=4096, vth_mant=1)
    net.add_input("s", spikes=[1])
    net.add_synapse("s", "r", 100)
    emu = Emulator(net, batch=3, probes=["r.spikes"], spikes={"s": [[2, 5], [], [9]]})
    emu.run(10)
    tr = emu.probe_data()["r.spikes"]
    assert (np.flatnonzero(tr[0]) + 1).tolist() == [3, 6]
    assert not tr[1].any()
    assert (np.flatnonzero(tr[2]) + 1).tolist() == [10]


def test_reset_rewinds_everything():
    emu = Emulator(poisson_net(), batch=2, probes=PROBES)
    emu.run(200)
    first = {k: v.copy() for k, v in emu.probe_data().items()}
    counts = emu.total_counts.copy()
    emu.reset()
    assert emu.t == 0 and emu.probe_data()["r.spikes"].shape == (2, 0)
    emu.run(200)
    for p in PROBES:
        assert np.array_equal(emu.probe_data()[p], first[p])
    assert np.array_equal(emu.total_counts, counts)


def test_zero_steps_is_a_no_op():
    emu = Emulator(poisson_net(), probes=["r.v"])
    emu.run(0)
    assert emu.t == 0 and emu.run_epoch(0).sum() == 0
    assert emu.probe_data()["r.v"].shape == (1, 0)
