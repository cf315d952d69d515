"""A stroke that grows with the drive (cpg/stroke.py): the stroke-gain neuron SG and its decoder."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import ParamsError, default_params, load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.stroke import SG, StrokeDecoder
from astrocpg.errors import AstrocpgError
from astrocpg.loop import run_walk

COXA = [i for i, j in enumerate(JOINTS) if j.endswith("coxa")]


def chip_only(params, rate_hz: float, seed: int, ticks: int = 1200, settle: int = 300):
    """SG's rate (spikes per step, mean over the ticks after ``settle``) and each coxa's commanded
    stroke (peak to peak of its targets), from the controller alone (no body)."""
    c = CpgController(params, seed=seed)
    c.set_rates({"sensory": rate_hz})
    rates, q = [], []
    for _ in range(ticks):
        q.append(c.decode(c.step()))
        rates.append(c.decoder.sg_rate())
    q_ = np.array(q[settle:])
    return float(np.mean(rates[settle:])), float(np.mean(np.ptp(q_[:, COXA], axis=0)))


def test_the_base_set_with_gains_0_walks_as_1_2_bit_for_bit() -> None:
    """Set 1.2-stroke has SG in its network but gains of 0: every tick's targets, counts and
    body state are set 1.2's (the fast path for 1.2, the general path for 1.2-stroke)."""
    p = load_params("astrocpg-cpg-1.2-stroke")
    assert p.stroke is not None and p.stroke.coxa_gain == p.stroke.tibia_gain == 0.0
    d, d12 = p.to_dict(), default_params().to_dict()
    assert {k: v for k, v in d.items() if k not in ("version", "stroke")} == \
        {k: v for k, v in d12.items() if k != "version"}  # it differs from 1.2 by its [stroke] section only
    for seed in (1, 4):
        sched = RateSchedule.parse("0:5,1:50")
        a = run_walk(sched, 4.0, seed=seed)
        b = run_walk(sched, 4.0, seed=seed, params=p)
        assert np.array_equal(a.counts, b.counts) and np.array_equal(a.targets, b.targets)
        assert np.array_equal(a.qpos, b.qpos)


def test_sg_is_silent_below_its_floor_and_faster_above() -> None:
    """SG codes the drive: silent at 5 Hz (sensory noise) and below its floor, firing faster the
    higher the rate above it; the decoder's scale is 1 + gain * that rate."""
    p = load_params("astrocpg-cpg-1.2-stroke").replace({"stroke.coxa_gain": 5.0})
    for seed in (1, 2, 3):
        r = {hz: chip_only(p, hz, seed)[0] for hz in (5.0, 20.0, 35.0, 50.0)}
        assert r[5.0] == 0.0 and r[20.0] == 0.0, r  # the shipped base's floor is ~20 Hz
        assert 0.0 < r[35.0] < r[50.0] < 0.2, r


def test_the_commanded_stroke_grows_with_the_rate() -> None:
    """With a coxa gain the same 16 spikes a phase command a longer coxa stroke at 50 Hz than at
    35 Hz; with gain 0 (set 1.2) the stroke is the decoder's range at both."""
    base = load_params("astrocpg-cpg-1.2-stroke")
    grown = base.replace({"stroke.coxa_gain": 5.0})
    for seed in (1, 2):
        s0 = {hz: chip_only(base, hz, seed)[1] for hz in (35.0, 50.0)}
        assert s0[35.0] == pytest.approx(0.54) and s0[50.0] == pytest.approx(0.54)
        s = {hz: chip_only(grown, hz, seed)[1] for hz in (35.0, 50.0)}
        assert s[50.0] > 1.1 * s[35.0] > 1.1 * 0.54, s


def test_the_decoder_scales_range_and_step() -> None:
    """One spike moves a coxa by (hi - lo) / T_j * s, clipped to [lo * s, hi * s], s = 1 + gain * rate."""
    p = load_params("astrocpg-cpg-1.2-stroke").replace({"stroke.coxa_gain": 2.0, "stroke.tibia_gain": 1.0,
                                                        "stroke.window_ticks": 2})
    # a window of 2 ticks (20 steps): 5 spikes a tick is a rate of 0.25 after one tick, 0.5 from the second
    d = StrokeDecoder(p)
    counts = np.zeros(24, np.int64)
    d.sg_count = 5
    d.targets(counts)
    assert d.sg_rate() == 0.25 and np.allclose(d.scale[COXA], 1.5)
    q = d.targets(counts)
    assert d.sg_rate() == 0.5 and np.allclose(d.scale[COXA], 2.0) and np.allclose(np.delete(d.scale, COXA), 1.5)
    assert np.array_equal(q, np.zeros(12))  # no motor spikes: the standing pose
    flex = d._flex[COXA[0]]
    counts[flex] = 100  # far more than T_j: clipped at the scaled front end
    q = d.targets(counts)
    assert q[COXA[0]] == pytest.approx(0.27 * 2.0)
    counts[flex] = 0
    counts[d._ext[COXA[0]]] = 1
    q = d.targets(counts)
    assert q[COXA[0]] == pytest.approx(0.27 * 2.0 - 0.54 / 16 * 2.0)
    d.reset()
    assert d.sg_rate() == 0.0 and np.array_equal(d.scale, np.ones(12))


def test_a_stroke_set_is_checked_like_any_other() -> None:
    p = load_params("astrocpg-cpg-1.2-stroke")
    with pytest.raises(ParamsError, match="stroke.coxa_gain"):
        p.replace({"stroke.coxa_gain": -1.0})
    with pytest.raises(ParamsError, match="stroke.window_ticks"):
        p.replace({"stroke.window_ticks": 0})
    emu = CpgController(p).emulator
    assert len(emu.net.names) == 65 and emu.net.names[emu.index(SG)] == SG  # the 64 of the paper and SG
    with pytest.raises(AstrocpgError, match="no compartment named 'SG'"):
        CpgController(default_params()).emulator.index(SG)  # set 1.2's network has no SG


def test_the_shipped_stroke_set_walks_as_documented(tmp_path) -> None:
    """docs/tune.md: set 1.2-stroke-tuned on 10 unseen seeds x 60 s walks 12.10 cm/s at 50 Hz and
    8.36 at 35 Hz; here 2 seeds x 60 s of the same sequence: each mean within its seeds' spread of
    the figure (3 % at 50 Hz, 5 % at 35 Hz, where the ten seeds span 11.87-12.46 and 8.00-8.65),
    50 Hz at least 1.15 times 35 Hz, no fall, the rhythm and the astrocytes set 1.2's."""
    from astrocpg.experiments.tune.judge import judge

    j = judge("astrocpg-cpg-1.2-stroke-tuned", rates="35,50", trials=2, duration_s=60.0, seed=1001, out=tmp_path,
              processes=2)
    r35, r50 = j["per_rate"]
    assert r35["falls"] == r50["falls"] == 0
    assert r35["mean_speed_m_s"] == pytest.approx(0.0836, rel=0.05), r35
    assert r50["mean_speed_m_s"] == pytest.approx(0.1210, rel=0.03), r50
    assert r50["mean_speed_m_s"] >= 1.15 * r35["mean_speed_m_s"]
    p = load_params("astrocpg-cpg-1.2-stroke-tuned")
    d12 = default_params()
    assert (p.triplet_bn, p.tibia_bn, p.network, p.input) == (d12.triplet_bn, d12.tibia_bn, d12.network, d12.input)
    assert p.stroke is not None and p.stroke.coxa_gain > 0
