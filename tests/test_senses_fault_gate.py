"""The heading hold's stroke extension behind its fault gate (set 1.8, docs/senses.md): the
lagging side's strokes grow only once a coxa of that side has failed. On the chip with
made-up signals, and in the closed loop at the figures the docs report (shorter walks than
the benchmark's 60 s)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS, LEGS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import default_params, load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import (COXA_ERR_INPUTS, SENSE_INPUTS, SensesConfig, input_names, sense_seed, senses_of,
                                 with_senses)
from astrocpg.faults import FaultSchedule
from astrocpg.loop import run_walk

#: What the benchmark's --senses-set gives 1.5's senses to make 1.8's.
CHANGES = {"stroke_max_rad": 0.3, "w_boost": 16, "fault_hz_per_rad": 100000.0, "w_stroke_damp": -32}
#: The paper's set with 1.5's senses (the veto alone), and with 1.8's.
P15 = senses_of("astrocpg-cpg-1.5")
P18 = with_senses(P15, {f"senses.{k}": v for k, v in CHANGES.items()})
Z6 = np.zeros(6)


def test_set_18_is_15_with_the_fault_gate() -> None:
    p15, p18 = load_params("astrocpg-cpg-1.5"), load_params("astrocpg-cpg-1.8")
    assert p15.senses is not None and p18.senses is not None
    assert dataclasses.replace(p15.senses, **CHANGES) == p18.senses
    assert dataclasses.replace(p18, version=p15.version, senses=p15.senses) == p15
    assert P18.senses == p18.senses
    for v in ("1.4", "1.5", "1.6"):  # the new keys leave the older sets' networks as they were
        s = load_params(f"astrocpg-cpg-{v}").senses
        assert s is not None and s.fault_hz_per_rad == 0.0 and s.stroke_max_rad == 0.0 and s.w_stroke_damp == 0
    on = SensesConfig.parse("on")
    assert not set(COXA_ERR_INPUTS) & set(input_names(p15.senses, on))
    assert input_names(p18.senses, on)[-6:] == COXA_ERR_INPUTS
    # their own Poisson seeds: none shared with another sense or danger input, for any seed
    seeds = {sense_seed(3, n) for n in SENSE_INPUTS} | {sense_seed(3, n) for n in COXA_ERR_INPUTS}
    assert len(seeds) == len(SENSE_INPUTS) + 6 and max(seeds) < sense_seed(4, SENSE_INPUTS[0])


def _extension(errors, seed: int, ticks: int = 600) -> tuple[np.ndarray, np.ndarray, int]:
    """Drive the heading circuit with a heading turned left (40 yaw events, then held: TR
    steers all along) and coxa errors ``errors(tick) -> (6,)``; the largest extra strokes
    (forward, per leg) and SE's spikes."""
    p = P18.senses
    assert p is not None
    ctl = CpgController(P18, seed=seed, senses="heading")
    coxa = [JOINTS.index(f"{leg}_coxa") for leg in LEGS]
    se = [ctl.emulator.index(f"SE_{leg}") for leg in LEGS]
    fwd, back, n_se = np.zeros(6), np.zeros(6), 0
    for k in range(ticks):
        e12 = np.zeros(12)
        e12[coxa] = errors(k)
        ctl.feel_signals(Z6, e12, 0.0, 0.0, p.yaw_event_rad / 0.01 if k < 40 else 0.0)
        ctl.decode(ctl.step_counts(35.0))
        d = ctl.link.decoder
        fwd, back = np.maximum(fwd, d.stroke_fwd), np.maximum(back, d.stroke_back)
        n_se += int(ctl.link.counts[se].sum())
    return fwd, back, n_se


