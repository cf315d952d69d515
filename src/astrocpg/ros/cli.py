"""`astrocpg ros cpg|sim|drive|launch|urdf|rtf`: the parsers, registered by `astrocpg.cli`
through `register(subparsers)`. Building them imports no rospy, numpy or MuJoCo: each
command's module is imported when it runs. Errors are `AstrocpgError`s, which
`astrocpg.cli` prints as one line naming the flag (exit status 2)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any, Callable

from ..checks import MAX_DURATION_S, MIN_DURATION_S, check_duration, check_rate
from ..commandline import checked, seconds, seed, validated
from ..defaults import ROS_INITIAL_RATE_HZ as DEFAULT_INITIAL_RATE_HZ
from ..defaults import ROS_NS as DEFAULT_NS
from ..defaults import ROS_STARTUP_GRACE_S as STARTUP_GRACE_S
from ..docpages import doc
from ..errors import AstrocpgError
from .options import (OBSTACLE_HELP, add_cpg_node_options, add_launch_options, add_rtf_options, add_sim_node_log,
                      add_terrain, check_node_file, check_node_files, guard, launch_command, namespace,
                      rtf_command)


def _guard(fn: Callable[[argparse.Namespace], Any]) -> Callable[[argparse.Namespace], int]:
    """Checks the arguments every ROS command shares before ``fn`` starts anything
    (`astrocpg.ros.options.guard`)."""
    return guard(fn, _check_common)


#: The run's lengths a node's --duration takes besides 0 (those of `astrocpg.commandline.seconds`).
UNTIL_STOPPED_LIMITS = f"{MIN_DURATION_S:g}..{MAX_DURATION_S:g} s"


def _until_stopped(value: float) -> float:
    """A node's --duration: 0 (until stopped) or a run's length (`astrocpg.checks.check_duration`)."""
    if value == 0:
        return 0.0
    try:
        return check_duration(value, min_s=MIN_DURATION_S)
    except AstrocpgError as e:
        raise AstrocpgError(param="duration_s", value=value, reason="must be 0 (until stopped) or a positive, "
                                                                    f"finite number of seconds ({UNTIL_STOPPED_LIMITS})"
                            ) from e


def _positive(value: float, param: str) -> float:
    if not math.isfinite(value) or value <= 0:
        raise AstrocpgError(param=param, value=value, reason="must be a positive, finite number")
    return value


#: Argument types: each value checked while parsing, before rospy, numpy or MuJoCo load.
node_seconds = checked(float, _until_stopped)
initial_rate = checked(float, check_rate, param="initial_rate")


def positive(param: str) -> Callable[[str], float]:
    return checked(float, _positive, param=param)


def _check_common(args: argparse.Namespace) -> None:
    """What the argument types of a node or tool command cannot check, before anything
    starts: the files a node writes when it stops, --ros-ip an IP address (it then applies
    to this process's nodes), the terrain, the schedule. (`launch` and `rtf` check every
    flag in their config.)"""
    check_node_files(args)
    if hasattr(args, "ros_ip"):
        from .master import choose_ros_ip

        choose_ros_ip(args.ros_ip)
    if getattr(args, "terrain", None) is not None:
        from astrocpg.robot.terrain import Terrain

        Terrain.parse(args.terrain)
    if getattr(args, "senses", "off") not in (None, "off"):  # (the default imports nothing)
        from astrocpg.cpg.senses import SensesConfig

        SensesConfig.parse(args.senses)
    if getattr(args, "obstacle", None):
        from astrocpg.robot.obstacles import parse_obstacles

        parse_obstacles(args.obstacle, getattr(args, "terrain", None))
    if args.ros_command in ("cpg", "sim", "drive") and getattr(args, "schedule", None) is not None:
        from .protocol import RateSchedule

        RateSchedule.from_spec(args.schedule, args.duration or 60.0)


def _cpg(args):
    from .cpg_node import main

    return main(args)


def _sim(args):
    from .sim_node import main

    return main(args)


def _drive(args):
    from .driver import main

    return main(args)


def _check_urdf_out(out: str) -> None:
    """``--out FILE`` could be written: not a folder, under folders (or nothing) only, writable."""
    check_node_file(out, "urdf_out", "hexapod.urdf")


def _urdf(args):
    """Standard output, or --out FILE: a write that fails is one line naming --out (exit 2),
    any earlier file kept; a file replaced is said, as every command's note says it."""
    from pathlib import Path

    from astrocpg.robot.urdf import generate_urdf, write_urdf

    if args.urdf_out in (None, "-"):
        sys.stdout.write(generate_urdf())
        return 0
    out = args.urdf_out
    _check_urdf_out(out)
    earlier = Path(out).is_file()
    try:
        wrote = write_urdf(out)
    except OSError as e:
        kept = "; the earlier file is kept" if earlier else ""
        raise AstrocpgError(param="urdf_out", value=out,
                            reason=f"could not be written: {e.strerror or e}{kept}") from None
    print(f"[urdf] wrote {wrote}")
    if earlier:
        sys.stdout.flush()
        print(f"note: {out!r} held an earlier file: this run's URDF replaced it", file=sys.stderr)
    return 0


