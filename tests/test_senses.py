"""The senses on the chip: encoding, the reflex circuits' spike responses and latencies,
and senses off being today's network spike for spike (docs/senses.md)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from astrocpg.anatomy import LEGS, MOTOR_NEURONS
from astrocpg.cpg.commands import Command
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.gaits import GaitController, cores_needed
from astrocpg.cpg.hexapod import build_cpg
from astrocpg.cpg.params import default_params, load_params
from astrocpg.cpg.reflex_figures import reflex_latencies
from astrocpg.cpg.reflexes import supporters
from astrocpg.cpg.senses import (DEFAULT_SENSES, ON, REFLEXES, SENSE_INPUTS, SENSES_VERSION, SenseEncoder, SensesConfig,
                                 check_senses, parse_steered, sense_seed, senses_of, senses_params, senses_source,
                                 with_senses)
from astrocpg.errors import AstrocpgError
from astrocpg.loihi import Emulator

Z6, Z12 = np.zeros(6), np.zeros(12)
#: The paper's set with 1.5's senses (the default senses before the fault gate).
P15 = senses_of("astrocpg-cpg-1.5")


def _counts(ctl, ticks: int, rate: float = 35.0) -> np.ndarray:
    return np.array([ctl.step_counts(rate) for _ in range(ticks)])


@pytest.mark.parametrize("seed", [1, 7, 31])
def test_senses_off_is_the_paper_network_spike_for_spike(seed: int) -> None:
    net, _ = build_cpg(default_params(), rate_hz=0.0, seed=seed)
    ref = Emulator(net)
    ref.set_rate("sensory", 35.0)
    idx = [ref.index(n) for n in MOTOR_NEURONS]
    want = np.array([ref.run_epoch(10)[0, idx] for _ in range(400)])
    for senses in (None, "off", False):
        ctl = CpgController(seed=seed, senses=senses)
        assert ctl.link is None and ctl.emulator.net.n == 64
        assert np.array_equal(_counts(ctl, 400), want)


def test_gait_controller_off_is_unchanged() -> None:
    cmd = Command(t_s=0.0, rate_hz=35.0, gait="tetrapod", turn=0.2, direction="forward")
    runs = []
    for senses in (None, "off"):
        g = GaitController(seed=3, senses=senses)
        g.set_command(cmd)
        runs.append(_counts(g, 300))
    assert np.array_equal(runs[0], runs[1])


def test_senses_on_changes_nothing_without_a_body_signal() -> None:
    """With every sense input silent the CPG's motor spikes are those of senses off (the
    reflex circuits only add; the steering's deadband and the releases keep quiet)."""
    off = _counts(CpgController(seed=5), 300)
    ctl = CpgController(seed=5, senses="on")
    assert np.array_equal(_counts(ctl, 300), off)


