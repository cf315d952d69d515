"""A ROS launch's options as one typed config: checked when built, built by the command line
from every launch flag, and light (no ROS library, numpy or MuJoCo to build one).

These need no ROS installation: nothing here starts a process."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from pathlib import Path
from typing import get_args

import pytest

from astrocpg.errors import AstrocpgError
from astrocpg.ros.config import BAG_FORMATS, DRIVES, MODES, Drive, LaunchConfig, Mode, Ros1Launch
from astrocpg.ros2.config import Discovery, Ros2Launch

ROOT = Path(__file__).resolve().parents[1]

#: (config class, field values, the field the one line must name, and the value)
BAD = [
    (Ros1Launch, dict(mode="Paced"), "mode", "'Paced'"),
    (Ros2Launch, dict(mode="fast"), "mode", "'fast'"),
    (Ros1Launch, dict(drive="off"), "drive", "'off'"),
    (Ros2Launch, dict(drive=None), "drive", "None"),
    (Ros1Launch, dict(duration_s=float("nan")), "duration_s", "nan"),
    (Ros2Launch, dict(duration_s=-3), "duration_s", "-3"),
    (Ros1Launch, dict(seed=1.5), "seed", "1.5"),
    (Ros1Launch, dict(schedule="0:abc"), "schedule", "'0:abc'"),
    (Ros2Launch, dict(max_speed=2.0), "max_speed", "2.0"),                     # paced: not for it
    (Ros1Launch, dict(mode="lockstep", max_speed=0), "max_speed", "0"),
    (Ros1Launch, dict(terrain="rough:99"), "terrain", "'rough:99'"),
    (Ros2Launch, dict(terrain_seed=-1), "terrain_seed", "-1"),
    (Ros1Launch, dict(record="run.txt"), "record", "'run.txt'"),
    (Ros1Launch, dict(record="run.bag", record_format="bag"), "record_format", "'bag'"),
    (Ros1Launch, dict(master="localhost:11311"), "master", "'localhost:11311'"),
    (Ros1Launch, dict(ros_ip="nowhere"), "ros_ip", "'nowhere'"),
    (Ros1Launch, dict(rviz_linger_s="5"), "rviz_linger_s", "'5'"),
    (Ros1Launch, dict(rviz_linger_s=-3.0), "rviz_linger_s", "-3.0"),  # a negative wait is a slip, not "at once"
    (Ros1Launch, dict(rviz_linger_s=1e9), "rviz_linger_s", "1000000000.0"),
    (Ros1Launch, dict(rviz_linger_s=5.0), "rviz_linger_s", "5.0"),    # without rviz: nothing to close, a slip
    (Ros2Launch, dict(record="run.bag"), "record", "'run.bag'"),
    (Ros2Launch, dict(gait="trot"), "gait", "'trot'"),
    (Ros2Launch, dict(domain_id=102), "domain_id", "102"),
    (Ros2Launch, dict(discovery="everywhere"), "discovery", "'everywhere'"),
    (Ros2Launch, dict(live_port=70000), "live_port", "70000"),
    (Ros2Launch, dict(live_host="host"), "live_host", "'host'"),
    (Ros1Launch, dict(rviz="no"), "rviz", "'no'"),
    (Ros2Launch, dict(live=1), "live", "1"),
    (Ros1Launch, dict(realtime=None), "realtime", "None"),
    (Ros1Launch, dict(ns="bad name"), "ns", "'bad name'"),
    (Ros2Launch, dict(ns="/robot/9"), "ns", "'/robot/9'"),
]


@pytest.mark.parametrize("cls, values, field, shown", BAD, ids=[f"{c.__name__}-{f}" for c, _, f, _ in BAD])
def test_a_bad_field_is_one_line_naming_it_and_its_value(cls, values, field, shown):
    with pytest.raises(AstrocpgError) as e:
        cls(**values)
    msg = str(e.value)
    assert e.value.param == field and msg.startswith(f"{field} = {shown} ") and "\n" not in msg, msg


#: The naming rule every bag option shares (docs/ros.md, "Bag names"): (name, ros launch's
#: --format, the format ros launch --record writes, what walk --bag and ros2 launch --record do),
#: None where the name is refused.
BAG_NAMES = [
    ("run.mcap", None, "ros2", "ros2"), ("run.bag", None, "ros1", None), ("run", None, None, "ros2"),
    ("run.txt", None, None, None), ("run.MCAP", None, None, None), ("d.v1/run.mcap", None, "ros2", "ros2"),
    ("run.mcap", "ros2", "ros2", "ros2"), ("run.bag", "ros1", "ros1", None), ("run", "ros2", "ros2", "ros2"),
    ("run.txt", "ros2", None, None), ("run.mcap", "ros1", None, "ros2"), ("run.bag", "ros2", None, None),
    ("run", "ros1", None, "ros2"),  # rosbag record would write run.bag: a ROS 1 bag is named .bag
]


@pytest.mark.parametrize("name, fmt, ros1_launch, ros2_only", BAG_NAMES,
                         ids=[f"{n}-{f}" for n, f, _, _ in BAG_NAMES])
def test_every_bag_option_names_its_bag_by_one_rule(name, fmt, ros1_launch, ros2_only):
    """walk --bag and ros2 launch --record (ROS 2 bags only) agree on every name, and with ros
    launch --record: .mcap a ROS 2 bag, .bag a ROS 1 bag, no extension a ROS 2 bag where the
    format is known, any other extension refused; each refusal one line naming the flag."""
    from astrocpg.cli import build_parser
    from astrocpg.commandline import RefusedArgument

    if ros1_launch is None:
        with pytest.raises(AstrocpgError) as e:
            Ros1Launch(record=name, record_format=fmt)
        assert e.value.param == "record" and str(e.value).startswith(f"record = {name!r} "), str(e.value)
    else:
        assert Ros1Launch(record=name, record_format=fmt).bag_format() == ros1_launch
    if fmt is not None:
        return  # walk and ros2 launch have no --format
    walk = build_parser()
    if ros2_only is None:
        with pytest.raises(AstrocpgError) as e:
            Ros2Launch(record=name)
        assert e.value.param == "record" and str(e.value).startswith(f"record = {name!r} ")
        with pytest.raises(RefusedArgument) as r:
            walk.parse_args(["walk", "--bag", name])
        assert r.value.error.param == "bag" and r.value.error.value == name
    else:
        assert Ros2Launch(record=name).record == name and walk.parse_args(["walk", "--bag", name]).bag == name


def test_a_config_is_frozen_and_a_changed_copy_is_checked_again():
    c = Ros1Launch(mode="lockstep", duration_s=4, max_speed=1)
    assert (c.duration_s, c.max_speed) == (4.0, 1.0) and isinstance(c.duration_s, float)  # normalised once
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.mode = "paced"  # type: ignore[misc]
    with pytest.raises(AstrocpgError, match="max_speed = 1.0 applies to --mode lockstep only"):
        c.but(mode="paced")
    assert c.but(mode="paced", max_speed=None).mode == "paced" and c.mode == "lockstep"


def test_the_closed_sets_are_the_types_and_the_flags_choices():
    """mode, drive, the bag's format and ROS 2's discovery: one list each, the Literal type
    the checks and the command line's choices read."""
    from astrocpg.cli import build_parser
    from astrocpg.ros2.env import DISCOVERY_RANGES

    assert MODES == get_args(Mode) == ("paced", "lockstep") and DRIVES == get_args(Drive) == ("schedule", "none")
    assert BAG_FORMATS == ("ros1", "ros2") and get_args(Discovery) == DISCOVERY_RANGES
    for words, flag, values in ((("ros", "launch"), "--mode", MODES), (("ros2", "launch"), "--mode", MODES),
                                (("ros", "launch"), "--drive", DRIVES), (("ros2", "launch"), "--drive", DRIVES),
                                (("ros", "launch"), "--format", BAG_FORMATS),
                                (("ros2", "launch"), "--discovery", DISCOVERY_RANGES)):
        action = next(a for a in _parser(build_parser(), words)._actions if flag in a.option_strings)
        assert tuple(action.choices) == values, (words, flag, action.choices)


