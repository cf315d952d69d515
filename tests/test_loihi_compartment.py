"""One compartment against traces computed by hand (and by the pure reference).

Every expected integer below was worked out on paper from the spec formulas; the
comments show the arithmetic. Property tests compare against the independent
reference in test_loihi_reference.py.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from astrocpg.loihi import Emulator, Network
from test_loihi_reference import RC, RefNet, ref_decay, ref_run, ref_wrap

BIG_VTH = 2**17 - 1  # largest threshold mantissa: vth = 8388544


def run1(steps: int, probes=("a.u", "a.v", "a.spikes"), inputs=(), **regs):
    """One compartment 'a'; inputs = [(name, spike_steps, weight, exp, delay)]."""
    net = Network()
    net.add_compartment("a", **regs)
    for name, spikes, w, e, d in inputs:
        net.add_input(name, spikes=spikes)
        net.add_synapse(name, "a", w, exp=e, delay=d)
    emu = Emulator(net, probes=list(probes))
    emu.run(steps)
    data = emu.probe_data()
    return {p.split(".")[1]: data[p][0].tolist() for p in probes}


# --- decays --------------------------------------------------------------------------
def test_current_decay_truncates_toward_zero_for_negative_u():
    # weight -1 -> -64 arrives at step 2; then u <- -((|u| * 3096) >> 12)
    #   64*3096 = 198144 -> 48.375 -> 48 ; 48 -> 36.28 -> 36 ; 36 -> 27.2 -> 27 ; 27 -> 20.4 -> 20
    # (flooring would give -49, -37, ...)
    r = run1(7, decay_u=1000, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1], -1, 0, 0)])
    assert r["u"] == [0, -64, -48, -36, -27, -20, -15]
    assert r["v"] == r["u"]  # decay_v = 4096 forgets v: v = u


def test_current_decay_positive_is_symmetric():
    r = run1(7, decay_u=1000, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1], 1, 0, 0)])
    assert r["u"] == [0, 64, 48, 36, 27, 20, 15]


def test_voltage_decay_truncates_toward_zero_for_negative_v():
    # u lasts one step (decay_u = 4096); v keeps it and leaks with decay_v = 1000
    r = run1(6, decay_u=4096, decay_v=1000, vth_mant=BIG_VTH, inputs=[("i", [1], -1, 0, 0)])
    assert r["u"] == [0, -64, 0, 0, 0, 0]
    assert r["v"] == [0, -64, -48, -36, -27, -20]


def test_zero_and_full_decays():
    r = run1(5, decay_u=0, decay_v=0, vth_mant=BIG_VTH, inputs=[("i", [1, 3], 1, 0, 0)])
    assert r["u"] == [0, 64, 64, 128, 128]  # decay 0 keeps u
    assert r["v"] == [0, 64, 128, 256, 384]  # and v integrates u
    r = run1(4, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1], 5, 0, 0)])
    assert r["u"] == [0, 320, 0, 0] and r["v"] == [0, 320, 0, 0]


# --- << 6 scalings -------------------------------------------------------------------
def test_weight_scaling_including_lossy_negative_exponents():
    # u = v = this step's input (both decays 4096); one input per (mantissa, exp), each alone in time
    cases = [  # (mant, exp, expected scaled weight)
        (3, 0, 3 * 64),
        (3, 2, 3 * 256),  # 768
        (3, -1, 64),  # 3 >> 1 = 1, << 6
        (-3, -1, -128),  # -3 >> 1 = -2 (floor), << 6
        (1, -1, 0),  # the bit is lost
        (-1, -8, -64),  # -1 >> 8 = -1
        (255, 7, 255 * 8192),  # 2088960, the largest positive
        (-255, 7, -255 * 8192),
        (100, -3, 12 * 64),  # 100 >> 3 = 12
        (-100, -3, -13 * 64),  # floor(-12.5) = -13
    ]
    inputs = [(f"i{k}", [2 * k + 1], m, e, 0) for k, (m, e, _) in enumerate(cases)]
    r = run1(2 * len(cases) + 1, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH, inputs=inputs)
    got = [r["u"][2 * k + 1] for k in range(len(cases))]  # spike at 2k+1 arrives at step 2k+2
    assert got == [w for _, _, w in cases]
    assert r["v"] == r["u"]


def test_strict_threshold_v_equal_vth_does_not_spike():
    # vth = 10 << 6 = 640; two inputs of 5*64 = 320 make v = 640 exactly: no spike
    r = run1(6, decay_u=4096, decay_v=0, vth_mant=10, inputs=[("i", [1, 2], 5, 0, 0)])
    assert r["v"] == [0, 320, 640, 640, 640, 640]
    assert r["spikes"] == [0] * 6
    # a third input makes it 960 > 640: spike at step 4 and reset to 0
    r = run1(6, decay_u=4096, decay_v=0, vth_mant=10, inputs=[("i", [1, 2, 3], 5, 0, 0)])
    assert r["v"] == [0, 320, 640, 0, 0, 0]
    assert r["spikes"] == [0, 0, 0, 1, 0, 0]


def test_threshold_one_above_spikes():
    # bias 1 per step on top of the 640: v = 1, 642 > 640 -> spike at 2
    r = run1(4, decay_u=4096, decay_v=0, vth_mant=10, bias_mant=1, inputs=[("i", [1], 10, 0, 0)])
    assert r["spikes"] == [0, 1, 0, 0]
    assert r["v"] == [1, 0, 1, 2]
    # zero threshold: any positive v spikes, v = 0 does not
    r = run1(3, decay_u=4096, decay_v=0, vth_mant=0, inputs=[("i", [2], 1, 0, 0)])
    assert r["spikes"] == [0, 0, 1]


def test_bias_with_exponent():
    # bias = 3 << 4 = 48 per step; vth = 2 << 6 = 128: 48, 96, 144 > 128 spike, ...
    r = run1(7, decay_u=4096, decay_v=0, vth_mant=2, bias_mant=3, bias_exp=4)
    assert r["v"] == [48, 96, 0, 48, 96, 0, 48]
    assert r["spikes"] == [0, 0, 1, 0, 0, 1, 0]
    assert r["u"] == [0] * 7  # bias goes to v, not u


def test_negative_bias_and_vmin_clip():
    # bias = -5 << 7 = -640 per step, vmin = -2000
    r = run1(5, decay_u=4096, decay_v=0, vth_mant=1, bias_mant=-5, bias_exp=7, vmin=-2000)
    assert r["v"] == [-640, -1280, -1920, -2000, -2000]


def test_vmax_clip_above_can_hide_threshold():
    # bias = 4095 << 7 = 524160; vmax = 1,000,000 < vth = 131071 << 6: clipped, never spikes
    r = run1(4, decay_u=4096, decay_v=0, vth_mant=BIG_VTH, bias_mant=4095, bias_exp=7, vmax=1_000_000)
    assert r["v"] == [524160, 1_000_000, 1_000_000, 1_000_000]
    assert r["spikes"] == [0] * 4


def test_vmax_clip_then_spike():
    # vmax = 700 > vth = 640: clipped to 700 and spikes
    r = run1(3, decay_u=4096, decay_v=0, vth_mant=10, vmax=700, inputs=[("i", [1], 100, 0, 0)])
    assert r["spikes"] == [0, 1, 0]


def test_u_wraps_in_24_bits():
    # no current decay; +2088960 five times: 8355840 fits, 10444800 wraps to 10444800 - 2**24
    r = run1(7, decay_u=0, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1, 2, 3, 4, 5], 255, 7, 0)])
    assert r["u"] == [0, 2088960, 4177920, 6266880, 8355840, -6332416, -6332416]
    assert r["v"] == r["u"]  # v = u + bias with decay_v = 4096 and no bias
    # and down: -2088960 * 5 = -10444800 wraps to +6332416
    r = run1(6, decay_u=0, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1, 2, 3, 4, 5], -255, 7, 0)])
    assert r["u"][-1] == 6332416


def test_u_plus_bias_wraps_in_24_bits():
    # a documented choice (nengo-loihi's u2 overflow): u + bias wraps before entering v
    # u = 8355840, bias = 524160: 8880000 - 2**24 = -7897216
    r = run1(
        5, decay_u=0, decay_v=4096, vth_mant=BIG_VTH, bias_mant=4095, bias_exp=7,
        inputs=[("i", [1, 2, 3, 4], 255, 7, 0)],
    )
    assert r["u"][4] == 8355840
    assert r["v"][4] == -7897216


def test_synaptic_input_of_one_step_wraps_in_22_bits():
    # a documented choice (nengo-loihi's q0 overflow): the per-step sum wraps into 21 bits + sign
    # two inputs at the same step: 2 * 2088960 = 4177920 -> 4177920 - 2**22 = -16384
    r = run1(
        3, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH,
        inputs=[("i", [1], 255, 7, 0), ("j", [1], 255, 7, 0)],
    )
    assert r["u"][1] == -16384


# --- refractory ----------------------------------------------------------------------
def test_refractory_one_means_no_hold():
    # bias 40 per step, vth 64: 40, 80 spike, 40, 80 spike ...
    r = run1(6, decay_u=4096, decay_v=0, vth_mant=1, bias_mant=40)
    assert r["spikes"] == [0, 1, 0, 1, 0, 1]
    assert r["v"] == [40, 0, 40, 0, 40, 0]


def test_refractory_holds_v_at_zero_for_r_minus_one_steps():
    # R = 3: spike at 2, held at 0 on 3 and 4 (R - 1 = 2 steps), 40 at 5, spike at 6 ...
    r = run1(10, decay_u=4096, decay_v=0, vth_mant=1, bias_mant=40, refractory=3)
    assert r["spikes"] == [0, 1, 0, 0, 0, 1, 0, 0, 0, 1]
    assert r["v"] == [40, 0, 0, 0, 40, 0, 0, 0, 40, 0]


def test_refractory_blocks_spikes_but_u_keeps_integrating():
    # bias 100 > vth 64 every step, R = 4: spikes at 1, 5, 9; a big input during the hold
    # shows in u but neither spikes nor enters v (decay_u = 4096, it is gone by step 5)
    r = run1(
        9, decay_u=4096, decay_v=0, vth_mant=1, bias_mant=100, refractory=4,
        inputs=[("i", [2], 100, 0, 0)],
    )
    assert r["spikes"] == [1, 0, 0, 0, 1, 0, 0, 0, 1]
    assert r["u"] == [0, 0, 6400, 0, 0, 0, 0, 0, 0]
    assert r["v"] == [0] * 9


# --- delays --------------------------------------------------------------------------
def test_input_at_step_k_reaches_u_at_k_plus_1_and_axonal_delay_adds():
    r = run1(
        8, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH,
        inputs=[("i", [1], 1, 0, 0), ("j", [2], 2, 0, 3)],
    )
    # i at 1 -> u at 2; j at 2 with delay 3 -> u at 2 + 1 + 3 = 6
    assert r["u"] == [0, 64, 0, 0, 0, 128, 0, 0]


def test_input_at_step_one_never_shows_at_step_one():
    r = run1(2, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH, inputs=[("i", [1], 1, 0, 0)])
    assert r["u"][0] == 0


def _chain(first: str):
    """i -> a (spikes at 2) -> b (delay 0) and -> c (delay 3); b or a declared first."""
    net = Network()
    relay = dict(decay_u=4096, decay_v=4096, vth_mant=1)
    quiet = dict(decay_u=4096, decay_v=4096, vth_mant=BIG_VTH)
    for name in (("a", "b", "c") if first == "a" else ("c", "b", "a")):
        net.add_compartment(name, **(relay if name == "a" else quiet))
    net.add_input("i", spikes=[1])
    net.add_synapse("i", "a", 100)
    net.add_synapse("a", "b", 1)
    net.add_synapse("a", "c", 2, delay=3)
    emu = Emulator(net, probes=["a.spikes", "b.u", "c.u"])
    emu.run(8)
    return {k: v[0].tolist() for k, v in emu.probe_data().items()}


def test_compartment_spike_at_t_reaches_targets_at_t_plus_1_whatever_the_order():
    for first in ("a", "c"):
        d = _chain(first)
        assert d["a.spikes"] == [0, 1, 0, 0, 0, 0, 0, 0]
        assert d["b.u"] == [0, 0, 64, 0, 0, 0, 0, 0]  # spike at 2 -> 3
        assert d["c.u"] == [0, 0, 0, 0, 0, 128, 0, 0]  # 2 + 1 + 3 = step 6


def test_self_synapse_arrives_next_step():
    # a spikes at 2 (from the input) and feeds itself +6400 at 3 -> spikes at 3, 4, ...
    net = Network()
    net.add_compartment("a", decay_u=4096, decay_v=4096, vth_mant=1)
    net.add_input("i", spikes=[1])
    net.add_synapse("i", "a", 100)
    net.add_synapse("a", "a", 100)
    emu = Emulator(net, probes=["a.spikes", "a.u"])
    emu.run(5)
    d = emu.probe_data()
    assert d["a.spikes"][0].tolist() == [0, 1, 1, 1, 1]
    assert d["a.u"][0].tolist() == [0, 6400, 6400, 6400, 6400]


# --- property tests against the pure reference --------------------------------------
@settings(max_examples=300, deadline=None)
@given(x=st.integers(-(2**23), 2**23 - 1), d=st.integers(0, 4096))
def test_decay_property(x, d):
    y = ref_decay(x, d)
    assert abs(y) <= abs(x)
    assert y == 0 or (y > 0) == (x > 0)
    # the float value truncated toward zero (exact for these magnitudes)
    assert y == int(x * (4096 - d) / 4096)


@settings(max_examples=300, deadline=None)
@given(x=st.integers(-(2**40), 2**40))
def test_wrap_property(x):
    y = ref_wrap(x, 23)
    assert -(2**23) <= y < 2**23
    assert (y - x) % 2**24 == 0


regs = st.fixed_dictionaries(
    {
        "decay_u": st.one_of(st.sampled_from([0, 1, 4095, 4096]), st.integers(0, 4096)),
        "decay_v": st.one_of(st.sampled_from([0, 1, 4095, 4096]), st.integers(0, 4096)),
        "vth_mant": st.one_of(st.sampled_from([0, 1, 2**17 - 1]), st.integers(0, 2000)),
        "bias_mant": st.one_of(st.just(0), st.integers(-(2**12), 2**12 - 1)),
        "bias_exp": st.integers(0, 7),
        "refractory": st.one_of(st.just(1), st.integers(1, 8)),
        "vmin": st.one_of(st.just(-(2**23 - 1)), st.integers(-(2**23 - 1), 0)),
        "vmax": st.one_of(st.just(2**23 - 1), st.integers(0, 2**23 - 1)),
    }
)
syn = st.tuples(
    st.lists(st.integers(1, 60), max_size=30, unique=True),
    st.integers(-255, 255),
    st.integers(-8, 7),
    st.integers(0, 4),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(r=regs, syns=st.lists(syn, min_size=0, max_size=3))
def test_single_compartment_matches_reference(r, syns):
    steps = 64
    inputs = [(f"i{k}", sp, w, e, d) for k, (sp, w, e, d) in enumerate(syns)]
    got = run1(steps, inputs=inputs, **r)
    rn = RefNet(
        comps={"a": RC(du=r["decay_u"], dv=r["decay_v"], vth=r["vth_mant"], bias=r["bias_mant"],
                       bias_exp=r["bias_exp"], refr=r["refractory"], vmin=r["vmin"], vmax=r["vmax"])},
        inputs={n: sp for n, sp, *_ in inputs},
        syns=[(n, "a", w, e, d) for n, _, w, e, d in inputs],
    )
    exp = ref_run(rn, steps)["a"]
    assert got["u"] == exp["u"]
    assert got["v"] == exp["v"]
    assert got["spikes"] == exp["spikes"]
    assert all(lo <= x <= hi for x, lo, hi in zip(got["v"], [r["vmin"]] * steps, [r["vmax"]] * steps))
    assert np.all(np.abs(np.array(got["u"])) <= 2**23)


def test_longest_axonal_delay_and_mixed_delays_in_flight():
    # delay 62 (the largest): a spike at 1 arrives at 64; delays 0 and 61 on the same input
    r = run1(
        70, decay_u=4096, decay_v=4096, vth_mant=BIG_VTH,
        inputs=[("i", [1, 3], 1, 0, 62), ("j", [2], 2, 0, 0), ("k", [2], 3, 0, 61)],
    )
    nz = {t + 1: x for t, x in enumerate(r["u"]) if x}
    assert nz == {3: 128, 64: 64 + 192, 66: 64}
