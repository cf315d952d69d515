"""The handover (cpg/handover.py): PL lowers the swing triplet before its phase ends."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import LEGS, TRIPLETS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.handover import pl_name
from astrocpg.cpg.params import ParamsError, load_params, params_from_dict
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.errors import AstrocpgError
from astrocpg.loop import run_walk

BASE = "astrocpg-cpg-1.2-stroke-lift"


def with_handover(base: str = BASE, **values: int):
    """``base`` with a [handover] section: the keys given, the rest off (no PL, no lift delay)."""
    d = load_params(base).to_dict()
    d["handover"] = {"lower_at": 0, "w_lower": 100, "exp_lower": 6, "lift_delay": 0, "stance_every": 0,
                     "stance_delay": 0, **values}
    return params_from_dict(d)


def spikes(params, rate_hz: float, seed: int, names: list[str], ticks: int = 600) -> dict[str, np.ndarray]:
    """Each compartment's spike train (0/1 per step) from the controller alone, no body."""
    c = CpgController(params, seed=seed, probes=tuple(f"{n}.spikes" for n in names))
    c.set_rates({"sensory": rate_hz})
    for _ in range(ticks):
        c.step()
    data = c.emulator.probe_data()
    return {n: data[f"{n}.spikes"][0] for n in names}


def test_a_section_that_is_off_walks_as_the_base_bit_for_bit() -> None:
    """With ``lower_at`` 0 and ``lift_delay`` 0 the section builds no compartment and changes no
    synapse: every tick's counts, targets and body state are the base set's."""
    off = with_handover()
    a, b = CpgController(load_params(BASE)), CpgController(off)
    na, nb = a.emulator.net, b.emulator.net
    assert na.names == nb.names
    assert np.array_equal(na.cparams, nb.cparams) and np.array_equal(na.syn_tab, nb.syn_tab)
    for seed in (1, 4):
        sched = RateSchedule.parse("0:5,1:50")
        x = run_walk(sched, 4.0, seed=seed, params=BASE)
        y = run_walk(sched, 4.0, seed=seed, params=off)
        assert np.array_equal(x.counts, y.counts) and np.array_equal(x.targets, y.targets)
        assert np.array_equal(x.qpos, y.qpos)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_pl_fires_once_a_phase_on_spike_lower_at_and_lowers_its_own_triplet(seed: int) -> None:
    """On the chip at 50 Hz: PL_L fires exactly once in each of BN_L's bursts, on its ``lower_at``-th S
    spike (counted from the burst's start, which IN's reset marks), before IN; and its triplet's
    tibia extensors fire within 20 steps after it while the other triplet's stay silent then."""
    n = 80
    p = with_handover(lower_at=n, w_lower=255, exp_lower=6)
    own = list(TRIPLETS["BN_L"])
    other = [leg for leg in LEGS if leg not in own]
    names = ["BN_L.S", "BN_L.IN", pl_name("BN_L"), *(f"E_T_{leg}" for leg in LEGS)]
    tr = spikes(p, 50.0, seed, names)
    s, inn, pl = (np.flatnonzero(tr[k]) for k in ("BN_L.S", "BN_L.IN", "PL_L"))
    assert len(inn) >= 3 and len(pl) >= 3
    starts = np.concatenate([[0], inn[:-1]])
    for a, b in zip(starts, inn):  # each burst: from the previous IN spike to this one
        burst = s[(s > a) & (s <= b)]
        mine = pl[(pl > a) & (pl <= b)]
        assert len(burst) == load_params(BASE).triplet_bn.burst_spikes
        assert len(mine) == 1, (a, b, mine)
        # PL's spike comes one step (the synaptic delay) after the n-th S spike of the burst
        assert mine[0] == burst[n - 1] + 1, (mine[0], burst[n - 1])
        win = slice(mine[0], mine[0] + 20)
        assert all(tr[f"E_T_{leg}"][win].any() for leg in own)
        assert not any(tr[f"E_T_{leg}"][win].any() for leg in other)


def test_without_pl_the_extensors_wait_for_in() -> None:
    """The same seed without PL: no tibia extensor of BN_L's triplet fires between the burst's
    80th S spike and IN (the lowering waits for the phase's end): PL is what moves it."""
    p = with_handover()
    own = list(TRIPLETS["BN_L"])
    tr = spikes(p, 50.0, 1, ["BN_L.S", "BN_L.IN", *(f"E_T_{leg}" for leg in own)])
    s, inn = np.flatnonzero(tr["BN_L.S"]), np.flatnonzero(tr["BN_L.IN"])
    starts = np.concatenate([[0], inn[:-1]])
    for a, b in zip(starts, inn):
        burst = s[(s > a) & (s <= b)]
        win = slice(burst[79] + 1, b + 1)
        assert not any(tr[f"E_T_{leg}"][win].any() for leg in own)


def test_the_lift_delay_moves_the_lift_by_its_steps() -> None:
    """``lift_delay`` d: every F_T spike comes d steps later than without it, for as long as the
    rhythm is the same (the first phases, before the body's feedback, here none, could differ)."""
    a = spikes(with_handover(), 50.0, 2, ["F_T_LF"], ticks=150)["F_T_LF"]
    b = spikes(with_handover(lift_delay=7), 50.0, 2, ["F_T_LF"], ticks=150)["F_T_LF"]
    ia, ib = np.flatnonzero(a), np.flatnonzero(b)
    assert len(ia) > 10
    k = min(len(ia), len(ib)) - 1
    assert np.array_equal(ib[:k], ia[:k] + 7)


