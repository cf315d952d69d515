"""What the parsers of `astrocpg ros ...` (`astrocpg.ros.cli`) and `astrocpg ros2 ...`
(`astrocpg.ros2.cli`) share: the flags both launches and both real-time figures take,
the guard every command runs through, and the one way a launch's config is built from
the parsed flags (`launch_config`).

A flag becomes a config field by its name: ``--drive`` sets ``drive``, ``--duration``
``duration_s`` (the unit suffix, as `astrocpg.commandline.flag_names` maps errors back),
``--out`` ``out_dir``, ``--format`` ``record_format``. An option of both launches is
therefore a field of `astrocpg.ros.config.LaunchConfig` and one ``add_argument`` in
`add_launch_options`. Building the parsers imports no numpy, MuJoCo or ROS library.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
from typing import TYPE_CHECKING, Any, Callable, TypeVar

from ..checks import MAX_PLACE_M, check_file_to_write, check_seed
from ..commandline import UNIT_SUFFIXES, checked, seconds, seed
from ..defaults import TERRAIN_FORMS
from ..docpages import doc
from ..errors import AstrocpgError
from .names import check_namespace, check_node_name

if TYPE_CHECKING:
    from .config import LaunchConfig

C = TypeVar("C", bound="LaunchConfig")
#: Flags whose names are not their fields' (besides a unit suffix).
FIELD_OF_DEST = {"out": "out_dir", "format": "record_format"}
SENSES_HELP = ("the CPG's senses and reflexes, fed from /imu, <ns>/<LEG>_foot/wrench, /joint_states and "
               "<ns>/obstacles only: off (default), on, all or a list such as elevator,heading; see " + doc("senses"))
OBSTACLE_HELP = ("a cylinder standing in the simulated world at (X, Y) with radius R, in m (repeatable), "
                 f"published on <ns>/obstacles; within {MAX_PLACE_M:g} m of the start and on the terrain")

terrain_seed = checked(int, check_seed, param="terrain_seed")
#: ``--ns`` of every ROS command (both versions): a namespace both accept, checked while parsing.
namespace = checked(str, check_namespace)
#: ``--wait-for`` of the ROS 2 nodes: a name a node can have.
node_name = checked(str, check_node_name)


def guard(fn: Callable[[argparse.Namespace], Any],
          check: Callable[[argparse.Namespace], None] | None = None) -> Callable[[argparse.Namespace], int]:
    """``fn`` after ``check`` (what the argument types cannot check, before anything
    starts; a launch or rtf command needs none, its config checks every flag); a
    RuntimeError of ROS (no master, not installed, a node that did not start) becomes the
    one-line error of `astrocpg.cli`."""

    def run(args: argparse.Namespace) -> int:
        if check is not None:
            check(args)
        try:
            return int(fn(args) or 0)
        except RuntimeError as e:
            raise AstrocpgError(str(e)) from e

    return run


def launch_config(cls: type[C], args: argparse.Namespace, **fixed: Any) -> C:
    """The config of class `cls` from the parsed flags (each field from the flag of its
    name, see the module's docstring; ``fixed`` fields as given), checked as it is built."""
    values: dict[str, Any] = {}
    names = {f.name for f in dataclasses.fields(cls)}
    for dest, value in vars(args).items():
        name = FIELD_OF_DEST.get(dest, dest)
        if name not in names:
            name = next((dest + u for u in UNIT_SUFFIXES if dest + u in names), name)
        if name in names:
            values[name] = value
    values.update(fixed)
    return cls(**values)


def _named(target: str) -> Any:
    module, _, name = target.partition(":")
    return getattr(importlib.import_module(module), name)


def launch_command(config: str, main: str) -> Callable[[argparse.Namespace], int]:
    """A launch command: the config class ``"module:Class"`` built from the flags
    (`launch_config`), handed to ``"module:main"``; both imported when it runs."""

    def run(args: argparse.Namespace) -> int:
        checked_config = launch_config(_named(config), args)  # before the command's heavy imports
        from ..robot.offscreen import check_gl_backend  # (the robot package checks it as it is imported)

        check_gl_backend()  # the simulator node imports MuJoCo: a misspelt MUJOCO_GL before it starts
        return int(_named(main)(checked_config))

    return run


def rtf_command(config: str, main: str) -> Callable[[argparse.Namespace], int]:
    """An rtf command: ``main(out, config, lockstep_duration_s)`` with the launch's config
    built from the flags (its ``out_dir`` is the runs' own, under ``--out``)."""

    def run(args: argparse.Namespace) -> int:
        checked_config = launch_config(_named(config), args, out_dir=None)  # before the command's heavy imports
        from ..robot.offscreen import check_gl_backend

        check_gl_backend()
        return int(_named(main)(args.out, checked_config, args.lockstep_duration))

    return run


def add_cpg_node_options(c: argparse.ArgumentParser) -> None:
    """The flags of both CPG nodes (`ros cpg`, `ros2 cpg`) that mean the same and take
    strings: the schedule, the stats and log files, --realtime and --senses."""
    c.add_argument("--schedule", default=None,
                   help='input-rate schedule by simulated time, used until a rate arrives on the '
                        'input topic: "walk", "30", or "0:20,20:30,40:45"')
    c.add_argument("--stats", default=None, help="write per-iteration timing: FILE.json (+ FILE.npz)")
    c.add_argument("--log", default=None, help="write targets, counts and rates per tick: FILE.npz")
    c.add_argument("--realtime", action="store_true",
                   help="paced: ask for the SCHED_FIFO real-time policy for the ticking thread (root or "
                        "CAP_SYS_NICE; otherwise it says so and runs at normal priority). Off by default")
    c.add_argument("--senses", default="off", help=SENSES_HELP)


def check_node_file(path: str, param: str, example: str) -> None:
    """A file a command writes (a node's ``--stats`` and ``--log`` when it stops, ``ros urdf
    --out``): `astrocpg.checks.check_file_to_write`, before it starts."""
    check_file_to_write(path, param, example)


def check_node_files(args: argparse.Namespace) -> None:
    """A node command's ``--stats`` and ``--log`` (`check_node_file`), those it has, and its
    ``--max-speed``, which only a lockstep run takes (as the launches refuse it paced)."""
    for name, example in (("stats", "cpg_stats.json"), ("log", "FILE.npz")):
        value = getattr(args, name, None)
        if value is not None:
            check_node_file(value, name, example)
    if getattr(args, "max_speed", None) is not None and getattr(args, "mode", "lockstep") != "lockstep":
        raise AstrocpgError(param="max_speed", value=args.max_speed, reason="applies to --mode lockstep only")


def add_sim_node_log(s: argparse.ArgumentParser) -> None:
    """Both simulator nodes' trajectory log."""
    s.add_argument("--log", default=None, help="write the trajectory per tick: FILE.npz (+ FILE.json)")


def add_terrain(p: argparse.ArgumentParser) -> None:
    p.add_argument("--terrain", default=None, metavar="SPEC",
                   help=f"the ground: {TERRAIN_FORMS} (default: flat; {doc('terrain')})")
    p.add_argument("--terrain-seed", type=terrain_seed, default=1, help="seed of a rough terrain (default 1)")


def add_launch_options(p: argparse.ArgumentParser, drive_help: str) -> None:
    """The flags of `astrocpg.ros.config.LaunchConfig` that ``_common`` of each CLI does not add."""
    p.add_argument("--seed", type=seed, default=1, help="seed of the controller's Poisson inputs")
    p.add_argument("--schedule", default="walk", help='input-rate schedule (default "walk")')
    p.add_argument("--drive", choices=("schedule", "none"), default="schedule", help=drive_help)
    p.add_argument("--out", default=None, help="folder for the nodes' logs, timing and ROS logs")
    p.add_argument("--senses", default="off", help=SENSES_HELP)
    p.add_argument("--obstacle", dest="obstacles", action="append", metavar="X,Y,R", help=OBSTACLE_HELP)


def add_rtf_options(r: argparse.ArgumentParser, ns_default: str) -> None:
    """The flags of `astrocpg ros rtf` and `astrocpg ros2 rtf` beside their isolation's."""
    r.add_argument("--ns", type=namespace, default=ns_default, help=f"topic namespace (default {ns_default})")
    r.add_argument("--duration", type=seconds, default=60.0, help="seconds of the paced run")
    r.add_argument("--seed", type=seed, default=1, help="seed of the controller's Poisson inputs")
    r.add_argument("--schedule", default="walk", help='input-rate schedule: "walk", "30", or "0:20,20:30,40:45"')
    r.add_argument("--out", required=True, help="output folder (summary.json, rtf.png)")
    r.add_argument("--lockstep-duration", type=float, default=10.0,
                   help="seconds of a lockstep run measuring the fastest sim/wall ratio (0: skip)")
