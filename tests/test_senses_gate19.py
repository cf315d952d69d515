"""Set 1.9's fault gate tells a failed coxa servo from a leg held by the ground
(docs/senses.md): a stumble of a leg (the elevator's ST) resets that leg's error counter SE.
On the chip with made-up signals, and in the closed loop at the figures the docs report."""

from __future__ import annotations

import dataclasses
import hashlib
import math

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS, LEGS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import SETS_DIR, default_params, load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import SENSES_VERSION, senses_of, with_senses
from astrocpg.faults import FaultSchedule
from astrocpg.loop import run_walk

#: What the benchmark's --senses-set gives 1.5's senses to make 1.8's, and 1.9's.
CHANGES_18 = {"stroke_max_rad": 0.3, "w_boost": 16, "fault_hz_per_rad": 100000.0, "w_stroke_damp": -32}
CHANGES_19 = {**CHANGES_18, "w_stumble_reset": -255}
P15 = senses_of("astrocpg-cpg-1.5")
P18 = with_senses(P15, {f"senses.{k}": v for k, v in CHANGES_18.items()})
P19 = with_senses(P15, {f"senses.{k}": v for k, v in CHANGES_19.items()})

#: Per set before 1.9: its values' fingerprint and the sha256 (first 16 hex digits) of the
#: network it builds (tripod controller, seed 3, senses on and all; multi-gait controller, on),
#: as the code built them before the stumble reset's key was added.
FINGERPRINTS: dict[str, tuple[str, str, str, str]] = {
    "astrocpg-cpg-1.2": ("47fb4fe024a075507bf12c1b1786676f22905b90df8141078c12930f922d06b3",
        "9358aa57818f27da", "66c65836df778470", "671e007f3a34ea70"),
    "astrocpg-cpg-1.2-stroke": ("07a7a2d60f81f4715d6717562e8ba1daf4cb0e6fca3eaa293098cece00f5249d",
        "d484810ebf0449fb", "fadcf903b1d08d5c", "671e007f3a34ea70"),
    "astrocpg-cpg-1.2-stroke-lift": ("edb705f653fd8035aba2de9579f23bdc7a4200a4148b59a0f0da8481a5890a84",
        "fe571d1c78119212", "350bb2c5632e7251", "0012684b772b5ac1"),
    "astrocpg-cpg-1.2-stroke-support": ("ef80ab00ca7336c0aad0cd6086722a57b33a29c16263d7f7d8d391dd411d21c5",
        "b36f03c6afe2df75", "c78a52c71ab614ad", "a47781a7c0dcc438"),
    "astrocpg-cpg-1.2-stroke-tuned": ("ff4d5cd7ef735c99f6f919e737164b3901f1eddb568652efab962e05ebe3dc85",
        "b36f03c6afe2df75", "c78a52c71ab614ad", "a47781a7c0dcc438"),
    "astrocpg-cpg-1.2-tuned": ("b7c529cdd4dcf94bba379c3a44667eca1f02f680863286b57a0cbe2ce4c35b6f",
        "7fa94d503766290a", "3ebc6786f705b94d", "77cfd4c944423632"),
    "astrocpg-cpg-1.3": ("9bef60d03b2c6339ce8af353ad992cdefcea84e39d8102f64d3cff8d77672af5",
        "d1f46b6dde129e19", "3f0ef66da7e51d89", "5d5698078685240b"),
    "astrocpg-cpg-1.4": ("dd4b8a164027c2bc98b6c92ad8346985b1d93e20c3776fb679af158a5d645bc4",
        "ed0b7834fd6b9c66", "263ab90a39ff21cd", "419b452f5272c678"),
    "astrocpg-cpg-1.5": ("f6a8e716eb2e7ba5d2d03a82a68a5ccacb1a79b1205b28809983f7c7b9399d65",
        "d1f46b6dde129e19", "3f0ef66da7e51d89", "5d5698078685240b"),
    "astrocpg-cpg-1.6": ("e705c602b2988af7f83e4568f18fb63957cdfa284561d96a84f9f02a9e321c7a",
        "f6762a60b7c95efc", "84341f67a6f340f6", "8a22a71d34a9e404"),
    "astrocpg-cpg-1.8": ("79f19a35d5750bdc3484a9498e67b0630c0fd58acee628a2b5d1c25f37ab0b0c",
        "70ceb37e1c49adde", "9212d2c5eaccc67c", "ec4243762a150311"),
}


