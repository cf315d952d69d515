"""The command line's conventions: one table of commands, a light parser, defaults in
--help, negative coordinates, a closed pipe, one rule for the case of names, --version.

Speed is not timed here (benchmarks/startup.py measures it); what makes it fast is
asserted instead: building the parser, every --help and an argument error import none
of the heavy modules.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import astrocpg
from astrocpg.cli import COMMANDS, build_parser, main

HEAVY = ("numpy", "numba", "mujoco", "matplotlib", "scipy", "rospy", "dask", "distributed")
ENV = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}


def run(*args: str, cwd: Path | None = None, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "astrocpg", *args], capture_output=True, text=True, cwd=cwd,
                          env=ENV, timeout=300, **kw)


def subparsers(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction):
            return dict(a.choices)
    return {}


def command_paths(p: argparse.ArgumentParser, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every runnable (sub)command: ("walk",), ("ros", "launch"), ..."""
    out = []
    for name, sp in subparsers(p).items():
        inner = command_paths(sp, prefix + (name,))
        out.extend(inner or [prefix + (name,)])
    return out


PATHS = command_paths(build_parser())


def test_every_command_is_registered_once_from_the_table():
    names = list(subparsers(build_parser()))
    assert len(names) == len(COMMANDS) == len(set(names))
    assert {"emulate", "network", "burst", "gait", "walk", "sweep", "tune", "approach", "faults", "reproduce", "ros",
            "ros2"} == set(names)
    assert {p[1] for p in PATHS if p[0] == "ros"} == {"cpg", "sim", "drive", "launch", "urdf", "rtf"}
    assert {p[1] for p in PATHS if p[0] == "ros2"} == {"cpg", "sim", "launch", "rtf"}


@pytest.mark.parametrize("path", PATHS, ids=" ".join)
def test_every_command_runs_a_function_that_exists(path):
    """The parser names each command's function as "module:function" (imported when it
    runs); a renamed function would otherwise fail only when a user runs that command."""
    p = build_parser()
    for w in path:
        p = subparsers(p)[w]
    func = p.get_default("func")
    assert callable(func)
    target = getattr(func, "__name__", "")
    if target.startswith("lazy["):
        module, _, name = target[5:-1].partition(":")
        assert callable(getattr(importlib.import_module(module), name)), target


PROBE = """
import sys
from astrocpg.cli import main
try:
    rc = main(sys.argv[1:])
except SystemExit as e:
    rc = e.code
# a module bound lazily (astrocpg.lazy) sits in sys.modules unloaded: loaded means its submodules are there
loaded = {{m.split('.')[0] for m in sys.modules if '.' in m}} | {{m for m in sys.modules if '.' not in m
                                                               and type(sys.modules[m]).__name__ == "module"}}
heavy = sorted(m for m in loaded if m in {heavy!r})
print("HEAVY=" + ",".join(heavy), file=sys.stderr)
""".format(heavy=HEAVY)


def heavy_after(*argv: str) -> tuple[list[str], str]:
    r = subprocess.run([sys.executable, "-c", PROBE, *argv], capture_output=True, text=True, env=ENV, timeout=120)
    line = [x for x in r.stderr.splitlines() if x.startswith("HEAVY=")]
    assert line, r.stderr
    return [m for m in line[-1][6:].split(",") if m], r.stderr


def test_building_the_parser_imports_no_heavy_module():
    code = ("import sys; from astrocpg.cli import build_parser; build_parser(); "
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {HEAVY!r}))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


@pytest.mark.parametrize("argv", [
    ["--help"], ["--version"], ["walk", "--help"], ["sweep", "--help"], ["ros", "launch", "--help"],
    ["approach", "--out", "x"],                          # a required flag missing
    ["gait", "--rate", "-5", "--out", "x"],              # a value the rate check refuses
    ["walk", "--duration", "nan"], ["sweep", "--trials", "0"], ["burst", "--seed", "-1", "--out", "x"],
    ["walk", "--no-such-flag"],
])
def test_help_and_argument_errors_import_no_heavy_module(argv):
    heavy, err = heavy_after(*argv)
    assert heavy == [], (argv, heavy)


@pytest.mark.parametrize("argv", [
    ["walk", "--terrain", "ROUGH:10"], ["walk", "--schedule", "0:abc"], ["walk", "--commands", "0:gait=trot"],
    ["walk", "--fault", "5:stuck:knee"], ["approach", "--target", "1,0", "--terrain", "slope:90"],
    ["ros", "sim", "--terrain", "rough:99"], ["ros", "cpg", "--schedule", "0:abc"], ["ros", "cpg", "--seed", "-3"],
    ["ros", "launch", "--duration", "nan"], ["ros", "sim", "--hold", "0"],
    ["walk", "--params", "no-such-set"], ["ros", "cpg", "--params", "no-such-set"],
    ["emulate", "no-such-net.toml", "--steps", "5", "--out", "x"], ["emulate", "", "--steps", "5", "--out", "x"],
    ["approach", "--target", "1,0", "--gait", "trot", "--out", "x"],
    ["sweep", "--param", "motor.nothing=1:2:1", "--out", "x"], ["sweep", "--param", "motor.coxa_delay=-5:2:1"],
])
def test_spec_errors_import_no_heavy_module(argv):
    """A bad terrain, schedule, command or fault spec, parameter set or network file is refused
    by the library's own parser while parsing, without numpy (loaded on first use there:
    astrocpg.lazy), numba or MuJoCo."""
    heavy, err = heavy_after(*argv)
    assert "error:" in err and heavy == [], (argv, heavy, err)


