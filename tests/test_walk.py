"""The robot walks: standing under noise, a tripod gait, speed against input rate (issue 4).

Every walk here is the real closed loop: the spiking CPG on the emulator, 10 steps
per 10 ms tick, decoded into servo targets for the MuJoCo hexapod with contacts.
"""

from __future__ import annotations

import json

import imageio.v3 as iio
import numpy as np
import pytest

from astrocpg.cli import main
from astrocpg.cpg.hexapod import LEGS, TRIPLETS
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import TICK_S, WalkLog, run_walk

WALK_RATES = (20.0, 30.0, 40.0, 50.0)
LONG_S = 60.0
LEFT = [LEGS.index(leg) for leg in TRIPLETS["BN_L"]]
RIGHT = [LEGS.index(leg) for leg in TRIPLETS["BN_R"]]


@pytest.fixture(scope="module")
def walks() -> dict[float, WalkLog]:
    """One 60 s walk per rate, shared by the gait and speed tests."""
    return {r: run_walk(RateSchedule.constant(r), LONG_S, seed=1) for r in WALK_RATES}


def mean_speed(log: WalkLog, t0: float = 0.0, t1: float | None = None) -> float:
    t = log.time_s
    i0 = int(np.searchsorted(t, t0))
    i1 = len(t) - 1 if t1 is None else int(np.searchsorted(t, t1)) - 1
    return float((log.position[i1, 0] - log.position[i0, 0]) / (t[i1] - t[i0]))


def test_stands_still_under_5hz_noise() -> None:
    log = run_walk(RateSchedule.constant(5.0), 20.0, seed=1)
    assert not log.fell
    assert abs(mean_speed(log)) < 1e-3
    h = log.body_height_m
    assert h.max() - h.min() < 2e-3, "body height must be kept while standing"
    assert log.counts.sum() == 0, "no motor neuron may fire under sensory noise"
    assert log.foot_contacts.all(), "all six feet stay on the floor"


@pytest.mark.parametrize("rate", WALK_RATES)
def test_tripod_gait(walks: dict[float, WalkLog], rate: float) -> None:
    log = walks[rate]
    assert not log.fell, f"fell at {rate} Hz"
    dist = log.position[-1, 0] - log.position[0, 0]
    drift = abs(log.position[-1, 1] - log.position[0, 1])
    assert dist > 1.0, f"walked only {dist:.2f} m in {LONG_S:g} s at {rate} Hz"
    assert drift < 0.10 * dist, f"lateral drift {drift:.3f} m over {dist:.2f} m"
    # Swing = a commanded lift of the tibia; the two triplets never swing together.
    lift = log.targets[:, 1::2] > 1e-9
    swing_left = lift[:, LEFT].any(axis=1)
    swing_right = lift[:, RIGHT].any(axis=1)
    assert swing_left.any() and swing_right.any()
    assert not (swing_left & swing_right).any(), "the two triplets' swing phases overlap"
    # Commanded support: at every tick at least three legs are commanded to stance.
    assert ((~lift).sum(axis=1) >= 3).all()
    # Measured support, from the contacts (a foot is down when its floor contact carries
    # more than 0.1 N): at every tick of the 60 s, at least three feet on the ground.
    feet_down = log.foot_contacts.sum(axis=1)
    assert feet_down.min() >= 3, (f"{int((feet_down < 3).sum())} ticks with < 3 feet down at {rate} Hz, "
                                  f"first at {log.time_s[np.argmax(feet_down < 3)]:.2f} s")
    # ... with margin: the third most loaded foot carries well above the 0.1 N contact
    # threshold at every tick (measured >= 1.08 N; a tripod foot's weight share is 3.9 N).
    third = np.sort(log.foot_forces, axis=1)[:, -3]
    assert third.min() > 0.5, f"least loaded support foot down to {third.min():.2f} N at {rate} Hz"


def test_speed_rises_with_rate(walks: dict[float, WalkLog]) -> None:
    speeds = [mean_speed(walks[r], 5.0) for r in WALK_RATES]
    assert all(b > a for a, b in zip(speeds, speeds[1:])), dict(zip(WALK_RATES, speeds))
    # The speeds of a real small hexapod: a few cm/s to a few tens of cm/s.
    assert 0.02 < speeds[0] and speeds[-1] < 0.5


@pytest.mark.parametrize("first, second", [(20.0, 45.0), (45.0, 20.0)])
def test_speed_follows_a_rate_change_within_2s(first: float, second: float) -> None:
    switch = 15.0
    log = run_walk(RateSchedule((0.0, switch), (first, second)), 30.0, seed=2)
    v1 = mean_speed(log, 5.0, switch)
    v2 = mean_speed(log, switch + 5.0, 30.0)
    assert abs(v2 - v1) > 0.01, "the two rates must give clearly different speeds"
    # Speed over a sliding 1 s window; when does it cross half-way?
    win = int(1.0 / TICK_S)
    x, t = log.position[:, 0], log.time_s
    v = (x[win:] - x[:-win]) / (t[win:] - t[:-win])
    tc = t[win:]
    after = tc > switch
    mid = (v1 + v2) / 2
    crossed = (v > mid) if v2 > v1 else (v < mid)
    k = np.nonzero(after & crossed)[0]
    assert k.size, "the speed never followed the new rate"
    assert tc[k[0]] - switch < 2.0, f"took {tc[k[0]] - switch:.2f} s to follow"


