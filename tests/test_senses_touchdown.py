"""Set 1.7's release at touchdown (docs/senses.md): a foot that has landed drops the
elevator's extra lift within tens of ms, on the chip; the keys it adds leave every older
set's values, fingerprint and network as they were; and 1.7's figures in the closed loop."""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np
import pytest

from astrocpg.anatomy import LEGS, MOTOR_NEURONS
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.params import CpgParams, load_params
from astrocpg.cpg.senses import senses_of

Z12 = np.zeros(12)

#: ``fingerprint()`` of each set that predates the touchdown keys, as the code before them
#: gave it (2026-12-24): a set that leaves the keys out keeps its values and its hash.
FINGERPRINTS = {
    "astrocpg-cpg-1.2": "47fb4fe024a075507bf12c1b1786676f22905b90df8141078c12930f922d06b3",
    "astrocpg-cpg-1.3": "9bef60d03b2c6339ce8af353ad992cdefcea84e39d8102f64d3cff8d77672af5",
    "astrocpg-cpg-1.4": "dd4b8a164027c2bc98b6c92ad8346985b1d93e20c3776fb679af158a5d645bc4",
    "astrocpg-cpg-1.5": "f6a8e716eb2e7ba5d2d03a82a68a5ccacb1a79b1205b28809983f7c7b9399d65",
    "astrocpg-cpg-1.6": "e705c602b2988af7f83e4568f18fb63957cdfa284561d96a84f9f02a9e321c7a",
    "astrocpg-cpg-1.8": "79f19a35d5750bdc3484a9498e67b0630c0fd58acee628a2b5d1c25f37ab0b0c",
    "astrocpg-cpg-1.9": "d4d8e8f52f30aa6b134ceef770d5a56e8b5e21902120bab55a5e7cfc078c7bbf",
}
#: `_network_digest` of each set with a [senses] section of its own (seed 3, every reflex and
#: the danger loop), as the code before the touchdown keys built it (1.2 and 1.3 take
#: SENSES_VERSION's senses: their fingerprints are checked, not their networks).
NETWORKS = {
    "astrocpg-cpg-1.4": "2df6317357ac121a31178f6e1dcba14f6d4f9f9bc04c55443f68134b66b4df7f",
    "astrocpg-cpg-1.5": "d19f4b7eff7098b5da42ead01bc4b4ee665985aba4f3008c542a5f409d3998de",
    "astrocpg-cpg-1.6": "5412f1037be217a5e58751906769012e3a5efd7ee0605998171aef1cbf1179ea",
    "astrocpg-cpg-1.8": "75a668979b81c08dbd9b3945c61f3d25d22e8446e0fba42887b63fc005d4d985",
    "astrocpg-cpg-1.9": "83de148ca6f1fa73f6049de5e92fd313e5f27ba2ff20b523b61cee66a1b89ad8",
}
TOUCHDOWN_KEYS = ("touchdown", "touchdown_load", "w_touchdown_load", "w_touchdown_release", "touchdown_delay")


def _network_digest(params: CpgParams) -> str:
    """SHA-256 over every compartment, input and synapse of the controller's network."""
    net = CpgController(params, seed=3, senses="all", danger=True).emulator.net.network
    s = (repr(sorted((k, repr(c)) for k, c in net.compartments.items()))
         + repr(sorted(repr(i) for i in net.inputs.values())) + repr([repr(x) for x in net.synapses]))
    return hashlib.sha256(s.encode()).hexdigest()


@pytest.mark.parametrize("version", sorted(FINGERPRINTS))
def test_older_sets_keep_their_values_fingerprint_and_network(version: str) -> None:
    p = load_params(version)
    assert p.fingerprint() == FINGERPRINTS[version]
    if p.senses is not None:
        assert all(k not in p.to_dict()["senses"] for k in TOUCHDOWN_KEYS)
        assert p.senses.w_touchdown_release == 0
    names = CpgController(p, seed=1, senses="all").emulator.names
    assert not any(n.startswith(("TD_", "LD_", "LT_")) for n in names), version
    if version in NETWORKS:
        assert _network_digest(p) == NETWORKS[version]


def test_the_touchdown_keys_load_dump_and_replace(tmp_path) -> None:
    p17 = load_params("astrocpg-cpg-1.7")
    assert p17.senses is not None and p17.senses.w_touchdown_release > 0
    p17.dump(tmp_path / "p.toml")
    assert load_params(tmp_path / "p.toml") == p17
    # a key left out at its default, and a register of a table left out, can still be replaced
    q = load_params("astrocpg-cpg-1.5").replace({"senses.w_touchdown_release": 60, "senses.touchdown.vth_mant": 500})
    assert q.senses is not None and (q.senses.w_touchdown_release, q.senses.touchdown.vth_mant) == (60, 500)
    names = CpgController(q, seed=1, senses="elevator").emulator.names
    assert {f"TD_{leg}" for leg in LEGS} <= set(names)


