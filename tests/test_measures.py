"""astrocpg.measures: one rule per figure, at the values the walks give.

Speeds from positions and headings, the cycle period from the legs' swing onsets (the
chip's period rule), the servos' work and the cost of transport from MuJoCo's actuator
forces and joint velocities, on real walks of several seeds and on arrays whose answer
is known.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from astrocpg import measures as M
from astrocpg.cpg.analysis import Burst, cycle_period_ms, median_interval
from astrocpg.cpg.params import TICK_S
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loihi.energy import walk_energy
from astrocpg.loop import run_walk

SEEDS = (4, 5, 6)


@pytest.fixture(scope="module")
def walks():
    return {s: run_walk(RateSchedule.constant(35.0), 6.0, seed=s) for s in SEEDS}


@pytest.fixture(scope="module")
def standing():
    return run_walk(RateSchedule.constant(5.0), 3.0, seed=4)


def test_speeds_of_a_known_path():
    t = np.arange(1, 101) * TICK_S
    h = np.full(100, math.pi / 2)  # facing +y
    pos = np.column_stack([np.zeros(100), 0.05 * t, np.zeros(100)])  # 5 cm/s along +y
    assert M.body_frame_speed(t, pos, h) == pytest.approx(0.05)
    assert M.progress_along(t, pos, math.pi / 2) == pytest.approx(0.05)
    assert M.progress_along(t, pos, 0.0) == pytest.approx(0.0, abs=1e-12)
    assert M.x_speed(pos, 1.0) == pytest.approx(0.0, abs=1e-12)
    assert M.path_length(pos) == pytest.approx(0.05 * (t[-1] - t[0]), rel=1e-9)
    assert M.body_frame_speed(t, pos, h + math.pi) == pytest.approx(-0.05)  # walking backward


def test_one_period_rule_for_bursts_and_swing_onsets():
    starts = [[0, 100, 210, 300], [50, 150, 260]]
    assert median_interval(*starts, skip=1) == 110.0  # first starts skipped: intervals 110, 90 and 110
    bursts = [[Burst(s, s + 5, 3) for s in tr] for tr in starts]
    assert cycle_period_ms(*bursts) == median_interval(*starts, skip=1)
    q = np.zeros((40, 12))
    for leg in range(6):
        for k in range(2 + leg, 40, 8):
            q[k:k + 3, 2 * leg + 1] = 0.3  # a lift of 3 ticks every 8 ticks
    assert M.cycle_period_s(q) == pytest.approx(8 * TICK_S)
    assert M.cycle_period_s(np.zeros((40, 12))) is None


def test_the_cycle_variation_is_the_spread_of_the_swing_intervals():
    """Even lifts: 0; lifts 8 and 12 ticks apart in turn: 2 / 10 (each leg's first onset, and what
    comes before the settle time, skipped); no two intervals: None."""
    q = np.zeros((200, 12))
    for leg in range(6):
        for k in range(2 + leg, 200, 10):
            q[k:k + 3, 2 * leg + 1] = 0.3
    assert M.cycle_variation(q, settle_s=0.0) == pytest.approx(0.0)
    q = np.zeros((400, 12))
    starts = np.cumsum([3] + [8, 12] * 20)
    for leg in range(6):
        for k in starts[starts < 397]:
            q[k:k + 3, 2 * leg + 1] = 0.3
    assert M.cycle_variation(q, settle_s=0.0) == pytest.approx(0.2, abs=0.01)
    q[:200] = 0.0  # before the settle time: not read
    q[:200:5, 1::2] = 0.3  # (a burst of onsets that would change it)
    assert M.cycle_variation(q, settle_s=200 * TICK_S) == pytest.approx(0.2, abs=0.01)
    assert M.cycle_variation(np.zeros((40, 12)), settle_s=0.0) is None


def test_servo_work_is_the_positive_part_of_force_times_velocity():
    f = np.array([[1.0, -2.0] + [0.0] * 10, [0.5, 0.5] + [0.0] * 10])
    v = np.array([[2.0, 1.0] + [0.0] * 10, [-1.0, 4.0] + [0.0] * 10])
    # tick 1: 1*2 = 2 (the -2 W braking joint is not recovered); tick 2: 0.5*4 = 2
    np.testing.assert_allclose(M.servo_power_W(f, v), [2.0, 2.0])
    assert M.servo_work_J(f, v) == pytest.approx(4.0 * TICK_S)


def test_walks_have_a_cost_of_transport_and_the_standing_robot_none(walks, standing):
    for s, log in walks.items():
        c = M.cost_of_transport(log)
        assert log.weight_N == pytest.approx(1.2 * 9.81, rel=1e-6), s  # the MJCF's 1.2 kg
        assert 0.3 < c["path_length_m"] < 0.7, s  # ~8 cm/s for 6 s
        assert c["servo_work_J"] > 0 and c["mechanical_power_W"] > 0.5, s
        # the mechanical cost of a 1.2 kg hexapod: of order 1 (measured 3.2-3.7 at 35 Hz)
        assert 1.0 < c["cost_of_transport"] < 10.0, (s, c)
        assert c["cost_of_transport"] == pytest.approx(
            c["servo_work_J"] / (c["weight_N"] * c["path_length_m"]))
    st = M.cost_of_transport(standing)
    assert st["cost_of_transport"] is None and st["path_length_m"] < M.COT_MIN_DISTANCE_M
    # holding the pose costs the servos far less power than walking
    assert st["mechanical_power_W"] < 0.1 * min(M.cost_of_transport(w)["mechanical_power_W"] for w in walks.values())


def test_gait_speed_and_period_of_real_walks(walks):
    for s, log in walks.items():
        late = slice(200, None)  # after 2 s
        assert M.detect_gait(log.foot_contacts[late]) == "tripod", s
        v = M.body_frame_speed(log.time_s[late], log.position[late], log.heading_rad[late])
        assert 0.05 < v < 0.11, s
        # walking straight, the body-frame speed and the progress along +x agree
        assert M.progress_along(log.time_s[late], log.position[late], 0.0) == pytest.approx(v, rel=0.05), s
        assert abs(M.yaw_rate(log.time_s, log.heading_rad)) < 0.05, s
        assert 0.5 < M.cycle_period_s(log.targets) < 0.9, s  # the triplet cycle at 35 Hz (~0.67 s)


def test_walk_figures_are_the_studies_figures(walks):
    """The studies' columns (experiments/study.py's walk_figures) by the measures' rules,
    value for value: a study that reads them gets the same results.csv."""
    from astrocpg.experiments.study import walk_figures

    for s, log in walks.items():
        assert M.walk_figures(log, walk_energy) == walk_figures(log, TICK_S, walk_energy), s
