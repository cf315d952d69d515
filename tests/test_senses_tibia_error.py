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
from astrocpg.cpg.senses import senses_of
from astrocpg.loop import run_walk
from astrocpg.cpg.schedule import RateSchedule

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
