"""`astrocpg ros2 cpg|sim|launch|rtf`: registered by `astrocpg.cli` through
`register(subparsers)`, beside `astrocpg ros ...` (ROS 1), with the same flags
where they mean the same. Nothing here imports rclpy: a node command re-executes itself
in the ROS 2 environment (`astrocpg.ros2.env`) after its arguments are checked. Building
the parsers imports no numpy, MuJoCo or ROS library."""

from __future__ import annotations

import argparse
import sys

from ..defaults import ROS_INITIAL_RATE_HZ as DEFAULT_INITIAL_RATE_HZ
from ..defaults import ROS_NS as DEFAULT_NS
from ..defaults import ROS_STARTUP_GRACE_S as STARTUP_GRACE_S
from ..docpages import doc
from ..ros.options import (OBSTACLE_HELP, add_cpg_node_options, add_launch_options, add_rtf_options,
                           add_sim_node_log, add_terrain, check_node_files, guard, launch_command, namespace, node_name,
                           rtf_command)

NODE_COMMANDS = ("cpg", "sim")


def _guard(fn):
    """Checks every argument before ``fn`` starts anything (`astrocpg.ros.options.guard`)."""
    return guard(fn, check_args)


def _positive(value: float, param: str) -> None:
    import math

    from ..errors import AstrocpgError

    if not math.isfinite(value) or value <= 0:
        raise AstrocpgError(param=param, value=value, reason="must be a positive, finite number")


def check_args(args: argparse.Namespace) -> None:
    """Every argument, before anything starts (one line naming the flag, exit status 2)."""
    from ..checks import MIN_DURATION_S, check_duration, check_rate, check_seed
    from ..cpg.commands import check_gait
    from ..errors import AstrocpgError
    from ..ros.protocol import RateSchedule
    from .env import check_discovery, check_domain_id

    node = args.ros2_command in NODE_COMMANDS
    check_node_files(args)
    if node and args.duration != 0:
        from ..ros.cli import UNTIL_STOPPED_LIMITS

        try:
            check_duration(args.duration, min_s=MIN_DURATION_S)
        except AstrocpgError as e:
            raise AstrocpgError(param="duration_s", value=args.duration,
                                reason="must be 0 (until stopped) or a positive, finite number of seconds "
                                       f"({UNTIL_STOPPED_LIMITS})") from e
    elif not node and hasattr(args, "duration"):
        check_duration(args.duration, min_s=MIN_DURATION_S)
    if getattr(args, "domain_id", None) is not None:
        check_domain_id(args.domain_id)
    if getattr(args, "discovery", None) is not None:
        check_discovery(args.discovery)
    if getattr(args, "terrain", None) is not None:
        from ..robot.terrain import Terrain

        Terrain.parse(args.terrain)
    if hasattr(args, "terrain_seed"):
        check_seed(args.terrain_seed, param="terrain_seed")
    for name in ("timeout", "startup_timeout", "hold", "max_speed"):
        v = getattr(args, name, None)
        if v is not None:
            _positive(v, name)
    if getattr(args, "initial_rate", None) is not None:
        check_rate(args.initial_rate, param="initial_rate")
    if getattr(args, "seed", None) is not None:
        check_seed(args.seed)
    if getattr(args, "gait", None) is not None:
        check_gait(args.gait)
    if getattr(args, "schedule", None) is not None:
        RateSchedule.from_spec(args.schedule, args.duration or 60.0)
    if getattr(args, "params", None):
        from ..cpg.params import load_params

        load_params(args.params)
    if getattr(args, "senses", "off") not in (None, "off"):  # (the default imports nothing)
        from ..cpg.senses import SensesConfig

        SensesConfig.parse(args.senses)
    if getattr(args, "obstacle", None):
        from ..robot.obstacles import parse_obstacles

        parse_obstacles(args.obstacle, getattr(args, "terrain", None))


def _node(kind: str):
    def run(args: argparse.Namespace) -> int:
        from .env import reexec_if_needed

        reexec_if_needed()
        if kind == "cpg":
            from .cpg_node import main
        else:
            from .sim_node import main
        return main(args)
    return run


def _common(p: argparse.ArgumentParser, duration_default: float) -> None:
    p.add_argument("--ns", type=namespace, default=DEFAULT_NS, help=f"topic namespace (default {DEFAULT_NS})")
    p.add_argument("--mode", choices=("paced", "lockstep"), default="paced",
                   help="paced: wall clock at 100 Hz; lockstep: simulated time (/clock), exact")
    p.add_argument("--duration", type=float, default=duration_default,
                   help="seconds of simulated time (0: until stopped)")


def _startup(p: argparse.ArgumentParser, peer: str) -> None:
    p.add_argument("--timeout", type=float, default=10.0,
                   help=f"lockstep: seconds to wait for {peer}'s next tick before stopping (exit status 3)")
    p.add_argument("--startup-timeout", type=float, default=STARTUP_GRACE_S,
                   help=f"lockstep: seconds for {peer} to match and send its first tick (exit status 4)")


def _wait_for(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wait-for", action="append", default=None, metavar="NODE", type=node_name,
                   help="before tick 0, wait (up to 10 s) for this node to join the graph and match, e.g. a "
                        "recorder (repeatable)")


