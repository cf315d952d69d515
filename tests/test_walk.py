"""The robot walks: standing under noise, a tripod gait, speed against input rate, Fig. 5.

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
SEEDS = (1, 2, 3)
LONG_S = 45.0
#: The documented figures: the sweep's mean speeds (README, Fig. 6: 10 trials x 60 s,
#: 5.1-9.2 cm/s) and the triplet-cycle periods (docs/cpg.md, mean over seeds 0..7).
DOC_SPEED_CM_S = {20.0: 5.06, 30.0: 8.49, 40.0: 9.02, 50.0: 9.23}
DOC_CYCLE_MS = {20.0: 913.0, 30.0: 707.0, 40.0: 631.0, 50.0: 573.0}
#: Stated tolerances (relative), per seed. 20 Hz is the edge of the astrocyte's gate:
#: its cycles have a tail of pauses (docs/cpg.md), so its figures vary more: the Fig. 6
#: sweep's ten 60 s trials at 20 Hz lie between -19 % and +23 % of their mean.
def tol(rate: float) -> float:
    return 0.25 if rate <= 20.0 else 0.08


CYCLE_TOL_20HZ = 0.20
#: The least loaded of the three most loaded feet (docs/robot.md: >= 1.04 N over 21 walks
#: of 30 s; 0.91-1.13 N measured over 60 s walks on seeds 1-5, docs/reliability.md).
SUPPORT_MIN_N = 0.8
#: Lateral drift, as a share of the distance walked.
MAX_DRIFT = 0.15
LEFT = [LEGS.index(leg) for leg in TRIPLETS["BN_L"]]
RIGHT = [LEGS.index(leg) for leg in TRIPLETS["BN_R"]]


@pytest.fixture(scope="module")
def walks() -> dict[tuple[float, int], WalkLog]:
    """One 45 s walk per rate and seed, shared by the gait and speed tests."""
    return {(r, s): run_walk(RateSchedule.constant(r), LONG_S, seed=s) for r in WALK_RATES for s in SEEDS}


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


def lift_cycle_ms(log: WalkLog, t0: float = 3.0) -> float:
    """Median interval between lift onsets (commanded tibia lifts), pooled over the six legs:
    each leg is lifted once per triplet cycle (held through its phase)."""
    t, iv = log.time_s, []
    for k in range(len(LEGS)):
        lift = log.targets[:, 2 * k + 1] > 1e-9
        on = np.flatnonzero(lift[1:] & ~lift[:-1]) + 1
        iv.extend(np.diff(t[on[t[on] > t0]]))
    return 1000 * float(np.median(iv))


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("rate", WALK_RATES)
def test_tripod_gait(walks: dict[tuple[float, int], WalkLog], rate: float, seed: int) -> None:
    log = walks[rate, seed]
    assert not log.fell, f"fell at {rate} Hz"
    dist = log.position[-1, 0] - log.position[0, 0]
    drift = abs(log.position[-1, 1] - log.position[0, 1])
    # the documented speed (README, Fig. 6), after the 5 s start
    v = 100 * mean_speed(log, 5.0)
    doc = DOC_SPEED_CM_S[rate]
    assert abs(v / doc - 1) <= tol(rate), f"{v:.2f} cm/s at {rate} Hz (seed {seed}), documented {doc} +- {tol(rate):.0%}"
    # the robot turns slowly (0.1-0.2 deg/s at 30 Hz, docs/reliability.md), so the lateral drift
    # grows faster than the distance: measured 0.2-11.5 % of it over 60 s on seeds 1-5
    assert drift < MAX_DRIFT * dist, f"lateral drift {drift:.3f} m over {dist:.2f} m"
    # the documented cycle period (docs/cpg.md)
    cyc, dc = lift_cycle_ms(log), DOC_CYCLE_MS[rate]
    ct = CYCLE_TOL_20HZ if rate <= 20.0 else tol(rate)
    assert abs(cyc / dc - 1) <= ct, f"cycle {cyc:.0f} ms at {rate} Hz (seed {seed}), documented {dc:.0f} +- {ct:.0%}"
    # Swing = a commanded lift of the tibia; the two triplets never swing together.
    lift = log.targets[:, 1::2] > 1e-9
    swing_left = lift[:, LEFT].any(axis=1)
    swing_right = lift[:, RIGHT].any(axis=1)
    assert swing_left.any() and swing_right.any()
    assert not (swing_left & swing_right).any(), "the two triplets' swing phases overlap"
    # Commanded support: at every tick at least three legs are commanded to stance.
    assert ((~lift).sum(axis=1) >= 3).all()
    # Measured support, from the contacts (a foot is down when its floor contact carries
    # more than 0.1 N): at every tick of the walk, at least three feet on the ground.
    feet_down = log.foot_contacts.sum(axis=1)
    assert feet_down.min() >= 3, (f"{int((feet_down < 3).sum())} ticks with < 3 feet down at {rate} Hz, "
                                  f"first at {log.time_s[np.argmax(feet_down < 3)]:.2f} s")
    # ... with margin: the third most loaded foot carries well above the 0.1 N contact
    # threshold at every tick (a tripod foot's weight share is 3.9 N).
    third = np.sort(log.foot_forces, axis=1)[:, -3]
    assert third.min() > SUPPORT_MIN_N, f"least loaded support foot down to {third.min():.2f} N at {rate} Hz"


def test_speed_rises_with_rate(walks: dict[tuple[float, int], WalkLog]) -> None:
    # mean over the seeds; the documented 5-9 cm/s from 20 to 50 Hz, rising with the rate
    speeds = [float(np.mean([mean_speed(walks[r, s], 5.0) for s in SEEDS])) for r in WALK_RATES]
    assert all(b > a for a, b in zip(speeds, speeds[1:])), dict(zip(WALK_RATES, speeds))
    for r, v in zip(WALK_RATES, speeds):
        assert abs(100 * v / DOC_SPEED_CM_S[r] - 1) <= tol(r) / 2, (r, 100 * v)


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


#: The README's Fig. 5 row: `astrocpg walk` with its defaults (the Fig. 5 schedule, 100 s,
#: seed 1), the speed of each segment (cm/s). Stated tolerance: 0.1 cm/s (the digit written).
DOC_FIG5_CM_S = [(5.0, 0.0), (20.0, 4.9), (30.0, 8.5), (45.0, 9.2), (20.0, 5.6)]
FIG5_TOL_CM_S = 0.1


def test_fig5_walk_as_documented(tmp_path) -> None:
    out = tmp_path / "fig5"
    assert _walk_cli(out) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["seed"] == 1 and s["duration_s"] == pytest.approx(100.0) and s["fell"] is False
    got = [(g["rate_hz"], 100 * g["mean_speed_m_s"]) for g in s["segments"]]
    assert [r for r, _ in got] == [r for r, _ in DOC_FIG5_CM_S], got
    for (r, v), (_, doc) in zip(got, DOC_FIG5_CM_S):
        assert abs(v - doc) <= FIG5_TOL_CM_S, f"{r} Hz: {v:.2f} cm/s, documented {doc}"
    assert s["ticks_with_fewer_than_3_feet_down"] == 0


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
        (["--duration", "0.004"], "0.004"),  # less than one 10 ms tick
        (["--duration", "inf"], "inf"),
        (["--seed", "-1"], "--seed"),
        (["--seed", str(2**64)], str(2**64)),
        (["--schedule", "0:1e400"], "inf"),
        (["--fault", "1:stuck:LF_cox"], "--fault"),
        (["--live", "--live-port", "-1"], "--live-port = -1"),
        (["--live", "--live-host", "nowhere"], "--live-host = 'nowhere'"),
        # the live view's address without --live would be ignored: refused, naming --live
        (["--live-port", "9999"], "--live-port = 9999 sets the live view's address, which only --live serves"),
        (["--live-host", "127.0.0.1"], "--live-host = '127.0.0.1' sets the live view's address"),
    ],
)
def test_walk_rejects_bad_input_before_running(tmp_path, capsys, args, needle) -> None:
    out = tmp_path / "never"
    assert _walk_cli(out, *args) == 2
    err = capsys.readouterr().err
    assert needle in err and "error" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists(), "nothing may be written for a bad command"


@pytest.mark.parametrize("gl, why", [
    ("glx", "DISPLAY"),  # no display (the variable is removed)
    ("osmesa", "OSMesa"),  # its library is not installed
    ("bogus", "invalid value"),
    ("", "DISPLAY"),  # empty: GLFW, which needs a display
])
def test_walk_video_without_a_renderer_is_refused_before_running(tmp_path, capsys, monkeypatch, gl, why) -> None:
    """``--video`` with a MUJOCO_GL that cannot render offscreen here: one line naming --video,
    MUJOCO_GL and what works (egl), exit 2, before the walk writes ticks.csv or walk.png."""
    monkeypatch.setenv("MUJOCO_GL", gl)
    monkeypatch.delenv("DISPLAY", raising=False)
    out = tmp_path / "never"
    assert _walk_cli(out, "--schedule", "0:30", "--duration", "1", "--video") == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("astrocpg walk: error: --video needs offscreen rendering") and why in err, err
    assert f"MUJOCO_GL={gl!r}" in err and "MUJOCO_GL=egl" in err, err
    assert not out.exists(), "nothing may be written for a walk that cannot make its video"


def test_video_check_only_with_video(monkeypatch) -> None:
    """Without --video no renderer is made (the check costs a child process); the library's
    walk(video=True) is refused by the same check, by name."""
    from astrocpg import walk
    from astrocpg.errors import AstrocpgError
    from astrocpg.robot import offscreen

    def no_probe(*a):
        raise AssertionError("probed without a video")

    monkeypatch.setattr(offscreen, "_probe", no_probe)
    offscreen.check_video(False)
    monkeypatch.undo()
    monkeypatch.setenv("MUJOCO_GL", "bogus")
    with pytest.raises(AstrocpgError, match="MUJOCO_GL='bogus'") as e:
        walk("0:30", duration_s=0.1, video=True, progress=False)
    assert e.value.param == "video" and str(e.value).startswith("walk: video needs offscreen rendering")


def test_walk_rejects_an_unwritable_output_folder(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert _walk_cli(blocker / "sub", "--duration", "1") == 2
    assert "--out" in capsys.readouterr().err


def test_sweep_figures(tmp_path) -> None:
    """The sweep's documented means (README, Fig. 6), on 2 trials x 30 s per rate (seeds 1, 2):
    each trial within the stated tolerance (speeds include the ~0.7 s start, as the sweep's do)."""
    out = tmp_path / "s"
    rates = (20.0, 30.0, 50.0)
    assert main(["sweep", "--rates", ",".join(f"{r:g}" for r in rates), "--trials", "2", "--duration", "30",
                 "--workers", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["rates_hz"] == list(rates)
    for k in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s"):
        assert len(s[k]) == len(rates)
    for r, lo, m, hi in zip(rates, s["min_speed_m_s"], s["mean_speed_m_s"], s["max_speed_m_s"]):
        assert lo <= m <= hi
        for v in (lo, hi):
            assert abs(100 * v / DOC_SPEED_CM_S[r] - 1) <= tol(r), (r, 100 * v, DOC_SPEED_CM_S[r])
    assert s["mean_speed_m_s"] == sorted(s["mean_speed_m_s"])
    # three loaded feet: at (nearly) every tick. The README's "none in 420,000" was measured on
    # seeds 1-10; with the sweep's SeedSequence seeds one 20 Hz trial has 1 tick in 3,000 on
    # two loaded feet (docs/reliability.md), so the stated bound is 0.1 % of the ticks.
    assert s["ticks_per_rate"] == 2 * 3000 and s["falls"] == 0
    assert all(u <= 0.001 * s["ticks_per_rate"] for u in s["ticks_with_fewer_than_3_feet_down"]), s
    assert sum(s["ticks_with_fewer_than_3_feet_down"][1:]) == 0  # none from 30 Hz on
    assert (out / "sweep.png").exists() and (out / "speeds.csv").exists()


@pytest.mark.parametrize(
    "args, needle",
    [(["--rates", "50:20:5"], "50:20:5"), (["--rates", "20:50:0"], "20:50:0"), (["--trials", "0"], "--trials"),
     (["--rates", "20,-3"], "-3"), (["--duration", "0"], "--duration"), (["--seed", "-1"], "--seed"),
     (["--duration", "0.004"], "--duration")],
)
def test_sweep_rejects_bad_input(tmp_path, capsys, args, needle) -> None:
    assert main(["sweep", "--out", str(tmp_path / "x"), *args]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "x").exists()


def _times(node, keys=("t0_s", "t1_s", "measured_from_s", "duration_s")):
    """Every (key, value) of ``node`` (nested dicts and lists) whose key names a time of the walk."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k in keys and isinstance(v, float):
                yield k, v
            yield from _times(v, keys)
    elif isinstance(node, list):
        for v in node:
            yield from _times(v, keys)


@pytest.mark.parametrize("plan", [["--schedule", "0:5,0.3:40"], ["--commands", "0:rate=35,gait=tripod;0.3:turn=0.5"]])
def test_summary_times_are_whole_ticks_without_float_noise(tmp_path, plan) -> None:
    """The segments' times in summary.json are written to the tick (6 decimals), not 0.7000000000000001."""
    out = tmp_path / "w"
    assert _walk_cli(out, *plan, "--duration", "0.7") == 0
    s = json.loads((out / "summary.json").read_text())
    times = list(_times(s))
    assert {k for k, _ in times} >= {"t0_s", "t1_s", "duration_s"}, times
    for k, v in times:
        assert v == round(v, 6) and abs(v / TICK_S - round(v / TICK_S)) < 1e-6, (k, v)
    assert s["duration_s"] == 0.7 and s["segments"][-1]["t1_s"] == 0.7, s["segments"]