def test_config_parsing() -> None:
    assert SensesConfig.parse("on").reflexes == ON and str(SensesConfig.parse("on")) == "on"
    assert SensesConfig.parse("all").reflexes == REFLEXES and str(SensesConfig.parse("all")) == "all"
    for upper, lower in (("ALL", "all"), ("On", "on"), ("elevator,HEADING", "heading")):  # one case rule
        with pytest.raises(AstrocpgError, match=f"names are case-sensitive: '{lower}'") as e:
            SensesConfig.parse(upper)
        assert e.value.param == "senses"
    assert not SensesConfig.parse("off").on and not SensesConfig.parse(None).on
    c = SensesConfig.parse("heading, elevator")
    assert c.reflexes == ("elevator", "heading") and str(c) == "elevator,heading"
    with pytest.raises(AstrocpgError, match="names no reflex 'wings'") as e:
        SensesConfig.parse("elevator,wings")
    assert e.value.param == "senses"
    for text, word in (("on,wings", "on"), ("elevator,all", "all")):  # the list is what is wrong
        with pytest.raises(AstrocpgError, match=f"puts '{word}' in a list"):
            SensesConfig.parse(text)
    for text in ("elevator,elevator", "heading, elevator,heading"):  # each reflex once, one rule everywhere
        with pytest.raises(AstrocpgError, match=r"names (elevator|heading) twice: each reflex once") as e:
            SensesConfig.parse(text)
        assert e.value.param == "senses"
    with pytest.raises(AstrocpgError, match="names load twice"):
        SensesConfig(("load", "load"))
    for empty in ("", " , "):  # an unset shell variable is not a way to say off
        with pytest.raises(AstrocpgError, match="is empty: use on, all, off") as e:
            SensesConfig.parse(empty)
        assert e.value.param == "senses"
    for gap in ("elevator,,heading", "elevator,", ",posture"):  # a name left out is not dropped silently
        with pytest.raises(AstrocpgError, match="has an empty name in its list") as e:
            SensesConfig.parse(gap)
        assert e.value.param == "senses" and e.value.value == gap
    # in Python, a list of names is the command line's comma list (the messages say "a list of ...")
    assert SensesConfig.parse(["heading", "elevator"]) == SensesConfig.parse("heading,elevator")
    assert SensesConfig.parse(("on",)) == SensesConfig.parse("on")
    with pytest.raises(AstrocpgError, match="names elevator twice") as e:
        SensesConfig.parse(["elevator", "elevator"])
    assert e.value.param == "senses" and e.value.value == ["elevator", "elevator"]
    with pytest.raises(AstrocpgError, match="leaves out"):  # approach steers by the bearing: no heading reflex
        parse_steered(["elevator", "heading"])
    with pytest.raises(AstrocpgError):
        SensesConfig.parse(3)  # type: ignore[arg-type]


def test_astrocpg_network_lists_each_reflexs_compartments(capsys) -> None:
    from astrocpg.cli import main

    assert main(["network", "--senses", "on"]) == 0
    out = capsys.readouterr().out
    assert "with --senses on (elevator, posture, heading): 213 compartments (149 beside the controller's 64), " \
           "298 compartment-level synapses, 32 sense inputs, 1 Loihi 1 core" in out
    rows = {line.split()[0]: line for line in out.splitlines() if line.startswith("  ") and ":" in line}
    assert [int(rows[r].split()[1].rstrip(":")) for r in ON] == [63, 36, 50]  # they add up to the 149 (the elevator's IC, IK: the incline gate; RG: the rear guard)
    assert "ST x6" in rows["elevator"] and "SE x6" in rows["heading"] and "ST" not in rows["posture"]
    assert main(["network"]) == 0 and "with --senses" not in capsys.readouterr().out  # off: the paper's table only


