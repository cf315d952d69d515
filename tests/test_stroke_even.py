"""Set 1.2-stroke-even: set 1.2-stroke-pace with the triplet BNs' input filtered over ~2 s, an even
step cycle, and a longer stroke (docs/tune.md, "An even rhythm at 50 Hz")."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.measures import TICK_S, cycle_period_s, cycle_variation
from astrocpg.loop import run_walk

EVEN, PACE = "astrocpg-cpg-1.2-stroke-even", "astrocpg-cpg-1.2-stroke-pace"
SECONDS = 30.0


def _targets(version: str, seed: int, rate_hz: float = 50.0) -> np.ndarray:
    """The chip alone (no body: with the senses off the targets do not depend on one)."""
    c = CpgController(load_params(version), seed=seed)
    c.set_rates({"sensory": rate_hz})
    return np.array([c.step_decode()[1].copy() for _ in range(int(round(SECONDS / TICK_S)))])


def _speed(log: Any) -> float:
    return float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_even_set_s_cycle_varies_by_less_than_half_of_the_pace_set_s(seed: int) -> None:
    """At 50 Hz, 30 s on the chip: the cycle's variation from cycle to cycle is under 4 % with the ~2 s
    input filter (measured 2.7-3.7 % on these seeds) and over 8 % with 1.2-stroke-pace's ~20 ms one
    (9.4-10.0 %), at about the same cycle."""
    even, pace = _targets(EVEN, seed), _targets(PACE, seed)
    assert cycle_variation(even) < 0.04 < 0.08 < cycle_variation(pace)
    assert cycle_period_s(even) == pytest.approx(cycle_period_s(pace), rel=0.06)


def test_the_even_set_changes_the_input_filter_the_ci_scale_and_the_stroke_only() -> None:
    """Set 1.2-stroke-even is set 1.2-stroke-pace with the triplet BNs' Inp filter, its input weight,
    CI's threshold and floor and the exponents of what drives CI (set 1.3's values), and new values of
    the stroke and the pacers' delays: the astrocytes, the tibia BNs and the motor layer are pace's."""
    a, b = load_params(PACE).to_dict(), load_params(EVEN).to_dict()
    t = load_params("astrocpg-cpg-1.3").to_dict()
    assert b["triplet_bn"]["inp"] == t["triplet_bn"]["inp"] and b["triplet_bn"]["ci"] == t["triplet_bn"]["ci"]
    assert b["network"] == t["network"] and b["triplet_bn"]["am"] == a["triplet_bn"]["am"]
    changed = {"input": ("w_inp",), "triplet_bn": ("inp", "ci"), "network": ("exp_mutual", "exp_handover"),
               "handover": ("swing_delay", "stance_delay"), "stroke": ("coxa_gain", "tibia_gain"),
               "decoder": ("coxa_range",)}
    for sec, keys in changed.items():
        for k in keys:
            a[sec].pop(k, None)
            b[sec].pop(k, None)
    assert {k: v for k, v in a.items() if k != "version"} == {k: v for k, v in b.items() if k != "version"}


def test_the_even_set_is_silent_at_5_hz_and_lets_go() -> None:
    """The tune's chip constraints on their 8 seeds: no spike at 5 Hz, no burst 1.5 s after Fig. 3's drop."""
    from astrocpg.experiments.tune.objectives import let_go, silence_5hz

    p = load_params(EVEN)
    assert silence_5hz(p, list(range(8))) == 0 and let_go(p, list(range(8))) == 0


@pytest.mark.parametrize("trial", [0, 1, 2])
def test_the_even_set_is_faster_at_50_hz_on_three_loaded_feet(trial: int) -> None:
    """Seeds that neither a tune nor the judge walks (SeedSequence(5005), where the stroke was set), 30 s at
    50 Hz: three loaded feet at every tick, the least loaded support foot above 0.6 N (measured
    0.90-1.03 N on these three), at least 1.04 times as fast as 1.2-stroke-pace (measured 1.059-1.065)."""
    seed = trial_seed(5005, trial)
    even = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(EVEN))
    pace = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(PACE))
    assert not even.fell
    assert (even.foot_contacts.sum(axis=1) >= 3).all()
    assert np.sort(even.foot_forces, axis=1)[:, -3].min() > 0.6
    assert _speed(even) >= 1.04 * _speed(pace)