@pytest.mark.parametrize("lower_at", [1, 92, 200])
def test_a_lowering_outside_the_burst_is_refused(lower_at: int) -> None:
    """``lower_at`` must fall within the triplet's burst (2 .. burst_spikes - 1), or be 0 (off)."""
    with pytest.raises(AstrocpgError, match="handover.lower_at"):
        CpgController(with_handover(lower_at=lower_at))
    with pytest.raises(ParamsError, match="handover.lower_at"):
        with_handover(lower_at=-1)


@pytest.mark.parametrize("every", [5, 6])
def test_the_stance_pacer_spreads_the_push_over_the_phase(every: int) -> None:
    """On the chip at 50 Hz: SP_L fires on every ``every``-th S spike of each of BN_L's bursts (one step
    after it, burst_spikes // every times, the count restarting with each burst), and every stance
    stroke spike (E_C) of the other triplet's legs follows one of SP's spikes by the pacer's delay
    (the swing legs' BN_T bursts no longer drive the stance strokes)."""
    delay = 25
    p = with_handover(stance_every=every, stance_delay=delay)
    other = [leg for leg in LEGS if leg not in TRIPLETS["BN_L"]]
    tr = spikes(p, 50.0, 3, ["BN_L.S", "BN_L.IN", "SP_L", "SP_R", *(f"E_C_{leg}" for leg in other)])
    s, inn, sp = (np.flatnonzero(tr[k]) for k in ("BN_L.S", "BN_L.IN", "SP_L"))
    n = load_params(BASE).triplet_bn.burst_spikes
    assert len(inn) >= 3
    for a, b in zip(np.concatenate([[0], inn[:-1]]), inn):
        burst = s[(s > a) & (s <= b)]
        mine = sp[(sp > a) & (sp <= b + 1)]
        assert np.array_equal(mine, burst[every - 1::every] + 1), (mine, burst[every - 1::every] + 1)
        assert len(mine) == n // every
    sp_r = np.flatnonzero(tr["SP_R"])
    for leg in other:
        ec = np.flatnonzero(tr[f"E_C_{leg}"])
        ec = ec[ec > inn[0] + delay + 5]  # from the first whole burst of BN_L on
        assert len(ec) > 10
        lag = ec[:, None] - sp[None, :] - delay
        assert ((lag >= 1) & (lag <= 3)).any(axis=1).all(), leg  # each follows an SP_L spike
        assert not np.isin(ec[:, None] - delay - np.arange(1, 4), sp_r).any()  # never SP_R's


@pytest.mark.parametrize("every", [4, 5])
def test_the_swing_pacer_spreads_the_swing_stroke_over_the_phase(every: int) -> None:
    """On the chip at 50 Hz: SW_L fires on every ``every``-th S spike of each of BN_L's bursts (one step
    after it, burst_spikes // every times, the count restarting with each burst), and every swing
    stroke spike (F_C) of its own triplet's legs follows one of SW_L's spikes by the pacer's delay
    (the legs' BN_T bursts no longer drive the swing strokes)."""
    delay = 40
    p = with_handover(stance_every=6, stance_delay=25, swing_every=every, swing_delay=delay)
    own = list(TRIPLETS["BN_L"])
    tr = spikes(p, 50.0, 3, ["BN_L.S", "BN_L.IN", "SW_L", "SW_R", *(f"F_C_{leg}" for leg in own)])
    s, inn, sw = (np.flatnonzero(tr[k]) for k in ("BN_L.S", "BN_L.IN", "SW_L"))
    n = load_params(BASE).triplet_bn.burst_spikes
    assert len(inn) >= 3
    for a, b in zip(np.concatenate([[0], inn[:-1]]), inn):
        burst = s[(s > a) & (s <= b)]
        mine = sw[(sw > a) & (sw <= b + 1)]
        assert np.array_equal(mine, burst[every - 1::every] + 1), (mine, burst[every - 1::every] + 1)
        assert len(mine) == n // every
    sw_r = np.flatnonzero(tr["SW_R"])
    for leg in own:
        fc = np.flatnonzero(tr[f"F_C_{leg}"])
        fc = fc[fc > inn[0] + delay + 5]
        assert len(fc) > 10
        lag = fc[:, None] - sw[None, :] - delay
        assert ((lag >= 1) & (lag <= 3)).any(axis=1).all(), leg  # each follows an SW_L spike
        assert not np.isin(fc[:, None] - delay - np.arange(1, 4), sw_r).any()  # never SW_R's


@pytest.mark.parametrize("hold", [30, 45])
def test_the_landing_hold_counts_its_steps_from_the_other_triplets_lowering(hold: int) -> None:
    """On the chip at 50 Hz: after each spike of BN_R's IN (the right triplet's lowering command) LH_L
    fires on exactly the ``hold`` steps that follow it, no other; its timer TM_L fires once, on the
    last of them; and no tibia BN of the left triplet starts a burst (its lift) during the hold."""
    p = with_handover(hold_steps=hold, w_hold=-50, exp_hold=0)
    own = list(TRIPLETS["BN_L"])
    tr = spikes(p, 50.0, 3, ["BN_R.IN", "LH_L", "TM_L", *(f"BN_T_{leg}.S" for leg in own)])
    inr, lh, tm = (np.flatnonzero(tr[k]) for k in ("BN_R.IN", "LH_L", "TM_L"))
    assert len(inr) >= 3
    expect = np.concatenate([np.arange(i + 1, i + 1 + hold) for i in inr if i + hold < len(tr["LH_L"])])
    assert np.array_equal(lh[lh <= expect[-1]], expect)
    assert np.array_equal(tm[tm <= expect[-1]], np.array([i + hold for i in inr if i + hold < len(tr["LH_L"])]))
    for leg in own:
        bt = tr[f"BN_T_{leg}.S"]
        for i in inr:
            assert not bt[i + 1:i + 1 + hold].any(), (leg, i)