#: (argv, the start of the one line after "error: "): walk's and approach's checks of a flag, or of
#: flags together, answered before numpy, numba or MuJoCo load (each the library's one rule).
EARLY_ERRORS = [
    (["walk", "--senses", "bogus"], "--senses = 'bogus' names no reflex 'bogus'"),
    # sweep's way of joining reflexes, given where a list is comma-separated: the hint says so
    (["walk", "--senses", "elevator+heading"],
     "--senses = 'elevator+heading' names no reflex 'elevator+heading': use on, all, off or a list of elevator, "
     "load, posture, heading (a list here is comma-separated: 'elevator,heading'; + joins reflexes in sweep's"),
    (["approach", "--target", "1,0", "--senses", "elevator+posture", "--out", "x"],
     "--senses = 'elevator+posture' names no reflex 'elevator+posture': use on, all, off or a list of elevator, "
     "load, posture, heading (a list here is comma-separated: 'elevator,posture'"),
    (["walk", "--obstacle", "1e9,0,0.1"], "--obstacle = '1e9,0,0.1' is more than 20 m from the start"),
    (["walk", "--obstacle", "11.8,0,0.1", "--terrain", "rough:10"],
     "--obstacle = '11.8,0,0.1' is off the rough:10 terrain"),
    (["approach", "--target", "1,0", "--obstacle", "1,0,0", "--out", "x"], "--obstacle = '1,0,0' needs a radius"),
    # one too many: named as written (it was '--obstacle = 18 at most 16 obstacles')
    (["walk", *[w for i in range(18) for w in ("--obstacle", f"{i + 1},3,0.1")]],
     "--obstacle = '17,3,0.1' is obstacle 17 of 18: a world takes at most 16"),
    (["walk", "--fault", "500:silence:LF", "--duration", "1"], "--fault = '500:silence:LF' starts at 500 s"),
    (["walk", "--live-port", "9000"], "--live-port = 9000 sets the live view's address"),
    (["walk", "--live", "--live-host", "bogus"], "--live-host = 'bogus' is not an IP address"),
    (["walk", "--live", "--live-port", "70000"], "--live-port = 70000 must be a port number"),
    (["walk", "--bag", "run.txt"], "--bag = 'run.txt' has the extension '.txt'"),
    (["approach", "--target", "1e9,0", "--out", "x"], "--target = '1e9,0' is more than 20 m from the start"),
    (["approach", "--target", "1", "--out", "x"], "--target = '1' must be X,Y in metres"),
]


@pytest.mark.parametrize("argv, line", EARLY_ERRORS, ids=[" ".join(a) for a, _ in EARLY_ERRORS])
def test_walk_and_approach_refuse_before_the_heavy_imports(argv, line):
    heavy, err = heavy_after(*argv)
    lines = [x for x in err.splitlines() if not x.startswith("HEAVY=")]
    assert len(lines) == 1 and lines[0].startswith(f"astrocpg {argv[0]}: error: {line}"), err
    assert heavy == [], (argv, heavy)


#: (argv, the one line's flag and value): the studies' and tune's own checks, answered before
#: numpy, Optuna, Dask or the simulators are imported (astrocpg.experiments.grid, the tune's
#: checks first), and reproduce's and ros rtf's.
STUDY_ERRORS = [
    (["sweep", "--rates", "5:1:1"], "--rates = '5:1:1' expected LO:HI:STEP"),
    (["sweep", "--rates", "20,abc"], "--rates = '20,abc' must be numbers of Hz"),
    (["sweep", "--param", "foo=1:2:1"], "--param = 'foo' is not a parameter of the set"),
    (["sweep", "--param", "motor.coxa_delay=5:1:1"], "--param = 'motor.coxa_delay=5:1:1' expected KEY=LO:HI:STEP"),
    (["sweep", "--gait", "WAVE"], "--gait = 'WAVE' is not one of"),
    (["sweep", "--terrain", "bogus"], "--terrain = 'bogus' is not a terrain"),
    (["sweep", "--workers", "2", "--processes", "2"], "--workers = 2 cannot be combined with --processes: choose one"),
    (["sweep", "--processes", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler = 'tcp://127.0.0.1:1' cannot"),
    (["sweep", "--scheduler", "bad"], "--scheduler = 'bad' must be an address like tcp://HOST:PORT"),
    (["tune", "--param", "x"], "--param = 'x' expected KEY=LO:HI"),
    (["tune", "--param", "no.such_key=1:2"], "--param = 'no.such_key' is not a parameter of the set"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "bogus"], "--objective = 'bogus' must name"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "speed@35"],
     "--objective = 'speed@35' names speed@35, but 35 Hz is not one of the trial's rates (50 Hz): add 35 to --rates"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--rates", "50", "--objective", "speed,cot@35"],
     "--objective = 'speed,cot@35' names cot@35, but 35 Hz"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "fast@50"], "--objective = 'fast@50' must name"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--constraint", "nope"], "--constraint = 'nope' must name"),
    # names as the docs write them, case included (the one case rule), the valid ones listed
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "SPEED"],
     "--objective = 'SPEED' must name distinct ones of speed, progress, cot, support"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "Speed,cot"], "(names are case-sensitive: 'speed')"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "speed,speed"], "--objective = 'speed,speed' names "
                                                                                "speed twice"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--objective", "speed@35"], "of the trial's rates (50 Hz)"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--constraint", "No_fall"],
     "--constraint = 'No_fall' must name distinct ones of no_fall, three_feet, silence_5hz, let_go, or none "
     "(names are case-sensitive: 'no_fall')"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--constraint", "None"], "(names are case-sensitive: 'none')"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--param", "motor.coxa_delay=2:8"],
     "--param = 'motor.coxa_delay=2:8' names motor.coxa_delay again: each key once"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--storage", "nourl"], "--storage = 'nourl' must be a database"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--heading", "nan"], "--heading = nan must be a finite angle"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--sampler", "cmaes", "--objective", "speed,cot"],
     "--sampler = 'cmaes' optimises one objective"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--duration", "0.001"], "--duration = 0.001 is shorter"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--study-name", ""], "--study-name = ''"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--workers", "1", "--scheduler", "tcp://x:1"],
     "--scheduler = 'tcp://x:1' cannot be combined with --workers"),
    (["tune", "--rates", "5:1:1"], "--rates = '5:1:1' expected LO:HI:STEP"),
    (["tune", "--gait", "trot"], "--gait = 'trot' is not one of"),
    (["tune"], "--param is needed"),
    (["reproduce", "--parts", "nope"], "--parts = 'nope' names no part 'nope' (the parts: network, fig3,"),
    # each value once, and a list shown as typed (the item refused named in the reason)
    (["reproduce", "--parts", "fig3,nope"], "--parts = 'fig3,nope' names no part 'nope'"),
    (["reproduce", "--parts", "fig3,fig3"], "--parts = 'fig3,fig3' names fig3 twice"),
    (["sweep", "--rates", "30,30"], "--rates = '30,30' names 30 Hz twice"),
    (["sweep", "--rates", "20,20.0"], "--rates = '20,20.0' names 20 Hz twice"),
    (["sweep", "--rates", "20,2000"], "--rates = '20,2000' names 2000, which must be a finite rate in 0..1000 Hz"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--rates", "50,50"], "--rates = '50,50' names 50 Hz twice"),
    (["sweep", "--gait", "tripod,WAVE"], "--gait = 'tripod,WAVE' names 'WAVE', which is not one of"),
    (["sweep", "--gait", "tripod,tripod"], "--gait = 'tripod,tripod' names tripod twice"),
    (["sweep", "--terrain", "flat,bogus"], "--terrain = 'flat,bogus' names 'bogus', which is not a terrain"),
    (["sweep", "--terrain", "rough:15,rough:15"], "--terrain = 'rough:15,rough:15' names rough:15 twice"),
    (["sweep", "--param", "motor.coxa_delay=2,2"], "--param = 'motor.coxa_delay=2,2' names 2 twice"),
    (["sweep", "--param", "motor.coxa_delay=2:10:2", "--param", "motor.coxa_delay=1,2"],
     "--param = 'motor.coxa_delay=1,2' sweeps motor.coxa_delay again: each input once"),
    (["sweep", "--param", "motor.coxa_delay=1:1000:1"],
     "--param = 'motor.coxa_delay=1:1000:1' is refused (at the value 1000)"),
    # an integer parameter given decimals: the value named is the first that is not whole (it was
    # 2.0, "must be an integer"), and whole decimals are said to be decimals
    (["sweep", "--param", "motor.coxa_delay=2:3:0.5"],
     "--param = 'motor.coxa_delay=2:3:0.5' is refused (at the value 2.5): parameters: motor.coxa_delay = 2.5 must be"),
    (["sweep", "--param", "motor.coxa_delay=2.0,3.0"],
     "--param = 'motor.coxa_delay=2.0,3.0' lists 2 as a decimal (2.0): motor.coxa_delay takes integers"),
    (["sweep", "--param", "triplet_bn.am.vth_mant=1e9"],
     "--param = 'triplet_bn.am.vth_mant=1e9' is refused: parameters: triplet_bn.am.vth_mant = 1000000000 is out of"),
    (["ros", "rtf", "--master", "bad"], "--master = 'bad' is not a ROS master URI"),
    # the caps on a study's size: processes and workers, a grid axis's values, the walks planned
    (["sweep", "--processes", "65"], "--processes = 65 must be an integer 1..64"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--workers", "65"], "--workers = 65 must be an integer 1..64"),
    (["faults", "--workers", "65"], "--workers = 65 must be an integer 1..64"),
    (["reproduce", "--workers", "65"], "--workers = 65 must be an integer 1..64"),
    (["sweep", "--rates", "0:1000:1"], "--rates = '0:1000:1' lists 1,001 rates: a grid holds at most 201"),
    (["sweep", "--rates", "0:1e300:1e-300"], "--rates = '0:1e300:1e-300' lists more than 10^12 rates"),
    (["sweep", "--param", "motor.coxa_delay=1:100000000:1"],
     "--param = 'motor.coxa_delay=1:100000000:1' lists 100,000,000 values"),
    (["tune", "--rates", "0:1000:1"], "--rates = '0:1000:1' lists 1,001 rates"),
    (["sweep", "--trials", "100001"], "--trials = 100001 must be an integer 1..100000"),
    (["sweep", "--trials", "100000"], "--trials = 100000 gives 700,000 walks (7 grid cells x 100,000 trials)"),
    (["sweep", "--rates", "20", "--gait", "tripod,wave", "--trials", "50001"],
     "--trials = 50001 gives 100,002 walks (2 grid cells x 50,001 trials)"),
    (["sweep", "--rates", "20:50:5", "--param", "motor.coxa_delay=0:62:1", "--trials", "227"],
     "--trials = 227 gives 100,107 walks (441 grid cells x 227 trials)"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--trials", "100000"],
     "--trials = 100000 gives 200,000 walks (2 walks per trial x 100,000 trials)"),
    # the tune's own ranges, said by the parser as the library says them
    (["tune", "--param", "motor.coxa_delay=2:6", "--population", "0"], "--population = 0 must be an integer 2..100000"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--seeds", "0"], "--seeds = 0 must be an integer 1..1000"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--batch", "0"], "--batch = 0 must be an integer 1..1024"),
]