def _net_hash(net: object) -> str:
    return hashlib.sha256(repr(net).encode()).hexdigest()[:16]


def test_set_19_is_18_with_the_stumble_reset() -> None:
    p18, p19 = load_params("astrocpg-cpg-1.8"), load_params("astrocpg-cpg-1.9")
    assert p18.senses is not None and p19.senses is not None
    assert dataclasses.replace(p18.senses, w_stumble_reset=-255) == p19.senses
    assert dataclasses.replace(p19, version=p18.version, senses=p18.senses) == p18
    assert P19.senses == p19.senses
    for v in ("1.4", "1.5", "1.6", "1.8"):  # the new key defaults to off and is not in the older files
        s = load_params(f"astrocpg-cpg-{v}").senses
        assert s is not None and s.w_stumble_reset == 0
        assert "w_stumble_reset" not in (SETS_DIR / f"astrocpg-cpg-{v}.toml").read_text()
        assert "w_stumble_reset" not in load_params(f"astrocpg-cpg-{v}").to_dict()["senses"]


@pytest.mark.parametrize("version", sorted(FINGERPRINTS))
def test_older_sets_build_the_networks_they_did(version: str) -> None:
    """The set's values (its fingerprint) and the networks it builds are those of the code before
    the stumble reset: a key added at its default changes neither."""
    from astrocpg.cpg.gaits import GaitController

    p = load_params(version)
    if p.senses is None and SENSES_VERSION != "astrocpg-cpg-1.5":  # a set without [senses] takes the default's
        assert p.fingerprint() == FINGERPRINTS[version][0]
        return
    got = (p.fingerprint(), _net_hash(CpgController(p, seed=3, senses="on").emulator.net),
           _net_hash(CpgController(p, seed=3, senses="all").emulator.net),
           _net_hash(GaitController(p, seed=3, senses="on").emulator.net))
    assert got == FINGERPRINTS[version]


