"""`--senses` on the studies: the sweep crosses it with its grid (steps:40, where the open
loop stops at the first riser and the reflexes climb it), the value canonical in
results.csv; bad values are refused while parsing, one line naming the flag."""

from __future__ import annotations

from pathlib import Path

import pytest

from astrocpg.cli import main


def test_sweep_crosses_senses_with_the_grid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from astrocpg import sweep

    r = sweep(rates="35", trials=2, duration_s=8.0, seed=3, terrain="steps:40", senses="off,on", processes=2,
              out=tmp_path, progress=False)
    assert r.summary["senses"] == ["off", "on"]
    by = {c["inputs"]["senses"]: c for c in r.combinations}
    assert set(by) == {"off", "on"}
    off, on = by["off"]["trial_speeds_m_s"][0], by["on"]["trial_speeds_m_s"][0]
    # the open loop stands at the first riser (about 0.13 m in 8 s); the elevator takes the robot over it
    assert max(off) < 0.02 and min(on) > 0.025, (off, on)
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert "senses" in header and "terrain" in header


def test_sweep_senses_values_are_canonical_and_checked(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from astrocpg.experiments.grid import parse_senses

    assert parse_senses("off, heading+elevator,all") == ("off", "elevator+heading", "all")
    assert parse_senses(["on"]) == ("on",)
    for bad in ("off,wings", "off,,on", "on,elevator+posture+heading", "On"):
        assert main(["sweep", "--senses", bad, "--out", str(tmp_path / "never")]) == 2, bad
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and all("--senses" in e for e in err), err
    assert "wings" in err[0] and "twice" in err[2]
    assert not (tmp_path / "never").exists()


def test_a_faster_replay_keeps_fewer_frames(tmp_path: Path) -> None:
    """The videos' ``speed``: simulated seconds per played second (the senses' clips, at a
    smaller size): twice the speed, half the frames, the same frame rate."""
    import imageio.v3 as iio
    import numpy as np

    from astrocpg.robot import Hexapod
    from astrocpg.robot.render import replay_video

    hx = Hexapod()
    hx.reset()
    qpos = np.repeat(hx.data.qpos[None, :], 40, axis=0)
    t = 0.01 * np.arange(40)
    for speed, frames in ((1.0, 4), (2.0, 2)):
        path = tmp_path / f"x{speed:g}.mp4"
        replay_video(qpos, t, path, fps=10, width=160, height=120, speed=speed)
        video = iio.imread(path)
        assert video.shape == (frames, 120, 160, 3), (speed, video.shape)


def test_reproduce_senses_off_leaves_the_senses_row_not_run(tmp_path: Path) -> None:
    from astrocpg import reproduce

    res = reproduce(tmp_path / "r", parts=["network", "senses"], senses="off", log=lambda msg: None)
    rows = {c["id"]: c for c in res.claims}
    assert rows["senses"]["status"] == "not run" and rows["fig2c-size"]["status"] == "holds"
    assert not (tmp_path / "r" / "parts" / "senses").exists()