@pytest.mark.parametrize("argv, needle", STUDY_ERRORS, ids=[" ".join(a) for a, _ in STUDY_ERRORS])
def test_study_tune_and_reproduce_errors_import_no_heavy_module(tmp_path, argv, needle):
    """One line naming the flag and the value, exit 2, no output folder, and none of the heavy
    modules (nor Optuna and its database layer) imported to say so."""
    out = ["--out", str(tmp_path / "out")]
    probe = PROBE.replace(repr(HEAVY), repr(HEAVY + ("optuna", "sqlalchemy"))) + 'print(f"rc={rc}")\n'
    assert "optuna" in probe
    r = subprocess.run([sys.executable, "-c", probe, *argv, *out], capture_output=True, text=True, env=ENV,
                       timeout=120, cwd=tmp_path)
    lines = [x for x in r.stderr.splitlines() if not x.startswith("HEAVY=")]
    heavy = [m for m in r.stderr.splitlines()[-1][6:].split(",") if m]
    assert len(lines) == 1 and needle in lines[0] and "error:" in lines[0], r.stderr
    assert heavy == [], (argv, heavy)
    assert "rc=2" in r.stdout and list(tmp_path.iterdir()) == [], (r.stdout, list(tmp_path.iterdir()))


def test_argument_errors_are_one_line_exit_2_naming_the_flag(tmp_path):
    for argv, needle in [
        (["gait", "--rate", "-5", "--out", str(tmp_path / "g")], "--rate = -5.0"),
        (["walk", "--duration", "inf", "--out", str(tmp_path / "w")], "--duration = inf"),
        (["sweep", "--trials", "0", "--out", str(tmp_path / "s")], "--trials = 0"),
        (["faults", "--seeds", "0", "--out", str(tmp_path / "f")], "--seeds = 0"),
        (["emulate", "", "--steps", "5", "--out", str(tmp_path / "e")], "NETWORK = '' must be a file path"),
        (["faults", "--only", "no-such-condition", "--out", str(tmp_path / "f")], "--only = 'no-such-condition'"),
        (["sweep", "--senses", "off,bogus", "--out", str(tmp_path / "s")],
         "--senses = 'off,bogus' names no reflex 'bogus'"),
        (["sweep", "--senses", "on,elevator+posture+heading", "--out", str(tmp_path / "s")],
         "--senses = 'on,elevator+posture+heading' names on twice (elevator+posture+heading is on)"),
        # a reflex named twice: one refusal (the senses parser's) in every command
        (["walk", "--senses", "elevator,elevator", "--out", str(tmp_path / "w")],
         "--senses = 'elevator,elevator' names elevator twice: each reflex once"),
        (["network", "--senses", "elevator,elevator"], "--senses = 'elevator,elevator' names elevator twice"),
        (["walk", "--senses", "elevator,,heading", "--out", str(tmp_path / "w")],
         "--senses = 'elevator,,heading' has an empty name in its list"),
        (["approach", "--target", "1,0", "--senses", "heading,heading", "--out", str(tmp_path / "a")],
         "--senses = 'heading,heading' names heading twice: each reflex once"),
        (["sweep", "--senses", "off,off", "--out", str(tmp_path / "s")], "--senses = 'off,off' names off twice: each value once"),
        (["sweep", "--senses", "elevator+elevator", "--out", str(tmp_path / "s")],
         "--senses = 'elevator+elevator' names elevator twice: each reflex once"),
        # the seeds of every condition are walks: 63 conditions x 2000 seeds is over the 100,000 a study runs
        (["faults", "--seeds", "2000", "--out", str(tmp_path / "f")], "--seeds = 2000 gives 126,000 walks"),
        (["faults", "--seeds", "10000", "--only", "stuck", "--out", str(tmp_path / "f")],  # 12 stuck conditions and the fault-free baseline
         "--seeds = 10000 gives 130,000 walks (13 conditions x 10,000 seeds)"),
        (["approach", "--out", str(tmp_path / "a")], "--target"),
        (["walk", "--durration", "3"], "astrocpg walk: error: unrecognized arguments: --durration 3"),
        (["ros", "cpg", "--duration", "-1"], "--duration = -1.0"),  # ros goes through the same mapping
        (["ros", "launch", "--rviz-linger", "-3", "--out", str(tmp_path / "l")], "--rviz-linger = -3.0 must be"),
    ]:
        r = run(*argv, cwd=tmp_path)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, r.stderr)
        assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, needle", [
    (["ros", "cpg", "--stats", "DIR"], "--stats = 'DIR' is not a file name (e.g. cpg_stats.json)"),
    (["ros", "cpg", "--log", "DIR"], "--log = 'DIR' is not a file name (e.g. FILE.npz)"),
    (["ros", "sim", "--log", "FILE/sim.npz"], "--log = 'FILE/sim.npz' cannot be created: "),
    (["ros", "cpg", "--stats", ""], "--stats = '' is not a file name"),
    (["ros2", "cpg", "--stats", "DIR"], "--stats = 'DIR' is not a file name"),
    (["ros2", "sim", "--log", "DIR"], "--log = 'DIR' is not a file name"),
    (["ros", "sim", "--max-speed", "2"], "--max-speed = 2.0 applies to --mode lockstep only"),  # paced: ignored
    (["ros2", "sim", "--max-speed", "2"], "--max-speed = 2.0 applies to --mode lockstep only"),
    # an empty schedule is refused as launch refuses it, not taken for "no schedule"
    (["ros", "cpg", "--schedule", ""], "--schedule = '' is not 'walk', 'fig5', a rate or 't:rate,...'"),
    (["ros", "drive", "--schedule", ""], "--schedule = '' is not 'walk', 'fig5', a rate or 't:rate,...'"),
    (["ros2", "cpg", "--schedule", ""], "--schedule = '' is not 'walk', 'fig5', a rate or 't:rate,...'"),
    # a node no graph can hold is not waited for in vain
    (["ros2", "cpg", "--wait-for", "bad name"], "--wait-for = 'bad name' is not a ROS node name"),
    (["ros2", "sim", "--wait-for", "2nd"], "--wait-for = '2nd' is not a ROS node name"),
])
def test_a_node_argument_is_checked_before_the_node_starts(tmp_path, argv, needle):
    """A node writes --stats and --log when it stops: a folder (or a path under a file) is
    refused in one line, exit 2, before any master is asked or node started, not a
    traceback after the run; --max-speed of a paced node, which it would ignore, too."""
    (tmp_path / "DIR").mkdir()
    (tmp_path / "FILE").write_text("")
    r = run(*argv, "--duration", "1", cwd=tmp_path)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["DIR", "FILE"] and not any((tmp_path / "DIR").iterdir())


