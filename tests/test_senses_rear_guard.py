"""The elevator's rear guard (set 1.12, docs/senses.md): while the body rears up, the hind legs
take no extra lift; on the chip with made-up signals, the older sets' networks as they were,
and set 1.12 in the closed loop at the figures the docs report."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.anatomy import LEGS, MOTOR_NEURONS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import load_params, shipped_versions
from astrocpg.cpg.reflexes import REAR_GUARD_LEGS
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.cpg.senses import SENSES_VERSION, senses_of, senses_params, with_senses
from astrocpg.loop import run_walk

Z12 = np.zeros(12)
P19 = senses_of("astrocpg-cpg-1.9")
P112 = senses_of("astrocpg-cpg-1.12")
REAR_GUARD_KEYS = ("rear_guard_hz_per_rad", "rear_guard_floor_rad", "rear_guard", "w_rear_guard_input", "w_rear_guard",
                   "w_rear_guard_block")


def _largest_lifts(ctl: CpgController, pitch_rad: float, ticks: int = 300) -> np.ndarray:
    """Every foot meets 7 N from the 6th tick of each of its swings on (a stumble: the memory
    fills) and carries 3 N in stance; the body is held at ``pitch_rad`` (- = nose up). Returns
    each leg's largest extra lift over the last two thirds of the run."""
    ft = [MOTOR_NEURONS.index(f"F_T_{leg}") for leg in LEGS]
    et = [MOTOR_NEURONS.index(f"E_T_{leg}") for leg in LEGS]
    swing = np.zeros(6, bool)
    since = np.zeros(6, int)
    peak = np.zeros(6)
    for k in range(ticks):
        f = np.where(swing, np.where(since < 6, 0.0, 7.0), 3.0)
        ctl.feel_signals(f, Z12, 0.0, pitch_rad, 0.0)
        c = ctl.step_counts(35.0)
        ctl.decode(c)
        assert ctl.link is not None
        if k >= ticks // 3:
            peak = np.maximum(peak, ctl.link.decoder.lift)
        since += 1
        for i in range(6):
            if c[ft[i]] > 0 and not swing[i]:
                swing[i], since[i] = True, 0
            elif c[et[i]] > 0 and swing[i]:
                swing[i] = False
    return peak


@pytest.mark.parametrize("seed", [1, 2])
def test_a_rearing_body_keeps_the_hind_legs_extra_lift_at_0(seed: int) -> None:
    """Stumbling on every swing, every leg lifts to (nearly) the full extra lift with 1.9's
    senses, level or nose up, and with 1.12's while level. Nose up by 0.5 rad (beyond the rear
    input's 0.3 rad floor), 1.12's hind legs take none of it while the front and middle legs keep it."""
    full = P19.senses.lift_max_rad  # type: ignore[union-attr]
    hind = [LEGS.index(leg) for leg in REAR_GUARD_LEGS]
    others = [i for i in range(6) if i not in hind]
    for params, pitch in ((P19, 0.0), (P19, -0.5), (P112, 0.0)):
        peak = _largest_lifts(CpgController(params, seed=seed, senses="on"), pitch)
        assert (peak >= 0.8 * full).all(), (params.senses.w_rear_guard, pitch, peak)  # type: ignore[union-attr]
    peak = _largest_lifts(CpgController(P112, seed=seed, senses="on"), -0.5)
    assert peak[hind].max() < 0.1 * full, peak
    assert (peak[others] >= 0.8 * full).all(), peak


