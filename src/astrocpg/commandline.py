"""What every command's parser shares: the parser class, lazily imported commands, flag names.

`astrocpg.cli` builds one parser from the registers of `astrocpg.experiments.commands` and
`astrocpg.ros.cli`; this leaf module (it imports only `astrocpg.checks` and
`astrocpg.errors`) holds the conventions they share, so that building the parser imports
no numpy, numba, MuJoCo or matplotlib:

- `Parser`: defaults shown in ``--help``; a word that starts with a minus and a digit
  (``--heading -0.5``, ``--target -0.3,0.8``, ``--obstacle -0.3,0.2,0.1``) is a value, not
  an unknown flag; an abbreviated flag is an unknown one; an error is one line.
- `rate`, `seconds` (`duration`), `seed`, `count`: argument types that apply the library's own checks
  (`astrocpg.checks`) while parsing, so a bad value is refused before any heavy import
  (the library checks again: the same function, one rule); `validated` does the same for
  specs (terrain, schedule, commands, faults) with the library's own parser.
- `parse_script`: a script's arguments (the examples') under the same rules: a refused
  value is one line naming the flag, exit status 2.
- `lazy`: a command's function named ``"module:function"``, imported when the command runs.
- `flag_names`: the library's parameter names (``duration_s``) mapped to the running
  command's flags (``--duration``), the one mapping every error message goes through.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from typing import Any, Callable, NoReturn, Sequence

from .checks import MAX_DURATION_S, MIN_DURATION_S, check_count, check_duration, check_rate, check_seed
from .errors import AstrocpgError

#: Library parameter names carry their unit; the flags do not (``duration_s`` -> ``--duration``).
UNIT_SUFFIXES = ("_s", "_hz", "_m", "_ms")
#: A word that starts with a minus and a digit (``-5``, ``-0.3,0.8``, ``-.5``, ``-1e-3``,
#: ``-5:10:5``, ``-1:stuck:LM_coxa``), or a negative infinity or NaN: a value, never a flag
#: (no flag starts so), which the option's own check then judges.
NEGATIVE_VALUE = re.compile(r"^-(?:\.?\d|(?:inf|infinity|nan)$)", re.IGNORECASE)

Command = Callable[[argparse.Namespace], "int | None"]


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: X)`` to an option's help, unless it has no default worth showing
    (None, False, an empty list) or its help already states one."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        d = action.default
        if (not action.option_strings or d is None or d is False or d == [] or d is argparse.SUPPRESS
                or "default" in text.lower()):
            return text
        shown = f"{d:g}" if isinstance(d, float) else str(d)
        shown = shown.replace("%", "%%")  # the help is %-formatted by argparse
        return f"{text} (default: {shown})" if text else f"(default: {shown})"


class Parser(argparse.ArgumentParser):
    """`argparse.ArgumentParser` with the project's conventions (subparsers inherit them)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        # an abbreviated flag (--dur for --duration) is an unknown one, not silently expanded:
        # a new flag would change what an old abbreviation means
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)
        # argparse takes "-0.3,0.8" for a flag; the README writes `--target -0.3,0.8`.
        self._negative_number_matcher = NEGATIVE_VALUE

    def error(self, message: str) -> NoReturn:
        """One line (the usage is one ``--help`` away), exit status 2. A missing subcommand is
        named by its choices, not by the parser's internal name for it (``ros_command``)."""
        for a in self._actions:
            if isinstance(a, argparse._SubParsersAction) and a.dest \
                    and message == f"the following arguments are required: {a.dest}":
                names = list(a.choices)
                message = f"a command is needed: {', '.join(names[:-1])} or {names[-1]}"
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

    def parse_args(self, args: Sequence[str] | None = None,  # type: ignore[override]
                   namespace: argparse.Namespace | None = None) -> argparse.Namespace:
        """As argparse's, but an unknown flag is reported by the (sub)command that was given
        it (``astrocpg walk: error: unrecognized arguments: --durration``)."""
        words = list(sys.argv[1:] if args is None else args)
        ns, extras = self.parse_known_args(words, namespace)
        if extras:
            p: argparse.ArgumentParser = self
            for w in subcommand_path(self, words):
                p = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction)).choices[w]
            p.error(f"unrecognized arguments: {' '.join(extras)}")
        return ns


class RefusedArgument(Exception):
    """A value the library's check refused while parsing; carries that `AstrocpgError`.

    Not a ValueError, so argparse lets it through (argparse would turn a ValueError into
    its own "invalid value" message): `astrocpg.cli` prints it like any library error,
    naming the flag and the value in one line."""

    def __init__(self, error: AstrocpgError) -> None:
        super().__init__(str(error))
        self.error = error


def checked(convert: Callable[[str], Any], check: Callable[..., Any], **kw: Any) -> Callable[[str], Any]:
    """An argparse ``type``: ``convert`` the text (a malformed number is argparse's error),
    then apply the library's own ``check`` to the value, before any heavy module is imported."""

    def parse(text: str) -> Any:
        value = convert(text)
        try:
            return check(value, **kw)
        except AstrocpgError as e:
            raise RefusedArgument(e) from None

    parse.__name__ = getattr(convert, "__name__", "value")
    return parse


