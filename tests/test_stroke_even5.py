"""Set 1.2-stroke-even5: set 1.2-stroke-even4 with a higher lift, a longer and earlier coxa stroke and quicker coxa
extensors, found by `astrocpg tune` (docs/tune.md, "A higher lift: astrocpg-cpg-1.2-stroke-even5"): the paper's
network, only values differing."""

from __future__ import annotations

from pathlib import Path

import pytest

from astrocpg.cpg.hexapod import build_cpg
from astrocpg.cpg.params import load_params

EVEN4, EVEN5 = "astrocpg-cpg-1.2-stroke-even4", "astrocpg-cpg-1.2-stroke-even5"
#: What even5 changes of even4's values: trial 12 of the tune 'stroke-even5-2', unrounded.
CHANGED = {("decoder", "tibia_range"): [0.0, 0.34354106954647234],
           ("decoder", "coxa_range"): [-0.26755628069566256, 0.18414545051902695],
           ("stroke", "coxa_gain"): 17.780339857280484, ("stroke", "tibia_gain"): 10.02648348764376,
           ("motor", "coxa_delay"): 17, ("motor", "emn", "decay_u"): 75}


def _pop(d: dict, path: tuple[str, ...]) -> object:
    for k in path[:-1]:
        d = d[k]
    return d.pop(path[-1])


def test_the_set_is_even4_s_network_with_the_tuned_values() -> None:
    """Only the listed values differ from even4's, besides the [senses] it walks with (1.15's, the error floor
    at 0.6 rad); 64 compartments and 70 connections (the paper's 68 and the 2 burst handovers), as set 1.2's."""
    from astrocpg.cpg.senses import senses_of, with_senses

    assert load_params(EVEN5).senses == with_senses(senses_of("astrocpg-cpg-1.15"),
                                                    {"senses.err_floor_rad": 0.6}).senses
    a, b = load_params(EVEN4).to_dict(), load_params(EVEN5).to_dict()
    for d in (a, b):
        d.pop("version")
        d.pop("senses", None)
    for path, value in CHANGED.items():
        assert _pop(b, path) == value, path
        _pop(a, path)
    assert a == b
    net, conns = build_cpg(load_params(EVEN5))
    assert len(net.compartments) == 64 and len(conns) == 70
    assert sum(c.role == "burst handover" for c in conns) == 2


def test_the_set_is_silent_at_5_hz_and_lets_go() -> None:
    """The tune's chip constraints on their 8 seeds: no spike at 5 Hz, no burst 1.5 s after Fig. 3's drop."""
    from astrocpg.experiments.tune.objectives import let_go, silence_5hz

    p = load_params(EVEN5)
    assert silence_5hz(p, list(range(8))) == 0 and let_go(p, list(range(8))) == 0


def test_the_set_walks_as_documented(tmp_path: Path) -> None:
    """docs/tune.md: judged at 50 Hz, 14.33 cm/s over 10 seeds x 60 s of SeedSequence(1001) (14.13 on
    SeedSequence(2002)); here the judge's first 2 seeds x 60 s at 50 Hz (measured 14.45 and 14.56 cm/s), within 3 %, no
    fall, three loaded feet at every tick."""
    from astrocpg.experiments.tune.judge import judge

    j = judge(EVEN5, rates="50", trials=2, duration_s=60.0, seed=1001, out=tmp_path / "j", processes=2)
    r = j["per_rate"][0]
    assert r["falls"] == 0 and r["ticks_fewer_than_3_feet"] == 0, r
    assert r["mean_speed_m_s"] == pytest.approx(0.1450, rel=0.03), r


@pytest.mark.parametrize("seed", [3, 4])
def test_with_its_senses_rough_25_walks_at_09_of_flat(seed: int) -> None:
    """35 Hz, 60 s (docs/tune.md, "The tuned set's senses": 0.94 of flat over seeds 1-10): with its own
    senses on, rough:25 at >= 0.9 of the same seed's flat walk (measured 0.99 and 0.95) and no fall; with
    senses off under half of it (0.40, and backwards on seed 4)."""
    import numpy as np

    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk

    def speed(senses: str, terrain: str) -> float:
        log = run_walk(RateSchedule.constant(35), 60, seed=seed, terrain=terrain, senses=senses,
                       params=load_params(EVEN5))
        assert not log.fell
        i0 = int(np.searchsorted(log.time_s, 5.0))
        return float((log.position[-1, 0] - log.position[i0, 0]) / (log.time_s[-1] - log.time_s[i0]))

    flat = speed("on", "flat")
    assert speed("on", "rough:25") >= 0.9 * flat
    assert speed("off", "rough:25") < 0.5 * flat