def test_rate_coding() -> None:
    p = DEFAULT_SENSES
    enc = SenseEncoder(p, SensesConfig.parse("all"))
    f = np.array([3.0, 0.1, 20.0, 0.0, 1.0, 5.0])
    e = np.zeros(12)
    e[0] = p.err_floor_rad + 0.1  # LF coxa held back beyond the servo's lag
    e[1] = -1.0  # LF tibia the other way: no spikes
    r = dict(zip(enc.names, enc.rates(f, e, 0.2, 0.0, 0.0)))
    assert r["load_LF"] == pytest.approx(p.load_hz_per_n * (3.0 - p.load_floor_n))
    assert r["load_LM"] == 0.0 and r["load_LH"] == p.max_hz  # below the floor; capped
    assert r["err_LF_coxa"] == pytest.approx(p.err_hz_per_rad * 0.1) and r["err_LF_tibia"] == 0.0
    assert r["roll_pos"] == pytest.approx(p.tilt_hz_per_rad * (0.2 - p.tilt_deadband_rad)) and r["roll_neg"] == 0.0
    with pytest.raises(AstrocpgError, match="finite"):
        enc.rates(f, e, float("nan"), 0.0, 0.0)
    with pytest.raises(AstrocpgError, match="6 foot forces"):
        enc.rates(f[:5], e, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_yaw_event_coding_keeps_the_heading_within_one_event(seed: int) -> None:
    p = DEFAULT_SENSES
    enc = SenseEncoder(p, SensesConfig.parse("heading"))
    rng = np.random.default_rng(seed)
    # below the largest rate one event a tick codes (yaw_event_rad / 10 ms = 0.25 rad/s)
    w = np.clip(0.15 * np.sin(np.arange(6000) * 0.07) + rng.normal(0.0, 0.04, 6000) + 0.004, -0.24, 0.24)
    net = 0
    for k, x in enumerate(w):
        r = enc.rates(Z6, Z12, 0.0, 0.0, float(x))
        assert set(r.tolist()) <= {0.0, 1000.0} and r.sum() <= 1000.0  # at most one event a tick
        net += int(r[0] > 0) - int(r[1] > 0)
        turned = float(np.sum(w[:k + 1]) * 0.01)
        assert abs(net * p.yaw_event_rad - turned) <= p.yaw_event_rad + 1e-12
    # a faster turn falls behind, and catches up once it slows
    for x in [1.0] * 20 + [0.0] * 100:
        r = enc.rates(Z6, Z12, 0.0, 0.0, x)
        net += int(r[0] > 0) - int(r[1] > 0)
    assert abs(net * p.yaw_event_rad - (float(np.sum(w) * 0.01) + 0.2)) <= p.yaw_event_rad + 1e-12


def test_sense_inputs_are_seeded_apart() -> None:
    seeds = {sense_seed(s, n) for s in range(50) for n in SENSE_INPUTS}
    assert len(seeds) == 50 * len(SENSE_INPUTS)
    others = {s for s in range(50)} | {(s * 16 + 1000 + k) for s in range(50) for k in range(7)}
    assert not seeds & others


def test_network_size_beside_the_papers_64() -> None:
    # posture: PF, PX and the return's PI, PN, QF, QX per leg
    # 1.5's senses: the heading hold without the stroke extension
    for senses, extra in (("elevator", 6 * 10), ("load", 6), ("posture", 6 * 6), ("heading", 4), ("all", 106)):
        ctl = CpgController(P15, senses=senses)
        assert ctl.emulator.net.n == 64 + extra, senses
    assert CpgController(load_params("astrocpg-cpg-1.4"), senses="posture").emulator.net.n == 64 + 12  # no return
    assert CpgController(P15, senses="on").emulator.net.n == 164
    # the default senses (1.13's): the heading adds the stroke extension (six per leg) and
    # its fault gate (SE per leg; FL, FR, SL, SR); the elevator (and the posture) the incline
    # gate (IC, IK), the elevator the rear guard (RG)
    gate, incline = 6 * 6 + 6 + 4, 2 + 1
    for senses, extra in (("heading", 4 + gate), ("all", 106 + gate + incline)):
        assert CpgController(senses=senses).emulator.net.n == 64 + extra, senses
    on = CpgController(senses="on").emulator.net
    assert on.n == 213 and cores_needed(on.n) == 1
    # the heading's stroke extension (off in 1.4): per leg GF, GE, VF, VE, XF, XE
    stroke = with_senses(P15, {"senses.stroke_max_rad": 0.3})
    assert CpgController(stroke, senses="heading").emulator.net.n == 64 + 4 + 6 * 6
    g = GaitController(senses="on").emulator.net
    assert cores_needed(g.n) == 1
    # the danger loop: two inputs and 16 synapses (one veto per coxa motor neuron, 12, and
    # the heading's steer pair cleared by each of the two inputs)
    d = CpgController(senses="on", danger=True).emulator.net.network
    base = CpgController(senses="on").emulator.net.network
    assert d.n_compartments == base.n_compartments and len(d.inputs) == len(base.inputs) + 2
    assert sum(len(x.post) for x in d.synapses) - sum(len(x.post) for x in base.synapses) == 16


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_reflex_latencies(seed: int) -> None:
    lat = reflex_latencies(seed=seed)
    el = lat["elevator"]
    # load spike -> ST (1 step) -> EL (1 step), once ST's temporal threshold is crossed
    assert 2 <= el["sense_to_spike_steps"] <= 15
    assert el["to_target_ms"] <= 20.0  # the servo target changes within two ticks
    assert lat["posture"]["sense_to_spike_steps"] == 1.0 and lat["posture"]["to_target_ms"] == 10.0
    h = lat["heading"]
    assert DEFAULT_SENSES.steer.bias_mant * -1 / (64 * 10) * DEFAULT_SENSES.yaw_event_rad \
        <= h["turn_before_steering_rad"] <= 0.015 + 3 * DEFAULT_SENSES.yaw_event_rad
    # U waits 0.3-1 s of no load (the longer, the more load it had): longer than a swing's own unloading
    assert 200 <= lat["load"]["sense_to_spike_steps"] <= 1000


def _lf_swing(ctl: CpgController, load_in_swing: float, ticks: int = 900) -> tuple[int, float]:
    """Walk the chip alone, every foot loaded (3 N) in stance, LF's load following its own
    commands as the servo does (from measured walks): still loaded 60 ms into the lift, then
    ``load_in_swing`` N until the foot lands 190 ms after its lowering began. Returns LF's
    stumble spikes and its largest extra lift."""
    return _lf_swing_loads(ctl, {"lift": [3.0] * 6 + [load_in_swing], "lower": [load_in_swing] * 19}, ticks)


@pytest.mark.parametrize("seed", [2, 4])
def test_elevator_lifts_only_a_swing_that_meets_something(seed: int) -> None:
    n, lift = _lf_swing(CpgController(seed=seed, senses="elevator"), load_in_swing=0.0)
    # lift-off's own load (60 ms) is not a stumble, nor the landing (a stray spike at most)
    assert n <= 3 and lift <= 3 * DEFAULT_SENSES.lift_max_rad / DEFAULT_SENSES.lift_tolerance
    n, lift = _lf_swing(CpgController(seed=seed, senses="elevator"), load_in_swing=7.0)
    assert n > 50 and lift == pytest.approx(DEFAULT_SENSES.lift_max_rad)


def _lf_swing_loads(ctl: CpgController, load: "dict[str, list[float]]", ticks: int = 900) -> tuple[int, float]:
    """As `_lf_swing`, with LF's load given per tick of each phase (``load["lift"][k]``: the
    k-th tick after the lift's first F_T spike, the last value held; ``load["lower"]`` from
    the first E_T spike on, 3 N after it runs out). Returns LF's stumble spikes and its
    largest extra lift."""
    li = LEGS.index("LF")
    ft, et = MOTOR_NEURONS.index("F_T_LF"), MOTOR_NEURONS.index("E_T_LF")
    st = ctl.emulator.index("ST_LF")
    phase, since = "stance", 0
    n_st, lift = 0, 0.0
    for _ in range(ticks):
        f = np.full(6, 3.0)
        if phase == "lift":
            f[li] = load["lift"][min(since, len(load["lift"]) - 1)]
        elif phase == "lower" and since < len(load["lower"]):
            f[li] = load["lower"][since]
        ctl.feel_signals(f, Z12, 0.0, 0.0, 0.0)
        c = ctl.step_counts(35.0)
        ctl.decode(c)
        n_st += int(ctl.link.counts[st])
        lift = max(lift, float(ctl.link.decoder.lift[li]))
        since += 1
        if c[ft] > 0 and phase != "lift":
            phase, since = "lift", 0
        elif c[et] > 0 and phase == "lift":
            phase, since = "lower", 0
    return n_st, lift


@pytest.mark.parametrize("seed", [2, 4])
def test_unload_gate_ignores_a_late_lift_off_but_not_a_stumble(seed: int) -> None:
    """Set 1.6's unload gate: a foot still carrying 5.5 N 100 ms into its lift (past the
    stumble window's 50 ms delay, as a lifting triplet's foot on flat ground can) is a
    stumble to 1.5 but not to 1.6; a foot that lets go for 30 ms and then meets 7 N still
    stumbles and lifts."""
    late = {"lift": [5.5] * 10 + [0.0], "lower": [0.0] * 19}
    sets = {v: load_params(f"astrocpg-cpg-{v}") for v in ("1.5", "1.6")}
    n15, lift15 = _lf_swing_loads(CpgController(sets["1.5"], seed=seed, senses="elevator"), late)
    n16, lift16 = _lf_swing_loads(CpgController(sets["1.6"], seed=seed, senses="elevator"), late)
    step = DEFAULT_SENSES.lift_max_rad / DEFAULT_SENSES.lift_tolerance
    assert n15 > 20 and lift15 > 4 * step  # the fixed delay alone reads the late lift-off as a stumble
    assert n16 <= n15 / 10 and lift16 <= 2 * step  # the landing's stray spike or two at most
    hit = {"lift": [3.0] * 6 + [0.0] * 3 + [7.0], "lower": [7.0] * 19}
    n16, lift16 = _lf_swing_loads(CpgController(sets["1.6"], seed=seed, senses="elevator"), hit)
    assert n16 > 50 and lift16 >= 0.5 * DEFAULT_SENSES.lift_max_rad


def test_heading_integrates_the_events_exactly() -> None:
    ctl = CpgController(seed=1, senses="heading", probes=("HL.v", "HR.v", "TR.spikes"))
    q = DEFAULT_SENSES.yaw_event_rad
    for k in range(40):
        ctl.feel_signals(Z6, Z12, 0.0, 0.0, q / 0.01 if k < 4 else 0.0)  # four left events
        ctl.step_counts(5.0)
    d = ctl.emulator.probe_data()
    per_event = 10 * 64 * DEFAULT_SENSES.w_heading
    assert d["HL.v"][0, -1] == 4 * per_event and d["HR.v"][0, -1] == -4 * per_event
    assert d["TR.spikes"].sum() == 0  # 0.01 rad: inside the deadband


@pytest.mark.parametrize("seed", [1, 3])
def test_heading_error_lengthens_the_lagging_sides_strokes(seed: int) -> None:
    """A heading turned left beyond the deadband: TR vetoes the right side's coxa spikes and,
    once its steering is past the boost's threshold, the left legs' strokes reach further
    (both ways, graded, within stroke_max_rad); the right legs' do not. A heading held
    (no yaw event) extends nothing."""
    params = with_senses(default_params(), {"senses.stroke_max_rad": 0.3, "senses.fault_hz_per_rad": 0.0})  # ungated
    p = params.senses
    assert p is not None
    left = np.array([leg[0] == "L" for leg in LEGS])
    coxa = [2 * i for i in range(6)]
    runs = {}
    for name, events in (("held", 0), ("turned", 40)):  # 40 events: 0.1 rad, TR fires every step
        ctl = CpgController(params, seed=seed, senses="heading")
        fwd, back, reach = np.zeros(6), np.zeros(6), np.zeros(6)
        for k in range(400):
            ctl.feel_signals(Z6, Z12, 0.0, 0.0, p.yaw_event_rad / 0.01 if k < events else 0.0)
            t = ctl.decode(ctl.step_counts(35.0))
            d = ctl.link.decoder
            fwd, back = np.maximum(fwd, d.stroke_fwd), np.maximum(back, d.stroke_back)
            reach = np.maximum(reach, np.abs(t[coxa]))
        runs[name] = (fwd, back, reach)
    fwd, back, reach = runs["held"]
    assert not fwd.any() and not back.any() and reach.max() == pytest.approx(0.27)
    fwd, back, reach = runs["turned"]
    assert (fwd[left] > 0.1).all() and (back[left] > 0.1).all() and (fwd[left] <= p.stroke_max_rad).all()
    assert not fwd[~left].any() and not back[~left].any()
    assert (reach[left] > 0.37).all() and reach[~left].max() <= 0.27 + 1e-9


def test_posture_sides() -> None:
    ctl = CpgController(seed=1, senses="posture")
    for _ in range(50):
        ctl.feel_signals(np.full(6, 3.0), Z12, 0.15, 0.0, 0.0)  # left side up
        ctl.decode(ctl.step_counts(5.0))
    off = ctl.link.decoder.posture_offset
    left = np.array([leg[0] == "L" for leg in LEGS])
    assert (off[left] > 0.05).all() and (off[~left] < -0.05).all()  # flex the high side, extend the low


@pytest.mark.parametrize("seed", [1, 2])
def test_posture_offset_returns_once_level(seed: int) -> None:
    """A roll of 0.5 s, then a level body: the return circuit (1.5) brings the offset back
    towards 0 with its time constant (2 s); without it (1.4) the offset stays."""
    kept = {}
    for version in ("astrocpg-cpg-1.4", "astrocpg-cpg-1.5"):
        ctl = CpgController(load_params(version), seed=seed, senses="posture")
        for k in range(650):  # 6.5 s: 0.5 s of roll, then 3 time constants level
            ctl.feel_signals(np.full(6, 3.0), Z12, 0.15 if k < 50 else 0.0, 0.0, 0.0)
            ctl.decode(ctl.step_counts(5.0))
            if k == 49:
                peak = ctl.link.decoder.posture_offset.copy()
        kept[version] = ctl.link.decoder.posture_offset / peak
        assert (peak[:3] > 0.05).all()
    assert (kept["astrocpg-cpg-1.4"] >= 0.95).all()
    assert (np.abs(kept["astrocpg-cpg-1.5"]) <= 0.1).all()  # e^-3 = 0.05, and the last spike's step


def test_load_reflex_vetoes_the_supporters_lift() -> None:
    """LM's foot without load: its neighbours' (LF, LH, RM) F_T spikes are vetoed."""
    assert set(supporters("LM")) == {"LF", "LH", "RM"}
    runs = {}
    for name, lm in (("loaded", 3.0), ("unloaded", 0.0)):
        ctl = CpgController(seed=2, senses="load")
        f = np.full(6, 3.0)
        f[LEGS.index("LM")] = lm
        tot = np.zeros(24)
        for _ in range(600):
            ctl.feel_signals(f, Z12, 0.0, 0.0, 0.0)
            tot += ctl.step_counts(35.0)
        runs[name] = {leg: tot[MOTOR_NEURONS.index(f"F_T_{leg}")] for leg in LEGS}
    assert runs["loaded"]["LF"] > 100
    for leg in ("LF", "LH", "RM"):
        assert runs["unloaded"][leg] == 0
    assert runs["unloaded"]["RF"] == runs["loaded"]["RF"]


@pytest.mark.parametrize("seed", range(1, 9))
def test_senses_do_not_start_the_cpg_at_5hz(seed: int) -> None:
    """Strong sense inputs (loads, tilt, turning) at the 5 Hz noise level: no BN spikes."""
    ctl = CpgController(seed=seed, senses="all")
    rng = np.random.default_rng(seed)
    bn = [ctl.emulator.index(n) for n in ctl.emulator.names if n.endswith(".S")]
    total = 0
    for _ in range(500):
        ctl.feel_signals(rng.uniform(0, 12, 6), rng.uniform(-1, 1, 12), rng.uniform(-0.4, 0.4),
                         rng.uniform(-0.5, 0.5), rng.uniform(-0.3, 0.3))
        ctl.step_counts(5.0)
        total += int(ctl.link.counts[bn].sum())
    assert total == 0


def test_parameter_sets() -> None:
    assert load_params("astrocpg-cpg-1.2").senses is None
    assert senses_params(load_params("astrocpg-cpg-1.2")) == DEFAULT_SENSES
    p14, p15 = load_params("astrocpg-cpg-1.4"), load_params("astrocpg-cpg-1.5")
    assert load_params(SENSES_VERSION).senses == DEFAULT_SENSES == load_params("astrocpg-cpg-1.15").senses
    assert p15.senses is not None and DEFAULT_SENSES.w_posture_return == p15.senses.w_posture_return
    assert p14.gaits == load_params("astrocpg-cpg-1.3").gaits  # 1.3 plus [senses]
    # 1.5 is 1.4 with the posture return on, nothing else
    assert p14.senses is not None and p14.senses.w_posture_return == 0 and p15.senses.w_posture_return > 0
    assert dataclasses.replace(p14.senses, w_posture_return=p15.senses.w_posture_return) == p15.senses
    assert dataclasses.replace(p14, version=p15.version, senses=p15.senses) == p15
    # 1.6 is 1.5 with the elevator's unload gate on, nothing else
    p16 = load_params("astrocpg-cpg-1.6")
    assert p15.senses.w_unload_window == 0 and p16.senses is not None and p16.senses.w_unload_window > 0
    assert dataclasses.replace(p16, version=p15.version,
                               senses=dataclasses.replace(p16.senses, w_unload_window=0)) == p15
    q = with_senses(default_params(), {"senses.lift_max_rad": 0.4})
    assert q.senses is not None and q.senses.lift_max_rad == 0.4 and q.motor == default_params().motor
    with pytest.raises(AstrocpgError, match="senses.w_support_veto"):
        check_senses(dataclasses.replace(DEFAULT_SENSES, w_support_veto=5))
    with pytest.raises(AstrocpgError, match="senses.ride_max_rad"):
        with_senses(default_params(), {"senses.ride_max_rad": 2.0})


@pytest.mark.parametrize("argv, flag", [
    (["walk", "--senses", "elevator,wings"], "--senses"),
    (["walk", "--obstacle", "1,2"], "--obstacle"),
    (["approach", "--target", "2,0", "--obstacle", "0.1,0,0.1"], "--obstacle"),
    (["walk", "--terrain", "bank:45"], "--terrain"),
])
def test_bad_senses_flags_fail_with_one_line(tmp_path, argv: list[str], flag: str) -> None:
    import subprocess
    import sys

    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "astrocpg", *argv, "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and not out.exists()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0], r.stderr


def test_senses_of_puts_a_sets_senses_on_the_paper_set() -> None:
    """senses_of gives the paper's CPG with a named set's [senses], and refuses a set without them."""
    p = senses_of("astrocpg-cpg-1.8")
    assert p.senses == load_params("astrocpg-cpg-1.8").senses
    assert dataclasses.replace(p, senses=None) == default_params()
    assert senses_of(SENSES_VERSION).senses == DEFAULT_SENSES
    with pytest.raises(AstrocpgError, match="astrocpg-cpg-1.2"):
        senses_of("astrocpg-cpg-1.2")
    with pytest.raises(AstrocpgError):
        senses_of("astrocpg-cpg-0.0")


def test_a_walk_says_whose_senses_it_used() -> None:
    """senses_source (summary.json's senses.values_of) names the shipped set whose [senses]
    values a set walks with, or "own" for values no shipped set has."""
    assert senses_source(default_params()) == SENSES_VERSION
    assert senses_source(senses_of("astrocpg-cpg-1.5")) == "astrocpg-cpg-1.5"
    assert senses_source(load_params("astrocpg-cpg-1.8")) == "astrocpg-cpg-1.8"
    assert senses_source(with_senses(default_params(), {"senses.lift_max_rad": 0.5})) == "own"
