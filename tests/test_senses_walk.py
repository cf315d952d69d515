"""The senses in the closed loop on the body: senses off vs on, side by side, on several
seeds, at the figures docs/senses.md reports (shorter walks than the benchmark's 60 s)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from astrocpg.cpg.commands import CommandSchedule
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import senses_of, with_senses
from astrocpg.experiments.approach import approach
from astrocpg.faults import FaultSchedule
from astrocpg.loop import run_walk
from astrocpg.measures import yaw_rate

RATE = RateSchedule.constant(35.0)


#: The paper's set with 1.5's senses: the heading hold as a veto alone (no stroke extension).
P15 = senses_of("astrocpg-cpg-1.5")


def _walk(terrain: str, senses: str, seed: int, duration: float, **kw):
    return run_walk(RATE, duration, seed=seed, terrain=terrain, senses=senses, **kw)


def _roll(log) -> np.ndarray:
    w, x, y, z = log.orientation_wxyz.T
    return np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_steps_30_climbed_with_senses_and_not_without(seed: int) -> None:
    off = _walk("steps:30", "off", seed, 20.0)
    on = _walk("steps:30", "on", seed, 20.0)
    assert off.position[-1, 0] < 0.3  # stopped at the first riser (0.25 m)
    assert not on.fell and on.position[-1, 0] > 0.9  # three risers and more
    assert on.reflex_lift_rad.max() > 0.3  # the elevator lifted the feet beyond the CPG's 0.35 rad


#: The senses as set 1.4 had them: the posture offset a pure integral (no return circuit).
def _senses_1_4():
    return with_senses(P15, {"senses.w_posture_return": 0})


@pytest.mark.parametrize("seed, fall_s", [(9, 32.4), (10, 48.1)])
def test_steps_40_climbed_without_a_lasting_lean(seed: int, fall_s: float) -> None:
    """With 1.4's senses these seeds fall on steps:40 (the torso catches a riser, the body
    leaning nose down on an offset a rearing leg left); with the posture return they climb on."""
    old = _walk("steps:40", "on", seed, fall_s, params=_senses_1_4())
    new = _walk("steps:40", "on", seed, fall_s)
    assert old.fell
    assert not new.fell and new.position[-1, 0] > 1.5  # five risers and more


def test_rough_50_without_a_fall() -> None:
    old = _walk("rough:50", "on", 5, 38.0, params=_senses_1_4())
    new = _walk("rough:50", "on", 5, 38.0)
    flat = _walk("flat", "on", 5, 38.0)
    assert old.fell and not new.fell
    v_new, v_flat = (float((w.position[-1, 0] - w.position[500, 0]) / (w.time_s[-1] - w.time_s[500])) for w in (new, flat))
    assert v_new >= 0.6 * v_flat


@pytest.mark.parametrize("seed", [1, 2])
def test_rough_35_near_the_flat_speed(seed: int) -> None:
    flat = _walk("flat", "on", seed, 20.0)
    on = _walk("rough:35", "on", seed, 20.0)
    off = _walk("rough:35", "off", seed, 20.0)

    def speed(log) -> float:
        return float((log.position[-1, 0] - log.position[500, 0]) / (log.time_s[-1] - log.time_s[500]))
    assert not on.fell and speed(on) >= 0.8 * speed(flat)
    assert speed(off) < 0.8 * speed(flat)


@pytest.mark.parametrize("seed", [1, 2])
def test_bank_10_levelled(seed: int) -> None:
    off = _walk("bank:10", "off", seed, 15.0)
    on = _walk("bank:10", "on", seed, 15.0)
    r_off, r_on = np.abs(_roll(off)[500:]).mean(), np.abs(_roll(on)[500:]).mean()
    assert r_off > 0.15 and r_on <= 0.5 * r_off


@pytest.mark.parametrize("seed", [1, 2])
def test_stuck_coxa_heading_held(seed: int) -> None:
    """A stuck middle coxa: the heading held within 15 degrees; the veto alone (1.4's and
    1.5's senses) keeps under 0.5 of the fault-free progress, with the stroke extension
    (ungated) more than 0.55."""
    fs = FaultSchedule(["5:stuck:RM_coxa"])
    off = _walk("flat", "off", seed, 25.0, faults=fs)
    veto = _walk("flat", "on", seed, 25.0, faults=FaultSchedule(["5:stuck:RM_coxa"]), params=P15)
    stroke = with_senses(P15, {"senses.stroke_max_rad": 0.3})
    on = _walk("flat", "on", seed, 25.0, faults=FaultSchedule(["5:stuck:RM_coxa"]), params=stroke)
    dev = {k: math.degrees(np.abs(np.unwrap(w.heading_rad)[500:]).max()) for k, w in (("off", off), ("veto", veto),
                                                                                    ("on", on))}
    assert dev["off"] > 30.0 and dev["veto"] <= 15.0 and dev["on"] <= 15.0
    assert on.position[-1, 0] - on.position[500, 0] > 1.5 * (off.position[-1, 0] - off.position[500, 0])
    free = _walk("flat", "on", seed, 25.0, params=stroke)

    def progress(w) -> float:
        return float(w.position[-1, 0] - w.position[500, 0]) / float(free.position[-1, 0] - free.position[500, 0])
    assert progress(on) > 0.55 and progress(veto) < 0.5


@pytest.mark.parametrize("seed", [1, 2])
def test_tetrapod_walks_straight(seed: int) -> None:
    cmds = CommandSchedule.parse("0:rate=35,gait=tetrapod")
    yaws = {}
    for s in ("off", "on"):
        w = run_walk(None, 20.0, seed=seed, commands=cmds, senses=s)
        yaws[s] = yaw_rate(w.time_s[500:], w.heading_rad[500:])
    assert abs(yaws["off"]) > 0.01 and abs(yaws["on"]) <= 0.003


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_flat_walk_kept(seed: int) -> None:
    off = _walk("flat", "off", seed, 20.0)
    on = _walk("flat", "on", seed, 20.0)
    v_off, v_on = (float(w.position[-1, 0] - w.position[500, 0]) for w in (off, on))
    assert abs(v_on / v_off - 1.0) <= 0.03
    assert on.foot_contacts[100:].sum(axis=1).min() >= 3


def test_obstacle_passed_on_the_way_to_the_target() -> None:
    r = approach(["3,0"], duration_s=90.0, seed=1, obstacles=["1.5,0,0.15"])
    s = r.summary
    assert s["targets"][0]["reached"] and s["closest_obstacle_clearance_m"] > 0.0
    blind = approach(["3,0"], duration_s=40.0, seed=1, obstacles=["1.5,0,0.15"], danger=False)
    assert not blind.summary["targets"][0]["reached"] and blind.summary["obstacle_touched_ticks"] > 100


def _swing_onsets(log) -> list[list[int]]:
    from astrocpg.anatomy import LEGS, MOTOR_NEURONS

    out = []
    for leg in LEGS:
        nz = np.flatnonzero(log.counts[:, MOTOR_NEURONS.index(f"F_T_{leg}")] > 0)
        out.append(nz[np.r_[True, np.diff(nz) > 20]].tolist() if nz.size else [])
    return out


@pytest.mark.parametrize("seed", [0, 10])
def test_senses_leave_the_20hz_rhythm_as_it_is(seed: int) -> None:
    """Set 1.2 at 20 Hz: the swings start at the same ticks with senses on as off (no reflex
    feeds a bursting neuron), stall included: a step cycle over 1.5 x the median."""
    from astrocpg.cpg.params import load_params

    p = load_params("astrocpg-cpg-1.2")
    logs = {s: run_walk(RateSchedule.constant(20.0), 30.0, seed=seed, senses=s, params=p) for s in ("off", "on")}
    on, off = (_swing_onsets(logs[s]) for s in ("on", "off"))
    assert on == off
    iv = np.concatenate([np.diff(o[1:]) for o in off if len(o) > 2])
    assert iv.max() > 1.5 * np.median(iv)


def test_no_rate_detector_bridges_20hz_within_the_letgo() -> None:
    """docs/senses.md's bound: counting the input's spikes, 20 Hz tells from 5 Hz with errors
    under 1 in 1,000 only in a 2 s window (k = 22), and after 40 -> 5 Hz that window's
    expected count is still above k for 1.66 s, past the 1 s let-go; a 1 s window errs about
    once in 90 and 70 readings. The exact Poisson sum is checked against numpy's draws."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import stall_gate  # benchmarks/stall_gate.py

    rng = np.random.default_rng(7)
    for k, mean in ((21, 40.0), (21, 10.0), (10, 20.0), (5, 2.5)):
        drawn = float((rng.poisson(mean, 400_000) <= k).mean())
        assert abs(stall_gate.poisson_cdf(k, mean) - drawn) < 3e-3, (k, mean, drawn)
    b = stall_gate.shortest_reliable_window()
    assert (b["window_s"], b["k"]) == (2.0, 22) and b["letgo_s"] > 1.0
    assert max(b["false_stand"], b["false_walk"]) < 1e-3
    one = stall_gate.counting_detector(1.0)
    assert one["k"] == 11 and one["letgo_s"] < 1.0
    assert 1 / 100 < one["false_stand"] < 1 / 80 and 1 / 80 < one["false_walk"] < 1 / 60
    half = stall_gate.counting_detector(0.5)
    assert half["false_stand"] > 1 / 20 and half["false_walk"] > 1 / 30


@pytest.mark.parametrize("version", ["astrocpg-cpg-1.2", "astrocpg-cpg-1.2-stroke-even4", "astrocpg-cpg-1.2-stroke-even5"])
def test_20hz_pauses_are_the_astrocytes(version: str) -> None:
    """The chip alone, set 1.2 and the tuned sets, which keep 1.2's astrocyte (docs/senses.md):
    in 20 Hz pauses the BN's AM stays below 0.8 of its threshold for over half a cycle, on
    every seed, while after Fig. 3's switch to 5 Hz AM falls below 0.8 within 1 s but stays
    above 0.7 beyond 4 s on some seed: no gate on AM both bridges the pauses and lets go
    within 1 s."""
    from astrocpg.cpg.analysis import find_bursts
    from astrocpg.cpg.hexapod import build_cpg
    from astrocpg.cpg.params import load_params
    from astrocpg.loihi import Emulator

    p = load_params(version)
    vth = p.triplet_bn.am.vth_mant * 64
    net, _ = build_cpg(p)
    seeds = list(range(4))
    emu = Emulator(net, batch=4, probes=["BN_L.AM.v", "BN_L.S.spikes"], seeds={"sensory": seeds},
                   rates={"sensory": 20.0})
    emu.run(60_000)
    d = emu.probe_data()
    for k in seeds:
        st = [b.start_ms for b in find_bursts(d["BN_L.S.spikes"][k])][1:]
        cyc = np.diff(st)
        med = float(np.median(cyc))
        blocked = 0
        for a, b in zip(st[:-1], st[1:]):
            if b - a > 1.5 * med:
                low = np.r_[0, (d["BN_L.AM.v"][k, a:b] <= 0.8 * vth).astype(np.int8), 0]
                e = np.diff(low)
                blocked += int((np.flatnonzero(e == -1) - np.flatnonzero(e == 1)).max(initial=0) > 0.5 * med)
        assert blocked >= 1, k
    seeds = list(range(16))
    emu = Emulator(net, batch=16, probes=["BN_L.AM.v", "BN_R.AM.v"], seeds={"sensory": seeds}, rates={"sensory": 40.0})
    emu.run(10_000)
    emu.set_rate("sensory", 5.0)
    emu.run(5_000)
    e = emu.probe_data()
    am = np.maximum(e["BN_L.AM.v"], e["BN_R.AM.v"])[:, 10_000:]

    def last_above(g: float) -> int:
        return max(int(np.flatnonzero(am[k] > g * vth)[-1]) + 1 if (am[k] > g * vth).any() else 0 for k in seeds)
    assert last_above(0.8) < 1000 and last_above(0.7) > 4000
