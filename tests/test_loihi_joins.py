"""Dendritic trees: each join operation and threshold behaviour against hand traces.

Conventions used throughout: a "holder" compartment has decay_u = 4096 (u is this
step's input only) and decay_v = 0 (v keeps the sum of all its inputs), so its v is a
running sum of 64 * weight that one can read off the input list.
"""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from astrocpg.loihi import Emulator, Join, Network
from test_loihi_reference import RC, RefNet, ref_run

BIG = 2**17 - 1
HOLD = dict(decay_u=4096, decay_v=0, threshold="pass")  # a non-spiking running sum
FOLLOW = dict(decay_u=4096, decay_v=4096)  # v = this step's u + bias + J


def run(net: Network, steps: int, probes):
    emu = Emulator(net, probes=list(probes))
    emu.run(steps)
    return {k: v[0].tolist() for k, v in emu.probe_data().items()}, emu


def _add_input(net, name, spikes, post, w):
    net.add_input(name, spikes=spikes)
    net.add_synapse(name, post, w)


# --- ADD -----------------------------------------------------------------------------
def add_net(parent_first: bool) -> Network:
    net = Network()
    specs = [
        ("p", dict(FOLLOW, vth_mant=BIG, join=Join("add", dendrites=("x", "y")))),
        ("x", dict(HOLD, vth_mant=BIG)),
        ("y", dict(HOLD, vth_mant=BIG)),
    ]
    for name, regs in specs if parent_first else specs[::-1]:
        net.add_compartment(name, **regs)
    _add_input(net, "ix", [1], "x", 10)  # x.v = 640 from step 2
    _add_input(net, "iy", [2], "y", -3)  # y.v = -192 from step 3
    return net


def test_add_sums_children_v_in_the_same_step_any_declaration_order():
    for parent_first in (True, False):
        d, _ = run(add_net(parent_first), 4, ["x.v", "y.v", "p.v", "p.u"])
        assert d["x.v"] == [0, 640, 640, 640]
        assert d["y.v"] == [0, 0, -192, -192]
        assert d["p.v"] == [0, 640, 448, 448]  # same step as the children, not one later
        assert d["p.u"] == [0, 0, 0, 0]  # J enters v, not u


def test_add_parent_spikes_on_the_sum_and_threshold_is_strict():
    net = add_net(True)
    net.compartments.pop("p")
    net.add_compartment("p", **dict(FOLLOW, vth_mant=7, join=Join("add", dendrites=("x", "y"))))
    d, _ = run(net, 4, ["p.v", "p.spikes"])
    # 640 > 448 spikes (v reset to 0); 448 == 448 does not
    assert d["p.spikes"] == [0, 1, 0, 0]
    assert d["p.v"] == [0, 0, 448, 448]


# --- PASS and BLOCK ------------------------------------------------------------------
def gate_net(op: str, parent_regs=None) -> Network:
    """gate g: v = 192 from 4, 384 from 7 (> vth 320), 192 from 10; value s: v = -128 from 2."""
    net = Network()
    net.add_compartment("p", **(parent_regs or dict(FOLLOW, threshold="pass", vth_mant=BIG)),
                        join=Join(op, gate="g", value="s"))
    net.add_compartment("g", **dict(HOLD, vth_mant=5))
    net.add_compartment("s", **dict(HOLD, vth_mant=BIG))
    _add_input(net, "ig", [3, 6], "g", 3)
    _add_input(net, "ig_off", [9], "g", -3)
    _add_input(net, "is", [1], "s", -2)
    _add_input(net, "ip", [8], "p", 1)  # the parent's own synaptic input: u = 64 at step 9
    return net


def test_pass_hands_value_v_while_gate_flag_is_set_negative_too():
    d, _ = run(gate_net("pass"), 12, ["g.v", "g.flag", "s.v", "p.v", "p.u"])
    assert d["g.v"] == [0, 0, 0, 192, 192, 192, 384, 384, 384, 192, 192, 192]
    assert d["g.flag"] == [0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0, 0]
    assert d["s.v"] == [0] + [-128] * 11
    # p.v = J + own u: -128 on 7..9, plus 64 of its own at 9
    assert d["p.v"] == [0, 0, 0, 0, 0, 0, -128, -128, -64, 0, 0, 0]
    assert d["p.u"] == [0, 0, 0, 0, 0, 0, 0, 0, 64, 0, 0, 0]  # its own current only


