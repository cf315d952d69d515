"""The `astrocpg` command line: parse, call the library, save, map errors to flags and exit codes.

Every command is registered here, in `COMMANDS`, the one table of the CLI (ROS included;
`python -m astrocpg` is the same entry). Each register function adds one subcommand from
a module that imports nothing heavy, so ``--help`` and argument errors are answered at
once; the command's own module is imported when it runs.

Every check lives in the library and raises `AstrocpgError` naming the parameter in
library terms (``duration_s``); this module only renames it to the command's flag
(``--duration``, through `astrocpg.commandline.flag_names`) and prints one line with exit
status 2. The output folder is checked before any work starts, so a bad run leaves
nothing behind. A closed standard output (``astrocpg network | head -5``) ends the
command quietly, a full disk is one line (exit status 1), and Ctrl-C, SIGTERM or SIGHUP one
line too (exit status 128 + the signal).
"""

from __future__ import annotations

import argparse
import errno
import os
import signal
import sys
from pathlib import Path
from typing import Callable, Sequence

from .version import __version__
from .commandline import Parser, RefusedArgument, flag_names, subcommand_path
from .errors import AstrocpgError
from .stopsignals import stop_signals_raise
from .experiments import commands as experiments
from .ros import cli as ros
from .ros2 import cli as ros2

#: Every command, in the order `astrocpg --help` lists them: each function adds one
#: subparser (and its ``func``). A new command is one function and one row here.
COMMANDS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    *experiments.REGISTERS,
    ros.register,
    ros2.register,
)


def build_parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="astrocpg",
        description="Loihi 1 emulator, astrocyte-gated spiking CPG, MuJoCo hexapod, ROS 1 and ROS 2 interfaces.",
    )
    p.add_argument("--version", action="version", version=f"astrocpg {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for register in COMMANDS:
        register(sub)
    return p


def _quiet_stdout() -> None:
    """Standard output was closed by the reader: send whatever is still buffered nowhere,
    so that neither this command nor Python's exit prints a BrokenPipeError."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    finally:
        os.close(devnull)


#: What a command that resumes from its folder leaves there: with it, the folder's summary is
#: the command's own earlier one, updated; without it, another run's, replaced (and said so).
RESUME_FILES: dict[str, str] = {"sweep": "results.csv", "tune": "", "reproduce": "parts"}


#: The file that marks a run's results in its folder, where it is not summary.json: a
#: launch's folder holds its simulator node's summary (and the nodes' logs, ros_log/).
RESULT_FILES: dict[str, str] = {"astrocpg ros launch": "sim.json", "astrocpg ros2 launch": "sim.json"}


def resumes(name: str, args: argparse.Namespace, out: Path) -> bool:
    """Whether ``name`` (sweep, tune, reproduce) resumes from ``out``: its own results are there
    (a tune with a ``--storage`` of its own resumes from that store)."""
    command = name.split()[1] if len(name.split()) > 1 else ""
    if command not in RESUME_FILES:
        return False
    if command == "tune":
        from .experiments.tune.spec import STORE_FILE  # (the default store under --out)

        return bool(getattr(args, "storage", None)) or (out / STORE_FILE).exists()
    return (out / RESUME_FILES[command]).exists()


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    name = " ".join(["astrocpg", *subcommand_path(parser, argv)])
    try:
        try:
            args = parser.parse_args(argv)
        except RefusedArgument as refused:  # a value the library's check refused while parsing
            raise refused.error from None
        except SystemExit:  # --help, --version, argparse's errors: the text reaches the reader now
            sys.stdout.flush()
            raise
        earlier = None
        if getattr(args, "out", None) is not None:
            from .experiments.outdir import check_outdir

            earlier = check_outdir(args.out) / RESULT_FILES.get(name, "summary.json")
            earlier = earlier if earlier.is_file() and not resumes(name, args, earlier.parent) else None
        with stop_signals_raise(yields=True):  # SIGTERM, SIGHUP: one line, as Ctrl-C (below)
            rc = int(args.func(args) or 0)
        sys.stdout.flush()
        if earlier is not None and rc == 0:
            print(f"note: {str(earlier.parent)!r} held an earlier run's results: this run's files replaced them",
                  file=sys.stderr)
        return rc
    except AstrocpgError as e:
        print(f"{name}: error: {e.for_flags(flag_names(parser, argv))}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `astrocpg network | head -5`: the reader has all it wanted
        _quiet_stdout()
        return 141  # 128 + SIGPIPE, as a command killed by the signal reports
    except OSError as e:  # a full disk (`astrocpg network > /dev/full`): one line, not a traceback
        if e.errno not in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise
        if e.filename is None:  # standard output: what is still buffered would fail again at exit
            _quiet_stdout()
        where = "standard output" if e.filename is None else repr(str(e.filename))
        print(f"{name}: error: cannot write {where}: {e.strerror}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as e:  # Ctrl-C: one line, not a traceback (130 = 128 + SIGINT)
        # (a study's SIGTERM or SIGHUP arrives as its KeyboardInterrupt, which names the signal)
        signum = int(getattr(e, "signum", signal.SIGINT))
        how = "" if signum == signal.SIGINT else f" by {signal.Signals(signum).name}"
        print(f"{name}: interrupted{how}; files already written are kept "
              "(sweep, tune and reproduce resume from them)", file=sys.stderr)
        return 128 + signum


if __name__ == "__main__":
    sys.exit(main())
