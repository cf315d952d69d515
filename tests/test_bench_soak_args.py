"""benchmarks/soak.py (docs/reliability.md's hour of walking), gaits.py (docs/gaits.md's tables) and
the speed benchmarks walk.py, study.py and tune.py refuse bad input in one line with exit status 2,
before any walk or output file (their walks are not run here)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.mark.parametrize("args, names", [
    # each was a traceback from the walks' processes, after they had started (or, --minutes 0, after the walk)
    (["--minutes", "0"], "--minutes = 0: must be 1..1440"),
    (["--minutes", "-1"], "--minutes = -1: must be 1..1440"),
    (["--minutes", "nan"], "--minutes = nan"),
    (["--rates", "x"], "--rates = 'x': must be input rates in Hz"),
    (["--rates", "30,"], "--rates = '30,'"),
    (["--rates", "1e9"], "--rates = '1e9'"),
    (["--seed", "-1"], "--seed = -1 must be an integer in 0..2**63-1"),
    (["--workers", "0"], "--workers = 0: must be 1..64"),
    (["--workers", "1000"], "--workers = 1000: must be 1..64"),
    (["--out", "/proc/soak"], "--out = '/proc/soak' is not writable"),
    (["--out", "a-file"], "--out = 'a-file' exists and is not a folder"),
    (["--out", ""], "--out = '' is not a folder name"),
])
def test_bad_input_is_one_line_and_exit_2(bench_refusal, tmp_path: Path, args: list[str], names: str) -> None:
    (tmp_path / "a-file").write_text("")
    assert names in bench_refusal("soak", ["--out", str(tmp_path / "soak"), *args], tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]  # nothing written


@pytest.mark.parametrize("args, names", [
    (["--part", "bogus"], "--part = 'bogus': bogus is not a part"),  # was a KeyError traceback
    (["--part", "gaits,,turn"], "an empty name is not a part"),
    (["--processes", "0"], "--processes = 0: must be 1..64"),  # was a ValueError traceback
    (["--processes", "1000"], "--processes = 1000: must be 1..64"),  # forked a thousand processes
])
def test_the_gaits_benchmark_refuses_bad_input_in_one_line(bench_refusal, tmp_path: Path, args: list[str], names: str) -> None:
    """benchmarks/gaits.py (docs/gaits.md's tables): one line, exit status 2, before any walk."""
    assert names in bench_refusal("gaits", [*args], tmp_path)


@pytest.mark.parametrize("script, args, names", [
    # each was a traceback from the library, after the benchmark had started (a JIT warm-up walk first)
    ("walk", ["--duration", "-1"], "--duration = -1.0 must be a positive, finite number of seconds"),
    ("walk", ["--rate", "1e9"], "--rate = 1000000000.0 must be a finite rate in 0..1000 Hz"),
    ("walk", ["--seed", "-1"], "--seed = -1 must be an integer in 0..2**63-1"),
    ("walk", ["--repeats", "0"], "--repeats = 0 must be an integer 1..1000"),
    ("study", ["--duration", "-1"], "--duration = -1.0"),
    ("study", ["--workers", "0"], "--workers = 0 must be an integer 1..64"),
    ("study", ["--trials", "0"], "--trials = 0"),
    ("tune", ["--duration", "-1"], "--duration = -1.0"),
    ("tune", ["--workers", "0"], "--workers = 0 must be an integer 1..64"),
    ("tune", ["--rates", "fast"], "--rates = 'fast' must be numbers of Hz"),
    # docs/senses.md's measurements: each was a traceback (or a run) before
    ("handover_gate", ["--duration", "-1"], "--duration = -1.0"),
    ("handover_gate", ["--first-seed", "-1"], "--first-seed = -1 must be an integer in 0..2**63-1"),
    ("steps_falls", ["--count", "0"], "--count = 0"),
    ("steps_falls", ["--workers", "1000"], "--workers = 1000 must be an integer 1..64"),
    ("fault_gate_terrain", ["--workers", "0"], "--workers = 0"),
    ("fault_gate_replay", ["--steps-seeds", "0"], "--steps-seeds = 0"),
    ("stall_gate", ["--workers", "1000"], "--workers = 1000 must be an integer 1..64"),
    ("stall_gate", ["--duration", "nan"], "--duration = nan: must be 10 to 3600 s"),
    ("stall_gate", ["--params", "astrocpg-cpg-9"], "--params 'astrocpg-cpg-9': must name a shipped set"),
    ("stall_gate", ["--out", "/proc/stall"], "--out = '/proc/stall.md'"),
    # each was a traceback from the walks' processes, after they had started
    ("handover_gate", ["--reflexes", "ON"], "--reflexes = 'ON' is not one of on, all, off"),
    ("handover_gate", ["--senses-of", "bogus"], "--senses-of = 'bogus' is neither a readable file nor a shipped set"),
    ("handover_gate", ["--senses-of", "astrocpg-cpg-1.2"], "--senses-of = 'astrocpg-cpg-1.2' has no [senses] section"),
    ("handover_gate", ["--senses-set", "x=1"], "--senses-set: parameters: unknown parameter 'senses.x'"),
    ("handover_gate", ["--senses-set", "err_floor_rad=-1"], "senses.err_floor_rad = -1.0 is out of range"),
    ("handover_gate", ["--duration", "10", "--skip", "20"], "--skip = 20: must be 0 s or more and less than --duration"),
    ("handover_gate", ["--skip", "nan"], "--skip = nan"),
    ("fault_gate_terrain", ["--terrain", "ruff:3"], "--terrain = 'ruff:3' is not a terrain"),
    # argparse's usage block came above the line before
    ("senses", ["--seeds", "0"], "--seeds = 0"),
    ("terrain", ["--seeds", "0"], "--seeds = 0"),
    ("startup", ["--repeats", "1"], "--repeats = 1 must be an integer 10..1000"),
    ("startup", ["--min-batch-s", "0.1"], "--min-batch-s = 0.1: must be 1 to 600 s"),
    ("steps_falls", ["--terrain", "ruff:3"], "--terrain = 'ruff:3' is not a terrain"),
    ("steps_falls", ["--senses-of", "bogus"], "--senses-of = 'bogus' is neither"),
    ("steps_falls", ["--seeds", "4,x"], "--seeds = '4,x' names 'x', which is not a seed"),
    ("steps_falls", ["--seeds", "-4"], "--seeds = '-4' names '-4', which is not a seed"),
    ("steps_falls", ["--seeds", "4,,5"], "--seeds = '4,,5' must be a comma list of seeds"),
    ("steps_falls", ["--seeds", "4,4"], "--seeds = '4,4' names a seed twice"),
])
def test_the_speed_and_senses_benchmarks_refuse_bad_input_in_one_line(bench_refusal, tmp_path: Path, script: str,
                                                                      args: list[str], names: str) -> None:
    """benchmarks/walk.py (the README's speed section), study.py (docs/cluster.md), tune.py
    (docs/tune.md) and docs/senses.md's measurement scripts take the commands' argument types:
    one line, exit status 2, before any walk."""
    assert names in bench_refusal(script, args, tmp_path)


@pytest.mark.parametrize("args, names", [
    (["--out", "/proc/emulator.md"], "--out = '/proc/emulator.md' is not writable"),  # was a traceback at the end
    (["--out", "."], "--out = '.' is not a file name"),
    (["--skip", "nengoo"], "--skip 'nengoo': not one of nengo, lava, brian2"),  # was ignored: nengo was run
    (["--batch", "0"], "--batch = 0"),
])
def test_the_emulator_benchmark_refuses_bad_input_before_measuring(bench_refusal, tmp_path: Path, args: list[str],
                                                                   names: str) -> None:
    """benchmarks/emulator.py (the README's speed table) writes its table after minutes of
    measurement: a bad value is one line, exit status 2, before the first."""
    assert names in bench_refusal("emulator", [*args], tmp_path)


@pytest.mark.parametrize("script, args, names", [
    # each was a traceback: ros_soak.py's after its roscore and nodes had started (--out: after the
    # 30 minutes, when the folder was made), ros_tick.py's with its simulator node started
    ("ros_soak", ["--minutes", "0"], "--minutes = 0.0 must be a positive, finite number of minutes"),
    ("ros_soak", ["--minutes", "nan"], "--minutes = nan"),
    ("ros_soak", ["--rate", "-1"], "--rate = -1.0 must be a finite rate in 0..1000 Hz"),
    ("ros_soak", ["--seed", "-1"], "--seed = -1 must be an integer in 0..2**63-1"),
    ("ros_soak", ["--out", "/proc/soak"], "--out = '/proc/soak' is not writable"),
    ("ros_tick", ["--seconds", "0"], "--seconds = 0.0 must be a positive, finite number of seconds"),
    ("ros_tick", ["--repeats", "0"], "--repeats = 0 must be an integer 1..1000"),
    ("ros_tick", [], "no ROS master answers at http://127.0.0.1:9: start one"),
])
def test_the_ros_benchmarks_refuse_bad_input_in_one_line(bench_refusal, tmp_path: Path, monkeypatch,
                                                         script: str, args: list[str], names: str) -> None:
    """benchmarks/ros_soak.py and ros_tick.py (docs/ros.md): one line, exit status 2, before any
    roscore, node or walk; ros_tick.py without a master says so in one line."""
    monkeypatch.setenv("ROS_MASTER_URI", "http://127.0.0.1:9")  # (nothing answers there)
    assert names in bench_refusal(script, args, tmp_path)
    assert list(tmp_path.iterdir()) == []