def duration(max_s: float = MAX_DURATION_S, param: str = "duration_s") -> Callable[[str], float]:
    """A run's length in seconds, one tick (`MIN_DURATION_S`) to ``max_s``: the limits of the
    command's own check, so that the one line names the limit the command applies. ``param``:
    the library name the flag maps to (``duration_s`` -> ``--duration``, ``seconds`` -> ``--seconds``)."""
    return checked(float, check_duration, min_s=MIN_DURATION_S, max_s=max_s, param=param)


#: A Poisson rate in Hz; a run's length in seconds (a tick to a day); a seed (`astrocpg.checks`).
rate = checked(float, check_rate)
seconds = duration()
seed = checked(int, check_seed)


def count(param: str, hi: int | None = None, lo: int = 1) -> Callable[[str], int]:
    """A whole number in ``lo``..``hi`` for the library parameter ``param`` (trials, seeds,
    workers; NSGA-II's population from 2), the range the library's own check applies."""
    return checked(int, check_count, param=param, lo=lo, hi=hi)


def parse_script(parser: argparse.ArgumentParser, argv: Sequence[str] | None = None) -> argparse.Namespace:
    """A script's arguments (``examples/*.py``), parsed as a command's are: a value the
    library's check refuses (the types and actions above) is one line naming the flag and
    the value, exit status 2, as `astrocpg.cli.main` reports it for a command."""
    words = list(sys.argv[1:] if argv is None else argv)
    try:
        return parser.parse_args(words)
    except RefusedArgument as refused:
        parser.exit(2, f"{parser.prog}: error: {refused.error.for_flags(flag_names(parser, words))}\n")


def _resolve(target: str) -> Callable[..., Any]:
    module, _, name = target.partition(":")
    obj: Any = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def validated(target: str, append: bool = False, param: str | None = None) -> type[argparse.Action]:
    """An argparse ``action`` that checks the given text with the library's own parser
    ``"module:function"`` (``Terrain.parse``, ``parse_fault``) and keeps the text: a bad
    spec is refused while parsing, with the library's message. The parser is imported
    only when the option is given (never for its default, nor to build the parser).
    ``param``: the library parameter the refusal names, where the option's name is not the
    one the library's check uses (a script's ``--reflexes`` checked as ``senses``)."""
    base: type[argparse.Action] = argparse._AppendAction if append else argparse._StoreAction

    class Validated(base):  # type: ignore[misc, valid-type]
        def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                     option_string: str | None = None) -> None:
            try:
                _resolve(target)(values)
            except AstrocpgError as e:
                if param is not None and e.param != param and e.reason is not None:
                    e = AstrocpgError(param=param, value=values, reason=e.reason)
                raise RefusedArgument(e) from None
            super().__call__(parser, namespace, values, option_string)

    Validated.__name__ = f"validated[{target}]"
    return Validated


def lazy(target: str, checks: Sequence[tuple[str, Sequence[str]]] = ()) -> Command:
    """The command function ``"package.module:function"``, imported only when it runs.

    ``checks``: rules that join several flags (``--workers`` with ``--processes``), each a
    light library function ``"module:function"`` and the flags' dests it takes as keywords;
    they run first, so a bad combination is refused before the command's module is imported."""
    module, _, name = target.partition(":")

    def run(args: argparse.Namespace) -> int | None:
        for check, dests in checks:
            _resolve(check)(**{d: getattr(args, d) for d in dests})
        fn: Command = getattr(importlib.import_module(module), name)
        return fn(args)

    run.__qualname__ = run.__name__ = f"lazy[{target}]"
    return run


def subcommand_path(parser: argparse.ArgumentParser, argv: Sequence[str]) -> list[str]:
    """The (sub)command words ``argv`` selects: ``["ros", "launch"]``."""
    path: list[str] = []
    p: argparse.ArgumentParser | None = parser
    while p is not None:
        nxt = None
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for w in argv:
                    if w in action.choices:
                        path.append(w)
                        nxt = action.choices[w]
                        break
        p = nxt
    return path


def flag_names(parser: argparse.ArgumentParser, argv: Sequence[str]) -> dict[str, str]:
    """Library parameter name -> the flag of the command that ``argv`` runs.

    ``duration_s``, ``duration`` -> ``--duration``; ``ros_ip`` -> ``--ros-ip``; a positional
    argument ``network`` -> ``NETWORK``.
    """
    flags: dict[str, str] = {}
    p: argparse.ArgumentParser | None = parser
    words = list(argv)
    while p is not None:
        nxt = None
        for action in p._actions:
            if isinstance(action, argparse._SubParsersAction):
                for w in words:
                    if w in action.choices:
                        nxt = action.choices[w]
                        break
            elif action.option_strings:
                flag = max(action.option_strings, key=len)
                for name in (action.dest, *(action.dest + u for u in UNIT_SUFFIXES)):
                    flags[name] = flag
            elif action.dest not in ("help",):
                flags[action.dest] = action.dest.upper()
        p = nxt
    return flags