def test_block_hands_value_v_while_gate_flag_is_clear():
    d, _ = run(gate_net("block"), 12, ["p.v", "p.u"])
    assert d["p.v"] == [0, -128, -128, -128, -128, -128, 0, 0, 64, -128, -128, -128]
    assert d["p.u"] == [0, 0, 0, 0, 0, 0, 0, 0, 64, 0, 0, 0]


def test_pass_into_an_integrating_parent():
    # decay_v = 0 parent integrates what passes: -128 per step on 7..9 (+64 own at 9)
    d, _ = run(gate_net("pass", dict(HOLD, vth_mant=BIG)), 12, ["p.v"])
    assert d["p.v"] == [0, 0, 0, 0, 0, 0, -128, -256, -320, -320, -320, -320]


def test_gate_and_value_are_named_not_positional():
    # swapping gate and value changes the result: gate s (never above threshold) passes nothing
    net = Network()
    net.add_compartment("p", **dict(FOLLOW, threshold="pass", vth_mant=BIG), join=Join("pass", gate="s", value="g"))
    net.add_compartment("g", **dict(HOLD, vth_mant=5))
    net.add_compartment("s", **dict(HOLD, vth_mant=BIG))
    _add_input(net, "ig", [3, 6], "g", 3)
    d, _ = run(net, 10, ["p.v"])
    assert d["p.v"] == [0] * 10


# --- OR and AND ----------------------------------------------------------------------
def flag_children(net: Network) -> None:
    """c1: flag on steps 5..8; c2: flag on steps 7..12 (both pass-threshold holders, vth 320)."""
    net.add_compartment("c1", **dict(HOLD, vth_mant=5))
    net.add_compartment("c2", **dict(HOLD, vth_mant=5))
    _add_input(net, "i1", [2, 4], "c1", 3)  # 192 at 3, 384 at 5
    _add_input(net, "i1_off", [8], "c1", -3)  # 192 at 9
    _add_input(net, "i2", [6], "c2", 6)  # 384 at 7
    _add_input(net, "i2_off", [12], "c2", -6)  # 0 at 13


def test_or_parent_spikes_while_a_child_flag_is_set_even_below_its_own_threshold():
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=BIG, join=Join("or", dendrites=("c1",)))
    flag_children(net)
    d, emu = run(net, 12, ["c1.flag", "p.spikes", "p.v"])
    assert d["c1.flag"] == [0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0]
    assert d["p.spikes"] == d["c1.flag"]  # same step, not one later
    assert d["p.v"] == [0] * 12
    assert emu.total_counts[0, emu.index("p")] == 4


def test_or_over_two_children_and_refractory_blocks_or_spikes():
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=BIG, refractory=2,
                        join=Join("or", dendrites=("c1", "c2")))
    flag_children(net)
    d, _ = run(net, 14, ["p.spikes"])
    # flags on 5..12 (union); R = 2 holds one step after each spike
    assert d["p.spikes"] == [0, 0, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 0, 0]


def test_or_parent_also_spikes_on_its_own_v():
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=40,
                        join=Join("or", dendrites=("c1",)))
    flag_children(net)
    d, _ = run(net, 12, ["p.spikes", "p.v"])
    # own: 40, 80 spike, 40, 80 spike; then flags 5..8; then own again: 40 (9), 80 spike (10) ...
    assert d["p.spikes"] == [0, 1, 0, 1, 1, 1, 1, 1, 0, 1, 0, 1]
    assert d["p.v"] == [40, 0, 40, 0, 0, 0, 0, 0, 40, 0, 40, 0]


def test_and_needs_own_v_and_every_child_flag():
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=100,
                        join=Join("and", dendrites=("c1", "c2")))
    flag_children(net)
    d, _ = run(net, 12, ["p.spikes", "p.v"])
    # own v > 64 from step 1 on, but both flags only on 7..8
    assert d["p.spikes"] == [0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0]
    assert d["p.v"] == [100, 200, 300, 400, 500, 600, 0, 0, 100, 200, 300, 400]


