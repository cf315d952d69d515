"""What the commands write and print, tried as a new user would: the shortest walk,
targets never reached, strict JSON, schedule segments past the end, a reused output
folder, parameter-set provenance, bags under the output folder, gaits commanded and seen."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import astrocpg
from astrocpg.experiments.outdir import dumps, json_safe

ROOT = Path(__file__).resolve().parents[1]


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "astrocpg.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, env={**__import__("os").environ, "MUJOCO_GL": "egl"})


def strict_json(path: Path) -> dict:
    """Parse as a strict reader does (JavaScript's JSON.parse refuses NaN and Infinity)."""
    def refuse(name: str) -> None:
        raise ValueError(f"{path.name}: bare {name} is not JSON")
    return json.loads(path.read_text(), parse_constant=refuse)


def test_json_has_null_where_a_value_does_not_exist():
    data = {"a": math.nan, "b": [1.0, -math.inf, {"c": math.inf}], "d": 2.5}
    assert json_safe(data) == {"a": None, "b": [1.0, None, {"c": None}], "d": 2.5}
    assert json.loads(dumps(data), parse_constant=lambda n: pytest.fail(n)) == json_safe(data)


def test_the_shortest_walk_writes_every_file(tmp_path):
    p = cli("walk", "--duration", "0.01", "--no-progress", "--out", "w", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    for f in ("summary.json", "ticks.csv", "walk.png"):
        assert (tmp_path / "w" / f).stat().st_size > 0, f
    s = strict_json(tmp_path / "w" / "summary.json")
    assert len(s["segments"]) == 1 and s["segments"][0]["t1_s"] == pytest.approx(0.01)


def test_a_short_commands_walk_is_strict_json_and_prints_both_gaits(tmp_path):
    # 0.05 s: the robot has no swing yet, the stability margin has no ticks to measure
    p = cli("walk", "--commands", "0:rate=35,gait=wave", "--duration", "0.05", "--no-progress", "--out", "c",
            cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = strict_json(tmp_path / "c" / "summary.json")
    seg = s["segments"][0]
    assert seg["gait_run"] == "wave"
    assert "wave commanded" in p.stdout and f"{seg['gait_detected']} detected" in p.stdout
    assert (tmp_path / "c" / "gait.png").exists() and (tmp_path / "c" / "path.png").exists()


def test_what_was_not_measured_is_said_in_words_not_none(tmp_path):
    """Too short to burst or to cycle: the line says so instead of printing Python's None."""
    b = cli("burst", "--duration", "0.01", "--out", "b", cwd=tmp_path)
    g = cli("gait", "--rate", "0", "--duration", "0.5", "--out", "g", cwd=tmp_path)
    assert b.returncode == 0 and g.returncode == 0, b.stderr + g.stderr
    assert "AM never crossed its threshold" in b.stdout and "None" not in b.stdout, b.stdout
    assert "no full cycle" in g.stdout and "None" not in g.stdout, g.stdout
    assert strict_json(tmp_path / "b" / "summary.json")["am_crossing_ms"] is None
    assert strict_json(tmp_path / "g" / "summary.json")["cycle_period_ms"] is None


def test_one_burst_is_one_burst_not_one_bursts(tmp_path):
    """``burst --duration 1`` (seed 0: AM crosses at 850 ms, one burst): the count agrees with its noun."""
    from astrocpg.experiments.burst import bursts_counted

    b = cli("burst", "--duration", "1", "--out", "b", cwd=tmp_path)
    assert b.returncode == 0, b.stderr
    assert len(strict_json(tmp_path / "b" / "summary.json")["bursts"]) == 1
    assert "fig3.png: 1 burst, AM crossed at" in b.stdout, b.stdout
    assert [bursts_counted(n) for n in (0, 1, 2)] == ["0 bursts", "1 burst", "2 bursts"]


def test_a_standing_robot_is_printed_as_0_and_a_commanded_reverse_is_named(tmp_path):
    """Seed 1 stands at 5 Hz with a speed of about -1e-11 m/s: printed 0.0 cm/s, not -0.0."""
    p = cli("walk", "--duration", "1", "--no-progress", "--out", "w", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert strict_json(tmp_path / "w" / "summary.json")["segments"][0]["mean_speed_m_s"] < 0
    assert "walked 0.00 m" in p.stdout and "5 Hz: 0.0 cm/s" in p.stdout and "-0.0" not in p.stdout, p.stdout
    c = cli("walk", "--commands", "0:rate=35;0.5:direction=backward", "--duration", "1", "--no-progress",
            "--out", "c", cwd=tmp_path)
    assert c.returncode == 0, c.stderr
    assert "0-0.5 s tripod commanded" in c.stdout and "0.5-1 s tripod backward commanded" in c.stdout, c.stdout


def test_segments_past_the_end_are_dropped_and_named():
    w = astrocpg.walk("0:30,1:40,3:45,5:20", duration_s=2, seed=3, progress=False)
    segs = w.summary["segments"]
    assert [g["rate_hz"] for g in segs] == [30, 40]
    assert segs[-1]["t1_s"] == pytest.approx(2.0)
    note = w.summary["segments_note"]
    assert "3, 5 s" in note and "cut at the walk's end" in note
    exact = astrocpg.walk("0:30,2:40", duration_s=2, seed=3, progress=False).summary
    assert [g["rate_hz"] for g in exact["segments"]] == [30]  # no 0-length 40 Hz segment
    assert "2 s" in exact["segments_note"]
    assert astrocpg.walk("0:30", duration_s=0.5, seed=3, progress=False).summary["segments_note"] is None


def test_targets_never_reached_are_reported(tmp_path):
    p = cli("approach", "--target", "1.0,0.5", "--target", "-0.3,0.8", "--duration", "3", "--no-progress",
            "--out", "a", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = strict_json(tmp_path / "a" / "summary.json")
    first, second = s["targets"]
    assert not first["reached"] and first["attempted"] and first["closest_m"] > 0.5
    assert not second["reached"] and not second["attempted"] and second["closest_m"] is None
    assert "not reached, closest" in p.stdout and "earlier target was never reached" in p.stdout


def test_a_reused_folder_keeps_no_file_of_the_earlier_run(tmp_path):
    out = tmp_path / "w"
    first = cli("walk", "--commands", "0:rate=30", "--duration", "0.2", "--no-progress", "--out", "w", cwd=tmp_path)
    assert first.returncode == 0 and "earlier run" not in first.stderr
    assert (out / "gait.png").exists()
    (out / "notes.txt").write_text("mine")
    again = cli("walk", "--schedule", "0:30", "--duration", "0.2", "--no-progress", "--out", "w", cwd=tmp_path)
    assert again.returncode == 0
    assert "note: 'w' held an earlier run's results: this run's files replaced them" in again.stderr  # not silent
    assert not (out / "gait.png").exists() and not (out / "path.png").exists()
    assert (out / "notes.txt").read_text() == "mine"  # not the command's: left alone
    assert strict_json(out / "summary.json")["schedule"] == "0:30"


def test_a_modified_parameter_file_is_recorded_by_path_and_hash(tmp_path):
    shipped = astrocpg.load_params()
    assert shipped.provenance()["differs_from_shipped"] is False
    f = tmp_path / "mine.toml"
    shipped.replace({"motor.coxa_delay": shipped.get("motor.coxa_delay") + 1}).dump(f)
    w = astrocpg.walk("0:30", duration_s=0.1, seed=1, params=str(f), progress=False).summary
    assert w["params_version"] == shipped.version
    assert w["params"]["source"] == str(f)
    assert w["params"]["differs_from_shipped"] is True
    assert w["params"]["sha256"] != shipped.fingerprint()
    same = tmp_path / "same.toml"
    shipped.dump(same)
    assert astrocpg.load_params(str(same)).provenance()["differs_from_shipped"] is False


def test_a_relative_bag_lands_under_the_output_folder(tmp_path):
    import rosbags  # noqa: F401  (the test extra installs it; without it see the missing-extra test)
    p = cli("walk", "--schedule", "0:30", "--duration", "0.3", "--no-progress", "--bag", "run.mcap",
            "--out", "w", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    bag = tmp_path / "w" / "run"
    assert (bag / "metadata.yaml").exists() and not (tmp_path / "run").exists()
    assert f"ROS 2 bag: {Path('w') / 'run'}" in p.stdout
    first = (bag / "metadata.yaml").read_text()
    # a reused output folder: the bag is the command's own file there, replaced like its other files
    again = cli("walk", "--schedule", "0:30", "--duration", "0.6", "--no-progress", "--bag", "run.mcap",
                "--out", "w", cwd=tmp_path)
    assert again.returncode == 0, again.stderr
    assert (bag / "metadata.yaml").read_text() != first and not list(bag.glob("*.earlier*"))
    # a bag named by an absolute path is the user's file elsewhere: never replaced
    elsewhere = cli("walk", "--schedule", "0:30", "--duration", "0.3", "--no-progress", "--bag",
                    str(tmp_path / "w" / "run.mcap"), "--out", "v", cwd=tmp_path)
    assert elsewhere.returncode == 2 and "--bag" in elsewhere.stderr and "Traceback" not in elsewhere.stderr
    assert not (tmp_path / "v").exists()


def test_a_ros1_bag_name_is_refused_by_walk(tmp_path):
    p = cli("walk", "--duration", "0.3", "--bag", "run.bag", "--out", "w", cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--bag" in p.stderr and "run.bag" in p.stderr
    assert "MCAP" in p.stderr and not (tmp_path / "w").exists() and p.stdout == ""


BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == {mod!r}:
            raise ModuleNotFoundError(name)
sys.meta_path.insert(0, Block())
from astrocpg.cli import main
sys.exit(main({argv!r}))
"""


def test_a_missing_extra_is_one_line_with_the_pip_command(tmp_path):
    code = BLOCK.format(mod="rosbags", argv=["walk", "--duration", "1", "--bag", "b.mcap", "--out", "w"])
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and "pip install 'astrocpg[ros]'" in p.stderr and "--bag" in p.stderr
    assert not (tmp_path / "w").exists() and p.stdout == ""


def test_a_save_that_fails_keeps_the_earlier_runs_files(tmp_path):
    from astrocpg.experiments.outdir import OutputError
    from astrocpg.experiments.results import ExperimentResult

    class Half(ExperimentResult):
        files = ("a.csv", "b.png")

        def write_files(self, outdir):
            (outdir / "a.csv").write_text("new")
            raise OSError(28, "No space left on device", str(outdir / "b.png"))

    out = tmp_path / "r"
    out.mkdir()
    for name, text in (("summary.json", "{}"), ("a.csv", "old a"), ("b.png", "old b")):
        (out / name).write_text(text)
    with pytest.raises(OutputError, match="could not be written .*b.png.*No space left on device; the earlier run's"):
        Half(summary={"x": 1}).save(out)
    assert {f.name: f.read_text() for f in out.iterdir()} == {"summary.json": "{}", "a.csv": "old a", "b.png": "old b"}


def test_a_folder_where_a_file_goes_is_one_line_and_nothing_is_lost(tmp_path):
    out = tmp_path / "w"
    (out / "ticks.csv").mkdir(parents=True)
    (out / "summary.json").write_text("earlier")
    p = cli("walk", "--schedule", "0:30", "--duration", "0.2", "--no-progress", "--out", "w", cwd=tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert p.stderr.strip().splitlines()[-1] == ("astrocpg walk: error: --out = 'w' holds a folder 'ticks.csv' "
                                                 "where this command writes a file")
    assert (out / "summary.json").read_text() == "earlier" and (out / "ticks.csv").is_dir()


@pytest.mark.parametrize("out, why", [
    ("a" * 300, "is not a usable folder name: File name too long"),  # too long to ask the system about
    ("x/" + "a" * 300 + "/y", "has a part of 300 bytes, more than the 255 a name may have here"),
])
def test_a_folder_name_too_long_is_one_line_before_the_run_and_nothing_is_made(tmp_path, out, why):
    """A name the file system refuses is refused before the run, not a traceback, nor a
    refusal after the walk that leaves the folders it made on the way (x/)."""
    p = cli("gait", "--rate", "30", "--duration", "0.1", "--out", out, cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert lines[0] == f"astrocpg gait: error: --out = {out!r} {why}", lines
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", [
    ("sweep", "--rates", "30", "--trials", "1", "--duration", "1"),
    ("tune", "--param", "motor.coxa_delay=2:10", "--trials", "1", "--duration", "1"),
    ("reproduce", "--parts", "network"),
])
def test_a_resuming_command_says_when_it_replaces_another_runs_summary(tmp_path, command):
    walked = cli("walk", "--schedule", "0:30", "--duration", "0.2", "--no-progress", "--out", "w", cwd=tmp_path)
    assert walked.returncode == 0, walked.stderr
    first = cli(*command, "--out", "w", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    assert "note: 'w' held an earlier run's results: this run's files replaced them" in first.stderr
    again = cli(*command, "--out", "w", cwd=tmp_path)  # its own results: resumed, not replaced
    assert again.returncode == 0, again.stderr
    assert "earlier run" not in again.stderr


@pytest.mark.parametrize("command", ["approach", "walk", "schedule"])
def test_path_png_draws_every_obstacle_inside_its_axes(tmp_path, monkeypatch, command):
    """An approach's path.png, a commanded walk's and a schedule's walk among obstacles (it
    wrote none) draw each --obstacle as a disc of its radius, and the axes take it in (before:
    the path went round an obstacle the plot left out)."""
    from matplotlib.patches import Circle

    import astrocpg.experiments.approach as approach_mod
    import astrocpg.experiments.outdir as outdir_mod

    figures = []

    def keep(fig, path, dpi=110):
        figures.append((Path(path).name, fig))

    monkeypatch.setattr(approach_mod, "save_figure", keep)
    monkeypatch.setattr(outdir_mod, "save_figure", keep)
    obstacles = ["1.5,0,0.15", "0.5,2.5,0.4"]
    if command == "approach":
        r = astrocpg.approach(["3,0"], obstacles=obstacles, duration_s=0.5)
    elif command == "walk":
        r = astrocpg.walk(commands="0:rate=35", duration_s=0.5, obstacles=obstacles, progress=False)
    else:
        r = astrocpg.walk("0:35", duration_s=0.5, obstacles=obstacles, progress=False)
    r.save(tmp_path / "o")
    (ax,) = [f for name, f in figures if name == "path.png"][0].axes[:1]
    discs = sorted((p.center, p.radius) for p in ax.patches
                   if isinstance(p, Circle) and p.get_facecolor()[:3] == pytest.approx((0.6, 0.6, 0.6)))
    assert discs == [((0.5, 2.5), 0.4), ((1.5, 0.0), 0.15)], discs
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= 0.1 and x1 >= 1.65 and y0 <= -0.15 and y1 >= 2.9, (ax.get_xlim(), ax.get_ylim())
    assert "obstacle" in ax.get_legend_handles_labels()[1]


@pytest.mark.parametrize("command", ["approach", "walk"])
def test_a_video_is_rendered_under_a_bar_of_its_frames(tmp_path, capsys, command):
    """Offscreen rendering without a GPU draws a few frames a second: a walk's video took minutes
    after the walk's bar had ended, with nothing on the screen. With the run's progress on, the
    frames have a bar of their own; with it off (--no-progress), none."""
    import imageio.v3 as iio

    for progress in (True, False):
        out = tmp_path / f"{command}-{progress}"
        if command == "approach":
            r = astrocpg.approach(["1,0"], duration_s=1.0, video=True, progress=progress)
        else:
            r = astrocpg.walk("0:30", duration_s=1.0, video=True, progress=progress)
        capsys.readouterr()
        r.save(out)
        err = capsys.readouterr().err
        frames = iio.imread(out / "video.mp4").shape[0]
        assert frames == 30, frames
        if progress:
            assert "video.mp4:" in err and f"/{frames} [" in err and "frame" in err, repr(err)
        else:
            assert "video.mp4" not in err, repr(err)


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
def test_a_walk_stopped_by_a_signal_says_so_in_one_line(tmp_path, sig):
    """SIGTERM or SIGHUP ends a walk as Ctrl-C does: one line naming the signal, exit status
    128 + the signal, no traceback (it ended silently), and no results folder of a half walk."""
    import signal
    import time

    out = tmp_path / "w"
    p = subprocess.Popen([sys.executable, "-m", "astrocpg", "walk", "--schedule", "0:35", "--duration", "3600",
                          "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    assert p.stderr is not None
    while "%" not in p.stderr.read(1) and time.monotonic() - t0 < 120:  # the progress bar: the walk runs
        pass
    p.send_signal(getattr(signal, sig))
    _, err = p.communicate(timeout=60)
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip() and "%" not in ln]
    assert p.returncode == 128 + getattr(signal, sig), err
    assert lines == [f"astrocpg walk: interrupted by {sig}; files already written are kept "
                     "(sweep, tune and reproduce resume from them)"], err
    assert not (out / "summary.json").exists()
