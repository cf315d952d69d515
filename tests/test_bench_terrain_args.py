"""benchmarks/terrain.py (docs/terrain.md's tables) refuses bad input in one line with exit
status 2, before any walk or output file (its walks are not run here)."""

from __future__ import annotations

from pathlib import Path

import pytest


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
    # each worker is a process started at once; a walk's longest; the runs planned
    (["--workers", "1000"], "--workers = 1000: must be at most 64"),
    (["--duration", "1e9"], "--duration = 1e+09: must be at most 86400 s"),
    (["--seeds", "20000", "--gaits", "paper,tripod,wave"], "540,000 runs, more than the 100,000"),
])
def test_bad_input_is_one_line_and_exit_2(bench_refusal, tmp_path: Path, args: list[str], names: str) -> None:
    out = tmp_path / "table.md"
    assert names in bench_refusal("terrain", [*args, "--out", str(out)], tmp_path)
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("out, names", [
    ("/proc/table.md", "--out = '/proc/table.md': is not writable"),
    ("", "--out = '': is not a name for the table"),
    (".", "--out = '.': is not a name for the table"),
    ("table.json", "is not a name for the table"),  # the runs' file, table.json, would be written over it
    ("a-file/table.md", "is not a folder"),
])
def test_an_out_that_cannot_be_written_is_refused_before_any_walk(bench_refusal, tmp_path: Path, out: str, names: str) -> None:
    """The table and the runs are written after every walk: a name they cannot take is refused
    first (it was a traceback once every walk had run)."""
    (tmp_path / "a-file").write_text("")
    assert names in bench_refusal("terrain", ["--terrains", "flat", "--seeds", "1", "--duration", "6", "--out", out],
                                  tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]
