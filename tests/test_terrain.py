"""Terrain: the spec, the height fields it makes, and the body standing and walking on them.

``flat`` is the MJCF's plane, untouched (bit-identical to a ``Hexapod()`` of before);
every other terrain is a MuJoCo height field under the same geom name ``floor``.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import math

import mujoco
import numpy as np
import pytest

from astrocpg.cpg.commands import Command, CommandSchedule
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.errors import AstrocpgError
from astrocpg.loop import TICK_S, WalkLog, run_walk
from astrocpg.measures import straight_line_speed
from astrocpg.robot import Hexapod
from astrocpg.robot.physics import HFIELD_CONTACT_SLOTS, JOINT_NAMES
from astrocpg.robot.terrain import (
    FIRST_RISER_X_M,
    GRID_M,
    TREAD_M,
    X_RANGE_M,
    Y_RANGE_M,
    HeightField,
    Terrain,
)
from test_robot import walk

HEIGHT_FIELDS = ("rough:15", "rough:25", "slope:10", "slope:-10", "steps:15")


# -- the spec -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, kind, value",
    [("flat", "flat", 0.0), (" flat ", "flat", 0.0), ("rough:15", "rough", 15.0), ("rough:0", "rough", 0.0),
     ("slope:10", "slope", 10.0), ("slope:-7.5", "slope", -7.5), ("steps:20", "steps", 20.0),
     ("rough:25:80", "rough", 25.0)],
)
def test_parse_accepts(text: str, kind: str, value: float) -> None:
    t = Terrain.parse(text)
    assert (t.kind, t.value) == (kind, value)
    assert t.spacing_mm == (80.0 if text.endswith(":80") else 120.0)
    assert Terrain.parse(str(t)) == t
    assert Terrain.parse(None) == Terrain() == Terrain.parse("flat")


@pytest.mark.parametrize(
    "text, reason",
    [("grass", "is not a terrain"), ("", "is not a terrain"), ("flat:3", "takes no number"),
     (" FLAT ", "case-sensitive: 'flat'"), ("Rough:15", "case-sensitive: 'rough'"),
     ("rough", "needs a number"), ("rough:", "needs a number"), ("rough:abc", "has no number"),
     ("rough:-1", "out of range"), ("rough:51", "out of range"), ("steps:1e9", "out of range"),
     ("slope:31", "too steep"), ("slope:-45", "too steep"), ("slope:nan", "finite"),
     ("rough:inf", "finite"), ("steps:15:2", "takes one number"), ("slope:5:1", "takes one number"),
     ("rough:15:", "no bump spacing"), ("rough:15:x", "no bump spacing"), ("rough:15:10", "spacing out of range"),
     ("rough:15:80:3", "no bump spacing")],
)
def test_parse_refuses_by_name(text: str, reason: str) -> None:
    with pytest.raises(AstrocpgError, match=reason) as err:
        Terrain.parse(text)
    assert err.value.param == "terrain" and err.value.value == text
    assert "\n" not in str(err.value) and str(err.value).startswith(f"terrain = {text!r}")


def test_constructor_checks_too() -> None:
    with pytest.raises(AstrocpgError, match="too steep"):
        Terrain("slope", 40.0)
    with pytest.raises(AstrocpgError, match="is not a terrain"):
        Terrain("ice", 1.0)  # type: ignore[arg-type]


# -- the height fields --------------------------------------------------------------


def test_flat_has_no_height_field() -> None:
    assert Terrain().heightfield(seed=3) is None and Terrain().is_flat


def test_height_field_grid() -> None:
    hf = Terrain.parse("slope:10").heightfield()
    assert isinstance(hf, HeightField)
    assert (hf.x0, hf.y0, hf.grid) == (X_RANGE_M[0], Y_RANGE_M[0], GRID_M)
    assert hf.x1 == pytest.approx(X_RANGE_M[1]) and hf.y1 == pytest.approx(Y_RANGE_M[1])
    assert hf.heights.shape == (hf.nrow, hf.ncol)


def test_slope_is_an_incline_along_x() -> None:
    hf = Terrain.parse("slope:10").heightfield()
    assert hf is not None
    for x, y in ((0.0, 0.0), (1.0, 0.3), (-2.0, -1.7), (5.01, 2.0)):
        assert hf.height_at(x, y) == pytest.approx(math.tan(math.radians(10.0)) * x, abs=1e-9)


def test_steps_are_a_staircase() -> None:
    hf = Terrain.parse("steps:15").heightfield()
    assert hf is not None
    assert hf.height_at(0.0, 0.0) == 0.0 and hf.height_at(FIRST_RISER_X_M - GRID_M, 0.5) == 0.0
    for k in range(1, 6):
        x = FIRST_RISER_X_M + (k - 1) * TREAD_M + TREAD_M / 2
        assert hf.height_at(x, -0.4) == pytest.approx(0.015 * k, abs=1e-12)
    assert hf.height_at(-3.0, 0.0) == 0.0  # flat behind the start
    rise = np.diff(hf.heights[0])
    assert set(np.round(rise[rise != 0.0], 9)) == {0.015}  # every riser is one cell, 15 mm


def test_bump_spacing() -> None:
    """A shorter lattice: the same heights, steeper bumps."""
    fine = Terrain.parse("rough:15:60").heightfield(seed=1)
    coarse = Terrain.parse("rough:15").heightfield(seed=1)
    assert fine is not None and coarse is not None
    assert str(Terrain.parse("rough:15:60")) == "rough:15:60" and str(Terrain.parse("rough:15:120")) == "rough:15"
    steep = [float(np.abs(np.diff(h.heights, axis=1)).max()) for h in (fine, coarse)]
    assert steep[0] > 1.5 * steep[1]
    assert fine.heights.max() <= 0.015 and coarse.heights.max() <= 0.015


def test_rough_bumps_come_from_the_seed() -> None:
    a = Terrain.parse("rough:15").heightfield(seed=1)
    b = Terrain.parse("rough:15").heightfield(seed=1)
    c = Terrain.parse("rough:15").heightfield(seed=2)
    assert a is not None and b is not None and c is not None
    assert np.array_equal(a.heights, b.heights) and not np.array_equal(a.heights, c.heights)
    h = a.heights
    assert h.min() >= 0.0 and h.max() <= 0.015 and h.max() > 0.0145
    assert 0.006 < h.mean() < 0.009  # bumps everywhere, not a few spikes
    # Smooth bumps: neighbouring grid points (2 cm apart) differ by far less than H.
    assert np.abs(np.diff(h, axis=1)).max() < 0.5 * 0.015


def test_height_at_matches_mujoco() -> None:
    """The numpy ground height is the surface MuJoCo collides with (rays straight down)."""
    hx = Hexapod(terrain="rough:15", terrain_seed=4)
    m, d = hx.model, hx.data
    floor = m.geom("floor").id
    rng = np.random.default_rng(0)
    gid = np.zeros(1, np.int32)
    for _ in range(200):
        x, y = rng.uniform(0.5, 3.0), rng.uniform(-1.0, 1.0)  # away from the robot
        dist = mujoco.mj_ray(m, d, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, gid)
        assert gid[0] == floor
        assert 1.0 - dist == pytest.approx(hx.ground_height(x, y), abs=1e-6)


# -- the body on them ---------------------------------------------------------------


def test_flat_is_the_plane_bit_identical() -> None:
    runs = []
    for kw in ({}, {"terrain": "flat"}, {"terrain": Terrain(), "terrain_seed": 9}):
        hx = Hexapod(**kw)  # type: ignore[arg-type]
        assert hx.model.geom("floor").type == mujoco.mjtGeom.mjGEOM_PLANE and hx.model.nhfield == 0
        walk(hx, 1.5, per_step=False)
        runs.append((hx.data.qpos.copy(), hx.data.qvel.copy(), hx.foot_forces()))
    for r in runs[1:]:
        for a, b in zip(runs[0], r):
            assert np.array_equal(a, b)


@pytest.mark.parametrize("spec", HEIGHT_FIELDS)
def test_starts_standing_on_the_terrain(spec: str) -> None:
    hx = Hexapod(terrain=spec, terrain_seed=2)
    assert hx.model.geom("floor").type == mujoco.mjtGeom.mjGEOM_HFIELD and str(hx.terrain) == spec
    m = hx.measure()
    assert m.time_s == 0.0 and not m.fallen and not m.torso_contact
    x, y, z = m.position
    assert math.hypot(x, y) < 0.03  # settling on a slope shifts it ~1.5 cm
    assert m.body_height_m == pytest.approx(z - hx.ground_height(x, y))
    assert 0.065 < m.body_height_m < 0.10
    assert sum(m.foot_contacts) >= 4  # settled onto its feet, not balanced on a bump
    assert np.abs(hx.joint_velocities()).max() < 0.05
    # The foot sensors sum every contact with the ground's triangles: they carry the weight.
    weight = mujoco.mj_getTotalmass(hx.model) * -hx.model.opt.gravity[2]
    assert hx.foot_forces().sum() == pytest.approx(weight, rel=0.03)
    assert hx.contacts() == (m.foot_contacts, False)


@pytest.mark.parametrize("spec", ["rough:25", "steps:15"])
def test_foot_sensors_follow_a_walk(spec: str) -> None:
    """Walking over bumps or risers, a lifted foot reads 0 N and the slots never run out."""
    hx = Hexapod(terrain=spec, terrain_seed=1)
    m, d = hx.model, hx.data
    floor = m.geom("floor").id
    feet = [m.geom(f"{leg}_foot").id for leg in ("LF", "LM", "LH", "RF", "RM", "RH")]
    most = 0
    lifted = 0
    for k in range(300):
        q = np.zeros(12)
        q[1::2] = 0.5 * max(0.0, math.sin(2 * math.pi * 1.0 * k * 0.01))  # all tibiae together
        q[JOINT_NAMES.index("LM_tibia")] = 0.0
        hx.set_targets(q)
        hx.advance(0.01)
        pairs = [(c.geom1, c.geom2) for c in d.contact[: d.ncon]]
        for g in feet:
            most = max(most, sum(1 for p in pairs if floor in p and g in p))
        f = hx.foot_forces()
        touching = [any(floor in p and g in p for p in pairs) for g in feet]
        for i, t in enumerate(touching):
            if not t:
                assert f[i] == 0.0
                lifted += 1
    assert lifted > 0
    assert most < HFIELD_CONTACT_SLOTS, f"a foot had {most} contacts, the sensor keeps {HFIELD_CONTACT_SLOTS}"


def test_fall_is_measured_above_the_ground() -> None:
    """Downhill the torso is below z = 0 but standing; lying on the slope is a fall."""
    hx = Hexapod(terrain="slope:-20")
    hx.set_targets(np.zeros(12))
    hx.advance(0.5)
    m = hx.measure()
    assert not m.fallen and 0.06 < m.body_height_m < 0.10
    d = hx.data
    d.qpos[0], d.qpos[2] = 2.0, hx.ground_height(2.0, 0.0) + 0.03  # torso 3 cm above the slope
    mujoco.mj_forward(hx.model, d)
    assert d.qpos[2] < -0.6 and hx.measure().fallen


def test_open_loop_tripod_walks_on_rough_ground() -> None:
    hx = Hexapod(terrain="rough:15", terrain_seed=3)
    ms = walk(hx, 5.0, per_step=False, freq_hz=1.5, coxa_amp=0.3, lift=0.5)
    assert not any(m.fallen for m in ms)
    assert ms[-1].position[0] - ms[100].position[0] > 0.15


def test_same_terrain_bit_identical() -> None:
    runs = []
    for _ in range(2):
        hx = Hexapod(terrain="rough:15", terrain_seed=5)
        walk(hx, 1.0, per_step=False)
        runs.append(hx.data.qpos.copy())
    assert np.array_equal(runs[0], runs[1])
    hx.reset()
    walk(hx, 1.0, per_step=False)
    assert np.array_equal(hx.data.qpos, runs[0])


# -- servo faults (the robot side of fault injection) -----------------------------------


def test_stuck_servo_holds_its_angle_until_reset() -> None:
    hx = Hexapod()
    i = JOINT_NAMES.index("LF_tibia")
    q = np.zeros(12)
    q[i] = 0.5
    hx.set_targets(q)
    hx.advance(0.3)
    held = hx.joint_positions()[i]
    assert held > 0.3
    hx.set_joint_fault("LF_tibia", "stuck")
    assert hx.joint_faults() == {"LF_tibia": "stuck"}
    q[i] = -0.3
    hx.set_targets(q)
    hx.advance(1.0)
    assert hx.joint_positions()[i] == pytest.approx(held, abs=0.01)
    hx.set_joint_fault("LF_tibia", None)
    hx.set_targets(q)
    hx.advance(1.0)
    assert hx.joint_positions()[i] == pytest.approx(-0.3, abs=0.05)
    hx.set_joint_fault("LF_tibia", "stuck")
    hx.reset()
    assert hx.joint_faults() == {}
    hx.set_targets(np.full(12, 0.2))
    hx.advance(1.0)
    assert hx.joint_positions()[i] == pytest.approx(0.2, abs=0.02)


def test_limp_servo_gives_no_torque_until_reset() -> None:
    hx = Hexapod()
    i = JOINT_NAMES.index("RM_coxa")
    hx.set_joint_fault("RM_coxa", "limp")
    q = np.zeros(12)
    q[i] = 0.5
    hx.set_targets(q)
    hx.advance(1.0)
    dof = hx.model.joint("RM_coxa").dofadr[0]
    assert abs(hx.joint_positions()[i]) < 0.05
    assert hx.data.actuator_force[i] == 0.0 and hx.data.qfrc_actuator[dof] == 0.0
    hx.reset()
    assert hx.joint_faults() == {} and hx.model.actuator_gainprm[i, 0] == 8.0
    hx.set_targets(q)
    hx.advance(1.0)
    assert hx.joint_positions()[i] == pytest.approx(0.5, abs=0.05)


def test_bad_fault_raises_by_name() -> None:
    hx = Hexapod()
    with pytest.raises(AstrocpgError, match=r"joint = 'LF_knee' is not a joint"):
        hx.set_joint_fault("LF_knee", "stuck")
    with pytest.raises(AstrocpgError, match=r"fault = 'broken' is not a servo fault"):
        hx.set_joint_fault("LF_tibia", "broken")
    assert hx.joint_faults() == {}


# -- the closed loop on terrain ------------------------------------

SEEDS = range(1, 11)
TERRAIN_RATE_HZ = 35.0
TERRAIN_S = 60.0


def ground_speed(log: WalkLog, skip_s: float = 5.0) -> float:
    """The terrain table's speed (benchmarks/terrain.py): straight-line, from ``skip_s`` to the end (m/s)."""
    i0 = int(round(skip_s / TICK_S))
    return straight_line_speed(log.time_s[i0:], log.position[i0:])


