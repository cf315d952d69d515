"""Tests of the hexapod body: standing, open-loop walking, determinism, input checks, video.

The tripod gait below is a test fixture that exercises the body; it is not the
project's controller (that is the spiking CPG in ``astrocpg.cpg``).
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import math
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from astrocpg.anatomy import TRIPLETS
from astrocpg.robot import (
    JOINT_NAMES,
    LEG_NAMES,
    MJCF_PATH,
    Hexapod,
    Measurement,
    VideoRecorder,
)

TICK = 0.01  # the 100 Hz control tick of the closed loop


def tripod_targets(
    t: float, freq_hz: float = 1.5, coxa_amp: float = 0.3, lift: float = 0.5, gap: float = 0.15
) -> np.ndarray:
    """Open-loop tripod: triplets in antiphase; swing = lift + coxa forward, stance = coxa back.

    ``gap`` shortens the lift window (lift only where sin(phase) > gap) so both
    triplets briefly share the ground at each hand-over, as a duty factor > 0.5.
    """
    q = np.zeros(12)
    for i, leg in enumerate(LEG_NAMES):
        phase = 2.0 * math.pi * freq_hz * t + (0.0 if leg in TRIPLETS["BN_L"] else math.pi)
        q[2 * i] = -coxa_amp * math.cos(phase)
        q[2 * i + 1] = lift * max(0.0, (math.sin(phase) - gap) / (1.0 - gap))
    return q


def walk(
    hx: Hexapod, seconds: float, per_step: bool = True, quantum: float = 0.0, **gait: float
) -> list[Measurement]:
    """Drive the fixture gait at the 100 Hz tick; measure every physics step (or tick).

    ``quantum`` > 0 rounds targets to multiples of it, like the CPG's spike increments.
    """
    out: list[Measurement] = []
    n_sub = round(TICK / hx.timestep)
    for k in range(round(seconds / TICK)):
        q = tripod_targets(k * TICK, **gait)
        if quantum > 0:
            q = np.round(q / quantum) * quantum
        hx.set_targets(q)
        if per_step:
            for _ in range(n_sub):
                hx.advance(hx.timestep)
                out.append(hx.measure())
        else:
            hx.advance(TICK)
            out.append(hx.measure())
    return out


@pytest.fixture(scope="module")
def hexapod() -> Hexapod:
    return Hexapod()


# -- model --------------------------------------------------------------------------


def test_model_layout_and_conventions() -> None:
    """Names, order, mass and the sign convention that the CPG decoder relies on."""
    m = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    assert m.nu == 12 and len(JOINT_NAMES) == 12
    assert [m.actuator(i).name for i in range(12)] == list(JOINT_NAMES)
    assert 1.0 <= mujoco.mj_getTotalmass(m) <= 1.5
    assert set(TRIPLETS["BN_R"]) == {"RF", "RH", "LM"}
    assert set(TRIPLETS["BN_L"]) == {"LF", "LH", "RM"}
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    for leg in LEG_NAMES:
        site = m.site(f"{leg}_foot_site").id
        p0 = d.site_xpos[site].copy()
        for joint, value in (("coxa", 0.3), ("tibia", 0.5)):
            d.qpos[:] = m.qpos0
            d.qpos[m.joint(f"{leg}_{joint}").qposadr[0]] = value
            mujoco.mj_forward(m, d)
            delta = d.site_xpos[site] - p0
            if joint == "coxa":
                assert delta[0] > 0.02, f"{leg}_coxa + must move the foot forward, got {delta}"
            else:
                assert delta[2] > 0.02, f"{leg}_tibia + must lift the foot, got {delta}"
        d.qpos[:] = m.qpos0
        mujoco.mj_forward(m, d)


def test_ctrlrange_matches_joint_range() -> None:
    """Out-of-range targets are clipped by MuJoCo to exactly the joint's range."""
    hx = Hexapod()
    lo, hi = hx.ctrl_range
    for i, name in enumerate(JOINT_NAMES):
        jr = hx.model.jnt_range[hx.model.joint(name).id]
        assert (lo[i], hi[i]) == (jr[0], jr[1])
    assert hx.model.actuator_ctrllimited.all()