def test_the_rear_guard_is_built_only_where_it_is_switched_on() -> None:
    """A set builds RG and the rear input exactly when the senses it walks with set
    w_rear_guard: its own (1.12, 1.13, which adds it to 1.11, 1.14, 1.15 and 1.16, 1.13's, and the tuned
    set 1.2-stroke-even5, 1.15's) or, for a set without
    [senses] (the paper's 1.2), SENSES_VERSION's; no other set names the keys. 1.12 builds
    both with the elevator (posture or not), and neither without it."""
    guarded = set()
    for version in shipped_versions():
        p = load_params(version)
        on = senses_params(p).w_rear_guard != 0
        net = CpgController(p, seed=1, senses="all").emulator.net.network
        assert ("RG" in net.compartments) == on and ("rear" in net.inputs) == on, version
        if on:
            guarded.add(version if p.senses is not None else "default")
        elif p.senses is not None:
            assert all(k not in p.to_dict()["senses"] for k in REAR_GUARD_KEYS), version
    assert {"astrocpg-cpg-1.12"} <= guarded - {"default"} <= {"astrocpg-cpg-1.12", "astrocpg-cpg-1.13",
                                                                "astrocpg-cpg-1.14", "astrocpg-cpg-1.15",
                                                                "astrocpg-cpg-1.16",
                                                                "astrocpg-cpg-1.2-stroke-even5"}, guarded
    assert ("default" in guarded) == (SENSES_VERSION in guarded)
    for senses, built in (("on", True), ("elevator,heading", True), ("posture,heading", False)):
        net = CpgController(P112, seed=1, senses=senses).emulator.net.network
        assert ("RG" in net.compartments) == built and ("rear" in net.inputs) == built, senses


def test_the_rear_input_codes_the_nose_up_pitch_beyond_its_floor() -> None:
    """The rear input: silent up to 0.3 rad nose up (a riser's own pitch, and any nose-down
    pitch), then 10,000 Hz per rad beyond it, at most max_hz; its seed is its own."""
    from astrocpg.cpg.senses import SenseEncoder, SensesConfig, sense_seed

    sp = P112.senses
    assert sp is not None
    enc = SenseEncoder(sp, SensesConfig.parse("on"))
    assert enc.names[-1] == "rear"
    rear = [float(enc.rates(np.full(6, 3.0), Z12, 0.0, pitch, 0.0)[-1]) for pitch in (0.5, 0.0, -0.29, -0.31, -0.6)]
    assert rear == pytest.approx([0.0, 0.0, 0.0, 100.0, 1000.0])
    names = enc.names
    seeds = {sense_seed(7, n) for n in names}
    assert len(seeds) == len(names) and sense_seed(8, "rear") not in seeds


def test_level_walks_are_19s_spike_for_spike() -> None:
    """On flat ground the body never rears: RG stays silent and 1.12's walk is 1.9's, every motor
    spike and every target."""
    a = run_walk(RateSchedule.constant(35), 8, seed=6, senses="on", params=P19)
    b = run_walk(RateSchedule.constant(35), 8, seed=6, senses="on", params=P112)
    assert np.array_equal(a.counts, b.counts) and np.array_equal(a.targets, b.targets)


def _steps_walk(params, seed: int):  # type: ignore[no-untyped-def]
    return run_walk(RateSchedule.constant(35), 60, seed=seed, terrain="steps:40", senses="on", params=params)


@pytest.mark.parametrize("seed", [4, 34])
def test_steps_40_seeds_that_tip_back_with_19_climb_with_112(seed: int) -> None:
    """Seed 4 (its torso's front edge catches a riser) and seed 34 (it tips back over the first
    riser, pitch past 60 degrees) fall with 1.9's senses; with 1.12's both walk past 1.5 m in
    60 s without a fall (docs/senses.md: 40 of seeds 1-40, 39 of 41-80)."""
    a = _steps_walk(P19, seed)
    assert a.fell
    b = _steps_walk(P112, seed)
    assert not b.fell and b.position[-1, 0] >= 1.5


def test_the_rear_guards_block_must_inhibit_as_every_blocking_weight_must() -> None:
    """w_rear_guard_block is checked with the other inhibitions of [senses] (check_senses), so a set
    with a positive one is refused as its senses are read, naming the key, not only as a network is built."""
    import dataclasses

    from astrocpg.cpg.senses import DEFAULT_SENSES, check_senses
    from astrocpg.errors import AstrocpgError

    with pytest.raises(AstrocpgError, match="is an inhibition: must be <= 0") as e:
        check_senses(dataclasses.replace(DEFAULT_SENSES, w_rear_guard_block=5))
    assert e.value.param == "senses.w_rear_guard_block" and e.value.value == 5
    assert check_senses(dataclasses.replace(DEFAULT_SENSES, w_rear_guard_block=0)).w_rear_guard_block == 0
