"""Set 1.2-stroke-support: why set 1.2-stroke-tuned stands on two feet at 50 Hz, and the smaller
stroke gain that keeps three (docs/tune.md, "Why a tick stands on two feet")."""

from __future__ import annotations

import numpy as np

from astrocpg.anatomy import LEGS
from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.loop import run_walk

#: the judge's 50 Hz trial 61 (SeedSequence(1001)): set 1.2-stroke-tuned's tick 5076 (50.77 s)
SEED = trial_seed(1001, 61)
SECONDS = 52.0


def test_the_tuned_sets_lost_tick_is_its_front_stance_foot_and_the_support_set_keeps_three() -> None:
    """1.2-stroke-tuned, 50 Hz, that seed: one tick on two loaded feet, at 50.77 s, where the stance
    tripod's front foot (RF) has gone from about 2 N to none while the swing tripod is still up; set
    1.2-stroke-support (the same values, coxa gain 10.5) walks the same seed on three loaded feet at
    every tick, its least loaded support foot above 0.5 N, at least 0.93 times as fast."""
    tuned = run_walk(RateSchedule.constant(50.0), SECONDS, seed=SEED, params="astrocpg-cpg-1.2-stroke-tuned")
    feet = tuned.foot_contacts.sum(axis=1)
    (k,) = np.flatnonzero(feet < 3)
    assert k == 5076 and not tuned.fell
    rf = LEGS.index("RF")
    down = set(np.flatnonzero(tuned.foot_contacts[k - 1]).tolist())
    assert down == {LEGS.index(leg) for leg in ("RF", "LM", "RH")}  # one tripod, the other swinging
    assert tuned.foot_forces[k, rf] == 0.0 and tuned.foot_contacts[k + 1, rf]  # back on the next tick
    assert tuned.foot_forces[k - 4, rf] > 1.5 > tuned.foot_forces[k - 1, rf] > 0.5  # it unloads, then lets go

    support = run_walk(RateSchedule.constant(50.0), SECONDS, seed=SEED, params="astrocpg-cpg-1.2-stroke-support")
    assert not support.fell
    assert (support.foot_contacts.sum(axis=1) >= 3).all()
    assert np.sort(support.foot_forces, axis=1)[:, -3].min() > 0.5
    v = lambda log: (log.position[-1, 0] - log.position[0, 0]) / log.duration_s  # noqa: E731
    assert 0.93 * v(tuned) <= v(support) < v(tuned)


def test_the_support_set_is_the_tuned_set_but_for_the_coxa_gain() -> None:
    a = load_params("astrocpg-cpg-1.2-stroke-tuned").to_dict()
    b = load_params("astrocpg-cpg-1.2-stroke-support").to_dict()
    assert b["stroke"]["coxa_gain"] == 10.5 < a["stroke"]["coxa_gain"]
    b["stroke"]["coxa_gain"] = a["stroke"]["coxa_gain"]
    assert {k: v for k, v in a.items() if k != "version"} == {k: v for k, v in b.items() if k != "version"}