# -- standing -----------------------------------------------------------------------


def test_reset_gives_settled_standing_pose(hexapod: Hexapod) -> None:
    m = hexapod.reset()
    assert m.time_s == 0.0
    assert all(m.foot_contacts) and not m.fallen and not m.torso_contact
    assert 0.07 < m.body_height_m < 0.10
    assert np.allclose(hexapod.joint_positions(), 0.0, atol=0.05)
    assert np.abs(hexapod.joint_velocities()).max() < 0.05


def test_stands_still_for_5_s(hexapod: Hexapod) -> None:
    m0 = hexapod.reset()
    hexapod.set_targets(np.zeros(12))
    heights = []
    for _ in range(500):
        hexapod.advance(TICK)
        m = hexapod.measure()
        heights.append(m.body_height_m)
        assert not m.fallen
    drift = math.dist(m.position[:2], m0.position[:2]) / 5.0
    assert drift < 1e-3, f"drift {drift} m/s"
    assert max(abs(h - m0.body_height_m) for h in heights) < 2e-3
    assert abs(m.heading_rad - m0.heading_rad) < 1e-3
    assert all(m.foot_contacts)


# -- walking ------------------------------------------------------------------------


def _speed(ms: list[Measurement], t0: float) -> tuple[float, float, float]:
    """(forward speed, lateral displacement, forward displacement) after t0."""
    start = next(m for m in ms if m.time_s >= t0 - 1e-9)
    end = ms[-1]
    dx = end.position[0] - start.position[0]
    dy = end.position[1] - start.position[1]
    return dx / (end.time_s - start.time_s), dy, dx


def test_open_loop_tripod_walks_forward_on_a_tripod() -> None:
    hx = Hexapod()
    ms = walk(hx, 5.0, freq_hz=1.5, coxa_amp=0.3, lift=0.5)
    speed, dy, dx = _speed(ms, 1.0)
    assert speed > 0.02, f"forward speed {speed} m/s"
    assert abs(dy) < 0.1 * dx, f"lateral drift {dy} m over {dx} m"
    assert not any(m.fallen for m in ms)
    # After the first step (transient from standing), >= 3 feet touch at every 2 ms step.
    feet = [m.n_feet_down for m in ms if m.time_s >= 0.5]
    assert min(feet) >= 3, f"only {min(feet)} feet down at some instant"
    # The body keeps its height while walking (no sagging onto the belly).
    assert min(m.body_height_m for m in ms) > 0.07
    # Mean forward velocity reported by measure() agrees with the displacement.
    v = np.mean([m.forward_velocity_m_s for m in ms if m.time_s >= 1.0])
    assert v == pytest.approx(speed, rel=0.15)


@pytest.mark.parametrize("quantum", [0.02, 0.05])
def test_walks_with_spike_quantised_targets(quantum: float) -> None:
    """Targets that jump in fixed increments every tick (like decoded spikes) still walk.

    Fine increments keep the tripod strict; coarse 0.05 rad jumps shift the lift
    edges by up to a tick, so brief 2-foot instants are tolerated (< 10 % of steps).
    """
    hx = Hexapod()
    ms = walk(hx, 4.0, per_step=True, quantum=quantum, freq_hz=1.0, coxa_amp=0.3, lift=0.5)
    speed, dy, dx = _speed(ms, 1.0)
    assert speed > 0.02 and abs(dy) < 0.1 * dx
    assert not any(m.fallen for m in ms)
    feet = np.array([m.n_feet_down for m in ms if m.time_s >= 0.5])
    if quantum <= 0.02:
        assert feet.min() >= 3
    else:
        assert feet.min() >= 2 and np.mean(feet < 3) < 0.1
    assert np.isfinite(hx.data.qacc).all() and np.abs(hx.joint_velocities()).max() < 20.0


