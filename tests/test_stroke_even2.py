"""Set 1.2-stroke-even2: set 1.2-stroke-even with a stroke that grows more steeply with the drive, the
same stroke at 50 Hz and a shorter, cheaper one at 35 Hz (docs/tune.md, "A cheaper stroke at 35 Hz")."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.experiments.tune.objectives import cost_of_transport
from astrocpg.loop import run_walk

EVEN2, EVEN = "astrocpg-cpg-1.2-stroke-even2", "astrocpg-cpg-1.2-stroke-even"
SECONDS = 30.0


def _speed(log: Any) -> float:
    return float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)


def test_the_set_changes_sg_s_filter_threshold_floor_and_the_stroke_gains_only() -> None:
    """Set 1.2-stroke-even2 is 1.2-stroke-even with SG's input filter twice as long (decay_u 2), its
    threshold and floor scaled with it (the floor higher than twice even's), and larger stroke gains."""
    a, b = load_params(EVEN).to_dict(), load_params(EVEN2).to_dict()
    assert (b["stroke"]["sg"]["decay_u"], b["stroke"]["sg"]["vth_mant"]) == (2, 2 * a["stroke"]["sg"]["vth_mant"])
    assert b["stroke"]["sg"]["bias_mant"] < 2 * a["stroke"]["sg"]["bias_mant"]
    assert b["stroke"]["coxa_gain"] > a["stroke"]["coxa_gain"] and b["stroke"]["tibia_gain"] > a["stroke"]["tibia_gain"]
    for d in (a, b):
        d.pop("version")
        for k in ("decay_u", "vth_mant", "bias_mant"):
            d["stroke"]["sg"].pop(k)
        for k in ("coxa_gain", "tibia_gain"):
            d["stroke"].pop(k)
    assert a == b


def test_the_set_is_silent_at_5_hz_and_lets_go() -> None:
    """The tune's chip constraints on their 8 seeds: no spike at 5 Hz, no burst 1.5 s after Fig. 3's drop."""
    from astrocpg.experiments.tune.objectives import let_go, silence_5hz

    p = load_params(EVEN2)
    assert silence_5hz(p, list(range(8))) == 0 and let_go(p, list(range(8))) == 0


@pytest.mark.parametrize("trial", [0, 1, 2])
def test_the_set_keeps_even_s_50_hz_walk_on_three_loaded_feet(trial: int) -> None:
    """Seeds that neither a tune nor the judge walks (SeedSequence(5005), where the set was chosen), 30 s
    at 50 Hz: three loaded feet at every tick, the least loaded support foot above 0.6 N (measured
    0.98-1.03 N on these three), at least 0.95 times as fast as 1.2-stroke-even (measured 0.969-0.989)."""
    seed = trial_seed(5005, trial)
    log = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(EVEN2))
    even = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(EVEN))
    assert not log.fell
    assert (log.foot_contacts.sum(axis=1) >= 3).all()
    assert np.sort(log.foot_forces, axis=1)[:, -3].min() > 0.6
    assert _speed(log) >= 0.95 * _speed(even)


@pytest.mark.parametrize("trial", [100, 101])
def test_the_set_costs_less_than_even_at_35_hz(trial: int) -> None:
    """SeedSequence(5005), 30 s at 35 Hz: a cost of transport under 3.58 (set 1.2's judged) and under
    1.2-stroke-even's (measured 3.440 / 3.414 against 3.679 / 3.715 on these two)."""
    seed = trial_seed(5005, trial)
    log = run_walk(RateSchedule.constant(35.0), SECONDS, seed=seed, params=load_params(EVEN2))
    even = run_walk(RateSchedule.constant(35.0), SECONDS, seed=seed, params=load_params(EVEN))
    assert not log.fell
    assert cost_of_transport(log) < 3.58 < cost_of_transport(even)
