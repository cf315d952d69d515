"""The body's own signals (IMU, foot loads, tracking errors), the bank terrain and obstacles."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from astrocpg.errors import AstrocpgError
from astrocpg.robot import Hexapod, Obstacle, parse_obstacles
from astrocpg.robot.physics import OBSTACLE_HEIGHT_M
from astrocpg.robot.terrain import Terrain


@pytest.mark.parametrize("deg", [10.0, -10.0, 20.0])
def test_bank_rolls_the_standing_body(deg: float) -> None:
    hx = Hexapod(terrain=f"bank:{deg:g}")
    m = hx.reset()
    roll, pitch, _ = hx.imu()
    assert roll == pytest.approx(m.roll_rad, abs=1e-9)  # the IMU site sits on the torso
    assert math.degrees(roll) == pytest.approx(deg, rel=0.2)  # the soft feet give a little more
    assert abs(math.degrees(pitch)) < 1.0
    assert hx.ground_height(0.0, 0.1) == pytest.approx(math.tan(math.radians(deg)) * 0.1, abs=1e-3)


def test_bank_spec() -> None:
    assert str(Terrain.parse("bank:7.5")) == "bank:7.5"
    with pytest.raises(AstrocpgError, match="bank:DEG needs"):
        Terrain.parse("bank:31")
    with pytest.raises(AstrocpgError, match="takes one number"):
        Terrain.parse("bank:5:3")


def test_gyro_gives_the_world_yaw_rate() -> None:
    hx = Hexapod(terrain="bank:15")
    hx.reset()
    d = hx.data
    d.qvel[:] = 0.0
    d.qvel[3:6] = [0.0, 0.0, 0.0]
    # a pure world-z rotation of the tilted body: MuJoCo's free joint takes angular
    # velocity in the body frame, so rotate world z into it
    R = d.xmat[hx.model.body("torso").id].reshape(3, 3)
    d.qvel[3:6] = R.T @ np.array([0.0, 0.0, 0.4])
    mujoco.mj_forward(hx.model, d)
    assert hx.imu()[2] == pytest.approx(0.4, abs=1e-6)
    assert hx.measure().yaw_rate_rad_s == pytest.approx(0.4, abs=1e-6)


def test_tracking_error_shows_a_blocked_servo() -> None:
    hx = Hexapod()
    hx.reset()
    hx.set_joint_fault("LF_tibia", "stuck")
    q = np.zeros(12)
    q[1] = 0.5  # LF_tibia: lift, which the stuck servo ignores
    q[3] = 0.5  # LM_tibia: lift, healthy
    hx.set_targets(q)
    for _ in range(100):
        hx.advance(0.01)
    err = hx.tracking_errors()
    assert err[1] == pytest.approx(0.5, abs=0.06)  # commanded 0.5, held where it was (~0.03 sag)
    assert abs(err[3]) < 0.05  # the healthy servo got there
    sig = hx.body_signals()
    assert sig.tracking_error_rad.shape == (12,) and sig.foot_forces_n.shape == (6,)
    m = hx.measure()
    assert m.tracking_error_rad[1] == pytest.approx(err[1])
    assert len(m.foot_forces_n) == 6 and sum(m.foot_forces_n) > 5.0  # ~1.2 kg on the floor


def test_an_obstacle_is_solid() -> None:
    """A body dropped over the cylinder comes to rest on its top, not on the floor."""
    hx = Hexapod(obstacles=["0.6,0,0.2"])
    assert hx.obstacles == (Obstacle(0.6, 0.0, 0.2),)
    hx.reset()
    d = hx.data
    d.qpos[0] = 0.6
    d.qpos[2] = OBSTACLE_HEIGHT_M + 0.12
    for _ in range(100):
        hx.advance(0.01)
    assert d.qpos[2] > OBSTACLE_HEIGHT_M  # resting on top
    assert (hx.foot_forces() < 0.1).all()  # the floor's load sensors see nothing


def test_obstacles_on_a_height_field_stand_on_it() -> None:
    hx = Hexapod(terrain="steps:30", obstacles=[(1.0, 0.3, 0.1)])
    g = hx.model.geom("obstacle_0")
    top = hx.model.geom_pos[g.id][2] + hx.model.geom_size[g.id][1]
    assert top > hx.ground_height(1.0, 0.3) + 0.15


@pytest.mark.parametrize("text, reason", [
    ("1,2", "X,Y,R"), ("a,b,c", "X,Y,R"), ("1,0,0", "radius"), ("1,0,-1", "radius"),
    ("0.1,0,0.1", "start"), ("nan,0,0.1", "X,Y,R"),
    ("1e9,0,0.1", "more than 20 m from the start"), ("0,-20.5,1", "more than 20 m"),  # as a target is
    ("1,0,inf", "X,Y,R"), ("3,0,2.5", "radius"),
])
def test_bad_obstacles_are_refused(text: str, reason: str) -> None:
    with pytest.raises(AstrocpgError, match=reason) as e:
        parse_obstacles([text])
    assert e.value.param == "obstacle" and e.value.value == text


def test_an_obstacle_off_the_terrain_is_refused_wherever_one_is_given() -> None:
    """A height field ends (x -4..12, y -5..5 m): an obstacle's centre keeps the margin an
    approach target keeps, in parse_obstacles, the Hexapod and run_walk alike; the plane has no edge."""
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk

    assert parse_obstacles(["11.8,0,0.1"], "flat") == (Obstacle(11.8, 0.0, 0.1),)
    assert parse_obstacles(["11.4,4.4,0.1"], "steps:30") == (Obstacle(11.4, 4.4, 0.1),)
    off = "off the steps:30 terrain (x -3.5..11.5, y -4.5..4.5 m)"
    for make in (lambda: parse_obstacles(["11.8,0,0.1"], "steps:30"),
                 lambda: Hexapod(terrain="steps:30", obstacles=["11.8,0,0.1"]),
                 lambda: run_walk(RateSchedule.constant(30.0), 0.1, terrain="steps:30", obstacles=["11.8,0,0.1"])):
        with pytest.raises(AstrocpgError) as e:
            make()
        assert e.value.param == "obstacle" and str(e.value) == f"obstacle = '11.8,0,0.1' is {off}"
    with pytest.raises(AstrocpgError, match="is more than 20 m from the start"):
        run_walk(RateSchedule.constant(30.0), 0.1, obstacles=[(1e9, 0.0, 0.1)])