def _common(p: argparse.ArgumentParser, duration_default: float) -> None:
    p.add_argument("--ns", type=namespace, default=DEFAULT_NS, help="topic namespace")
    p.add_argument("--mode", choices=("paced", "lockstep"), default="paced",
                   help="paced: wall clock at 100 Hz; lockstep: simulated time, exact")
    p.add_argument("--duration", type=node_seconds if duration_default == 0 else seconds, default=duration_default,
                   help="seconds of simulated time" + (" (0: until stopped)" if duration_default == 0 else ""))
    p.add_argument("--ros-ip", default=None, metavar="IP",
                   help="address the nodes bind to and advertise (default 127.0.0.1, whatever ROS_IP says)")


def _startup(p: argparse.ArgumentParser, peer: str) -> None:
    p.add_argument("--startup-timeout", type=positive("startup_timeout"), default=STARTUP_GRACE_S,
                   help=f"lockstep: seconds for {peer} to connect and send its first tick before "
                        "stopping with exit status 4")


def _isolation(p: argparse.ArgumentParser, ros_ip: bool = True) -> None:
    p.add_argument("--master", default=None, metavar="URI",
                   help="use the ROS master at URI (default: start a roscore of its own on loopback, "
                        "never one it finds running)")
    if ros_ip:
        p.add_argument("--ros-ip", default=None, metavar="IP",
                       help="address the master and nodes bind to (default 127.0.0.1, whatever ROS_IP says)")
    p.add_argument("--realtime", action="store_true",
                   help="the CPG node's ticking thread asks for SCHED_FIFO (root or CAP_SYS_NICE); off by default")


