"""Set 1.10: the stumble's tibia error input at half weight (docs/senses.md, set 1.10).

On the chip, a tibia error in the swing as large as the servo's lag behind a partial extra
lift is a stumble to 1.9 and not to 1.10, while the saturated error of a foot held down (or
of a full lift) is one to both; the per-joint keys leave every older set's network as it was;
and 1.10's figures in the closed loop, at the values docs/senses.md measured."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS, LEGS, MOTOR_NEURONS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import AS_W_ERR_STUMBLE, load_params, shipped_versions
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import senses_of, with_senses
from astrocpg.loop import run_walk

NEW_KEYS = ("w_err_stumble_coxa", "w_err_stumble_tibia", "onset", "onset_slow", "w_onset_fast", "w_onset_slow",
            "w_onset_stumble")


def _swing_with_tibia_error(version: str, err_rad: float, seed: int, ticks: int = 300) -> tuple[int, float]:
    """LF swings, its foot never loaded (no load stumble, no touchdown), with a tibia tracking
    error of ``err_rad`` from 6 ticks into each lift to its lowering (the other feet 3 N, no
    other error). Returns LF's ST spikes and its
    largest extra lift over the run."""
    ctl = CpgController(load_params(version), seed=seed, senses="elevator")
    li, ti = LEGS.index("LF"), JOINTS.index("LF_tibia")
    ft, et = MOTOR_NEURONS.index("F_T_LF"), MOTOR_NEURONS.index("E_T_LF")
    st = ctl.emulator.names.index("ST_LF")
    lifting, since, spikes, peak = False, 0, 0, 0.0
    for _ in range(ticks):
        f = np.full(6, 3.0)
        f[li] = 0.0
        e = np.zeros(12)
        if lifting and since >= 6:
            e[ti] = err_rad
        ctl.feel_signals(f, e, 0.0, 0.0, 0.0)
        c = ctl.step_counts(35.0)
        ctl.decode(c)
        assert ctl.link is not None
        spikes += int(ctl.link.counts[st])
        peak = max(peak, float(ctl.link.decoder.lift[li]))
        since += 1
        if c[ft] > 0 and not lifting:
            lifting, since = True, 0
        elif c[et] > 0 and lifting:
            lifting = False
    return spikes, peak


@pytest.mark.parametrize("seed", [2, 4, 7])
def test_a_lagging_tibia_is_a_stumble_to_19_not_to_110(seed: int) -> None:
    """0.7 rad (the error input at 500 Hz: the servo's lag behind some 0.3 rad of extra lift):
    1.9's ST fires 15-34 times over the run's swings and the leg lifts 0.26-0.39 rad; 1.10's
    fires 1-4 times and nothing lifts. 1.0 rad (the input saturated: a foot held down, or the
    lag behind a full lift): a stumble to both (1.9 the full 0.7 rad, 1.10 0.22). No error: none."""
    s19, p19 = _swing_with_tibia_error("astrocpg-cpg-1.9", 0.7, seed)
    s110, p110 = _swing_with_tibia_error("astrocpg-cpg-1.10", 0.7, seed)
    assert s19 >= 15 and p19 >= 0.25
    assert s110 <= 4 and p110 == 0.0
    s19, p19 = _swing_with_tibia_error("astrocpg-cpg-1.9", 1.0, seed)
    s110, p110 = _swing_with_tibia_error("astrocpg-cpg-1.10", 1.0, seed)
    assert s19 >= 40 and p19 == pytest.approx(0.7)
    assert s110 >= 15 and p110 >= 0.2
    assert _swing_with_tibia_error("astrocpg-cpg-1.10", 0.0, seed) == (0, 0.0)


def test_the_new_keys_leave_every_older_set_as_it_was() -> None:
    """No set before 1.10 names the new keys; each takes w_err_stumble for both joints and
    builds no onset circuit (the fingerprints and networks: tests/test_senses_touchdown.py)."""
    for v in shipped_versions():
        p = load_params(v)
        if p.senses is None or v == "astrocpg-cpg-1.10":
            continue
        assert all(k not in p.to_dict()["senses"] for k in NEW_KEYS), v
        assert p.senses.w_err_stumble_coxa == p.senses.w_err_stumble_tibia == AS_W_ERR_STUMBLE
        assert p.senses.err_stumble_weights() == (p.senses.w_err_stumble,) * 2
        assert p.senses.w_onset_stumble == 0
    p110 = load_params("astrocpg-cpg-1.10").senses
    assert p110 is not None and p110.err_stumble_weights() == (60, 30)
    q = load_params("astrocpg-cpg-1.9").replace({"senses.w_err_stumble": 0})
    assert q.senses is not None and q.senses.err_stumble_weights() == (0, 0)


def _speed(log, skip_s: float = 5.0) -> float:  # type: ignore[no-untyped-def]
    """World-x speed (m/s) from ``skip_s`` on, as benchmarks/senses.py computes it."""
    t, x = log.time_s, log.position[:, 0]
    i0 = int(np.searchsorted(t, skip_s))
    return float((x[-1] - x[i0]) / (t[-1] - t[i0]))


@pytest.mark.parametrize("seed", [1, 4])
def test_slope_20_about_as_fast_as_off_with_110s_senses(seed: int) -> None:
    """slope:20, 60 s (docs/senses.md, set 1.10): seeds 1 and 4, two of 1.9's slow walks
    (4.85 and 3.90 cm/s against 7.33 and 7.65 off), walk 7.14 and 7.22 cm/s with 1.10's
    senses: within 0.94 of off (the target, no slower than off, is not met: 7.14 against 7.38
    over ten seeds)."""
    walk = {name: run_walk(RateSchedule.constant(35), 60, seed=seed, terrain="slope:20",
                           senses="off" if name == "off" else "on",
                           params=None if name == "off" else senses_of(f"astrocpg-cpg-{name}"))
            for name in ("off", "1.9", "1.10")}
    v = {k: _speed(w) for k, w in walk.items()}
    assert not any(w.fell for w in walk.values())
    assert v["1.9"] < 0.7 * v["off"]
    assert v["1.10"] >= 0.93 * v["off"]


@pytest.mark.parametrize("seed", [3, 14])
def test_steps_40_climbed_with_110s_senses(seed: int) -> None:
    """steps:40, 60 s: seed 3 climbs with 1.9's senses and 1.10's (3.19 m), seed 14, on which
    1.9 falls (2.29 m), climbs 2.89 m with 1.10's without a fall."""
    log = run_walk(RateSchedule.constant(35), 60, seed=seed, terrain="steps:40", senses="on",
                   params=senses_of("astrocpg-cpg-1.10"))
    assert not log.fell and log.position[-1, 0] >= 1.5


def test_the_load_onset_fires_while_the_load_rises_only() -> None:
    """The onset circuit (`add_load_onset`, tried for 1.10 and not in a shipped set): on the
    chip, LF's OD fires while its foot's load rises from 0 to 7 N, and not while the load holds
    at 7 N, falls back to 0 (a lift-off) or holds at 0."""
    p = with_senses(senses_of("astrocpg-cpg-1.9"), {"senses.w_onset_stumble": 120, "senses.w_load_stumble": 0})
    for seed in (2, 4):
        ctl = CpgController(p, seed=seed, senses="elevator")
        od = ctl.emulator.names.index("OD_LF")
        profile = [0.0] * 20 + [7.0] * 40 + [max(0.0, 7.0 - 0.7 * k) for k in range(20)] + [0.0] * 20
        spikes = []
        for load in profile:
            f = np.full(6, 3.0)
            f[0] = load
            ctl.feel_signals(f, np.zeros(12), 0.0, 0.0, 0.0)
            ctl.decode(ctl.step_counts(35.0))
            assert ctl.link is not None
            spikes.append(int(ctl.link.counts[od]))
        assert sum(spikes[:20]) == 0
        assert sum(spikes[20:28]) >= 20  # the rise: OD fires within tens of ms
        assert sum(spikes[35:60]) == 0  # a steady load
        assert sum(spikes[60:]) == 0  # falling, and none