@pytest.mark.parametrize("argv, line", [
    ([], "astrocpg: error: a command is needed: emulate, network, burst, gait, walk, sweep, tune, approach, "
         "faults, reproduce, ros or ros2 (see astrocpg --help)"),
    (["ros"], "astrocpg ros: error: a command is needed: cpg, sim, drive, launch, urdf or rtf "
              "(see astrocpg ros --help)"),
    (["ros2"], "astrocpg ros2: error: a command is needed: cpg, sim, launch or rtf (see astrocpg ros2 --help)"),
])
def test_a_missing_command_is_named_by_its_choices(capsys, argv, line):
    """Not by the parser's internal name for it (``ros_command``)."""
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and capsys.readouterr().err.strip() == line


LONG = "a" * 300  # a name no file system here takes (NAME_MAX is 255 bytes)


@pytest.mark.parametrize("argv, needle", [
    (["ros", "cpg", "--stats", f"{LONG}.json"], f"--stats = '{LONG}.json' is not a usable file name: "),
    (["ros", "urdf", "--out", f"{LONG}.urdf"], f"--out = '{LONG}.urdf' is not a usable file name: "),
    (["ros", "urdf", "--out", f"x/{LONG}/h.urdf"], "has a part of 300 bytes, more than the 255 a name may have"),
    (["ros", "launch", "--record", f"{LONG}.bag"], f"--record = '{LONG}.bag' is not a usable bag name: "),
    (["ros", "launch", "--record", f"{LONG}.mcap"], f"--record = '{LONG}.mcap' is not a usable bag name: "),
    (["walk", "--bag", f"{'b' * 252}.mcap", "--out", "w"],  # the folder's name fits, its file's (257 bytes) not
     "has a part of 257 bytes, more than the 255 a name may have here"),
    (["walk", "--params", f"{LONG}.toml", "--out", "w"], f"--params = '{LONG}.toml' is neither a readable file"),
])
def test_a_name_too_long_is_one_line_before_anything_starts(tmp_path, argv, needle):
    """A file name the file system refuses (a part over 255 bytes) is refused like any bad
    value, in one line with exit status 2 before the run: not an OSError's traceback, nor
    a refusal after the walk, nor folders made on the way."""
    r = run(*argv, "--duration", "0.1", cwd=tmp_path) if argv[0] != "ros" or argv[1] != "urdf" \
        else run(*argv, cwd=tmp_path)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, r.stderr[-2000:])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc, where no file can be made")