def test_faster_stepping_walks_faster() -> None:
    speeds = []
    for f in (0.75, 1.5):
        hx = Hexapod()
        speed, _, _ = _speed(walk(hx, 4.0, per_step=False, freq_hz=f), 1.0)
        speeds.append(speed)
    # Twice the frequency, but the servos' command filter (timeconst 0.15 s) passes less
    # of the faster stroke: measured 1.36x.
    assert speeds[1] > 1.25 * speeds[0] > 0.0, speeds


def test_step_targets_do_not_explode() -> None:
    """A full-range step on every joint at once saturates the servos but stays bounded."""
    hx = Hexapod()
    lo, hi = hx.ctrl_range
    for target in (hi, lo, np.zeros(12)):
        hx.set_targets(target)
        for _ in range(50):
            hx.advance(TICK)
            assert np.isfinite(hx.data.qpos).all()
            assert np.abs(hx.joint_velocities()).max() < 20.0
    hx.advance(1.0)
    m = hx.measure()
    assert np.allclose(hx.joint_positions(), 0.0, atol=0.1)
    assert m.body_height_m > 0.07


def test_joint_tracks_target_like_a_servo() -> None:
    """A lifted tibia follows a 0.5 rad step as a smoothed servo: ~60 % after 0.2 s, done
    after ~0.8 s (command filter 0.15 s, finite gain, finite speed)."""
    hx = Hexapod()
    q = np.zeros(12)
    i = JOINT_NAMES.index("LM_tibia")
    q[i] = 0.5
    hx.set_targets(q)
    hx.advance(0.05)
    assert 0.02 < hx.joint_positions()[i] < 0.15  # not instantaneous
    hx.advance(0.15)
    assert 0.25 < hx.joint_positions()[i] < 0.4
    hx.advance(0.6)
    assert hx.joint_positions()[i] == pytest.approx(0.5, abs=0.02)
    assert hx.measure().foot_contacts[LEG_NAMES.index("LM")] is False


def test_foot_contact_means_a_loaded_foot(hexapod: Hexapod) -> None:
    """Contact = the foot's floor contact carries normal force; standing, they carry the weight."""
    hexapod.reset()
    f = hexapod.foot_forces()
    weight = mujoco.mj_getTotalmass(hexapod.model) * -hexapod.model.opt.gravity[2]
    assert f.sum() == pytest.approx(weight, rel=0.02)
    assert (f > 1.0).all()  # every foot carries a real share, not a grazing touch
    q = np.zeros(12)
    q[JOINT_NAMES.index("RM_tibia")] = 0.5
    hexapod.set_targets(q)
    hexapod.advance(0.5)
    f = hexapod.foot_forces()
    leg = LEG_NAMES.index("RM")
    assert f[leg] == 0.0 and hexapod.measure().foot_contacts[leg] is False
    assert f.sum() == pytest.approx(weight, rel=0.02)
    assert hexapod.contacts() == (hexapod.measure().foot_contacts, False)


def test_fall_is_detected() -> None:
    hx = Hexapod()
    d = hx.data
    d.qpos[3:7] = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]  # rolled 90 deg
    d.qpos[2] = 0.1
    mujoco.mj_forward(hx.model, d)
    assert hx.measure().fallen


def test_same_inputs_bit_identical() -> None:
    runs = []
    for _ in range(2):
        hx = Hexapod()
        walk(hx, 1.5, per_step=False)
        runs.append((hx.data.qpos.copy(), hx.data.qvel.copy()))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][1], runs[1][1])
    # reset() restores the same start too.
    hx = Hexapod()
    walk(hx, 1.0, per_step=False)
    hx.reset()
    walk(hx, 1.5, per_step=False)
    assert np.array_equal(hx.data.qpos, runs[0][0])


# -- input validation ---------------------------------------------------------------