def _parser(parser, words):
    import argparse

    p = parser
    for w in words:
        p = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[w]
    return p


@pytest.mark.parametrize("cls, words", [(Ros1Launch, ("ros", "launch")), (Ros2Launch, ("ros2", "launch"))])
def test_every_launch_flag_is_a_field_and_the_defaults_agree(cls, words):
    """No flag is dropped on its way to the config (a new option needs its field), and the
    command line's defaults are the config's."""
    from astrocpg.cli import build_parser
    from astrocpg.ros.options import launch_config

    fields = {f.name for f in dataclasses.fields(cls)}
    p = _parser(build_parser(), words)
    dests = {a.dest for a in p._actions if a.option_strings and a.dest != "help"}
    built = launch_config(cls, build_parser().parse_args(list(words)))
    unmatched = [d for d in dests if not any(n in fields for n in (d, d + "_s", {"out": "out_dir",
                                                                                "format": "record_format"}.get(d)))]
    assert not unmatched, unmatched
    assert built == cls(), (built, cls())
    flags = build_parser().parse_args([*words, "--mode", "lockstep", "--duration", "7", "--drive", "none",
                                       "--max-speed", "2", "--terrain", "slope:5", "--out", "o", "--seed", "4"])
    c = launch_config(cls, flags)
    assert (c.mode, c.duration_s, c.drive, c.max_speed, c.terrain, c.out_dir, c.seed) == \
        ("lockstep", 7.0, "none", 2.0, "slope:5", "o", 4)