@pytest.mark.parametrize("seed", [1, 2])
def test_fault_gate_opens_for_a_stuck_coxa_only(seed: int) -> None:
    """The same steering (TR, the heading turned left) lengthens the left legs' strokes only
    when a left coxa's error outlasts the stroke's hold (0.35 rad, the sign turning every
    330 ms: a stuck servo). A healthy servo's lag (0.4 rad for the 100 ms after each
    stroke, then 0.1) on every coxa opens nothing, nor does a stuck right coxa (its side
    does not lag) or no error at all; before the gate, TR alone extended the strokes."""
    left = np.array([leg[0] == "L" for leg in LEGS])

    def stuck(leg: str):
        i = LEGS.index(leg)
        return lambda k: np.where(np.arange(6) == i, 0.35 if (k // 33) % 2 else -0.35, 0.0)

    def lag(k: int) -> np.ndarray:
        return np.full(6, 0.4 if k % 33 < 10 else 0.1) * (1 if (k // 33) % 2 else -1)

    fwd, back, n_se = _extension(stuck("LM"), seed)
    assert n_se >= 3 and (fwd[left] > 0.1).all() and (back[left] > 0.1).all() and not fwd[~left].any()
    assert (fwd <= 0.3 + 1e-9).all()
    for errors in (lag, stuck("RM"), lambda k: np.zeros(6)):
        fwd, back, n_se = _extension(errors, seed)
        assert not fwd.any() and not back.any()
    assert _extension(lag, seed)[2] == 0  # a lag that ends within the hold: no SE spike at all


def _walk(params, seed: int, duration: float, terrain: str = "flat", fault: str | None = None):
    kw = {"faults": FaultSchedule([fault])} if fault else {}
    return run_walk(RateSchedule.constant(35.0), duration, seed=seed, terrain=terrain, senses="on", params=params, **kw)


@pytest.mark.parametrize("leg, seed", [("LM", 3), ("RM", 1)])
def test_stuck_middle_coxa_keeps_its_progress(leg: str, seed: int) -> None:
    """A middle coxa stuck at 10 s (the worst case of docs/senses.md): with the gated
    extension (1.8) the heading stays within 15 degrees and the progress along it keeps
    >= 0.6 of the fault-free walk's; with 1.5's senses (the veto alone) it is under 0.6."""
    free = _walk(P18, seed, 40.0)  # no fault: the gate never opens, 1.5's walk
    ref = float(free.position[-1, 0] - free.position[1000, 0])
    prog, dev = {}, {}
    for name, params in (("1.5", P15), ("1.8", P18)):
        w = _walk(params, seed, 40.0, fault=f"10:stuck:{leg}_coxa")
        prog[name] = float(w.position[-1, 0] - w.position[1000, 0]) / ref
        dev[name] = math.degrees(float(np.abs(np.unwrap(w.heading_rad)[1000:]).max()))
        assert not w.fell
    assert prog["1.5"] < 0.6 and prog["1.8"] >= 0.6
    assert dev["1.8"] <= 15.0 and dev["1.5"] <= 15.0


@pytest.mark.parametrize("terrain, seed", [("rough:50", 1), ("slope:-20", 2)])
def test_no_failed_servo_no_change(terrain: str, seed: int) -> None:
    """Where no coxa fails the gate stays shut, and the walk is 1.5's spike for spike: the
    ground on which the ungated extension made the robot fall (rough:50, slope:-20)."""
    a, b = _walk(P15, seed, 20.0, terrain), _walk(P18, seed, 20.0, terrain)
    assert np.array_equal(a.counts, b.counts) and np.array_equal(a.position, b.position)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fault_gate_latency(seed: int) -> None:
    """docs/senses.md's latency row: from a coxa's error staying 0.35 rad off its command to
    SL's first spike, 484 steps (three SE spikes of 160 steps each open FL); the first extra
    stroke 0.5-0.8 s after the error began. The default senses (1.15's) have the same gate,
    whose stumble reset waits for a stumble that a made-up error without load never gives, and
    its stronger extension (w_boost 24) reaches the target no later; 1.5's senses have no fault
    gate."""
    from astrocpg.cpg.reflex_figures import reflex_latencies

    r = reflex_latencies(P18, seed=seed)["fault gate"]
    assert r["sense_to_spike_steps"] == 484.0 and 500.0 <= r["to_target_ms"] <= 800.0
    d = reflex_latencies(seed=seed)["fault gate"]
    assert d["sense_to_spike_steps"] == r["sense_to_spike_steps"]
    assert 500.0 <= d["to_target_ms"] <= r["to_target_ms"], (d, r)
    assert "fault gate" not in reflex_latencies(P15, seed=seed)