def _add_drive(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    d = sub.add_parser("drive", help="publish an input-rate schedule on <ns>/input_rate (wall clock, from the "
                                     "moment the first subscriber, the CPG node, connects)")
    d.add_argument("--ns", type=namespace, default=DEFAULT_NS, help="topic namespace")
    d.add_argument("--schedule", default="walk", help='"walk", "30", or "0:20,20:30,40:45"')
    d.add_argument("--duration", type=node_seconds, default=60.0,
                   help="seconds after the first subscriber connects; until then it waits (0: until stopped)")
    d.add_argument("--ros-ip", default=None, metavar="IP",
                   help="address the node binds to and advertises (default 127.0.0.1, whatever ROS_IP says)")
    return d


def register(subparsers: argparse._SubParsersAction) -> None:
    """Register `ros` and its subcommands on the `astrocpg` parser's subparsers."""
    ros = subparsers.add_parser("ros", help=f"ROS 1: cpg and sim (the nodes), drive, launch, urdf, rtf ({doc('ros')})")
    sub = ros.add_subparsers(dest="ros_command", required=True)

    c = sub.add_parser("cpg", help="the CPG as a ROS node (input rate in, joint commands out)")
    _common(c, 0.0)
    c.add_argument("--seed", type=seed, default=1, help="seed of the controller's Poisson inputs")
    c.add_argument("--params", default=None, metavar="FILE", action=validated("astrocpg.cpg.params:load_params"),
                   help="a parameter set: a TOML file or a shipped version (default: the package's)")
    c.add_argument("--initial-rate", type=initial_rate, default=DEFAULT_INITIAL_RATE_HZ,
                   help="rate (Hz) held until one arrives")
    c.add_argument("--timeout", type=positive("timeout"), default=10.0,
                   help="lockstep: seconds to wait for the simulator's next tick before stopping")
    _startup(c, "the simulator")
    add_cpg_node_options(c)
    c.set_defaults(func=_guard(_cpg))

    s = sub.add_parser("sim", help="the MuJoCo hexapod as a ROS node (commands in, joint states out)")
    _common(s, 0.0)
    s.add_argument("--timeout", type=positive("timeout"), default=10.0,
                   help="lockstep: seconds to wait for the next command before stopping")
    _startup(s, "the CPG node")
    s.add_argument("--hold", type=positive("hold"), default=0.5,
                   help="paced: seconds without a command before it logs that it holds")
    add_sim_node_log(s)
    s.add_argument("--max-speed", type=positive("max_speed"), default=None, metavar="X",
                   help="lockstep: at most X times real time (to watch a run; the trajectory is the same)")
    s.add_argument("--command-tf", action="store_true",
                   help="also publish base_link -> command/base_link on /tf_static (RViz's ghost of the "
                        "commanded pose)")
    add_terrain(s)
    s.add_argument("--obstacle", action="append", metavar="X,Y,R", help=OBSTACLE_HELP)
    s.set_defaults(func=_guard(_sim))

    _add_drive(sub).set_defaults(func=_guard(_drive))

    la = sub.add_parser("launch", help="roscore (unless one runs), the cpg and sim nodes and the walk protocol")
    _common(la, 60.0)
    add_launch_options(la, "schedule (default): a drive node publishes --schedule; none: no built-in input, "
                           "the robot stands until an outside node publishes <ns>/cmd_vel (geometry_msgs/Twist), "
                           "<ns>/gait (std_msgs/String) or <ns>/input_rate")
    la.add_argument("--record", default=None, metavar="FILE",
                    help="record the run: FILE.bag a ROS 1 bag (rosbag record), FILE.mcap a ROS 2 bag "
                         "(rosbag2 directory FILE/ with MCAP storage); any other extension is refused; a relative FILE "
                         f"is taken from the current folder, not from --out (bag names: {doc('ros')})")
    la.add_argument("--format", default=None, choices=("ros1", "ros2"),
                    help="the format of a --record FILE without an extension (ros2: the rosbag2 directory FILE/; "
                         "a ROS 1 bag is always FILE.bag); an extension must agree with it")
    _isolation(la, ros_ip=False)
    add_terrain(la)
    la.add_argument("--rviz", action="store_true",
                    help="open RViz with the shipped configuration (robot model, TF, odometry trail, the "
                         "commanded pose); needs DISPLAY")
    la.add_argument("--rviz-linger", type=float, default=None, metavar="S",
                    help="with --rviz: close RViz S seconds after the run (default: when you close it)")
    la.add_argument("--max-speed", type=float, default=None, metavar="X",
                    help="lockstep: at most X times real time (e.g. 1 to watch it in RViz)")
    la.set_defaults(func=guard(launch_command("astrocpg.ros.config:Ros1Launch", "astrocpg.ros.launch:main")))

    u = sub.add_parser("urdf", help="write the robot's URDF, generated from the MuJoCo model")
    u.add_argument("--out", dest="urdf_out", default=None, metavar="FILE",
                   help="output file (default: standard output)")
    u.set_defaults(func=_guard(_urdf))

    r = sub.add_parser("rtf", help="the real-time figure (Fig. 7): iteration times, misses, RTF")
    add_rtf_options(r, DEFAULT_NS)
    _isolation(r)
    r.set_defaults(func=guard(rtf_command("astrocpg.ros.config:Ros1Launch", "astrocpg.ros.rtf:main")))

