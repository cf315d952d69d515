"""The library's front door: experiments return results equal to what the CLI writes."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import astrocpg
from astrocpg.cli import main
from astrocpg.errors import AstrocpgError

FRONT_DOOR = {"Network", "Emulator", "load_network", "build_cpg", "CpgController", "RateSchedule", "Hexapod",
              "run_walk", "load_params", "default_params", "burst", "gait", "walk", "sweep", "emulate",
              "AstrocpgError"}
EXAMPLE_NET = Path(__file__).resolve().parents[1] / "src" / "astrocpg" / "loihi" / "networks" / "gated_integrator.toml"
#: Wall-clock figures differ between any two runs; everything else must be equal.
WALL_CLOCK = {"real_time_factor", "timing_s"}


def test_front_door_names_resolve():
    assert FRONT_DOOR <= set(astrocpg.__all__)
    for name in astrocpg.__all__:
        assert getattr(astrocpg, name) is not None
    with pytest.raises(AttributeError):
        astrocpg.no_such_thing  # noqa: B018


def test_python_api_in_an_empty_folder_writes_nothing_and_matches_the_cli(tmp_path):
    work = tmp_path / "empty"
    work.mkdir()
    code = ("import astrocpg; r = astrocpg.gait(40, duration_s=3, seed=5); print(r.summary['cycle_period_ms'])")
    p = subprocess.run([sys.executable, "-c", code], cwd=work, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "MPLCONFIGDIR": str(tmp_path / "mpl")})
    assert p.returncode == 0, p.stderr
    assert list(work.iterdir()) == []
    out = tmp_path / "D"
    assert main(["gait", "--rate", "40", "--duration", "3", "--seed", "5", "--out", str(out)]) == 0
    assert float(p.stdout) == json.loads((out / "summary.json").read_text())["cycle_period_ms"]


@pytest.mark.parametrize("argv, call", [
    (["gait", "--rate", "35", "--duration", "2", "--seed", "3"], lambda: astrocpg.gait(35, duration_s=2, seed=3)),
    (["burst", "--seed", "4"], lambda: astrocpg.burst(seed=4)),
    (["walk", "--schedule", "0:5,2:35", "--duration", "4", "--seed", "2", "--no-progress"],
     lambda: astrocpg.walk("0:5,2:35", duration_s=4, seed=2, progress=False)),
])
def test_summary_is_the_cli_summary_and_save_writes_the_cli_files(tmp_path, argv, call):
    cli = tmp_path / "cli"
    assert main([*argv, "--out", str(cli)]) == 0
    r = call()
    want = json.loads((cli / "summary.json").read_text())
    got = json.loads(json.dumps(r.summary))  # as JSON would round-trip it
    assert {k: v for k, v in got.items() if k not in WALL_CLOCK} == {k: v for k, v in want.items()
                                                                     if k not in WALL_CLOCK}
    lib = r.save(tmp_path / "lib")
    assert sorted(f.name for f in lib.iterdir()) == sorted(f.name for f in cli.iterdir())
    assert set(r.files) | {"summary.json"} == {f.name for f in lib.iterdir()}


@pytest.mark.parametrize("call, param, value", [
    (lambda: astrocpg.gait(40, duration_s=-1), "duration_s", -1),
    (lambda: astrocpg.gait(4000), "rate_hz", 4000),
    (lambda: astrocpg.burst(seed=-1), "seed", -1),
    (lambda: astrocpg.walk("0:30", duration_s=0.004), "duration_s", 0.004),
    (lambda: astrocpg.gait(40, duration_s=0.004), "duration_s", 0.004),   # less than a tick
    (lambda: astrocpg.burst(duration_s=0.004), "duration_s", 0.004),
    (lambda: astrocpg.sweep(trials=0), "trials", 0),
    (lambda: astrocpg.sweep(rates="50:20:5"), "rates", "50:20:5"),
    (lambda: astrocpg.emulate(EXAMPLE_NET, -5), "steps", -5),
])
def test_library_errors_name_the_library_parameter(call, param, value):
    with pytest.raises(AstrocpgError) as e:
        call()
    assert e.value.param == param and e.value.value == value
    assert f"{param} = {value!r}" in str(e.value) and "--" not in str(e.value)


def test_the_cli_names_the_flag_and_creates_nothing(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["gait", "--rate", "40", "--duration", "-1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "astrocpg gait: error: --duration = -1.0 must be a positive, finite number of seconds (0.01..3600 s)"
    assert not out.exists()


def test_the_api_reference_builds_every_module_once_without_warnings():
    """`make docs` (pdoc over every module): no warning (a module named twice, an annotation
    that does not resolve, a lazily imported name pdoc cannot see), and a page per module."""
    import pkgutil

    root = Path(__file__).resolve().parents[1]
    env = {**os.environ, "PY": sys.executable, "MUJOCO_GL": "egl"}
    p = subprocess.run(["bash", str(root / "scripts" / "build_docs.sh")], cwd=root, env=env, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "Warn" not in p.stdout + p.stderr, (p.stdout + p.stderr)[:2000]
    modules = ["astrocpg"] + [m.name for m in pkgutil.walk_packages(astrocpg.__path__, "astrocpg.")
                              if not m.name.endswith("__main__")]
    missing = [m for m in modules if not (root / "build" / "api" / (m.replace(".", "/") + ".html")).exists()]
    assert not missing, missing