def _cpg_options(p: argparse.ArgumentParser, seed: bool = True) -> None:
    if seed:
        p.add_argument("--seed", type=int, default=1, help="seed of the controller's Poisson inputs (parameter seed)")
    p.add_argument("--params", default=None, metavar="FILE",
                   help="a parameter set: a TOML file or a shipped version (the node's parameter params; default: "
                        "the package's)")
    p.add_argument("--gait", default="tripod", help="tripod, tetrapod, wave or auto (parameter gait; also at run time)")


def _isolation(p: argparse.ArgumentParser) -> None:
    p.add_argument("--domain-id", type=int, default=None, metavar="N",
                   help="ROS_DOMAIN_ID of the run's graph (0..101; default: ROS_DOMAIN_ID, else 0)")
    p.add_argument("--discovery", default="localhost", choices=("localhost", "subnet", "off"),
                   help="ROS_AUTOMATIC_DISCOVERY_RANGE: localhost (default, loopback only), subnet, off")
    p.add_argument("--realtime", action="store_true",
                   help="the CPG node's ticking thread asks for SCHED_FIFO (root or CAP_SYS_NICE); off by default")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Register `ros2` and its subcommands on an argparse subparsers object."""
    ros2 = subparsers.add_parser("ros2", help="ROS 2 (Jazzy): cpg and sim (the nodes), launch (--live: a live view "
                                              f"in Foxglove), rtf ({doc('ros2')})")
    sub = ros2.add_subparsers(dest="ros2_command", required=True)

    c = sub.add_parser("cpg", help="the CPG as a ROS 2 node (rate, cmd_vel, gait, goal in; joint commands out)")
    _common(c, 0.0)
    _cpg_options(c)
    c.add_argument("--initial-rate", type=float, default=DEFAULT_INITIAL_RATE_HZ,
                   help="rate (Hz) held until one arrives (parameter input_rate; default %(default)s)")
    _startup(c, "the simulator")
    add_cpg_node_options(c)
    _wait_for(c)
    c.set_defaults(func=_guard(_node("cpg")))

    s = sub.add_parser("sim", help="the MuJoCo hexapod as a ROS 2 node (commands in; joint states, odom, TF out)")
    _common(s, 0.0)
    _startup(s, "the CPG node")
    s.add_argument("--hold", type=float, default=0.5, help="paced: seconds without a command before it says it holds")
    add_sim_node_log(s)
    s.add_argument("--max-speed", type=float, default=None, metavar="X",
                   help="lockstep: at most X times real time (the trajectory is the same)")
    add_terrain(s)
    _wait_for(s)
    s.add_argument("--obstacle", action="append", metavar="X,Y,R", help=OBSTACLE_HELP)
    s.set_defaults(func=_guard(_node("sim")))

    la = sub.add_parser("launch", help="the cpg and sim nodes and the walk protocol, discovery on loopback, "
                                       "in the domain --domain-id")
    _common(la, 60.0)
    add_launch_options(la, "schedule (default): the CPG node follows --schedule; none: the robot stands until an "
                           "outside node publishes <ns>/cmd_vel, <ns>/goal, <ns>/gait or <ns>/input_rate")
    _cpg_options(la, seed=False)
    la.add_argument("--record", default=None, metavar="FILE.mcap",
                    help="record the live ROS 2 graph: a rosbag2 directory FILE/ with MCAP storage (FILE without "
                         "an extension: that directory; any other extension is refused; a relative FILE is taken from "
                         "the current folder, not from --out)")
    la.add_argument("--max-speed", type=float, default=None, metavar="X",
                    help="lockstep: at most X times real time")
    la.add_argument("--live", action="store_true",
                    help=f"serve the run over the Foxglove WebSocket protocol ({doc('ros2')})")
    la.add_argument("--live-host", default=None, metavar="IP",
                    help="the live view's address, with --live (default: 127.0.0.1, loopback)")
    la.add_argument("--live-port", type=int, default=None, help="the live view's port, with --live (default: 8765)")
    _isolation(la)
    add_terrain(la)
    la.set_defaults(func=guard(launch_command("astrocpg.ros2.config:Ros2Launch", "astrocpg.ros2.launch:main"),
                               check=_live_flags))

    r = sub.add_parser("rtf", help="the real-time figure (Fig. 7) over ROS 2: iteration times, misses, RTF")
    add_rtf_options(r, DEFAULT_NS)
    _isolation(r)
    r.set_defaults(func=guard(rtf_command("astrocpg.ros2.config:Ros2Launch", "astrocpg.ros2.rtf:main")))


def _live_flags(args: argparse.Namespace) -> None:
    from .config import check_live_flags

    check_live_flags(args)


def node_parser() -> argparse.ArgumentParser:
    """The parser of `python -m astrocpg.ros2` (a launch's nodes): the command line's own
    conventions (`astrocpg.commandline.Parser`), so that what ``astrocpg ros2 launch`` takes
    (``--obstacle -0.3,0.2,0.1``) its nodes take too."""
    from ..commandline import Parser

    p = Parser(prog="astrocpg")
    register(p.add_subparsers(dest="command", required=True))
    return p


def main(argv=None) -> int:
    """`python -m astrocpg.ros2 ...`, how a launch starts its nodes. A SIGINT that arrives
    before a node has installed its own handler (its launcher stopping it while it still
    loads rclpy) ends it quietly with 130, not with a KeyboardInterrupt traceback."""
    args = node_parser().parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        return 130  # 128 + SIGINT


if __name__ == "__main__":
    sys.exit(main())