@pytest.mark.parametrize("argv, needle", [
    (["walk", "--out", "/proc/x"], "--out = '/proc/x' is not writable (nothing can be made in '/proc')"),
    (["walk", "--bag", "/proc/x/run.mcap", "--out", "w"], "--bag = '/proc/x/run.mcap' cannot be written"),
    (["sweep", "--trials", "1", "--rates", "30", "--out", "/proc/x/s"], "--out = '/proc/x/s' is not writable"),
    (["ros", "launch", "--record", "/proc/x/run.bag", "--out", "w"], "--record = '/proc/x/run.bag' cannot be written"),
    (["ros", "urdf", "--out", "/proc/x/h.urdf"], "--out = '/proc/x/h.urdf' is not writable"),
])
def test_a_folder_that_takes_no_file_is_refused_before_anything_starts(tmp_path, argv, needle):
    """/proc lets root write by its permission bits, yet no file or folder can be made in it:
    the output checks ask the file system itself, so the run is refused in one line before
    it starts (not after a whole walk, not with the --out flag for a bag, not a traceback)."""
    r = run(*argv, "--duration", "0.1", cwd=tmp_path) if argv[:2] != ["ros", "urdf"] else run(*argv, cwd=tmp_path)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], (argv, r.stderr[-2000:])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["walk", "--duration", "0.1", "--out", "w"],
    ["sweep", "--rates", "30", "--trials", "1", "--duration", "0.1", "--out", "s"],
    ["tune", "--param", "motor.coxa_delay=10:20", "--trials", "1", "--seeds", "1", "--duration", "0.1", "--out", "t"],
    ["reproduce", "--quick", "--parts", "fig5", "--out", "r"],
    ["ros", "launch", "--duration", "1", "--out", "l"],
    ["ros2", "launch", "--duration", "1", "--out", "l"],
], ids=lambda a: " ".join(a[:2]))
def test_a_misspelt_mujoco_gl_is_one_line_before_anything_starts(tmp_path, argv):
    """MuJoCo reads MUJOCO_GL as it is imported and raises for a value it does not know, in
    whichever process imports it first (a study's trial processes, the simulator node): the
    commands that simulate refuse it in one line naming it, exit status 2, nothing written."""
    env = {**ENV, "MUJOCO_GL": "bogus"}
    r = subprocess.run([sys.executable, "-m", "astrocpg", *argv], capture_output=True, text=True, cwd=tmp_path,
                       env=env, timeout=300)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, (argv, r.stderr[-3000:])
    assert "error: MUJOCO_GL = 'bogus' is not a rendering backend MuJoCo takes here: egl" in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == []


def test_a_misspelt_mujoco_gl_leaves_the_help_and_the_chip_alone(tmp_path):
    """Commands that never load MuJoCo (the help, gait) still run with any MUJOCO_GL."""
    env = {**ENV, "MUJOCO_GL": "bogus"}
    for argv in (["--help"], ["walk", "--help"], ["gait", "--rate", "30", "--duration", "0.1", "--out", "g"]):
        r = subprocess.run([sys.executable, "-m", "astrocpg", *argv], capture_output=True, text=True, cwd=tmp_path,
                           env=env, timeout=300)
        assert r.returncode == 0, (argv, r.stderr[-2000:])


#: What a command needs besides --duration to reach its duration check; its longest run.
DURATION_NEEDS = {("gait",): ["--rate", "30", "--out", "OUT"], ("burst",): ["--out", "OUT"],
                  ("approach",): ["--target", "1,0", "--out", "OUT"]}
DURATION_CAPS = {("gait",): "3600", ("burst",): "600"}


def _with_duration(p: argparse.ArgumentParser, path: tuple[str, ...]) -> bool:
    for w in path:
        p = subparsers(p)[w]
    return any("--duration" in a.option_strings for a in p._actions)


DURATION_PATHS = [p for p in PATHS if _with_duration(build_parser(), p)]


@pytest.mark.parametrize("path", DURATION_PATHS, ids=" ".join)
@pytest.mark.parametrize("value, limit", [("0.005", "0.01"), ("0.0001", "0.01"), ("1e6", None), ("-2", "0.01")])
def test_every_duration_is_a_tick_to_the_commands_own_cap(tmp_path, capsys, path, value, limit):
    """Under one 10 ms tick is refused by every command, in one line naming --duration, the
    value and the limit; over the longest run too, naming the limit the command applies
    (gait 3600 s, burst 600 s: not a day's 86400 s that its own check would not take)."""
    assert len(DURATION_PATHS) >= 14, DURATION_PATHS
    limit = limit or DURATION_CAPS.get(path, "86400")
    extra = [a.replace("OUT", str(tmp_path / "out")) for a in DURATION_NEEDS.get(path, [])]
    assert main([*path, "--duration", value, *extra]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--duration = {float(value)!r}" in lines[0], lines
    assert re.search(rf"(?<!\d)(?<!\d\.){re.escape(limit)}(?!\d)[^=]* s\b", lines[0]), (limit, lines)
    assert list(tmp_path.iterdir()) == []


def test_the_duration_caps_of_gait_and_burst_are_their_librarys():
    from astrocpg.errors import AstrocpgError

    for call, cap in ((lambda d: astrocpg.gait(30, duration_s=d), 3600), (lambda d: astrocpg.burst(duration_s=d), 600)):
        with pytest.raises(AstrocpgError, match=f"more than the {cap} s allowed"):
            call(cap + 1)
        with pytest.raises(AstrocpgError, match="shorter than the 0.01 s"):
            call(0.005)


def test_negative_coordinates_as_the_readme_writes_them(tmp_path):
    a = build_parser().parse_args(["approach", "--target", "1.0,0.5", "--target", "-0.3,0.8", "--out", "x"])
    assert a.target == ["1.0,0.5", "-0.3,0.8"]
    a = build_parser().parse_args(["approach", "--target", "-1,-2", "--target", "-.5,3e-1", "--out", "x"])
    assert a.target == ["-1,-2", "-.5,3e-1"]
    # ... and the command runs with them (a short run: the README's targets, 2 s)
    r = run("approach", "--target", "1.0,0.5", "--target", "-0.3,0.8", "--duration", "2", "--no-progress",
            "--out", str(tmp_path / "a"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert [(t["x_m"], t["y_m"]) for t in s["targets"]] == [(1.0, 0.5), (-0.3, 0.8)]


@pytest.mark.parametrize("argv, dest, value", [
    (["tune", "--param", "motor.coxa_delay=2:6", "--heading", "-0.5"], "heading", -0.5),
    (["tune", "--param", "motor.coxa_delay=2:6", "--heading", "-90"], "heading", -90.0),
    (["walk", "--obstacle", "-0.3,0.2,0.1"], "obstacle", ["-0.3,0.2,0.1"]),
    (["walk", "--obstacle", "-.3,-2e-1,1E-1"], "obstacle", ["-.3,-2e-1,1E-1"]),
    (["approach", "--target", "1,0", "--obstacle", "-0.3,0.2,0.1", "--out", "x"], "obstacle", ["-0.3,0.2,0.1"]),
    (["ros", "sim", "--obstacle", "-0.3,0.2,0.1"], "obstacle", ["-0.3,0.2,0.1"]),
    (["ros", "launch", "--obstacle", "-0.3,0.2,0.1"], "obstacles", ["-0.3,0.2,0.1"]),
    (["ros2", "sim", "--obstacle", "-0.3,-0.2,0.1"], "obstacle", ["-0.3,-0.2,0.1"]),
])
def test_a_word_that_starts_with_a_minus_and_a_digit_is_a_value(argv, dest, value):
    a = build_parser().parse_args(argv)
    assert getattr(a, dest) == value, (argv, getattr(a, dest, None))


@pytest.mark.parametrize("argv, needle", [
    (["sweep", "--rates", "-5:10:5"], "--rates = '-5:10:5' names -5, which must be a finite rate"),
    (["walk", "--fault", "-1:stuck:LM_coxa"], "--fault = '-1:stuck:LM_coxa' has time '-1'"),
    (["walk", "--commands", "-1:rate=30"], "--commands = '-1:rate=30'"),
    (["tune", "--param", "motor.coxa_delay=2:6", "--heading", "-inf"], "--heading = -inf must be a finite angle"),
])
def test_a_negative_value_is_judged_by_its_options_check(tmp_path, capsys, argv, needle):
    """Not argparse's "expected one argument": the option's own one line, naming the value."""
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "expected one argument" not in lines[0], lines
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["network"], ["network", "--gaits"], ["ros", "urdf"], ["--help"], ["walk", "--help"], ["--version"],
    ["gait", "--rate", "40", "--duration", "0.3", "--out", "OUT"],
])
def test_a_closed_stdout_ends_quietly(tmp_path, argv):
    """`astrocpg network | head -5`: the reader closed the pipe before the command wrote."""
    argv = [a.replace("OUT", str(tmp_path / "out")) for a in argv]
    p = subprocess.Popen([sys.executable, "-m", "astrocpg", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=ENV, cwd=tmp_path)
    p.stdout.close()  # before the interpreter has even started: every write hits a closed pipe
    err = p.stderr.read().decode()
    rc = p.wait(timeout=300)
    assert "Traceback" not in err and "BrokenPipe" not in err and "Exception ignored" not in err, err
    assert rc in (0, 141), (rc, err)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a device that is always full)")
@pytest.mark.parametrize("argv", [
    ["network"], ["network", "--gaits"], ["ros", "urdf"], ["gait", "--rate", "40", "--duration", "0.3", "--out", "OUT"],
])
def test_a_full_standard_output_is_one_line(tmp_path, argv):
    """`astrocpg network > /dev/full`: one line naming standard output and the system's reason,
    exit status 1, not a traceback (nor Python's 'Exception ignored' as it exits)."""
    argv = [a.replace("OUT", str(tmp_path / "out")) for a in argv]
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "astrocpg", *argv], stdout=full, stderr=subprocess.PIPE,
                           text=True, env=ENV, cwd=tmp_path, timeout=300)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1 and len(lines) == 1, (r.returncode, r.stderr)
    assert lines[0].startswith("astrocpg") and lines[0].endswith(
        "error: cannot write standard output: No space left on device"), lines