@pytest.fixture(scope="module")
def flat_tripod_speed() -> float:
    logs = [run_walk(RateSchedule.constant(TERRAIN_RATE_HZ), TERRAIN_S, seed=s) for s in SEEDS]
    assert not any(log.fell for log in logs)
    return float(np.mean([ground_speed(log) for log in logs]))


#: docs/terrain.md (benchmarks/terrain.py: these walks, seeds 1-10): speed relative to the same
#: gait's mean flat speed, the least seed's and the mean. Stated tolerances: 0.05 below the
#: least, 0.03 either side of the mean.
DOC_RELATIVE = {"rough:15": (0.87, 0.90), "slope:10": (0.95, 0.96), "wave rough:25": (0.71, 0.82)}
LEAST_TOL, MEAN_TOL = 0.05, 0.03


def check_relative(name: str, logs: list[WalkLog], flat: float) -> None:
    falls = [s for s, log in zip(SEEDS, logs) if log.fell]
    assert not falls, f"{name}: fell on seeds {falls}"
    rel = [ground_speed(log) / flat for log in logs]
    least, mean = DOC_RELATIVE[name]
    slow = {s: round(r, 3) for s, r in zip(SEEDS, rel) if r < least - LEAST_TOL}
    assert not slow, f"{name}: seeds below {least} - {LEAST_TOL} of the flat speed: {slow}"
    assert abs(float(np.mean(rel)) - mean) <= MEAN_TOL, f"{name}: mean {np.mean(rel):.3f} of flat, documented {mean}"