@pytest.mark.parametrize(
    "q, match",
    [
        (np.zeros(11), r"shape \(12,\).*\(11,\)"),
        (np.zeros((2, 6)), r"shape \(12,\).*\(2, 6\)"),
        ([0.0] * 3 + [float("nan")] + [0.0] * 8, r"targets\[3\] \(LM_tibia\).*nan"),
        ([0.0] * 11 + [float("inf")], r"targets\[11\] \(RH_tibia\).*inf"),
    ],
)
def test_bad_targets_raise(hexapod: Hexapod, q: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        hexapod.set_targets(q)  # type: ignore[arg-type]


@pytest.mark.parametrize("dt", [0.003, 0.0101, -0.01, 0.0, float("nan"), float("inf")])
def test_bad_dt_raises(hexapod: Hexapod, dt: float) -> None:
    t0 = hexapod.data.time
    with pytest.raises(ValueError, match=r"dt"):
        hexapod.advance(dt)
    assert hexapod.data.time == t0


def test_advance_counts_steps(hexapod: Hexapod) -> None:
    hexapod.reset()
    hexapod.advance(0.01)
    assert hexapod.measure().time_s == pytest.approx(0.01)
    n = round(0.01 / hexapod.timestep)
    assert hexapod.timestep == pytest.approx(0.0025)
    assert hexapod.steps_for(0.01) == n == 4 and hexapod.steps_for(1.0) == 100 * n


# -- speed --------------------------------------------------------------------------


def test_physics_speed() -> None:
    """Per-step control writes: a loose floor well below the ~50k steps/s measured."""
    hx = Hexapod()
    m, d = hx.model, hx.data
    qs = [tripod_targets(k * 0.002) for k in range(500)]
    n = 10000
    t0 = time.perf_counter()
    for k in range(n):
        d.ctrl[:] = qs[k % 500]
        mujoco.mj_step(m, d)
    rate = n / (time.perf_counter() - t0)
    assert rate > 10000, f"{rate:.0f} steps/s"


# -- video --------------------------------------------------------------------------


def test_video_recorder_writes_mp4(tmp_path: Path) -> None:
    import imageio.v3 as iio

    hx = Hexapod()
    path = tmp_path / "walk.mp4"
    rec = VideoRecorder(hx, path, fps=30, width=320, height=240)
    for k in range(50):  # ticks at 0.01..0.50 s -> frames due at 0, 1/30, ..., 15/30 s
        hx.set_targets(tripod_targets(k * TICK))
        hx.advance(TICK)
        rec.capture()
    rec.close()
    rec.close()  # idempotent
    assert rec.frames == 16
    frames = iio.imread(path)
    assert frames.shape[0] == rec.frames and frames.shape[1:] == (240, 320, 3)
    assert frames.std() > 5.0  # not a blank image
    with pytest.raises(RuntimeError):
        rec.capture()


@pytest.mark.parametrize("value", ["egl", "EGL", " osmesa ", "glx", "glfw", "off", "disable", "1", "",
                                   "bogus", "wgl", "cgl", "eg l"])
def test_the_gl_backends_astrocpg_takes_are_those_mujoco_takes(value):
    """`robot.offscreen.check_gl_backend` refuses exactly the MUJOCO_GL values that make
    `import mujoco` raise (it answers before MuJoCo is imported, in one line)."""
    import os
    import subprocess
    import sys

    from astrocpg.errors import AstrocpgError
    from astrocpg.robot import offscreen

    env = {**os.environ, "MUJOCO_GL": value}
    mujoco_takes = subprocess.run([sys.executable, "-c", "import mujoco"], env=env, capture_output=True,
                                  timeout=120).returncode == 0
    old = os.environ.get("MUJOCO_GL")
    os.environ["MUJOCO_GL"] = value
    try:
        offscreen.check_gl_backend()
        we_take = True
    except AstrocpgError as e:
        we_take = False
        assert str(e).startswith(f"MUJOCO_GL = {value!r} is not a rendering backend MuJoCo takes here"), e
    finally:
        if old is None:
            del os.environ["MUJOCO_GL"]
        else:
            os.environ["MUJOCO_GL"] = old
    assert we_take == mujoco_takes, value
