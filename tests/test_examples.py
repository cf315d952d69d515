"""Every example in examples/ runs to exit 0 and prints what its docstring promises."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, *args: str) -> str:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True,
                       timeout=120, env=env, cwd=EXAMPLES)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.parametrize("name, args, named", [
    ("closed_loop.py", ["--seconds", "0"], "--seconds = 0.0"),
    ("closed_loop.py", ["--rate", "-5"], "--rate = -5.0"),
    ("closed_loop.py", ["--seed", "-1"], "--seed = -1"),
    ("sine_tripod.py", ["--seconds", "-1"], "--seconds = -1.0"),
    ("sine_tripod.py", ["--schedule", "0:x"], "--schedule = '0:x'"),
    ("sine_tripod.py", ["--terrain", "bogus"], "--terrain = 'bogus'"),
    ("bursting_neuron.py", ["--seed", "-1"], "--seed = -1"),
    ("bursting_neuron.py", ["--plot", ""], "--plot = ''"),
    ("bursting_neuron.py", ["--plot", "/"], "--plot = '/'"),  # a folder, not a file
    ("bursting_neuron.py", ["--plot", "/proc/x.png"], "--plot = '/proc/x.png'"),  # nothing can be made there
    ("custom_network.py", ["--steps", "-3"], "--steps = -3"),
    ("parameter_study.py", ["--seeds", "0"], "--seeds = 0"),
    ("parameter_study.py", ["--seconds", "nan"], "--seconds = nan"),
])
def test_an_example_refuses_a_bad_value_in_one_line(name, args, named):
    """A bad option is one line naming the option and the value, exit status 2, before any
    output: no traceback, no NaN result with exit 0."""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True,
                       timeout=120, env=env, cwd=EXAMPLES)
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    assert p.stderr.count("\n") == 1 and p.stderr.startswith(f"{name}: error: {named} "), p.stderr


def number(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in {text!r}"
    return float(m.group(1))


def test_every_example_has_a_test():
    tested = {"bursting_neuron.py", "closed_loop.py", "parameter_study.py", "custom_network.py", "sine_tripod.py"}
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


@pytest.mark.parametrize("seed", [0, 1])
def test_bursting_neuron_is_gated_by_the_astrocyte(seed):
    out = run_example("bursting_neuron.py", "--seed", str(seed))
    assert number(r"bursts before the 40 Hz onset \(500 ms\): (\d+)", out) == 0
    # README, docs/cpg.md (Fig. 3 over 128 seeds): AM crosses 188-645 ms after the 40 Hz onset
    # (stated tolerance 50 ms), then 5-7 bursts
    assert 500 + 188 - 50 <= number(r"AM crossed its threshold at (\d+) ms", out) <= 500 + 645 + 50
    assert 5 <= number(r"(\d+) bursts?, first", out) <= 7


def test_closed_loop_walks_at_the_documented_speed():
    out = run_example("closed_loop.py", "--rate", "35", "--seconds", "20")
    # README, Fig. 6: 8.82 cm/s at 35 Hz (the sweep's mean; its trials, like this walk, count
    # from the start). Stated tolerance for one seed: 8 %, as tests/test_walk.py (measured 8.61).
    assert abs(number(r"\(([\d.]+) cm/s\)", out) / 8.82 - 1) <= 0.08
    assert "fell: False" in out


def test_parameter_study_longer_strokes_walk_faster():
    out = run_example("parameter_study.py", "--seconds", "15", "--seeds", "2")
    assert number(r"ratio ([\d.]+)", out) > 1.2


def test_custom_network_spikes_and_batch_rates():
    out = run_example("custom_network.py")
    assert "soma spikes at steps [16]" in out  # as the independent reference model in tests/test_loihi_toml_cli.py gives
    counts = [int(x) for x in re.search(r"drive: \[([\d, ]+)\]", out).group(1).split(",")]
    assert len(counts) == 4 and counts == sorted(counts) and counts[0] < counts[-1]


@pytest.mark.parametrize("terrain", ["flat", "rough:25"])
def test_a_hand_written_controller_walks_through_the_same_loop(terrain):
    """examples/sine_tripod.py: an open-loop sine tripod (no chip) in astrocpg.loop.ClosedLoop,
    switched on by the rate schedule's sensory rate: it stands at 5 Hz, then walks a tripod."""
    out = run_example("sine_tripod.py", "--terrain", terrain, "--seconds", "12", "--schedule", "0:5,4:30")
    assert abs(number(r"0-4 s at 5 Hz: (-?[\d.]+) cm/s", out)) < 0.3
    assert number(r"4-12 s at 30 Hz: ([\d.]+) cm/s", out) > 6.0  # the 7.7-8.3 cm/s on rough:50
    assert re.search(r"4-12 s at 30 Hz: [\d.]+ cm/s, gait tripod", out)
    assert "fell: False" in out
    assert 0.5 < number(r"cost of transport ([\d.]+)", out) < 20