def test_both_launches_share_the_common_fields():
    common = [f.name for f in dataclasses.fields(LaunchConfig)]
    assert [f.name for f in dataclasses.fields(Ros1Launch)][:len(common)] == common
    assert [f.name for f in dataclasses.fields(Ros2Launch)][:len(common)] == common
    assert issubclass(Ros1Launch, LaunchConfig) and issubclass(Ros2Launch, LaunchConfig)


def test_the_nodes_flags_follow_from_the_config(tmp_path):
    c = Ros2Launch(mode="lockstep", duration_s=5, max_speed=2, terrain="rough:10", terrain_seed=3, seed=9)
    sim, cpg = c.sim_args(tmp_path), c.cpg_args(tmp_path)
    assert sim[sim.index("--duration") + 1] == "5.0" and sim[sim.index("--max-speed") + 1] == "2.0"
    assert sim[sim.index("--terrain") + 1:sim.index("--terrain") + 4] == ["rough:10", "--terrain-seed", "3"]
    assert cpg[cpg.index("--seed") + 1] == "9" and "--realtime" not in cpg
    paced = c.but(mode="paced", max_speed=None, realtime=True)
    assert paced.sim_args(tmp_path)[paced.sim_args(tmp_path).index("--duration") + 1] == "0"  # until stopped
    assert "--realtime" in paced.cpg_args(tmp_path)


