"""Perception to action: the rate-coded target sensor and `astrocpg approach`.

Every approach here is the real closed loop: the body's measured position and heading
give distance and bearing, the sensor maps them to the drive rate and the turn command,
and the multi-gait CPG receives them as Poisson spike trains through its inputs.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from astrocpg.cli import main
from astrocpg.cpg.params import load_params
from astrocpg.cpg.sensing import DEFAULT_SENSING, TargetSensor, check_sensing, distance_bearing, sensing_params
from astrocpg.errors import AstrocpgError
from astrocpg.experiments.approach import ApproachResult, approach

SEEDS = range(1, 11)
TWO_TARGETS = ["1.0,0.5", "-0.3,0.8"]


# -- the sensor's mapping -----------------------------------------------------------


def test_distance_to_drive_rate() -> None:
    s = TargetSensor()
    p = s.params
    assert p == DEFAULT_SENSING
    assert s.drive_hz(0.0) == s.drive_hz(p.stop_m - 1e-6) == p.noise_hz == 5.0
    assert s.drive_hz(p.stop_m) == p.walk_hz
    assert s.drive_hz(p.far_m) == s.drive_hz(10.0) == p.far_hz
    d = np.linspace(p.stop_m, p.far_m, 50)
    r = [s.drive_hz(float(x)) for x in d]
    assert all(b > a for a, b in zip(r, r[1:])), "far: fast; nearer: slower"
    with pytest.raises(AstrocpgError, match="distance_m"):
        s.drive_hz(-1.0)


def test_bearing_to_turn() -> None:
    s = TargetSensor()
    p = s.params
    assert s.turn(0.0) == 0.0 and s.turn(p.deadband_rad) == 0.0
    assert s.turn(0.3) > 0.0 > s.turn(-0.3)  # target to the left: counter-clockwise
    assert s.turn(0.3) == pytest.approx(-s.turn(-0.3))
    assert s.turn(p.full_rad) == s.turn(math.pi - 1e-9) == p.turn_max == 1.0  # behind: strongest turn
    assert s.turn(0.3 + 2 * math.pi) == pytest.approx(s.turn(0.3))
    assert s.turn(1.0, distance_m=p.stop_m / 2) == 0.0  # at the target: no turn
    cmd = s.command(1.0, -0.4, gait="wave", t_s=3.0)
    assert (cmd.rate_hz, cmd.gait, cmd.direction, cmd.t_s) == (s.drive_hz(1.0), "wave", "forward", 3.0)
    assert cmd.turn == s.turn(-0.4) < 0
    c2 = s.command_to(1.0, 1.0, math.pi / 2, 1.0, 2.0, gait="wave")
    assert (c2.rate_hz, c2.turn, c2.gait) == (s.drive_hz(1.0), 0.0, "wave")


def test_distance_and_bearing() -> None:
    assert distance_bearing(0, 0, 0, 1, 0) == (1.0, 0.0)
    d, b = distance_bearing(1, 1, math.pi / 2, 1, 3)
    assert d == pytest.approx(2.0) and b == pytest.approx(0.0)
    d, b = distance_bearing(0, 0, 0, -0.6, 0)
    assert d == pytest.approx(0.6) and abs(b) == pytest.approx(math.pi)
    _, b = distance_bearing(0, 0, 3.0, 0, 1)  # target at +90 deg, heading 172 deg: to the right
    assert b == pytest.approx(math.pi / 2 - 3.0)


@pytest.mark.parametrize(
    "kw, name",
    [({"walk_hz": 2.0}, "sensing.walk_hz"), ({"far_m": 0.05}, "sensing.far_m"), ({"full_rad": 4.0}, "sensing.full_rad"),
     ({"turn_max": 1.5}, "sensing.turn_max"), ({"stop_m": float("nan")}, "sensing.stop_m"),
     ({"noise_hz": -1.0}, "sensing.noise_hz")],
)
def test_bad_sensing_params_raise_by_name(kw: dict[str, float], name: str) -> None:
    with pytest.raises(AstrocpgError) as e:
        check_sensing(dataclasses.replace(DEFAULT_SENSING, **kw))
    assert e.value.param == name
    with pytest.raises(AstrocpgError) as e:
        TargetSensor(dataclasses.replace(DEFAULT_SENSING, **kw))
    assert e.value.param == name


def test_mapping_is_in_the_parameter_set() -> None:
    """Set 1.3 carries [sensing] (its values are the defaults); 1.2 has none and uses them."""
    p13 = load_params("astrocpg-cpg-1.3")
    assert p13.sensing == DEFAULT_SENSING and sensing_params(p13) == DEFAULT_SENSING
    assert load_params("astrocpg-cpg-1.2").sensing is None and sensing_params(load_params()) == DEFAULT_SENSING
    q = p13.replace({"sensing.far_hz": 45.0, "sensing.stop_m": 0.12})
    s = TargetSensor(sensing_params(q))
    assert s.drive_hz(5.0) == 45.0 and s.drive_hz(0.11) == 5.0
    r = approach(["0.4,0"], duration_s=1.0, params=q)
    assert r.summary["sensing"]["far_hz"] == 45.0 and r.summary["params_version"] == p13.version


# -- walking to targets -------------------------------------------------------------


@pytest.fixture(scope="module")
def two_targets() -> list[ApproachResult]:
    return [approach(TWO_TARGETS, duration_s=120.0, seed=s) for s in SEEDS]


#: docs/terrain.md, "Measured": when each target is reached, seeds 1-10 (s), and the stated
#: tolerance around that range (s).
DOC_REACHED_S = [(12.4, 12.8), (33.5, 34.4)]
DOC_BEHIND_S = (21.6, 22.3)
TIME_TOL_S = 1.0


def test_reaches_both_targets_in_order(two_targets: list[ApproachResult]) -> None:
    """(1.0, 0.5) then (-0.3, 0.8) within 0.15 m in 120 s, no fall, on 10 of 10 seeds, each
    reached at the documented time within 1 s."""
    for seed, r in zip(SEEDS, two_targets):
        s = r.summary
        t = s["targets"]
        assert not s["fell"] and s["all_reached"] and all(x["reached"] for x in t), (seed, t)
        assert all(x["closest_m"] <= 0.15 for x in t), (seed, t)
        for x, (lo, hi) in zip(t, DOC_REACHED_S):
            assert lo - TIME_TOL_S <= x["time_to_reach_s"] <= hi + TIME_TOL_S, (seed, x, (lo, hi))


def test_stops_after_the_last_target(two_targets: list[ApproachResult]) -> None:
    """After the last target the drive falls to the noise level and the robot moves at most
    the documented 0.09 m (docs/terrain.md: 0.05-0.09 m; stated tolerance 0.03 m) from where it
    was when it reached it, then stands still for the rest of the 120 s."""
    for r in two_targets:
        s = r.summary
        assert s["all_reached"], s["targets"]
        assert s["moved_after_last_target_m"] is not None and s["moved_after_last_target_m"] <= 0.09 + 0.03
        t_last = s["targets"][-1]["time_to_reach_s"]
        late = r.time_s > t_last + 10.0
        assert (r.drive_hz[late] == DEFAULT_SENSING.noise_hz).all()
        assert np.ptp(r.position[late, 0]) < 1e-3 and np.ptp(r.position[late, 1]) < 1e-3  # standing still


def test_turns_around_for_a_target_behind() -> None:
    """(-0.6, 0): the strongest turn first, then reached on 10 of 10 seeds at the documented
    time within 1 s, no fall, and it stops there."""
    lo, hi = DOC_BEHIND_S
    for s in SEEDS:
        r = approach(["-0.6,0"], duration_s=60.0, seed=s)
        t = r.summary["targets"][0]
        assert not r.summary["fell"] and t["reached"] and r.summary["moved_after_last_target_m"] < 0.2, (s, r.summary)
        assert lo - TIME_TOL_S <= t["time_to_reach_s"] <= hi + TIME_TOL_S, (s, t)
        assert r.turn[:100].max() == 1.0  # it started with the strongest turn


def test_summary_and_files(tmp_path: Path) -> None:
    out = tmp_path / "a"
    rc = main(["approach", "--target", "0.3,0", "--target", "0.3,0.3", "--duration", "4", "--seed", "2",
               "--no-progress", "--video", "--out", str(out)])
    assert rc == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("path_length_m", "fell", "final_position_m", "real_time_factor", "targets"):
        assert key in s
    assert [set(t) for t in s["targets"]] == [{"x_m", "y_m", "reached", "time_to_reach_s", "closest_m", "attempted"}] * 2
    assert s["targets"][0]["x_m"] == 0.3 and s["targets"][1]["y_m"] == 0.3
    assert s["path_length_m"] > 0.0 and len(s["final_position_m"]) == 2
    lines = (out / "ticks.csv").read_text().splitlines()
    assert len(lines) == 401 and lines[0].startswith("time_s,x_m,y_m")
    assert (out / "path.png").stat().st_size > 10_000
    import imageio.v3 as iio

    assert iio.imread(out / "video.mp4").shape[0] == 120  # 4 s at 30 fps


def test_runs_on_terrain() -> None:
    r = approach(["0.5,0"], duration_s=12.0, seed=3, terrain="rough:15")
    assert r.summary["terrain"] == "rough:15" and not r.summary["fell"]
    assert r.position[-1, 0] > 0.3


@pytest.mark.parametrize("targets", ["0.3,0", (0.3, 0.0), ["0.3,0"]])
def test_one_target_alone_is_that_target(targets: object) -> None:
    """``approach("0.3,0")`` walks to 0.3,0 (as a lone obstacle string is one obstacle), not "needs a target"."""
    r = approach(targets, duration_s=0.05)  # type: ignore[arg-type]
    assert r.targets == [(0.3, 0.0)] and len(r.summary["targets"]) == 1


def test_no_target_says_targets_are_a_list() -> None:
    from astrocpg.errors import AstrocpgError

    for none in ([], ()):
        with pytest.raises(AstrocpgError, match=r"needs at least one target: a list of X,Y strings") as e:
            approach(none, duration_s=1)
        assert e.value.param == "target"


@pytest.mark.parametrize(
    "args, message",
    [(["--target", "1,2,3"], "--target = '1,2,3' must be X,Y"),
     (["--target", "a,b"], "--target = 'a,b' must be X,Y"),
     (["--target", "nan,0"], "--target = 'nan,0' must be finite"),
     (["--target", "30,0"], "more than 20 m"),
     (["--target", "1,0", "--radius", "0"], "--radius = 0.0 must be in (0, 2] m"),
     (["--target", "1,0", "--radius", "0.05"], "stop distance"),
     (["--target", "1,0", "--duration", "-1"], "--duration = -1.0"),
     (["--target", "1,0", "--terrain", "ice"], "--terrain = 'ice' is not a terrain"),
     (["--target", "0,4.8", "--terrain", "rough:10"], "off the rough:10 terrain"),
     (["--target", "1,0", "--gait", "gallop"], "--gait = 'gallop' is not one of tripod, tetrapod, wave, auto"),
     (["--target", "1,0", "--seed", "-3"], "--seed = -3"),
     (["--target", "1,0", "--senses", "elevator,heading"], "names heading, which approach leaves out"),
     (["--target", "0.5,0.1", "--obstacle", "0.5,0,0.15"], "--target = '0.5,0.1' is inside the obstacle at 0.5,0"),
     # an obstacle is bounded as a target is (a short walk, should one run)
     (["--target", "1,0", "--obstacle", "30,0,0.1", "--duration", "0.1"],
      "--obstacle = '30,0,0.1' is more than 20 m from the start"),
     (["--target", "1,0", "--obstacle", "0,4.8,0.1", "--terrain", "rough:10", "--duration", "0.1"],
      "--obstacle = '0,4.8,0.1' is off the rough:10 terrain (x -3.5..11.5, y -4.5..4.5 m)")],
)
def test_bad_input_is_one_line_and_writes_nothing(args: list[str], message: str, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never"
    assert main(["approach", *args, "--no-progress", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    assert not out.exists()


def test_video_without_a_renderer_is_refused_before_running(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """``--video`` with a MUJOCO_GL that cannot render offscreen: one line, exit 2, nothing written."""
    monkeypatch.setenv("MUJOCO_GL", "glx")
    monkeypatch.delenv("DISPLAY", raising=False)
    out = tmp_path / "never"
    assert main(["approach", "--target", "0.3,0", "--duration", "1", "--video", "--no-progress",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("astrocpg approach: error: --video needs offscreen"), err
    assert "MUJOCO_GL='glx'" in err and "MUJOCO_GL=egl" in err, err
    assert not out.exists()