def test_and_with_own_v_below_threshold_never_spikes():
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=BIG, join=Join("and", dendrites=("c1", "c2")))
    flag_children(net)
    d, _ = run(net, 12, ["p.spikes"])
    assert d["p.spikes"] == [0] * 12


def test_spiking_child_flag_is_its_spike():
    # a spike-threshold child: its flag is "spiked this step"; an OR parent follows it
    net = Network()
    net.add_compartment("p", decay_u=4096, decay_v=0, vth_mant=BIG, join=Join("or", dendrites=("c",)))
    net.add_compartment("c", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=40)
    d, _ = run(net, 6, ["c.spikes", "p.spikes", "c.flag"])
    assert d["c.spikes"] == [0, 1, 0, 1, 0, 1]
    assert d["p.spikes"] == d["c.spikes"]
    assert d["c.flag"] == d["c.spikes"]


# --- the pass threshold ----------------------------------------------------------------
def test_pass_threshold_never_spikes_never_resets():
    net = Network()
    net.add_compartment("a", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=100, threshold="pass")
    net.add_compartment("t", decay_u=0, decay_v=0, vth_mant=BIG)  # a target of a's (absent) spikes
    net.add_synapse("a", "t", 100)
    d, emu = run(net, 5, ["a.v", "a.flag", "t.u"])
    assert d["a.v"] == [100, 200, 300, 400, 500]  # above vth = 64 all along, no reset
    assert d["a.flag"] == [1] * 5
    assert d["t.u"] == [0] * 5  # no spike ever left it
    assert emu.total_counts[0, emu.index("a")] == 0


def test_pass_threshold_spikes_probe_is_zero():
    # A pass compartment never spikes, so its `spikes` probe must read 0 (its v > vth shows
    # in the `flag` probe), and the probe's sum must equal the SNIP's count (0).
    net = Network()
    net.add_compartment("a", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=100, threshold="pass")
    d, emu = run(net, 5, ["a.spikes", "a.flag"])
    assert d["a.flag"] == [1] * 5
    assert d["a.spikes"] == [0] * 5
    assert sum(d["a.spikes"]) == emu.total_counts[0, emu.index("a")]


def test_pass_threshold_hands_v_and_flag_up_a_two_level_tree():
    # leaf -> mid (ADD, pass) -> top (OR): top spikes when mid's own v (incl. the leaf's) > vth
    net = Network()
    net.add_compartment("top", decay_u=4096, decay_v=0, vth_mant=BIG, join=Join("or", dendrites=("mid",)))
    net.add_compartment("mid", decay_u=4096, decay_v=4096, vth_mant=5, threshold="pass",
                        join=Join("add", dendrites=("leaf",)))
    net.add_compartment("leaf", **dict(HOLD, vth_mant=BIG))
    _add_input(net, "i", [1, 2], "leaf", 3)  # leaf.v = 192, 384
    d, _ = run(net, 4, ["leaf.v", "mid.v", "top.spikes"])
    assert d["leaf.v"] == [0, 192, 384, 384]
    assert d["mid.v"] == [0, 192, 384, 384]
    assert d["top.spikes"] == [0, 0, 1, 1]


def test_spiking_child_hands_its_reset_v_to_add():
    # a documented choice: on the step a spike-threshold child spikes, its v is 0 (reset)
    net = Network()
    net.add_compartment("p", **dict(FOLLOW, threshold="pass", vth_mant=BIG), join=Join("add", dendrites=("c",)))
    net.add_compartment("c", decay_u=4096, decay_v=0, vth_mant=1, bias_mant=40)
    d, _ = run(net, 4, ["c.v", "p.v"])
    assert d["c.v"] == [40, 0, 40, 0]
    assert d["p.v"] == d["c.v"]


