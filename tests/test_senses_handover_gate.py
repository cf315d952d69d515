"""The handover gate (set 1.16 only, docs/senses.md): a leg's tibia lift held on the chip
while one of its supporters is unloaded, released once it loads; off (w_handover_hold = 0) it
builds nothing."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS, LEGS, MOTOR_NEURONS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.reflexes import supporters
from astrocpg.cpg.senses import check_senses, senses_of, senses_params, with_senses
from astrocpg.errors import AstrocpgError

Z12 = np.zeros(12)
P19 = senses_of("astrocpg-cpg-1.9")
GATE = {"senses.w_handover_hold": 16}
TIBIA = JOINTS.index("LM_tibia")
FT = MOTOR_NEURONS.index("F_T_LM")


def _lift_with_rm_unloaded(keys: dict, load_after: int = 3, seed: int = 2):
    """LM's supporter RM has no load until ``load_after`` ticks after LM's first F_T spike;
    every other foot carries 3 N (LM's own none, so it does not stumble). Per tick from that
    spike on: F_T_LM's spikes, HT_LM's (0 without the gate) and the CPG's LM tibia target."""
    ctl = CpgController(with_senses(P19, keys), seed=seed, senses="elevator")
    ht = ctl.emulator.index("HT_LM") if "HT_LM" in ctl.emulator.names else None
    f = np.full(6, 3.0)
    f[LEGS.index("LM")] = 0.0
    f[LEGS.index("RM")] = 0.0
    rows, since = [], None
    for _ in range(400):
        ctl.feel_signals(f, Z12, 0.0, 0.0, 0.0)
        counts = ctl.step_counts(35.0)
        ctl.decode(counts)
        if since is None and counts[FT] > 0:
            since = 0
        if since is not None:
            rows.append((int(counts[FT]), 0 if ht is None else int(ctl.link.counts[ht]), float(ctl.decoder.theta[TIBIA])))
            since += 1
            if since == load_after:
                f[LEGS.index("RM")] = 3.0
            if since == load_after + 10:
                break
    assert since is not None, "LM lifted within 4 s"
    return np.array(rows)


def test_the_lift_waits_for_the_supporter_to_load() -> None:
    """Without the gate LM's tibia goes up with its first F_T spikes, RM unloaded or not; with
    it the lift stays pending (no HT spike, the target at 0) until RM has load, then goes out."""
    assert "RM" in supporters("LM")
    off = _lift_with_rm_unloaded({})
    assert off[0, 2] > 0.0  # the ungated lift: at once
    on = _lift_with_rm_unloaded(GATE)
    assert on[:3, 0].sum() >= 3  # F_T fired while RM was unloaded ...
    assert on[:3, 1].sum() == 0 and (on[:3, 2] == 0.0).all()  # ... and nothing of it went out
    # once RM carries load (from the 4th tick's inputs) the pending spikes go out, one a step
    out = on[3:, 1].sum()
    assert out > 0 and on[-1, 2] > 0.0
    assert on[:, 1].sum() <= on[:, 0].sum()  # HT never adds a lift spike
    first_out = 3 + int(np.flatnonzero(on[3:, 1])[0])
    assert first_out <= 5  # within two ticks of the load (UQ falls silent on the first load spike)


def test_with_every_supporter_loaded_ht_repeats_f_t() -> None:
    """All feet loaded: HT is F_T one step late, spike for spike (a tick's count may move to the next)."""
    ctl = CpgController(with_senses(P19, GATE), seed=3, senses="elevator")
    idx = [ctl.emulator.index(f"HT_{leg}") for leg in LEGS]
    ft = [MOTOR_NEURONS.index(f"F_T_{leg}") for leg in LEGS]
    tot_ft, tot_ht = np.zeros(6), np.zeros(6)
    for _ in range(300):
        ctl.feel_signals(np.full(6, 5.0), Z12, 0.0, 0.0, 0.0)
        c = ctl.step_counts(35.0)
        tot_ft += c[ft]
        tot_ht += ctl.link.counts[idx]
    assert tot_ft.min() > 10
    assert (tot_ft - tot_ht <= 1).all() and (tot_ht <= tot_ft).all()


def test_prelift_lets_the_first_spikes_out() -> None:
    """handover_prelift = 3: the first 3 lift spikes of the swing go out though RM is unloaded, the rest wait."""
    on = _lift_with_rm_unloaded({**GATE, "senses.handover_prelift": 3})
    assert on[:3, 1].sum() == 3 and on[:3, 0].sum() > 3
    assert on[2, 2] == pytest.approx(3 * 0.35 / 8)


def test_off_builds_nothing() -> None:
    names = CpgController(P19, seed=1, senses="on").emulator.names
    assert not any(n.startswith(("UQ_", "HG_", "HA_", "HT_", "HK_")) for n in names)
    assert CpgController(with_senses(P19, {"senses.w_handover_hold": 0}), seed=1, senses="on").emulator.names == names
    gated = CpgController(with_senses(P19, GATE), seed=1, senses="on").emulator.names
    assert len(gated) == len(names) + 24


def test_release_threshold_follows_the_weight() -> None:
    with pytest.raises(AstrocpgError, match="handover_release.vth_mant"):
        check_senses(senses_params(with_senses(P19, {"senses.w_handover_hold": 8})))
    with pytest.raises(AstrocpgError, match="w_handover_load"):
        check_senses(senses_params(with_senses(P19, {"senses.w_handover_load": 5})))