@pytest.mark.parametrize("spec", ["rough:15", "slope:10"])
def test_tripod_walks_rough_ground_and_slope(spec: str, flat_tripod_speed: float) -> None:
    """60 s at 35 Hz without a fall on 10 of 10 seeds, at the documented share of the flat
    speed (docs/terrain.md: 0.87-0.93, mean 0.90, on rough:15; 0.95-0.98, mean 0.96, on slope:10)."""
    logs = [run_walk(RateSchedule.constant(TERRAIN_RATE_HZ), TERRAIN_S, seed=s, terrain=spec) for s in SEEDS]
    assert all(log.terrain == spec for log in logs)
    check_relative(spec, logs, flat_tripod_speed)


def _wave(seed: int, terrain: str) -> WalkLog:
    cmds = CommandSchedule.constant(Command(rate_hz=TERRAIN_RATE_HZ, gait="wave"))
    return run_walk(None, TERRAIN_S, seed=seed, terrain=terrain, commands=cmds)


def test_wave_walks_rough_25() -> None:
    """The multi-gait network's wave, 60 s at 35 Hz on 25 mm bumps: no fall on 10 of 10 seeds,
    at the documented share of its flat speed (docs/terrain.md: 0.71-0.88, mean 0.82)."""
    flat = float(np.mean([ground_speed(_wave(s, "flat")) for s in SEEDS]))
    check_relative("wave rough:25", [_wave(s, "rough:25") for s in SEEDS], flat)