def _stumble_then_land(ctl: CpgController, ticks: int = 300, landed_n: float = 5.0,
                       keep: int = 30) -> tuple[float, list[float]]:
    """LF meets 7 N in its swing (a stumble) and carries ``landed_n`` from its lowering (first
    E_T spike) on; the other feet 3 N throughout. Returns LF's largest extra lift during the
    swing and its extra lift at each of ``keep`` ticks from the lowering on."""
    li = LEGS.index("LF")
    ft, et = MOTOR_NEURONS.index("F_T_LF"), MOTOR_NEURONS.index("E_T_LF")
    phase, since, peak = "stance", 0, 0.0
    after: list[float] = []
    for _ in range(ticks):
        f = np.full(6, 3.0)
        if phase == "lift":
            f[li] = 0.0 if since < 6 else 7.0
        elif phase == "lower":
            f[li] = landed_n
        ctl.feel_signals(f, Z12, 0.0, 0.0, 0.0)
        c = ctl.step_counts(35.0)
        ctl.decode(c)
        assert ctl.link is not None
        lift = float(ctl.link.decoder.lift[li])
        if phase == "lift":
            peak = max(peak, lift)
        elif phase == "lower":
            after.append(lift)
            if len(after) >= keep:
                break
        since += 1
        if c[ft] > 0 and phase == "stance":
            phase, since = "lift", 0
        elif c[et] > 0 and phase == "lift":
            phase, since = "lower", 0
    return peak, after


@pytest.mark.parametrize("seed", [2, 4, 7])
def test_a_landed_foot_releases_its_extra_lift(seed: int) -> None:
    """Both sets lift the stumbling swing (nearly) to the full extra lift: the release does
    not act while the lift window is open. With the foot down and loaded, 1.7 has released
    it 120 ms after the lowering began, while 1.5 still holds nearly all of it then and more
    than half of it 200 ms after."""
    runs = {v: _stumble_then_land(CpgController(load_params(f"astrocpg-cpg-{v}"), seed=seed, senses="elevator"))
            for v in ("1.5", "1.7")}
    full = load_params("astrocpg-cpg-1.7").senses.lift_max_rad  # type: ignore[union-attr]
    for peak, after in runs.values():
        assert peak >= 0.8 * full
        assert len(after) == 30
    assert max(runs["1.7"][1][12:]) < 1e-9
    assert runs["1.5"][1][11] >= 0.9 * full and runs["1.5"][1][20] > 0.4 * full
    assert runs["1.5"][1][29] < 1e-9  # 1.5 gets there too, later


def test_an_unloaded_landing_releases_nothing_more() -> None:
    """Without load after the lowering (a foot still in the air) 1.7 releases at ER's tonic
    rate only, as 1.5 does: the release is the foot's load, not the lowering."""
    def unloaded(version: str) -> list[float]:
        return _stumble_then_land(CpgController(load_params(version), seed=2, senses="elevator"),
                                  landed_n=0.0, keep=20)[1]
    a15, a17 = unloaded("astrocpg-cpg-1.5"), unloaded("astrocpg-cpg-1.7")
    tonic = max(-np.diff(a15))  # 1.5: ER's tonic rate, one release spike a tick
    # (the lowering's first ticks still carry the stumble's load: the foot was loaded then)
    drops = -np.diff(a17[3:])
    assert a17[3] > 0.2 and drops.max() <= tonic + 1e-9


def test_set_17_is_15_with_the_touchdown_release_and_a_wider_nose_up_deadband() -> None:
    p15, p17 = load_params("astrocpg-cpg-1.5"), load_params("astrocpg-cpg-1.7")
    assert p15.senses is not None and p17.senses is not None
    assert p15.senses.w_touchdown_release == 0 < p17.senses.w_touchdown_release
    assert (p15.senses.pitch_up_deadband_rad, p17.senses.pitch_up_deadband_rad) == (0.3, 0.38)
    back = dataclasses.replace(p17.senses, w_touchdown_release=0, pitch_up_deadband_rad=0.3)
    assert dataclasses.replace(p17, version=p15.version, senses=back) == p15




def _walk(terrain: str, seed: int, version: str | None, duration_s: float = 60.0):
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk

    if version is None:
        return run_walk(RateSchedule.constant(35), duration_s, seed=seed, terrain=terrain, senses="off")
    return run_walk(RateSchedule.constant(35), duration_s, seed=seed, terrain=terrain, senses="on",
                    params=senses_of(version))


def test_steps_40_seed_4_climbed_with_17s_senses() -> None:
    """steps:40, tripod at 35 Hz, seed 4: with 1.5's senses the torso catches the third riser
    (a fall at 0.75 m); with 1.7's the robot climbs past 1.5 m in 60 s without a fall
    (2.92 m: docs/senses.md)."""
    log15 = _walk("steps:40", 4, "astrocpg-cpg-1.5", 20.0)
    assert log15.fell and log15.position[-1, 0] < 1.5
    log = _walk("steps:40", 4, "astrocpg-cpg-1.7")
    assert not log.fell
    assert log.position[-1, 0] >= 1.5


def _speed(log) -> float:
    """World-x speed from 5 s to the end, as the benchmark's."""
    i0 = int(np.searchsorted(log.time_s, 5.0))
    return float((log.position[-1, 0] - log.position[i0, 0]) / (log.time_s[-1] - log.time_s[i0]))


def test_slope_20_seed_1_no_slower_than_off_with_17s_senses() -> None:
    """slope:20 uphill, seed 1: 1.5's senses walk 4.85 cm/s against senses off's 7.33 (the
    elevator takes the incline for a riser and keeps lifting); 1.7's 7.41 (from 5 s on, as
    the benchmark). Over seeds 1-10 1.7 is slower, not faster (5.31 against 1.5's 6.18 cm/s
    mean: docs/senses.md), so this is one seed's figure, not the target met."""
    off = _speed(_walk("slope:20", 1, None))
    on15 = _walk("slope:20", 1, "astrocpg-cpg-1.5")
    on17 = _walk("slope:20", 1, "astrocpg-cpg-1.7")
    assert not on17.fell
    assert _speed(on15) < 0.8 * off <= off <= _speed(on17)