def test_update_order_independent_of_declaration_order():
    # the same tree declared in all 6 orders gives the same traces
    specs = {
        "top": dict(decay_u=4096, decay_v=0, vth_mant=3, join=Join("or", dendrites=("mid",))),
        "mid": dict(decay_u=4096, decay_v=1000, vth_mant=4, threshold="pass", join=Join("pass", gate="g", value="leaf")),
        "g": dict(HOLD, vth_mant=2),
        "leaf": dict(decay_u=2000, decay_v=0, vth_mant=BIG, threshold="pass"),
    }
    results = []
    for perm in itertools.permutations(["top", "mid", "g", "leaf"]):
        net = Network()
        for n in perm:
            net.add_compartment(n, **specs[n])
        _add_input(net, "i", [1, 4, 5, 9, 12], "leaf", 7)
        _add_input(net, "ig", [3, 8], "g", 2)
        _add_input(net, "it", [6], "top", 50)
        d, _ = run(net, 16, ["top.spikes", "top.v", "mid.v", "mid.flag", "leaf.u"])
        results.append(d)
    assert all(r == results[0] for r in results)
    assert sum(results[0]["top.spikes"]) > 0


# --- random trees against the reference ----------------------------------------------
comp_regs = st.fixed_dictionaries(
    {
        "du": st.sampled_from([0, 100, 2048, 4000, 4096]),
        "dv": st.sampled_from([0, 100, 2048, 4096]),
        "vth": st.integers(0, 20),
        "bias": st.integers(-30, 30),
        "refr": st.integers(1, 4),
        "mode": st.sampled_from(["spike", "pass"]),
    }
)


@st.composite
def trees(draw):
    """A root with up to two children, each with up to two children (at most 7 compartments)."""
    names = ["r", "a", "b", "aa", "ab", "ba", "bb"]
    kids = {"r": ["a", "b"], "a": ["aa", "ab"], "b": ["ba", "bb"]}
    present = {"r"}
    comps: dict[str, RC] = {}
    for n in names:
        if n not in present:
            continue
        regs = draw(comp_regs)
        k = kids.get(n, [])
        nk = draw(st.integers(0, len(k)))
        op = None
        c = RC(**regs)
        if nk:
            ch = k[:nk]
            present.update(ch)
            op = draw(st.sampled_from(["add", "or", "and"] + (["pass", "block"] if nk == 2 else [])))
            c.op = op
            if op in ("pass", "block"):
                c.gate, c.value = (ch if draw(st.booleans()) else ch[::-1])
            else:
                c.kids = tuple(ch)
        comps[n] = c
    ins = {}
    syns = []
    for k, n in enumerate(comps):
        sp = draw(st.lists(st.integers(1, 40), max_size=15, unique=True))
        ins[f"i{k}"] = sp
        syns.append((f"i{k}", n, draw(st.integers(-20, 20)), 0, draw(st.integers(0, 2))))
    if len(comps) > 1 and draw(st.booleans()):  # a recurrent synapse
        syns.append(("r", draw(st.sampled_from(sorted(comps))), draw(st.integers(-50, 50)), 0, 0))
    order = list(comps)
    order = draw(st.permutations(order))
    return RefNet(comps={n: comps[n] for n in order}, inputs=ins, syns=syns)


def to_network(rn: RefNet) -> Network:
    net = Network()
    for n, c in rn.comps.items():
        join = None
        if c.op in ("pass", "block"):
            join = Join(c.op, gate=c.gate, value=c.value)
        elif c.op:
            join = Join(c.op, dendrites=c.kids)
        net.add_compartment(n, decay_u=c.du, decay_v=c.dv, vth_mant=c.vth, bias_mant=c.bias,
                            refractory=c.refr, threshold=c.mode, join=join)
    for name, sp in rn.inputs.items():
        net.add_input(name, spikes=sp)
    for pre, post, m, e, d in rn.syns:
        net.add_synapse(pre, post, m, exp=e, delay=d)
    return net


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rn=trees())
def test_random_trees_match_reference(rn):
    steps = 48
    probes = [f"{n}.{k}" for n in rn.comps for k in ("u", "v", "flag")]
    d, emu = run(to_network(rn), steps, probes)
    exp = ref_run(rn, steps)
    for n in rn.comps:
        for k in ("u", "v", "flag"):
            assert d[f"{n}.{k}"] == exp[n][k], f"{n}.{k}"
        assert emu.total_counts[0, emu.index(n)] == sum(exp[n]["spikes"]), n
