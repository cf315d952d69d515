"""Set 1.14's gentler heading hold (docs/senses.md): the steering relays TL / TR fire at 340/500
of 1.13's rate for the same heading error, with the same deadband; every other value is 1.13's;
and in the closed loop rough:25 walks faster with it than with 1.13's hold."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import senses_of, with_senses
from astrocpg.loop import run_walk

Z6, Z12 = np.zeros(6), np.zeros(12)
P113 = senses_of("astrocpg-cpg-1.13")
P114 = senses_of("astrocpg-cpg-1.14")


def test_114_is_113_with_a_gentler_steer_only() -> None:
    """1.14's [senses] are 1.13's with steer.vth_mant 500 (1.13: 340), nothing else; 1.13's file keeps 340."""
    assert load_params("astrocpg-cpg-1.13").senses.steer.vth_mant == 340  # type: ignore[union-attr]
    assert P114.senses == with_senses(P113, {"senses.steer.vth_mant": 500}).senses
    assert P114.senses != P113.senses


def _tr_spikes(params, events: int, seed: int, ticks: int = 40) -> int:  # type: ignore[no-untyped-def]
    """TR's spikes after ``events`` left yaw events (one a tick), the heading then held."""
    ctl = CpgController(params, seed=seed, senses="heading", probes=("TR.spikes",))
    q = params.senses.yaw_event_rad
    for k in range(ticks):
        ctl.feel_signals(Z6, Z12, 0.0, 0.0, q / 0.01 if k < events else 0.0)
        ctl.step_counts(5.0)
    return int(ctl.emulator.probe_data()["TR.spikes"].sum())


@pytest.mark.parametrize("seed", [1, 2])
def test_the_steer_fires_at_340_500_of_113s_rate_with_the_same_deadband(seed: int) -> None:
    """A heading error inside the deadband (6 events: 0.015 rad) steers neither set; beyond it
    (8 and 12 events, the heading then held for the rest of the 40 ticks) 1.14's TR fires
    340/500 = 0.68 as often as 1.13's, within 0.05 (measured on seed 1: 12 of 18, 34 of 51)."""
    assert _tr_spikes(P113, 6, seed) == _tr_spikes(P114, 6, seed) == 0
    for events in (8, 12):
        a, b = _tr_spikes(P113, events, seed), _tr_spikes(P114, events, seed)
        assert a > 15 and b / a == pytest.approx(340 / 500, abs=0.05), (events, a, b)


def _speed(log, skip_s: float = 5.0) -> float:  # type: ignore[no-untyped-def]
    """World-x speed (m/s) from ``skip_s`` on, as benchmarks/senses.py computes it."""
    t, x = log.time_s, log.position[:, 0]
    i0 = int(np.searchsorted(t, skip_s))
    return float((x[-1] - x[i0]) / (t[-1] - t[i0]))


def _walk(params, seed: int, terrain: str):  # type: ignore[no-untyped-def]
    return run_walk(RateSchedule.constant(35), 60, seed=seed, terrain=terrain, senses="on", params=params)


@pytest.mark.parametrize("seed", [3, 5])
def test_rough_25_walks_at_09_of_flat_with_114(seed: int) -> None:
    """rough:25 at 35 Hz, 60 s (docs/senses.md, set 1.14: 0.93 of flat over seeds 1-10, 1.13: 0.88):
    on seeds 3 and 5 1.14 walks at >= 0.9 of its own flat speed (measured 0.96 and 0.92) and
    >= 0.3 cm/s faster than 1.13 (measured 8.65 against 7.96 and 8.16 against 7.19 cm/s), which
    stays below 0.9 of its flat (0.89, 0.85); no fall with either."""
    r114, r113 = _walk(P114, seed, "rough:25"), _walk(P113, seed, "rough:25")
    f114, f113 = _walk(P114, seed, "flat"), _walk(P113, seed, "flat")
    assert not r114.fell and not r113.fell
    assert _speed(r114) >= 0.9 * _speed(f114)
    assert _speed(r113) < 0.9 * _speed(f113)
    assert _speed(r114) >= _speed(r113) + 0.003
