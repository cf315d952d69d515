"""Set 1.16 (docs/senses.md): 1.15's senses with the handover gate (w_handover_hold 16,
handover_prelift 7): the end of a leg's lift waits while one of its supporters is unloaded. On
flat ground the two ticks of seeds 1-200 on which 1.15 stands on two loaded feet (seeds 6 and
200) have three with 1.16, and the tibia's lift, swing and speed stay 1.15's within a few per
cent."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import senses_of, with_senses
from astrocpg.loop import run_walk
from astrocpg.measures import feet_down

P115 = senses_of("astrocpg-cpg-1.15")
P116 = senses_of("astrocpg-cpg-1.16")


def test_116_is_115_with_the_handover_gate_only() -> None:
    assert P116.senses == with_senses(P115, {"senses.w_handover_hold": 16, "senses.handover_prelift": 7}).senses
    assert P115.senses.w_handover_hold == 0  # type: ignore[union-attr]


@pytest.mark.parametrize("seed,until_s", [(6, 58.0), (200, 54.0)])
def test_the_handover_gate_keeps_three_loaded_feet(seed: int, until_s: float) -> None:
    """Flat ground, 35 Hz, after the first 5 s (as benchmarks/senses.py counts): 1.15 has one tick
    on two loaded feet (seed 6 at 57.47 s, seed 200 at 53.57 s), 1.16 none, at about 1.15's speed."""
    logs = {}
    for name, p in (("1.15", P115), ("1.16", P116)):
        log = run_walk(RateSchedule.constant(35), until_s, seed=seed, senses="on", params=p)
        k = int(np.searchsorted(log.time_s, 5.0))
        logs[name] = (feet_down(log.foot_contacts[k:]), log)
    assert logs["1.15"][0].min() == 2 and (logs["1.15"][0] < 3).sum() == 1
    assert logs["1.16"][0].min() >= 3
    x15, x16 = (logs[n][1].position[-1, 0] for n in ("1.15", "1.16"))
    assert abs(x16 - x15) < 0.03 * x15


def test_the_gate_holds_only_the_end_of_a_lift() -> None:
    """With the prelift the swing keeps its lift: over a 20 s flat walk (seed 3) the tibia's
    highest lift target, the median over the six legs, is 1.15's within 0.05 rad, and the mean
    lift target too; yet the walks differ, so the gate acts."""
    a, b = (run_walk(RateSchedule.constant(35), 20, seed=3, senses="on", params=p) for p in (P115, P116))
    ta, tb = (np.asarray(log.targets)[:, 1::2] for log in (a, b))  # the tibia targets, LEGS order
    assert abs(np.median(ta.max(axis=0)) - np.median(tb.max(axis=0))) < 0.05
    assert abs(ta.mean() - tb.mean()) < 0.02
    assert not np.array_equal(a.counts, b.counts)  # the gate does act
