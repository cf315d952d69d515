"""Set 1.11's incline gate (docs/senses.md, set 1.11): on the chip, a nose-up pitch that lasts
shuts the elevator's stumble relays and the posture's nose-up relays, one that comes and goes
(a climb up stairs) leaves every spike as it was; the keys leave every older set's network as
it was; and 1.11's figures in the closed loop, at the values docs/senses.md measured."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import JOINTS, LEGS, MOTOR_NEURONS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import load_params, shipped_versions
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import SENSES_VERSION, INCLINE_INPUT, SensesConfig, input_names, senses_of, senses_params
from astrocpg.loop import run_walk

NEW_KEYS = ("incline_hz_per_rad", "incline_deadband_rad", "incline", "w_incline", "incline_flag",
            "w_incline_stumble", "w_incline_posture")


def _swing_on(version: str, pitch_of_tick, seed: int, ticks: int = 600) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    """LF swings with its tibia held down (error 1.0 rad from 6 ticks into each lift to its
    lowering: a stumble each swing), its foot never loaded, the other feet 3 N, the body's pitch
    ``pitch_of_tick(k)`` (rad, nose up negative). Returns per tick the spikes of LF's ST, of IK
    (zeros without it), of the front legs' PF and of the hind legs' PX."""
    ctl = CpgController(senses_of(version), seed=seed, senses="elevator,posture")
    names = ctl.emulator.names
    li, ti = LEGS.index("LF"), JOINTS.index("LF_tibia")
    ft, et = MOTOR_NEURONS.index("F_T_LF"), MOTOR_NEURONS.index("E_T_LF")
    pick = {"ST": [names.index("ST_LF")], "IK": [names.index("IK")] if "IK" in names else [],
            "PF": [names.index(f"PF_{leg}") for leg in ("LF", "RF")],
            "PX": [names.index(f"PX_{leg}") for leg in ("LH", "RH")]}
    out: dict[str, list[int]] = {k: [] for k in pick}
    lifting, since = False, 0
    for k in range(ticks):
        f = np.full(6, 3.0)
        f[li] = 0.0
        e = np.zeros(12)
        if lifting and since >= 6:
            e[ti] = 1.0
        ctl.feel_signals(f, e, 0.0, pitch_of_tick(k), 0.0)
        c = ctl.step_counts(35.0)
        ctl.decode(c)
        assert ctl.link is not None
        for key, idx in pick.items():
            out[key].append(int(ctl.link.counts[idx].sum()) if idx else 0)
        since += 1
        if c[ft] > 0 and not lifting:
            lifting, since = True, 0
        elif c[et] > 0 and lifting:
            lifting = False
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("seed", [2, 5])
def test_a_lasting_incline_shuts_the_stumble_and_the_nose_up_posture(seed: int) -> None:
    """0.31 rad nose up (slope:20's pitch) all along: IK fires from some 2.5 s on (0.7 of IC's
    ~2 s leak), and from then on LF's ST and the nose-up relays are silent, though the tibia
    stays held down in every swing; 1.9's ST fires in every swing to the end. Level, 1.11 is
    1.9 spike for spike, IK silent."""
    up = _swing_on("astrocpg-cpg-1.11", lambda k: -0.31, seed)
    ref = _swing_on("astrocpg-cpg-1.9", lambda k: -0.31, seed)
    first = int(np.flatnonzero(up["IK"])[0])
    assert 220 <= first <= 280  # ticks: 2.2-2.8 s
    assert up["IK"][first + 1:].min() == 10  # then every step
    assert up["ST"][first + 1:].sum() == 0 and up["PF"][first + 1:].sum() == 0 and up["PX"][first + 1:].sum() == 0
    assert ref["ST"][300:].sum() >= 50 and ref["PF"][300:].sum() >= 20  # (0.01 rad beyond posture's deadband: 10 Hz)
    level, level19 = _swing_on("astrocpg-cpg-1.11", lambda k: 0.0, seed), _swing_on("astrocpg-cpg-1.9", lambda k: 0.0, seed)
    assert level["IK"].sum() == 0
    assert all((level[k] == level19[k]).all() for k in ("ST", "PF", "PX"))


@pytest.mark.parametrize("seed", [2, 5])
def test_a_pitch_that_comes_and_goes_leaves_the_gate_shut(seed: int) -> None:
    """0.31 rad nose up for 1 s of every 2 s (a climb up stairs pitches the body beyond 0.2 rad
    30-49 % of the time, for 1.8 s at most): IC never reaches its
    threshold, IK never fires, and ST, PF and PX spike as with 1.9, step for step."""
    wave = (lambda k: -0.31 if (k % 200) < 100 else 0.0)
    gate, ref = _swing_on("astrocpg-cpg-1.11", wave, seed), _swing_on("astrocpg-cpg-1.9", wave, seed)
    assert gate["IK"].sum() == 0
    assert all((gate[k] == ref[k]).all() for k in ("ST", "PF", "PX"))
    assert ref["PF"].sum() > 0  # the nose-up relays did fire (beyond posture's 0.3 rad deadband)


def test_the_new_keys_leave_every_older_set_as_it_was() -> None:
    """A set builds the gate and its input exactly when the senses it walks with switch it on:
    its own (1.11 and the sets after it that keep it) or, for a set without [senses] (the
    paper's 1.2), SENSES_VERSION's. No set before 1.11 names the new keys (their fingerprints
    and networks: tests/test_senses_touchdown.py); 1.11 builds IC and IK with the elevator or
    the posture, and the incline input after every other."""
    gated = set()
    for v in shipped_versions():
        p = load_params(v)
        on = senses_params(p).w_incline_stumble != 0 or senses_params(p).w_incline_posture != 0
        net = CpgController(p, seed=1, senses="all").emulator.net.network
        assert ("IC" in net.compartments) == on and ("IK" in net.compartments) == on, v
        assert (INCLINE_INPUT in net.inputs) == on, v
        if on:
            gated.add(v if p.senses is not None else "default")
        elif p.senses is not None:
            assert all(k not in p.to_dict()["senses"] for k in NEW_KEYS), v
    later = {v for v in shipped_versions() if v.startswith("astrocpg-cpg-1.1") and v >= "astrocpg-cpg-1.11"}
    later.add("astrocpg-cpg-1.2-stroke-even5")  # the tuned set, with 1.15's senses
    assert "astrocpg-cpg-1.11" in gated and gated - {"default"} <= later, gated
    assert ("default" in gated) == (SENSES_VERSION in gated)
    p = senses_of("astrocpg-cpg-1.11")
    assert p.senses is not None
    for reflexes, built in (("elevator", True), ("posture", True), ("heading", False), ("load", False)):
        names = CpgController(p, seed=1, senses=reflexes).emulator.names
        assert ("IK" in names) is built, reflexes
        assert (input_names(p.senses, SensesConfig.parse(reflexes))[-1:] == (INCLINE_INPUT,)) is built


def _speed(log, skip_s: float = 5.0) -> float:  # type: ignore[no-untyped-def]
    """World-x speed (m/s) from ``skip_s`` on, as benchmarks/senses.py computes it."""
    t, x = log.time_s, log.position[:, 0]
    i0 = int(np.searchsorted(t, skip_s))
    return float((x[-1] - x[i0]) / (t[-1] - t[i0]))


@pytest.mark.parametrize("seed", [1, 4])
def test_slope_20_no_slower_than_off_with_111s_senses(seed: int) -> None:
    """slope:20, 60 s (docs/senses.md, set 1.11): seeds 1 and 4, two of 1.9's slow walks (4.85
    and 3.90 cm/s, off 7.33 and 7.65), walk 7.50 and 7.61 cm/s with 1.11's senses."""
    walk = {name: run_walk(RateSchedule.constant(35), 60, seed=seed, terrain="slope:20",
                           senses="off" if name == "off" else "on",
                           params=None if name == "off" else senses_of(f"astrocpg-cpg-{name}"))
            for name in ("off", "1.9", "1.11")}
    v = {k: _speed(w) for k, w in walk.items()}
    assert not any(w.fell for w in walk.values())
    assert v["1.9"] < 0.7 * v["off"]
    assert v["1.11"] >= 0.98 * v["off"] and v["1.11"] >= 0.0744


def test_steps_40_is_19s_walk_spike_for_spike() -> None:
    """steps:40, seed 3, 60 s: the climb pitches the body beyond the deadband only part of the
    time, IK never fires, and 1.11's walk is 1.9's to the last motor spike (3.0 m, no fall)."""
    logs = [run_walk(RateSchedule.constant(35), 60, seed=3, terrain="steps:40", senses="on",
                     params=senses_of(v)) for v in ("astrocpg-cpg-1.9", "astrocpg-cpg-1.11")]
    assert (logs[0].counts == logs[1].counts).all()
    assert (logs[0].position == logs[1].position).all()
    assert not logs[1].fell and logs[1].position[-1, 0] >= 1.5
