"""The package as people install it: a wheel built by `python -m build`, installed with its
runtime dependencies into an empty virtual environment, run from an empty folder.

Every other test runs on the editable install of src/, which reads data files from the
source tree; this one catches a data file the wheel leaves out, a module that imports
a test-only package, or a command that finds its files through the working folder.
The sources are copied first (the files git knows, tracked or new), so the build
writes nothing into the repository. Pip installs the dependencies from its usual
indexes and cache, without byte-compiling them (--no-compile: the slow part of an install).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def sh(cmd: list[str | Path], cwd: Path | None = None, env: dict[str, str] | None = None,
       timeout: float = 900) -> subprocess.CompletedProcess:
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


def source_files() -> list[str]:
    """The repository's files as a fresh clone (plus new, not ignored, files) has them."""
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("needs the git repository to know which files are sources")
    out = sh(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=ROOT).stdout
    return [f for f in out.split("\0") if f and (ROOT / f).is_file()]


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict[str, Path]:
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    files = source_files()
    for f in files:
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, src / f)
    dist = base / "dist"
    sh([sys.executable, "-m", "build", "--outdir", dist, src])  # the sdist, then the wheel built from it
    wheel = next(dist.glob("astrocpg-*.whl"))
    sdist = next(dist.glob("astrocpg-*.tar.gz"))
    venv = base / "venv"
    sh([sys.executable, "-m", "venv", "--without-pip", venv])
    py = venv / "bin" / "python"
    # without the caller's PYTHONPATH: a source tree on it (with its editable install's
    # egg-info) would make pip take the package as installed already and skip the wheel
    sh([sys.executable, "-m", "pip", "--python", py, "install", "--quiet", "--no-compile",
        "--disable-pip-version-check", wheel], env=env_for(venv))
    unpacked = base / "sdist"
    with tarfile.open(sdist) as t:
        t.extractall(unpacked, filter="data")
    empty = base / "empty"
    empty.mkdir()
    return {"wheel": wheel, "sdist": sdist, "dist": dist, "venv": venv, "py": py, "files": base / "src",
            "sdist_root": next(unpacked.iterdir()), "empty": empty}


def env_for(venv: Path) -> dict[str, str]:
    """The installed package only: no PYTHONPATH, no source tree on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["MUJOCO_GL"] = os.environ.get("MUJOCO_GL", "egl")
    return env


def astrocpg(built: dict[str, Path], *args: str) -> subprocess.CompletedProcess:
    return sh([built["venv"] / "bin" / "astrocpg", *args], cwd=built["empty"], env=env_for(built["venv"]))


def test_twine_accepts_both_distributions(built):
    r = sh([sys.executable, "-m", "twine", "check", "--strict", *sorted(built["dist"].iterdir())])
    assert r.stdout.count("PASSED") == 2, r.stdout


def test_the_wheel_holds_every_file_of_the_package(built):
    """Every file under src/astrocpg (data files included: parameter sets, MJCF, URDF,
    the RViz configuration, py.typed) is in the wheel, and the sdist has the examples."""
    pkg = built["files"] / "src"
    wanted = {p.relative_to(pkg).as_posix() for p in (pkg / "astrocpg").rglob("*")
              if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}
    with zipfile.ZipFile(built["wheel"]) as z:
        have = {n for n in z.namelist() if n.startswith("astrocpg/")}
    assert wanted - have == set(), f"missing from the wheel: {sorted(wanted - have)}"
    data = {n for n in have if not n.endswith(".py")}
    assert {"astrocpg/cpg/sets/astrocpg-cpg-1.2.toml", "astrocpg/loihi/networks/gated_integrator.toml",
            "astrocpg/robot/hexapod.xml",
            "astrocpg/robot/hexapod.urdf", "astrocpg/ros/hexapod.rviz"} <= data
    root = built["sdist_root"]
    assert (root / "examples" / "custom_network.py").is_file() and (root / "README.md").is_file()


def test_the_installed_package_is_the_one_running(built):
    r = sh([built["py"], "-c", "import astrocpg; print(astrocpg.__file__)"], cwd=built["empty"],
           env=env_for(built["venv"]))
    assert Path(r.stdout.strip()).is_relative_to(built["venv"]), r.stdout
    version = built["wheel"].name.split("-")[1]
    assert astrocpg(built, "--version").stdout.strip() == f"astrocpg {version}"
    r = sh([built["py"], "-m", "astrocpg", "--help"], cwd=built["empty"], env=env_for(built["venv"]))
    assert "walk" in r.stdout and "reproduce" in r.stdout


def test_the_commands_run_from_an_empty_folder(built):
    """burst, gait (the command the issue found broken), walk, approach and emulate of the
    shipped example, short runs, each writing its summary under the empty folder."""
    runs = {
        "burst": ["burst", "--out", "burst"],
        "gait": ["gait", "--rate", "40", "--duration", "2", "--out", "gait"],
        "walk": ["walk", "--duration", "2", "--no-progress", "--out", "walk"],
        "approach": ["approach", "--target", "0.3,0.1", "--target", "-0.3,0.8", "--duration", "2", "--no-progress",
                     "--out", "approach"],
        "emulate": ["emulate", "gated_integrator", "--steps", "60", "--probe", "integ.v", "--probe", "soma.spikes",
                    "--out", "emulate"],
    }
    for name, argv in runs.items():
        astrocpg(built, *argv)
        s = json.loads((built["empty"] / name / "summary.json").read_text())
        assert s, name
    gait = json.loads((built["empty"] / "gait" / "summary.json").read_text())
    assert gait["params_version"] == "astrocpg-cpg-1.2"  # the shipped set, found inside the wheel
    assert (built["empty"] / "emulate" / "probes.csv").stat().st_size > 0


def readme_snippet() -> tuple[str, float]:
    """The README's Python API block (walks shortened to 2 s), and the cycle period it states."""
    text = README.read_text()
    block = re.search(r"## Python API.*?```python\n(.*?)```", text, re.S)
    assert block, "README has no Python API snippet"
    code = block.group(1)
    period = float(re.search(r'r\.summary\["cycle_period_ms"\]\s+#\s*([\d.]+)', code).group(1))
    code = re.sub(r"(astrocpg\.walk\([^\n]*duration_s=)\d+", r"\g<1>2", code)
    return code, period


def test_the_readme_python_snippet_runs_from_the_wheel(built):
    code, period = readme_snippet()  # as written: its network is the one the wheel ships
    code += '\nprint("PERIOD", r.summary["cycle_period_ms"])\n'
    work = built["empty"] / "snippet"
    work.mkdir()
    r = sh([built["py"], "-c", code], cwd=work, env=env_for(built["venv"]))
    got = float(re.search(r"PERIOD ([\d.]+)", r.stdout).group(1))
    assert abs(got - period) <= 0.05, (got, period)  # the README's figure, to the digits written
    assert (work / "results" / "gait" / "summary.json").is_file()
