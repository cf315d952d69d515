"""The paper's five-compartment bursting neuron, built from the emulator's mechanisms.

Inp and AM are non-spiking children of CI through PASS (gate = AM, value = Inp): CI
integrates the input only while the astrocytic membrane AM is above threshold. S is
CI's parent through OR: it spikes every step CI is above threshold, although its own
v never reaches its own threshold. IN counts S's spikes (an integrator with threshold
256 = 5 spikes of 64) and its spike inhibits CI strongly, which ends the burst; CI's
slow current decay keeps it quiet for a while, then it climbs and bursts again.

(The CPG's own bursting neuron is built elsewhere; this is a test of the emulator.)
"""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.loihi import Emulator, Join, Network
from test_loihi_reference import RC, RefNet, ref_run

T = 400
PROBES = ["S.spikes", "IN.spikes", "CI.v", "CI.flag", "AM.flag", "S.v", "Inp.v", "Inp.u"]


def burster(drive=None, astro=None, rate_hz=None) -> Network:
    net = Network()
    net.add_compartment("S", decay_u=4096, decay_v=4096, vth_mant=2**17 - 1, join=Join("or", dendrites=("CI",)))
    net.add_compartment("CI", decay_u=300, decay_v=200, vth_mant=40, threshold="pass",
                        join=Join("pass", gate="AM", value="Inp"))
    net.add_compartment("Inp", decay_u=4096, decay_v=4096, vth_mant=2**17 - 1, threshold="pass")
    net.add_compartment("AM", decay_u=4096, decay_v=3000, vth_mant=1, threshold="pass")
    net.add_compartment("IN", decay_u=4096, decay_v=0, vth_mant=4)
    if rate_hz is None:
        net.add_input("drive", spikes=list(drive if drive is not None else range(1, T + 1)))
    else:
        net.add_input("drive", rate_hz=rate_hz, seed=5)
    net.add_input("astro", spikes=list(astro if astro is not None else range(1, T + 1)))
    net.add_synapse("drive", "Inp", 4)
    net.add_synapse("astro", "AM", 2)
    net.add_synapse("S", "IN", 1)
    net.add_synapse("IN", "CI", -100, exp=2)
    return net


def bursts(spike_steps: np.ndarray, gap: int = 20) -> list[list[int]]:
    """Group spike steps into bursts separated by more than ``gap`` quiet steps."""
    out: list[list[int]] = []
    for s in spike_steps.tolist():
        if out and s - out[-1][-1] <= gap:
            out[-1].append(s)
        else:
            out.append([s])
    return out


def run(net: Network, batch: int = 1, **kw):
    emu = Emulator(net, batch=batch, probes=PROBES, **kw)
    emu.run(T)
    return emu.probe_data(), emu


def check_bursting(d: dict[str, np.ndarray], b: int = 0, min_bursts: int = 2, strict: bool = True) -> list[list[int]]:
    s_steps = np.flatnonzero(d["S.spikes"][b]) + 1
    in_steps = np.flatnonzero(d["IN.spikes"][b]) + 1
    bs = bursts(s_steps)
    assert len(bs) >= min_bursts, bs
    for x in bs:
        assert len(x) >= 3, bs  # a burst, not a stray spike
    for prev, nxt in zip(bs, bs[1:]):
        assert nxt[0] - prev[-1] > 50, bs  # a quiet gap between bursts
    # IN's spikes end the bursts: each burst's last S spike is on a step IN spikes (or, with
    # a noisy drive, one step before it), IN spikes nowhere else, and the step after an IN
    # spike CI is below its threshold and S quiet for more than 50 steps.
    slack = 0 if strict else 1
    in_list = in_steps.tolist()
    for i in in_list:
        assert any(x[-1] <= i <= x[-1] + slack for x in bs), (in_steps, bs)
        if i < T:
            assert d["CI.flag"][b, i] == 0  # column i is step i + 1
            assert not d["S.spikes"][b, i : i + 50].any()
    for x in bs:
        if x[-1] < T - slack:
            assert any(x[-1] <= i <= x[-1] + slack for i in in_list), (x, in_steps)
    return bs


def test_bursts_stop_and_burst_again_under_regular_drive():
    d, emu = run(burster())
    bs = check_bursting(d, min_bursts=3)
    # S spikes exactly while CI is above threshold, its own v (0) below its own threshold
    assert np.array_equal(d["S.spikes"][0], d["CI.flag"][0])
    assert not d["S.v"].any()
    # Inp and AM never spike; S and IN do
    counts = emu.total_counts[0]
    assert counts[emu.index("Inp")] == 0 and counts[emu.index("AM")] == 0
    assert counts[emu.index("S")] == sum(len(x) for x in bs)
    assert counts[emu.index("IN")] == len([x for x in bs if x[-1] < T])
    # what PASS hands on enters CI's v; Inp's probed u stays its own synaptic current
    assert d["Inp.u"][0, 5] == 4 * 64 and d["Inp.v"][0, 5] == 4 * 64


def test_bursting_matches_the_pure_reference():
    rn = RefNet(
        comps={
            "S": RC(du=4096, dv=4096, vth=2**17 - 1, op="or", kids=("CI",)),
            "CI": RC(du=300, dv=200, vth=40, mode="pass", op="pass", gate="AM", value="Inp"),
            "Inp": RC(du=4096, dv=4096, vth=2**17 - 1, mode="pass"),
            "AM": RC(du=4096, dv=3000, vth=1, mode="pass"),
            "IN": RC(du=4096, dv=0, vth=4),
        },
        inputs={"drive": list(range(1, T + 1)), "astro": list(range(1, T + 1))},
        syns=[("drive", "Inp", 4, 0, 0), ("astro", "AM", 2, 0, 0), ("S", "IN", 1, 0, 0), ("IN", "CI", -100, 2, 0)],
    )
    exp = ref_run(rn, T)
    d, _ = run(burster())
    assert d["S.spikes"][0].tolist() == exp["S"]["spikes"]
    assert d["IN.spikes"][0].tolist() == exp["IN"]["spikes"]
    assert d["CI.v"][0].tolist() == exp["CI"]["v"]


def test_bursts_under_poisson_drive_in_every_copy():
    d, emu = run(burster(rate_hz=500.0), batch=4, seeds={"drive": [5, 6, 7, 8]})
    trains = [d["S.spikes"][b] for b in range(4)]
    for b in range(4):
        check_bursting(d, b, strict=False)
    assert not all(np.array_equal(trains[0], t) for t in trains[1:])  # the copies differ


def test_astrocyte_gate_closes_and_bursting_stops():
    # AM's input ends at step 200: AM drops below threshold, CI no longer integrates Inp
    d, _ = run(burster(astro=range(1, 200)))
    am_off = np.flatnonzero(d["AM.flag"][0] == 0) + 1
    assert am_off[am_off > 5].min() <= 205
    check_bursting(d, min_bursts=2)
    s_steps = np.flatnonzero(d["S.spikes"][0]) + 1
    assert s_steps.max() < 205


@pytest.mark.parametrize("astro", [[], None])
def test_no_gate_no_burst(astro):
    # without the astrocytic membrane above threshold nothing passes; with it, bursts
    d, _ = run(burster(astro=astro))
    if astro == []:
        assert not d["S.spikes"].any() and not d["CI.v"].any()
    else:
        assert d["S.spikes"].any()