def test_building_a_config_imports_no_ros_library_numpy_or_mujoco():
    code = ("import sys; from astrocpg.ros.config import Ros1Launch; from astrocpg.ros2.config import Ros2Launch; "
            "Ros1Launch(mode='lockstep', terrain='rough:10', record='x.bag', master='http://127.0.0.1:1'); "
            "Ros2Launch(gait='wave', domain_id=7); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('rospy', 'rclpy', 'numpy', 'mujoco')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


def test_what_only_the_machine_can_say_is_refused_before_any_folder_exists(tmp_path, monkeypatch):
    """A bag in a folder that cannot be written, RViz without a display: AstrocpgError from the
    launch itself before its run folder is made."""
    from astrocpg.ros.launch import run_launch
    from astrocpg.ros2.launch import run_launch2

    (tmp_path / "file").write_text("")
    out = tmp_path / "run"
    with pytest.raises(AstrocpgError, match="record = .* cannot be written"):
        run_launch(Ros1Launch(record=str(tmp_path / "file" / "x.bag"), out_dir=str(out)))
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(AstrocpgError, match="rviz = True needs an X display"):
        run_launch(Ros1Launch(rviz=True, out_dir=str(out)))
    (tmp_path / "taken").mkdir()
    with pytest.raises(AstrocpgError, match="exists already"):
        run_launch2(Ros2Launch(record=str(tmp_path / "taken.mcap"), out_dir=str(out)))
    with pytest.raises(AstrocpgError, match="record = .* would be the run's folder"):
        run_launch2(Ros2Launch(record=str(tmp_path / "run.mcap"), out_dir=str(out)))
    assert not out.exists()


def test_the_rtf_summary_is_one_function_for_both_versions(tmp_path, monkeypatch):
    """`measure_rtf` with a stand-in launch (only to isolate the summary from ROS): the paced
    run's statistics, the lockstep run's ratio, the files, for ROS 1 and ROS 2 alike."""
    import numpy as np

    from astrocpg.ros.processes import LaunchResult, StopFlag
    from astrocpg.ros.rtf_figure import measure_rtf, rtf_configs

    stats = {"iterations": 100, "p50_ms": 0.5, "p90_ms": 0.8, "p99_ms": 1.5, "max_ms": 3.0, "mean_ms": 0.6,
             "deadline_misses": 0, "real_time_factor": 1.0, "paper_rtf_texec_over_twc": 0.06}
    seen = []

    def launch(config, stop):
        seen.append(config)
        out = Path(config.out_dir)
        out.mkdir(parents=True)
        if config.mode == "paced":
            np.savez(out / "cpg_stats.npz", exec_s=np.full(100, 6e-4), start_s=np.arange(100) * 0.01)
            return LaunchResult("paced", config.duration_s, out, exit_codes={"cpg": 0}, cpg=dict(stats),
                                sim={"final_position": [0.5, 0, 0]})
        return LaunchResult("lockstep", config.duration_s, out, exit_codes={"cpg": 0},
                            cpg={**stats, "real_time_factor": 4.25})

    for cls, mw in ((Ros1Launch, None), (Ros2Launch, "ROS 2")):
        seen.clear()
        d = tmp_path / cls.__name__
        paced, ls = rtf_configs(cls(duration_s=12, seed=3, realtime=True), str(d), 5.0)
        s = measure_rtf(launch, paced, ls, str(d), StopFlag(), middleware=mw)
        assert [c.mode for c in seen] == ["paced", "lockstep"] and seen[1].duration_s == 5.0 and not seen[1].realtime
        assert (s["iterations"], s["p99_ms"], s["duration_s"], s["seed"], s["realtime"]) == (100, 1.5, 12.0, 3, True)
        assert s["headroom_twc_over_texec"] == pytest.approx(10 / 0.6) and s["sim_distance_m"] == 0.5
        assert s["lockstep_real_time_factor"] == 4.25 and s.get("middleware") == mw
        assert s["cpu_steal_s"] is None or s["cpu_steal_s"] >= 0.0  # the machine's, over the paced launch
        assert json.loads((d / "summary.json").read_text()) == s
        assert (d / "rtf.png").stat().st_size > 0 and len((d / "iterations.csv").read_text().splitlines()) == 101


def test_a_launch_names_its_logs_only_where_they_are_kept(tmp_path, capsys):
    """Without --out the run's temporary folder is removed after a run that went well (and is not
    named), kept and named after one that failed (its error names a log in it); --out is always named."""
    import tempfile

    from astrocpg.ros.processes import LaunchResult, close_run_folder, print_result, ros_log_note

    def run(ok: bool, out_given: bool, failed: bool = False) -> tuple[LaunchResult, Path]:
        folder = tmp_path / "given" if out_given else Path(tempfile.mkdtemp(dir=tmp_path))
        folder.mkdir(exist_ok=True)
        (folder / "record.log").write_text("rosbag said why")
        res = LaunchResult("lockstep", 1.0, folder, exit_codes={"cpg": 0 if ok else 1})
        close_run_folder(res, None if out_given else str(folder), failed)
        print_result(res)
        return res, folder

    res, folder = run(ok=True, out_given=False)
    assert res.logs_dir is None and not folder.exists() and "logs in" not in capsys.readouterr().out
    for kw in ({"ok": False}, {"ok": True, "failed": True}):  # a child failed; an error left the launch
        res, folder = run(out_given=False, **kw)
        assert res.logs_dir == folder and (folder / "record.log").is_file()
        assert f"[launch] logs in {folder}" in capsys.readouterr().out
    res, folder = run(ok=True, out_given=True)
    assert res.logs_dir == folder and f"[launch] logs in {folder}" in capsys.readouterr().out
    assert ros_log_note(folder, None) == f"ROS logs in {folder / 'ros_log'}"
    assert "kept with --out" in ros_log_note(folder, str(folder))


def test_a_robot_that_stood_is_at_zero_not_minus_zero(tmp_path, capsys):
    from astrocpg.ros.processes import LaunchResult, print_result

    for pos, line in (([-0.0000004, -0.0002, 0.08], "[launch] robot at x=0.000 m, y=0.000 m after 50 ticks"),
                      ([-0.0123, 0.0456, 0.08], "[launch] robot at x=-0.012 m, y=0.046 m after 50 ticks")):
        print_result(LaunchResult("lockstep", 0.5, tmp_path, sim={"final_position": pos, "ticks": 50}))
        assert capsys.readouterr().out.splitlines() == [line]


@pytest.mark.parametrize("flag, value", [("--live-port", "9999"), ("--live-host", "127.0.0.1")])
def test_ros2_launch_refuses_the_live_address_without_live(tmp_path, capsys, flag, value):
    """``ros2 launch --live-port N`` without ``--live`` would start no live view: one line naming
    the flag and --live, exit 2, before anything starts; with --live the address is taken."""
    from astrocpg.cli import build_parser, main
    from astrocpg.ros.options import launch_config

    out = tmp_path / "never"
    assert main(["ros2", "launch", "--duration", "1", flag, value, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.splitlines() == [f"astrocpg ros2 launch: error: {flag} = {value if flag == '--live-port' else repr(value)} "
                                "sets the live view's address, which only --live serves: add --live"], err
    assert not out.exists()
    c = launch_config(Ros2Launch, build_parser().parse_args(["ros2", "launch", "--live", "--live-port", "9999"]))
    assert (c.live, c.live_host, c.live_port) == (True, "127.0.0.1", 9999)
