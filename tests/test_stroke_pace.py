"""Set 1.2-stroke-pace: the swing pacer (cpg/handover.py) with a longer stroke (docs/tune.md, "A swing
stroke spread over the phase: astrocpg-cpg-1.2-stroke-pace")."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.loop import run_walk

SECONDS = 30.0
PACE, FAST, LIFT = "astrocpg-cpg-1.2-stroke-pace", "astrocpg-cpg-1.2-stroke-fast", "astrocpg-cpg-1.2-stroke-lift"


def _speed(log: Any) -> float:
    return float((log.position[-1, 0] - log.position[0, 0]) / log.duration_s)


@pytest.mark.parametrize("trial", [0, 1, 2])
def test_the_pace_set_is_faster_at_50_hz_on_three_loaded_feet(trial: int) -> None:
    """Seeds that neither a tune nor the judge walks (SeedSequence(5005), where the set was chosen), 30 s
    at 50 Hz: set 1.2-stroke-pace stands on three loaded feet at every tick, its least loaded support
    foot above 0.5 N (measured 0.69-0.78 N on these three), and walks at least 1.01 times as fast as set
    1.2-stroke-lift on the same seed (measured 1.016-1.025; the judge: 1.017-1.027 on its 10 x 60 s)."""
    seed = trial_seed(5005, trial)
    pace = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(PACE))
    lift = run_walk(RateSchedule.constant(50.0), SECONDS, seed=seed, params=load_params(LIFT))
    assert not pace.fell
    assert (pace.foot_contacts.sum(axis=1) >= 3).all()
    assert np.sort(pace.foot_forces, axis=1)[:, -3].min() > 0.5
    assert _speed(pace) >= 1.01 * _speed(lift)


def test_the_pace_set_adds_the_swing_pacer_and_changes_only_the_stroke_and_lift() -> None:
    """Set 1.2-stroke-pace is set 1.2-stroke-fast with the swing pacer on (the early lowering, the
    lift delay and the landing hold off) and new values of the stroke gain, the lift and SP's delay
    only: the rhythm, the astrocytes, the motor layer and SG's registers are 1.2-stroke-fast's."""
    a, b = load_params(FAST).to_dict(), load_params(PACE).to_dict()
    h = b["handover"]
    assert h["swing_every"] > 0 and h["stance_every"] == a["handover"]["stance_every"]
    assert h["lower_at"] == 0 and h["lift_delay"] == 0 and h.get("hold_steps", 0) == 0
    changed = {"handover": ("swing_every", "swing_delay", "stance_delay"),
               "stroke": ("coxa_gain", "tibia_gain"), "decoder": ("coxa_range", "tibia_range", "tibia_tolerance")}
    for sec, keys in changed.items():
        for k in keys:
            a[sec].pop(k, None)
            b[sec].pop(k, None)
    assert {k: v for k, v in a.items() if k != "version"} == {k: v for k, v in b.items() if k != "version"}


def test_the_network_summary_names_what_the_pace_set_leaves_out() -> None:
    """`astrocpg network` on set 1.2-stroke-pace: the two pacers take the twelve BN_T -> E_C and
    BN_T -> F_C connections out of the tripod network and run SG, SP_L, SP_R, SW_L and SW_R beside it."""
    from astrocpg.experiments.network_summary import summary_text

    text = summary_text(load_params(PACE))
    assert "connections: 58 (paper: 68; with the 2 BN_L/BN_R burst handovers 70; this set leaves out 12" in text
    assert "compartments: 64 (the controller runs 69: this set adds 5 beside the CPG" in text


def test_the_new_keys_leave_the_stance_pacers_set_as_it_was() -> None:
    """The swing pacer's and the landing hold's keys, at their defaults (off), are not in set
    1.2-stroke-fast's file or dump, and its values and the network it builds are those of the code
    before they were added (sha256 of the values and of the tripod controller's network, seed 3)."""
    import hashlib

    from astrocpg.cpg.controller import CpgController

    p = load_params(FAST)
    for k in ("swing_every", "swing_delay", "hold_steps", "w_hold", "exp_hold"):
        assert k not in p.to_dict()["handover"]
    assert p.fingerprint()[:16] == "4b404884efa9e551"
    assert hashlib.sha256(repr(CpgController(p, seed=3).emulator.net).encode()).hexdigest()[:16] == "37ad7980e94a5f89"
