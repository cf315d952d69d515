"""benchmarks/senses.py refuses bad input in one line with exit status 2, before any run or
output file (its walks are not run here)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("args, names", [
    (["--workers", "0"], "--workers = 0"),
    (["--seeds", "0"], "--seeds = 0"),
    (["--first-seed", "-3"], "--first-seed = -3"),
    (["--skip", "-1", "--duration", "6"], "--skip = -1"),
    (["--duration", "nan"], "--duration (nan s)"),
    (["--groups", "steps,bogus"], "bogus is not a group"),
    (["--reflexes", "bogus"], "'bogus'"),
    (["--senses-set", "bogus=1"], "senses.bogus"),
    (["--senses-set", "w_support_veto=5"], "senses.w_support_veto = 5"),
    (["--senses-of", "astrocpg-cpg-1.2"], "--senses-of 'astrocpg-cpg-1.2'"),
    (["--groups", "faults", "--duration", "6"], "with the faults group"),
    (["--params", "astrocpg-cpg-9.9"], "--params 'astrocpg-cpg-9.9'"),
    (["--rate", "-35"], "--rate = -35"),
    (["--rate", "0"], "--rate = 0"),
    # each worker is a process started at once; a walk's longest; seeds and the runs planned
    (["--workers", "1000"], "--workers = 1000: must be at most 64"),
    (["--duration", "1e9"], "--duration = 1e+09: must be at most 86400 s"),
    (["--first-seed", str(2**63)], f"--first-seed = {2**63}: must be at most"),
    (["--first-seed", str(2**63 - 2), "--groups", "paper"], "the 128 seeds from it"),
    (["--seeds", "100000000"], "more than the 100,000 a study may plan"),
])
def test_bad_input_is_one_line_and_exit_2(bench_refusal, tmp_path: Path, args: list[str], names: str) -> None:
    out = tmp_path / "run"
    assert names in bench_refusal("senses", [*args, "--out", str(out)], tmp_path)
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("out, names", [
    ("/proc/senses", "--out = '/proc/senses': '/proc/senses.md' is not writable"),
    ("", "--out = '': is not a file name"),
    (".", "--out = '.': is not a file name"),
    ("a-file/senses", "is not a folder"),
])
def test_an_out_that_cannot_be_written_is_refused_before_any_run(bench_refusal, tmp_path: Path, out: str, names: str) -> None:
    """The table and the runs' figures are written after every run: a name they cannot take is
    refused first (it was a traceback once the whole benchmark had run)."""
    (tmp_path / "a-file").write_text("")
    assert names in bench_refusal("senses", ["--groups", "steps", "--seeds", "1", "--duration", "6", "--out", out],
                                  tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


@pytest.mark.parametrize("out, names", [
    ("/proc/media", "--out = '/proc/media' is not writable"),
    ("a-file", "--out = 'a-file' exists and is not a folder"),
    ("", "--out = '' is not a folder name"),
])
def test_the_senses_videos_refuse_an_out_before_any_walk(bench_refusal, tmp_path: Path, out: str, names: str) -> None:
    """scripts/senses_videos.py (docs/senses.md's videos): a folder it cannot make or write is one
    line, exit status 2, before its walks (it was a traceback; '' wrote the clip where it ran)."""
    (tmp_path / "a-file").write_text("")
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "senses_videos.py"), "--out", out, "--only", "steps"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert names in last and "Traceback" not in r.stderr and r.stdout == "", r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]
