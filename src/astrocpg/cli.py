"""The `astrocpg` command line: one subcommand per job, errors as one clear line."""

from __future__ import annotations

import argparse
import sys
from typing import Callable, Sequence

from .experiments.outdir import OutputError
from .loihi import NetworkError


def _cmd_emulate(a: argparse.Namespace) -> int:
    from .experiments.emulate import run_emulate

    path = run_emulate(a.network, a.steps, a.probe or [], a.out, plot=not a.no_plot)
    print(f"wrote {path} and {path.with_suffix('.png')}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="astrocpg",
        description="Loihi 1 emulator, astrocyte-gated spiking CPG, MuJoCo hexapod, ROS 1 interface.",
    )
    sub = p.add_subparsers(dest="command", required=True)

    e = sub.add_parser("emulate", help="run a TOML network and write its probes (CSV and PNG)")
    e.add_argument("network", help="network file (TOML; see docs/network-format.md)")
    e.add_argument("--steps", type=int, required=True, help="number of 1 ms steps")
    e.add_argument("--probe", action="append", help="NAME.u, NAME.v, NAME.spikes or NAME.flag; repeatable")
    e.add_argument("--out", required=True, help="output folder")
    e.add_argument("--no-plot", action="store_true", help="write the CSV only")
    e.set_defaults(func=_cmd_emulate)

    for register in _extra_commands():
        register(sub)
    return p


def _extra_commands() -> list[Callable[[argparse._SubParsersAction], None]]:
    """Subcommands of the higher layers (each module imports its heavy parts when run)."""
    from .experiments.commands import add_experiment_commands
    from .ros.cli import add_ros_subcommands  # imports no rospy until a ros command runs

    return [add_experiment_commands, add_ros_subcommands]


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (NetworkError, OutputError, ValueError) as e:
        print(f"astrocpg {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
