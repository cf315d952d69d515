"""benchmarks/open_loop_bound.py: its open-loop tripod is counted as the tune counts a walk, its
constraint is broken by a gait whose tripods' lift windows overlap, its search repeats for a
sampler seed, and bad input is one line with exit status 2."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "open_loop_bound.py"
FREQ = 1.73


def bound():
    spec = importlib.util.spec_from_file_location("open_loop_bound", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    sys.modules["open_loop_bound"] = mod
    spec.loader.exec_module(mod)
    return mod


def test_a_walk_is_counted_as_measure_walk_counts_it() -> None:
    from astrocpg.experiments.tune.objectives import measure_walk

    b = bound()
    g, seed = b.Gait(duty=0.55, coxa_back=-0.6, coxa_front=0.5), 424242
    mine, log = b.walk(g, FREQ, seed, 4.0)
    theirs = measure_walk(None, b.condition(), seed, 4.0, 0.0, controller=b.OpenLoopTripod(g, FREQ, seed=seed))
    assert mine == theirs
    assert mine["speed_m_s"] > 0.02 and len(log.time_s) == 400


def test_overlapping_lift_windows_break_three_feet_and_a_plain_tripod_keeps_them() -> None:
    b = bound()
    # duty 0.45: each tripod is commanded up for 0.55 of the cycle, so both are up at each handover
    w, log = b.walk(b.Gait(duty=0.45), FREQ, 1, 8.0)
    v = b.violations([w])
    assert v["three_feet"] > 0 and v["three_feet"] == w["ticks_fewer_than_3_feet"] and v["no_fall"] == 0
    shape = b.gait_shape(log, settle_s=2.0)
    assert shape["lower_to_other_lift_ms"] < 0  # the other tripod's lift command comes before the lowering
    w, log = b.walk(b.Gait(), FREQ, 1, 8.0)
    assert b.violations([w]) == {"no_fall": 0, "three_feet": 0}
    shape = b.gait_shape(log, settle_s=2.0)
    # duty 0.65: the other tripod's lift command (duty - 0.5) of a cycle after the lowering, to a tick
    assert abs(shape["lower_to_other_lift_ms"] - 1000 * 0.15 / FREQ) <= 10.0
    assert abs(shape["duty_commanded"] - 0.65) < 0.02 and abs(shape["cycle_hz"] - FREQ) < 0.02


def test_a_search_repeats_for_its_sampler_seed() -> None:
    b = bound()
    one = b.search(7, 5, FREQ, 2.0, 1, 0.0, 1.0, 3)
    two = b.search(7, 5, FREQ, 2.0, 1, 0.0, 1.0, 3)
    assert one["trials"] == two["trials"] and len(one["trials"]) == 5
    assert one["trials"][0]["gait"] == b.asdict(b.Gait())  # trial 0: the default gait
    other = b.search(8, 5, FREQ, 2.0, 1, 0.0, 1.0, 3)
    assert other["trials"][3]["gait"] != one["trials"][3]["gait"]


def test_a_short_run_prints_its_figures(tmp_path: Path) -> None:
    out = tmp_path / "bound.json"
    r = subprocess.run([sys.executable, str(SCRIPT), "--freq", "1.73", "--trials", "3", "--startup", "2",
                        "--search-seeds", "1", "--duration", "2", "--judge-seeds", "1", "--judge-duration", "3",
                        "--judge-top", "1", "--compare-walks", "0", "--processes", "1", "--gait", "duty=0.45",
                        "--json", str(out)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "CPU: " in r.stdout and "MuJoCo " in r.stdout and "judge: 1 seeds x 3 s" in r.stdout
    data = json.loads(out.read_text())
    given = [j for j in data["judged"] if j["name"] == "given gait 0"][0]
    assert given["ticks_fewer_than_3_feet"] > 0  # the overlapping lift windows, judged
    assert data["bound"] is None or data["bound"]["name"] != "given gait 0"


@pytest.mark.parametrize("args, says", [
    (["--trials", "-1"], "--trials must be >= 0"),
    (["--freq", "0"], "--freq must be > 0"),
    (["--freq", "9"], "0.2..5 Hz"),
    (["--search-seeds", "1,1"], "distinct"),
    (["--gait", "duty=2"], "duty=2.0 must be a number in 0.45..0.85"),
    (["--gait", "bogus=1"], "KEY one of"),
    (["--fix", "lift=x"], "is not a number"),
    (["--trials", "0"], "judges only the --gait given"),
    (["--compare-walks", "0"], "--freq auto measures the cycle"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], says: str) -> None:
    r = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert says in r.stderr.strip().splitlines()[-1] and "Traceback" not in r.stderr and r.stdout == ""
