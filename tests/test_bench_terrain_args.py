"""benchmarks/terrain.py (docs/terrain.md's tables) refuses bad input in one line with exit
status 2, before any walk or output file (its walks are not run here)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("args, names", [
    (["--duration", "5"], "--duration (5 s) must be longer than --skip (5 s"),
    (["--duration", "nan"], "--duration (nan s)"),
    (["--skip", "-1"], "--skip = -1"),
    (["--seeds", "0"], "--seeds = 0"),
    (["--workers", "0"], "--workers = 0"),
    (["--rate", "nan"], "--rate = nan"),
    (["--gaits", "paper,bogus"], "--gaits = 'paper,bogus': bogus"),
    (["--gaits", ","], "--gaits = ',': empty"),
    (["--terrains", "rough:x"], "--terrains: terrain = 'rough:x'"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, args: list[str], names: str) -> None:
    out = tmp_path / "table.md"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "terrain.py"), *args, "--out", str(out)],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert names in last and "Traceback" not in r.stderr and r.stdout == "", r.stderr
    assert not list(tmp_path.iterdir())  # nothing written
