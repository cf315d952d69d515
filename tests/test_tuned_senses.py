"""The tuned set with senses (docs/tune.md, "The tuned sets with senses"): at 35 Hz the default
senses carry set 1.2-stroke-even4 over rough:25 at >= 0.9 of its flat speed (seeds 101 and 102
of the documented 101-110: 0.945 and 0.928); at 50 Hz their stumble reflex takes the servo's
longer lag on flat ground for a stumble and a tick goes without a loaded foot, which a 0.6 rad
error floor removes (seed 101: fewest loaded feet 0, then 3)."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import with_senses
from astrocpg.loop import run_walk

SET = "astrocpg-cpg-1.2-stroke-even4"
SKIP_S = 5.0  # settling time left out, as benchmarks/senses.py does


def walk(rate: float, seed: int, terrain: str = "flat", floor: float | None = None) -> tuple[float, int, bool]:
    """x speed after SKIP_S (m/s), the fewest loaded feet at any tick after it, and whether it fell."""
    p = load_params(SET)
    if floor is not None:
        p = with_senses(p, {"senses.err_floor_rad": floor})
    log = run_walk(RateSchedule.constant(rate), 60.0, seed=seed, params=p, senses="on", terrain=terrain)
    i0 = int(np.searchsorted(log.time_s, SKIP_S))
    speed = float((log.position[-1, 0] - log.position[i0, 0]) / (log.time_s[-1] - log.time_s[i0]))
    return speed, int(log.foot_contacts[i0:].sum(axis=1).min()), bool(log.fell)


@pytest.mark.parametrize("seed", [101, 102])
def test_the_tuned_set_crosses_rough_ground_with_senses_at_35hz(seed: int) -> None:
    flat, _, _ = walk(35.0, seed)
    rough, _, fell = walk(35.0, seed, "rough:25")
    assert not fell and rough >= 0.9 * flat, (seed, rough, flat)


def test_at_50hz_the_stumble_reflex_needs_a_higher_error_floor_on_flat() -> None:
    _, fewest, _ = walk(50.0, 101)
    assert fewest < 3  # the default floor, 0.45 rad: the elevator lifts feet on flat ground
    speed, fewest, fell = walk(50.0, 101, floor=0.6)
    assert fewest == 3 and not fell and speed >= 0.13, speed