def test_help_shows_the_defaults():
    walk = run("walk", "--help").stdout
    for shown in ("(default: 100)", "(default: 1)", "(default: results/walk)", "(default: flat)",
                  "0:5,20:20,40:30,60:45,80:20"):
        assert shown in " ".join(walk.split()), shown
    sweep = " ".join(run("sweep", "--help").stdout.split())
    for shown in ("(default: 20:50:5)", "trials per grid cell, at most 100,000 walks in all (default: 10)", "seconds per trial (default: 60)",
                  "(default: results/sweep)"):
        assert shown in sweep, shown
    launch = " ".join(run("ros", "launch", "--help").stdout.split())
    assert "(default: /hexapod)" in launch and "(default: 60)" in launch


def _parsers(p: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    out = [(path, p)]
    for name, sp in subparsers(p).items():
        out += _parsers(sp, path + (name,))
    return out


def _options(p: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in p._actions if a.option_strings and not isinstance(a, argparse._HelpAction)]


def test_the_ros_commands_help_names_their_subcommands_as_typed():
    top = build_parser()
    helps = {a.dest: a.help for a in next(a for a in top._actions
                                          if isinstance(a, argparse._SubParsersAction))._choices_actions}
    for group in ("ros", "ros2"):
        names = subparsers(subparsers(top)[group])
        words = set(re.findall(r"[a-z0-9]+", helps[group]))
        assert set(names) <= words, (group, helps[group], sorted(set(names) - words))
    for group in ("ros", "ros2"):  # a launch starts the nodes named as their commands are
        launch = next(a for a in next(a for a in subparsers(top)[group]._actions
                                      if isinstance(a, argparse._SubParsersAction))._choices_actions
                      if a.dest == "launch")
        assert "cpg and sim nodes" in launch.help, launch.help


def test_every_terrain_help_names_every_kind():
    from astrocpg.robot.terrain import KINDS

    seen = 0
    for path, p in _parsers(build_parser()):
        for a in _options(p):
            if "--terrain" in a.option_strings:
                seen += 1
                missing = [k for k in KINDS if not re.search(rf"\b{k}(:|\b)", a.help or "")]
                assert not missing, (" ".join(path), a.help, missing)
                assert "bank:DEG" in a.help, (" ".join(path), a.help)
    assert seen >= 8  # walk, sweep, tune, approach, ros sim and launch, ros2 sim and launch


def test_every_option_has_help_and_no_flag_is_abbreviated(tmp_path, capsys):
    """--params of ros2 included; --dur is not --duration (allow_abbrev=False in every parser,
    the ROS 2 nodes' own too)."""
    from astrocpg.ros2.cli import node_parser

    for root in (build_parser(), node_parser()):
        for path, p in _parsers(root):
            assert p.allow_abbrev is False, path
            for a in _options(p):
                assert a.help and a.help.strip(), (" ".join(path), a.option_strings)
    for argv, extra in ((["walk", "--dur", "3"], "--dur 3"), (["sweep", "--trial", "5"], "--trial 5"),
                        (["ros", "launch", "--term", "flat"], "--term flat"), (["ros2", "sim", "--obst", "1,1,1"],
                                                                             "--obst 1,1,1")):
        with pytest.raises(SystemExit) as e:  # argparse's own error, in one line
            main([*argv, "--out", str(tmp_path / "o")])
        lines = capsys.readouterr().err.strip().splitlines()
        assert e.value.code == 2 and len(lines) == 1 and f"unrecognized arguments: {extra}" in lines[0], lines
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("module, argv", [("astrocpg.ros2.record", ["--out", "x", "--rea", "y"]),
                                          ("astrocpg.ros2.live", ["--bridge", "--po", "1"])])
def test_the_ros2_launchs_helpers_expand_no_abbreviated_flag(capsys, module, argv):
    """The recorder and the live view a launch starts take their flags whole, like the CLI."""
    with pytest.raises(SystemExit) as e:
        importlib.import_module(module).main(argv)
    assert e.value.code == 2 and "unrecognized arguments" in capsys.readouterr().err


def test_the_ros2_nodes_take_what_their_launch_takes():
    """`ros2 launch --obstacle -0.3,0.2,0.1` runs `python -m astrocpg.ros2 sim --obstacle -0.3,0.2,0.1`."""
    from astrocpg.ros2.cli import node_parser

    a = node_parser().parse_args(["ros2", "sim", "--obstacle", "-0.3,0.2,0.1", "--obstacle", "-1,-2,0.1"])
    assert a.obstacle == ["-0.3,0.2,0.1", "-1,-2,0.1"]


def _senses_help(path: tuple[str, ...]) -> str:
    p = build_parser()
    for w in path:
        p = subparsers(p)[w]
    return " ".join(next(a for a in p._actions if "--senses" in a.option_strings).help.split())


@pytest.mark.parametrize("path, runs", [(("walk",), lambda c: c), (("approach",), "steered")], ids=["walk", "approach"])
def test_the_senses_help_names_what_the_command_runs(path, runs):
    """``on (...)`` and ``all (...)`` in --help are the reflexes the command builds: approach's
    leave the heading hold out (it steers by the target's bearing), walk's do not."""
    from astrocpg.cpg.senses import SensesConfig, steered

    runs = steered if runs == "steered" else runs
    text = _senses_help(path)
    for word in ("on", "all"):
        m = re.search(rf"\b{word} \(([a-z, ]+)\)", text)
        if m is None:
            assert word == "all" and path == ("walk",), text  # walk's help says "all" alone: every reflex
            continue
        assert tuple(m.group(1).split(", ")) == runs(SensesConfig.parse(word)).reflexes, (word, text)


def test_approach_with_senses_on_runs_elevator_and_posture(tmp_path):
    from astrocpg.experiments.approach import approach

    r = approach(["1,0"], duration_s=0.05, senses="on")  # five ticks: what it builds, not how it walks
    assert r.summary["senses"] == "elevator,posture"


@pytest.mark.parametrize("senses", ["heading", "elevator,heading", "posture, heading"])
def test_approach_refuses_a_list_that_names_heading(tmp_path, capsys, senses):
    assert main(["approach", "--target", "1,0", "--senses", senses, "--out", str(tmp_path / "a")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--senses = {senses!r} names heading, which approach leaves out" in lines[0], lines
    assert "on runs elevator,posture, all elevator,load,posture" in lines[0]
    assert list(tmp_path.iterdir()) == []


#: command -> (the library function, {flag dest: keyword}) whose defaults --help shows.
LIBRARY = {
    "gait": ("astrocpg.experiments.gait:gait", {"duration": "duration_s", "seed": "seed"}),
    "burst": ("astrocpg.experiments.burst:burst", {"seed": "seed", "duration": "duration_s"}),
    "walk": ("astrocpg.experiments.walk:walk", {"duration": "duration_s", "seed": "seed", "terrain": None,
                                                "schedule": "schedule"}),
    "sweep": ("astrocpg.experiments.sweep:sweep", {"rates": "rates", "trials": "trials", "duration": "duration_s",
                                                   "seed": "seed"}),
    "approach": ("astrocpg.experiments.approach:approach", {"radius": "radius_m", "duration": "duration_s",
                                                            "seed": "seed", "gait": "gait"}),
    "faults": ("astrocpg.experiments.faults:run_table", {"rate": "rate", "duration": "duration",
                                                         "workers": "workers"}),
}


@pytest.mark.parametrize("command", sorted(LIBRARY))
def test_the_defaults_help_shows_are_the_librarys(command):
    """One source for each default: the flag's default is the Python function's."""
    target, keys = LIBRARY[command]
    module, _, name = target.partition(":")
    sig = inspect.signature(getattr(importlib.import_module(module), name))
    p = subparsers(build_parser())[command]
    for dest, kw in keys.items():
        if kw is None:
            continue
        lib = sig.parameters[kw].default
        flag = p.get_default(dest)
        if dest == "schedule":  # None on the command line means the library's default protocol
            assert flag is None and lib == astrocpg.defaults.FIG5_SCHEDULE
            continue
        assert flag == lib, (command, dest, flag, lib)


def test_version_is_one_figure_everywhere():
    from importlib.metadata import version

    assert run("--version").stdout.strip() == f"astrocpg {astrocpg.__version__}"
    script = Path(sys.executable).with_name("astrocpg")  # the console script pip installed beside this Python
    r = subprocess.run([str(script), "--version"], capture_output=True, text=True, env=ENV)
    assert r.stdout.strip() == f"astrocpg {astrocpg.__version__}"
    assert version("astrocpg") == astrocpg.__version__
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in pyproject and '\nversion = "' not in pyproject


def test_python_m_astrocpg_is_the_same_command(capsys):
    r = run("network")
    assert r.returncode == 0
    assert main(["network"]) == 0
    assert capsys.readouterr().out == r.stdout


# -- one case rule for names: written as the docs write them, case included ----------------

@pytest.mark.parametrize("parse, wrong, good, spelling", [
    ("astrocpg.robot.terrain:Terrain.parse", "ROUGH:10", "rough:10", "rough"),
    ("astrocpg.robot.terrain:Terrain.parse", "Slope:5", "slope:5", "slope"),
    ("astrocpg.cpg.commands:CommandSchedule.parse", "0:gait=WAVE", "0:gait=wave", "wave"),
    ("astrocpg.cpg.commands:CommandSchedule.parse", "0:RATE=30", "0:rate=30", "rate"),
    ("astrocpg.cpg.commands:CommandSchedule.parse", "0:rate=30,direction=Backward", "0:rate=30,direction=backward",
     "backward"),
    ("astrocpg.cpg.commands:check_gait", "Tripod", "tripod", "tripod"),
    ("astrocpg.faults:parse_fault", "5:STUCK:LM_coxa", "5:stuck:LM_coxa", "stuck"),
    ("astrocpg.faults:parse_fault", "5:stuck:lm_coxa", "5:stuck:LM_coxa", "LM_coxa"),
    ("astrocpg.faults:parse_fault", "5:dropout:Sensory:1", "5:dropout:sensory:1", "sensory"),
])
def test_names_in_another_case_are_refused_naming_the_spelling(parse, wrong, good, spelling):
    from astrocpg.errors import AstrocpgError

    module, _, attr = parse.partition(":")
    fn = importlib.import_module(module)
    for part in attr.split("."):
        fn = getattr(fn, part)
    with pytest.raises(AstrocpgError, match=f"case-sensitive: '{spelling}'"):
        fn(wrong)
    fn(good)  # the documented spelling is accepted


def test_the_cli_applies_the_same_rule(tmp_path):
    for argv, flag in ((["walk", "--terrain", "ROUGH:10"], "--terrain"),
                       (["walk", "--commands", "0:rate=35,gait=WAVE"], "--commands"),
                       (["walk", "--fault", "5:STUCK:LM_coxa"], "--fault"),
                       (["approach", "--target", "1,0", "--gait", "WAVE"], "--gait"),
                       (["sweep", "--gait", "Tripod"], "--gait")):
        r = run(*argv, "--out", str(tmp_path / "o"), cwd=tmp_path)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and flag in lines[0] and "case-sensitive" in lines[0], \
            (argv, r.stderr)
    assert list(tmp_path.iterdir()) == []


# -- one rule each: one rate check, one seed check ------------------------------------------

SRC = Path(__file__).resolve().parents[1] / "src" / "astrocpg"


def test_one_rate_check_and_one_seed_check():
    """Rates and seeds are checked by astrocpg.checks only: no module defines its own."""
    import ast

    defs: dict[str, list[str]] = {"check_rate": [], "check_seed": []}
    for f in sorted(SRC.rglob("*.py")):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name in defs:
                defs[node.name].append(str(f.relative_to(SRC)))
    assert defs == {"check_rate": ["checks.py"], "check_seed": ["checks.py"]}


@pytest.mark.parametrize("bad", [True, False, float("nan"), -1.0, 1000.5, "x"])
def test_every_rate_goes_through_the_one_check(bad):
    """A command's rate, the controller's, a schedule's and the ROS input's refuse the same values."""
    from astrocpg.checks import check_rate
    from astrocpg.cpg.commands import CommandSchedule
    from astrocpg.errors import AstrocpgError
    from astrocpg.ros.protocol import rate_or_reason

    with pytest.raises(AstrocpgError):
        check_rate(bad)
    assert rate_or_reason(bad)[0] is None
    if not isinstance(bad, bool):  # a command string has no booleans
        with pytest.raises(AstrocpgError):
            CommandSchedule.parse(f"0:rate={bad}")


BLOCKED = """
import sys
class Block:  # as if the extra were not installed
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] == {mod!r}:
            raise ModuleNotFoundError(name)
sys.meta_path.insert(0, Block())
from astrocpg.cli import main
sys.exit(main({argv!r}))
"""


def test_ros_launch_recording_a_ros2_bag_without_the_extra_is_one_line(tmp_path):
    code = BLOCKED.format(mod="rosbags", argv=["ros", "launch", "--duration", "1", "--record", "run.mcap",
                                               "--out", str(tmp_path / "out")])
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=ENV,
                       timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "--record" in lines[0] and "pip install 'astrocpg[ros]'" in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, flag", [
    (["sweep", "--rates", "20", "--trials", "1", "--duration", "1", "--workers", "2"], "--workers"),
    (["sweep", "--rates", "20", "--trials", "1", "--duration", "1", "--scheduler", "tcp://127.0.0.1:1"],
     "--scheduler"),
    (["reproduce", "--quick", "--workers", "2"], "--workers"),
])
def test_a_dask_cluster_without_the_extra_is_one_line(tmp_path, argv, flag):
    """`pip install astrocpg` has no Dask: --workers/--scheduler name the extra, not a traceback."""
    code = BLOCKED.format(mod="distributed", argv=argv + ["--out", str(tmp_path / "out")])
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=ENV,
                       timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert flag in lines[0] and "pip install 'astrocpg[cluster]'" in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == [] and r.stdout == ""


@pytest.mark.parametrize("storage, driver, needle", [
    # postgresql:// is psycopg (SQLAlchemy 2.1's default), installed by the test extra: blocked here
    ("postgresql://astrocpg@127.0.0.1:1/tune", "psycopg", "needs the database driver 'psycopg', which is not "
                                                          "installed: pip install 'psycopg[binary]'"),
    ("postgresql+psycopg2://astrocpg@127.0.0.1:1/tune", "psycopg2", "pip install psycopg2-binary"),
    ("mysql+pymysql://astrocpg@127.0.0.1:1/tune", "pymysql", "needs the database driver 'pymysql'"),
])
def test_a_database_without_its_driver_is_one_line_with_the_pip_command(tmp_path, storage, driver, needle):
    """Not SQLAlchemy's "Failed to import DB access module", nor a connection attempt."""
    import optuna  # noqa: F401  (the test extra installs it: a missing install fails here, it is not skipped)
    argv = ["tune", "--param", "motor.coxa_delay=2:6", "--trials", "1", "--storage", storage,
            "--out", str(tmp_path / "out")]
    code = BLOCKED.format(mod=driver, argv=argv)  # (as if not installed, whether it is or not)
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=ENV,
                       timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert f"--storage = {storage!r}" in lines[0] and needle in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == [] and r.stdout == ""


def test_ros_rtf_without_rospy_writes_nothing(tmp_path):
    """No ROS 1: the setup hint in one line, exit 2, and no output folder."""
    code = BLOCKED.format(mod="rospy", argv=["ros", "rtf", "--duration", "1", "--out", str(tmp_path / "out")])
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=ENV,
                       timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and "setup_ros.sh" in lines[0], r.stderr
    assert "apt-get install -y ros-core" in lines[0] and "in the source repository" in lines[0], lines[0]
    assert list(tmp_path.iterdir()) == []


def test_ros2_rtf_without_ros2_writes_nothing(tmp_path, capsys, monkeypatch):
    """No ROS 2 beside the venv: the setup hint in one line, exit 2, and no output folder."""
    from astrocpg.cli import main
    from astrocpg.ros2 import env as ros2env

    monkeypatch.setattr(ros2env, "installed", lambda: False)
    assert main(["ros2", "rtf", "--duration", "1", "--out", str(tmp_path / "out")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "setup_ros2.sh" in lines[0] and "in the source repository" in lines[0], lines
    assert list(tmp_path.iterdir()) == []


def test_nothing_imports_the_cli():
    """The CLI is the top layer: only `python -m astrocpg` (__main__.py) imports it."""
    import ast

    bad = []
    for f in sorted(SRC.rglob("*.py")):
        rel = f.relative_to(SRC).as_posix()
        if rel in ("cli.py", "__main__.py"):
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                mod = node.module or ""
                names = {a.name for a in node.names}
                depth = len(rel.split("/")) - 1
                if (mod in ("astrocpg.cli",) or (node.level and mod == "cli" and node.level == depth + 1)
                        or (node.level == depth + 1 and not mod and "cli" in names)):
                    bad.append(rel)
            elif isinstance(node, ast.Import) and any(a.name == "astrocpg.cli" for a in node.names):
                bad.append(rel)
    assert bad == [], bad
