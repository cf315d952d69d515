"""Set 1.15 (docs/senses.md): 1.14's gentle heading hold with a stronger stroke extension once a
coxa servo has failed (w_boost 24; 1.14: 16). The extension acts only through the open fault
gate, so a walk without a failed servo is 1.14's tick for tick, and with a stuck middle coxa the
lagging side's longer strokes keep the heading within 15 degrees where 1.14's did not."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import senses_of, with_senses
from astrocpg.faults import FaultSchedule
from astrocpg.loop import run_walk

P114 = senses_of("astrocpg-cpg-1.14")
P115 = senses_of("astrocpg-cpg-1.15")
FAULT_AT_S = 10.0


def test_115_is_114_with_a_stronger_fault_extension_only() -> None:
    assert P115.senses == with_senses(P114, {"senses.w_boost": 24}).senses
    assert P114.senses.w_boost == 16  # type: ignore[union-attr]


@pytest.mark.parametrize("terrain,seed", [("rough:25", 3), ("flat", 6)])
def test_without_a_failed_servo_115_walks_as_114(terrain: str, seed: int) -> None:
    """The fault gate stays shut on rough ground and on flat ground: 60 s at 35 Hz, every tick's
    torso position and motor spike count the same with both sets."""
    a, b = (run_walk(RateSchedule.constant(35), 60, seed=seed, terrain=terrain, senses="on", params=p)
            for p in (P114, P115))
    assert np.array_equal(a.counts, b.counts)
    assert np.array_equal(a.position, b.position)


def _stuck(params, seed: int, leg: str):  # type: ignore[no-untyped-def]
    return run_walk(RateSchedule.constant(35), 60, seed=seed, senses="on", params=params,
                    faults=FaultSchedule([f"{FAULT_AT_S:g}:stuck:{leg}_coxa"]))


def _after_fault(log) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """The heading's largest deviation (deg) from the command after the fault, and the x walked
    after it (m), as benchmarks/senses.py measures them."""
    k = int(np.searchsorted(log.time_s, FAULT_AT_S))
    h = np.unwrap(log.heading_rad)
    return float(np.degrees(np.max(np.abs(h[k:])))), float(log.position[-1, 0] - log.position[k, 0])


def test_a_stuck_left_middle_coxa_is_held_within_15_degrees() -> None:
    """Seed 29, the left middle coxa stuck at 10 s (docs/senses.md, set 1.15; seeds 21-30): 1.14's
    heading swings 15.2 degrees, 1.15's at most 10.5 (asserted: within 13), and 1.15 keeps >= 0.6
    of the fault-free walk's progress (measured 0.80), more than 1.14 (0.77)."""
    free = run_walk(RateSchedule.constant(35), 60, seed=29, senses="on", params=P115)
    k = int(np.searchsorted(free.time_s, FAULT_AT_S))
    free_x = float(free.position[-1, 0] - free.position[k, 0])
    dev114, x114 = _after_fault(_stuck(P114, 29, "LM"))
    dev115, x115 = _after_fault(_stuck(P115, 29, "LM"))
    assert dev114 > 15.0 and dev115 < 13.0, (dev114, dev115)
    assert x115 >= 0.6 * free_x and x115 > x114, (x115, x114, free_x)
