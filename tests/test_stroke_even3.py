"""Sets 1.2-stroke-even3 and 1.2-stroke-even4: set 1.2-stroke-even2's walk in the paper's network, only values
differing: no pacer (the strokes from BN_T's connections, the stance push spread by the coxa extensors' own
registers), and bursts that end on the N-th spike (even3: the even rhythm at a quarter of even2's input weight;
even4: even2's rhythm with CI's voltage capped) (docs/tune.md, "The paper's network: astrocpg-cpg-1.2-stroke-even3")."""

from __future__ import annotations

from pathlib import Path

import pytest

from astrocpg.cpg.hexapod import build_cpg
from astrocpg.cpg.params import load_params

EVEN2, EVEN3, EVEN4 = "astrocpg-cpg-1.2-stroke-even2", "astrocpg-cpg-1.2-stroke-even3", "astrocpg-cpg-1.2-stroke-even4"
#: What each set changes of even2's values (besides dropping the [handover] section with its pacers).
CHANGED = {
    EVEN3: {("input", "w_inp"): 2, ("triplet_bn", "ci", "vth_mant"): 12000, ("triplet_bn", "ci", "vmin"): -1200000,
            ("network", "exp_mutual"): 1, ("network", "exp_handover"): 4, ("motor", "emn", "decay_u"): 100,
            ("motor", "emn", "refractory"): 13},
    EVEN4: {("triplet_bn", "ci", "vmax"): 3840000, ("motor", "emn", "decay_u"): 113, ("motor", "emn", "refractory"): 13,
            ("motor", "coxa_delay"): 22, ("decoder", "coxa_range"): [-0.2702, 0.1936], ("stroke", "coxa_gain"): 16.2,
            ("stroke", "tibia_gain"): 10.3488},
}


def _pop(d: dict, path: tuple[str, ...]) -> object:
    for k in path[:-1]:
        d = d[k]
    return d.pop(path[-1], None)  # (a register at the chip's default is not written: even2 has no CI vmax)


@pytest.mark.parametrize("name", [EVEN3, EVEN4])
def test_the_set_is_even2_s_values_in_the_paper_s_network(name: str) -> None:
    """No [handover] section (no pacer) and only the listed values differ from even2's; 64 compartments and
    70 connections (the paper's 68 and the 2 burst handovers), as set 1.2's (even2: 58, the pacers')."""
    a, b = load_params(EVEN2).to_dict(), load_params(name).to_dict()
    assert "handover" in a and "handover" not in b
    for d in (a, b):
        d.pop("version"), d.pop("handover", None)
    for path, value in CHANGED[name].items():
        assert _pop(b, path) == value, path
        _pop(a, path)
    assert a == b
    for s in (name, "astrocpg-cpg-1.2"):
        net, conns = build_cpg(load_params(s))
        assert len(net.compartments) == 64 and len(conns) == 70
        assert sum(c.role == "burst handover" for c in conns) == 2
    assert len(build_cpg(load_params(EVEN2))[1]) == 58


@pytest.mark.parametrize("name", [EVEN3, EVEN4])
def test_every_complete_burst_has_exactly_n_spikes(name: str) -> None:
    """Fig. 3's burst size on 8 seeds: every complete burst at 40 Hz has N S spikes, for the set's N (92) and
    for N = 60 (set 1.2-stroke-even2: 92-93 and 60-61)."""
    from astrocpg.experiments.burst import burst

    for n in (92, 60):
        p = load_params(name).replace({"triplet_bn.burst_spikes": n})
        sizes: set[int] = set()
        for seed in range(8):
            b = [x for x in burst(seed=seed, params=p, duration_s=8.0).summary["bursts"] if 500 < x["start_ms"] <= 3500]
            assert len(b) >= 3
            sizes |= {x["spikes"] for x in b[:-1]}
        assert sizes == {n}, (n, sizes)


@pytest.mark.parametrize("name", [EVEN3, EVEN4])
def test_the_set_is_silent_at_5_hz_and_lets_go(name: str) -> None:
    """The tune's chip constraints on their 8 seeds: no spike at 5 Hz, no burst 1.5 s after Fig. 3's drop."""
    from astrocpg.experiments.tune.objectives import let_go, silence_5hz

    p = load_params(name)
    assert silence_5hz(p, list(range(8))) == 0 and let_go(p, list(range(8))) == 0


@pytest.mark.parametrize("name, measured", [(EVEN3, 0.1351), (EVEN4, 0.1336)])
def test_the_set_walks_as_documented(name: str, measured: float, tmp_path: Path) -> None:
    """docs/tune.md: judged at 50 Hz, 13.33 (even3) and 13.19 cm/s (even4) over 10 seeds x 60 s of
    SeedSequence(1001); here the judge's first 2 seeds x 60 s at 50 Hz (measured 13.51 and 13.36 cm/s), within
    3 %, no fall, three loaded feet at every tick."""
    from astrocpg.experiments.tune.judge import judge

    j = judge(name, rates="50", trials=2, duration_s=60.0, seed=1001, out=tmp_path / "j", processes=2)
    r = j["per_rate"][0]
    assert r["falls"] == 0 and r["ticks_fewer_than_3_feet"] == 0, r
    assert r["mean_speed_m_s"] == pytest.approx(measured, rel=0.03), r
