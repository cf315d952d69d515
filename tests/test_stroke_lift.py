"""Set 1.2-stroke-lift: a higher lift over more spikes walks faster at 50 Hz than set
1.2-stroke-support on three loaded feet (docs/tune.md, "A higher lift: astrocpg-cpg-1.2-stroke-lift")."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.loop import run_walk

SECONDS = 30.0


def _speed(log: Any) -> float:
    return float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)


@pytest.mark.parametrize("trial", [60, 64])
def test_the_lift_set_is_faster_at_50_hz_on_three_loaded_feet(trial: int) -> None:
    """The judge's 50 Hz seeds (SeedSequence(1001)): set 1.2-stroke-lift stands on three loaded feet at
    every tick, its least loaded support foot above 0.5 N, and walks at least 1.04 times as fast as
    set 1.2-stroke-support on the same seed (the judge: 1.06 times over 10 seeds x 60 s)."""
    seed = trial_seed(1001, trial)
    lift = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params("astrocpg-cpg-1.2-stroke-lift"))
    support = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params("astrocpg-cpg-1.2-stroke-support"))
    assert not lift.fell
    assert (lift.foot_contacts.sum(axis=1) >= 3).all()
    assert np.sort(lift.foot_forces, axis=1)[:, -3].min() > 0.5
    assert _speed(lift) >= 1.04 * _speed(support)


def test_the_lift_set_changes_the_lift_and_the_stroke_only() -> None:
    """Set 1.2-stroke-lift differs from 1.2-stroke-support in the decoder's ranges and tibia tolerance,
    the stroke gains and the coxa delay only: the rhythm, the astrocytes and SG are the same."""
    a = load_params("astrocpg-cpg-1.2-stroke-support").to_dict()
    b = load_params("astrocpg-cpg-1.2-stroke-lift").to_dict()
    # a higher lift, over more spikes, that grows more with the drive
    assert b["decoder"]["tibia_range"][1] > a["decoder"]["tibia_range"][1]
    assert b["decoder"]["tibia_tolerance"] > a["decoder"]["tibia_tolerance"]
    assert b["stroke"]["tibia_gain"] > a["stroke"]["tibia_gain"]
    for section, keys in (("decoder", ("coxa_range", "tibia_range", "tibia_tolerance")),
                          ("stroke", ("coxa_gain", "tibia_gain")), ("motor", ("coxa_delay",))):
        for k in keys:
            b[section][k] = a[section][k]
    assert {k: v for k, v in a.items() if k != "version"} == {k: v for k, v in b.items() if k != "version"}