def _walk_cli(out, *extra: str) -> int:
    return main(["walk", "--out", str(out), "--no-progress", *extra])


def test_same_seed_same_result(tmp_path) -> None:
    args = ("--schedule", "0:5,1:40", "--duration", "4", "--seed", "3")
    assert _walk_cli(tmp_path / "a", *args) == 0
    assert _walk_cli(tmp_path / "b", *args) == 0
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    wall = ("real_time_factor", "timing_s")  # wall-clock measurements, the only difference
    assert {k: v for k, v in a.items() if k not in wall} == {k: v for k, v in b.items() if k not in wall}
    assert (tmp_path / "a" / "ticks.csv").read_bytes() == (tmp_path / "b" / "ticks.csv").read_bytes()
    assert _walk_cli(tmp_path / "c", "--schedule", "0:5,1:40", "--duration", "4", "--seed", "4") == 0
    assert (tmp_path / "a" / "ticks.csv").read_bytes() != (tmp_path / "c" / "ticks.csv").read_bytes()


def test_walk_writes_its_files(tmp_path) -> None:
    out = tmp_path / "w"
    assert _walk_cli(out, "--schedule", "0:5,0.5:45", "--duration", "3", "--video") == 0
    s = json.loads((out / "summary.json").read_text())
    assert [seg["rate_hz"] for seg in s["segments"]] == [5.0, 45.0]
    assert {"t0_s", "t1_s", "rate_hz", "mean_speed_m_s"} <= set(s["segments"][0])
    assert s["fell"] is False and s["real_time_factor"] > 0
    rows = (out / "ticks.csv").read_text().splitlines()
    assert len(rows) == 1 + 300
    header = rows[0].split(",")
    assert {"contact_LF", "force_LF_N", "spikes_E_T_RH"} <= set(header)
    forces = [float(rows[1].split(",")[header.index(f"force_{leg}_N")]) for leg in LEGS]
    assert sum(forces) > 5.0, "standing at the first tick, the feet carry the weight"
    assert (out / "walk.png").stat().st_size > 10_000
    frames = iio.imread(out / "video.mp4")
    assert frames.shape[0] >= 80 and frames.shape[-1] == 3


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--schedule", "0:5,abc"], "abc"),
        (["--schedule", "3:5"], "start at 0"),
        (["--schedule", "0:5,10:20,10:30"], "increase"),
        (["--schedule", "0:-5"], "-5"),
        (["--schedule", "0:nan"], "nan"),
        (["--duration", "-1"], "-1"),
    ],
)
def test_walk_rejects_bad_input_before_running(tmp_path, capsys, args, needle) -> None:
    out = tmp_path / "never"
    assert _walk_cli(out, *args) == 2
    err = capsys.readouterr().err
    assert needle in err and "error" in err
    assert not out.exists(), "nothing may be written for a bad command"


def test_walk_rejects_an_unwritable_output_folder(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert _walk_cli(blocker / "sub", "--duration", "1") == 2
    assert "--out" in capsys.readouterr().err


def test_sweep_small(tmp_path) -> None:
    out = tmp_path / "s"
    assert main(["sweep", "--rates", "20,45", "--trials", "2", "--duration", "5", "--workers", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["rates_hz"] == [20.0, 45.0]
    for k in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s"):
        assert len(s[k]) == 2
    for lo, m, hi in zip(s["min_speed_m_s"], s["mean_speed_m_s"], s["max_speed_m_s"]):
        assert lo <= m <= hi
    assert s["mean_speed_m_s"][1] > s["mean_speed_m_s"][0]
    assert s["ticks_per_rate"] == 2 * 500 and s["ticks_with_fewer_than_3_feet_down"] == [0, 0]
    assert (out / "sweep.png").exists() and (out / "speeds.csv").exists()


@pytest.mark.parametrize(
    "args, needle",
    [(["--rates", "50:20:5"], "50:20:5"), (["--rates", "20:50:0"], "20:50:0"), (["--trials", "0"], "--trials"),
     (["--rates", "20,-3"], "-3"), (["--duration", "0"], "--duration")],
)
def test_sweep_rejects_bad_input(tmp_path, capsys, args, needle) -> None:
    assert main(["sweep", "--out", str(tmp_path / "x"), *args]) == 2
    assert needle in capsys.readouterr().err