def _held_or_stuck(params, seed: int, case: str, ticks: int = 700) -> tuple[float, int, int]:
    """Drive the elevator and the heading circuit (the heading turned left: TR steers all
    along) with the CPG walking at 35 Hz and a made-up body, and return LM's largest extra
    stroke forward, the SE spikes of the left front and middle coxae and their ST spikes.
    The swing is timed by the legs' own F_T spikes (the first after stance starts it).
    ``stuck``: LF and LM's coxae 0.35 rad off their command at every tick (its sign turning
    every 330 ms), their feet unloaded in swing and loaded (5 N) in stance: a failed servo,
    the leg swings free. ``held``, as steps:40 gives it (docs/senses.md): 120 ms into each
    swing the coxa falls 0.42 rad behind its command for 240 ms, into the stance, while the
    foot, unloaded for the first 50 ms of the swing, carries 6 N (pressed against a riser)."""
    p = params.senses
    ctl = CpgController(params, seed=seed, senses="elevator,heading")
    legs = ("LF", "LM")
    coxa = [JOINTS.index(f"{leg}_coxa") for leg in legs]
    ix = ctl.emulator.index
    ft, et = [ix(f"F_T_{leg}") for leg in legs], [ix(f"E_T_{leg}") for leg in legs]
    se, st = [ix(f"SE_{leg}") for leg in legs], [ix(f"ST_{leg}") for leg in legs]
    feet = [LEGS.index(leg) for leg in legs]
    age = np.full(2, 10_000)  # ticks since the leg's swing began
    lifting = np.zeros(2, bool)  # F_T has fired since the last E_T
    fwd, n_se, n_st = 0.0, 0, 0
    for k in range(ticks):
        e12, loads = np.zeros(12), np.full(6, 5.0)
        if case == "stuck":
            e12[coxa] = 0.35 if (k // 33) % 2 else -0.35
            loads[feet] = np.where(lifting, 0.0, 5.0)
        else:
            e12[coxa] = np.where((age >= 12) & (age < 36), 0.42, 0.0)
            loads[feet] = np.where(age < 5, 0.0, 6.0)
        ctl.feel_signals(loads, e12, 0.0, 0.0, p.yaw_event_rad / 0.01 if k < 40 else 0.0)
        ctl.decode(ctl.step_counts(35.0))
        c = ctl.link.counts
        start = (c[ft] > 0) & ~lifting
        lifting = np.where(c[et] > 0, False, lifting | (c[ft] > 0))
        age = np.where(start, 0, age + 1)
        fwd = max(fwd, float(ctl.link.decoder.stroke_fwd[LEGS.index("LM")]))
        n_se += int(c[se].sum())
        n_st += int(c[st].sum())
    return fwd, n_se, n_st


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_stumble_tells_a_held_leg_from_a_failed_coxa(seed: int) -> None:
    """The same coxa error opens 1.8's gate whether the leg is held by the ground or its servo
    has failed; 1.9's opens only for the failed servo, whose leg does not stumble."""
    fwd, n_se, n_st = _held_or_stuck(P19, seed, "stuck")
    assert n_se >= 3 and fwd > 0.1  # a failed coxa: the left legs' strokes grow, as with 1.8
    assert _held_or_stuck(P18, seed, "stuck")[0] > 0.1
    held18 = _held_or_stuck(P18, seed, "held")
    assert held18[1] >= 3 and held18[0] > 0.1 and held18[2] > 100  # 1.8: the held leg looks failed
    fwd, n_se, n_st = _held_or_stuck(P19, seed, "held")
    assert n_st > 100 and n_se == 0 and fwd == 0.0  # 1.9: it stumbles, so SE never fires


def _walk(params, seed: int, duration: float, terrain: str = "flat", fault: str | None = None):
    kw = {"faults": FaultSchedule([fault])} if fault else {}
    return run_walk(RateSchedule.constant(35.0), duration, seed=seed, terrain=terrain, senses="on", params=params, **kw)


@pytest.mark.parametrize("leg, seed", [("LM", 3), ("RM", 1)])
def test_19_keeps_a_stuck_middle_coxas_progress(leg: str, seed: int) -> None:
    """A middle coxa stuck at 10 s: with 1.9 the heading stays within 15 degrees and the
    progress keeps >= 0.6 of the fault-free walk's (1.5: under 0.6)."""
    free = _walk(P19, seed, 40.0)  # no fault: the gate never opens, 1.5's walk
    ref = float(free.position[-1, 0] - free.position[1000, 0])
    w = _walk(P19, seed, 40.0, fault=f"10:stuck:{leg}_coxa")
    prog = float(w.position[-1, 0] - w.position[1000, 0]) / ref
    dev = math.degrees(float(np.abs(np.unwrap(w.heading_rad)[1000:]).max()))
    assert not w.fell and prog >= 0.6 and dev <= 15.0


@pytest.mark.parametrize("seed", [3, 5])
def test_19_climbs_where_18_fell(seed: int) -> None:
    """steps:40, seeds on which 1.8's gate opened and the robot fell: with 1.9 the gate stays
    shut and the walk is 1.5's spike for spike, past 1.5 m without a fall."""
    a, b = _walk(P15, seed, 60.0, "steps:40"), _walk(P19, seed, 60.0, "steps:40")
    assert np.array_equal(a.counts, b.counts) and np.array_equal(a.position, b.position)
    assert not b.fell and b.position[-1, 0] >= 1.5
    assert _walk(P18, seed, 60.0, "steps:40").fell
