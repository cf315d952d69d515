"""A study's inputs from the user's words: the grid's axes, rates, gaits, terrains, where trials run.

Pure Python (it imports only the library's light checks and spec parsers), so the command
line refuses a bad ``--rates``, ``--param``, ``--gait``, ``--terrain``, ``--senses`` or a bad choice of
``--processes`` / ``--workers`` / ``--scheduler`` while it parses, before numpy, the
simulators or Dask are imported. The studies package (`astrocpg.experiments.study`), the
sweep and the tune use these same functions: one rule each.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

from ..checks import MAX_RATES, MAX_TRIALS, MAX_WORKERS, check_rate
from ..errors import AstrocpgError

#: The inputs of a study that are not dotted keys of the parameter set.
PLAIN_AXES = ("rate_hz", "gait", "terrain", "senses")


@dataclass(frozen=True)
class Axis:
    """One input of the grid: a name (``rate_hz``, ``gait``, or a dotted parameter key) and its values."""

    name: str
    values: tuple[Any, ...]
    #: The spec as the user wrote it (``motor.coxa_delay=2:10:2``), for error messages.
    text: str | None = field(default=None, compare=False, repr=False)


class TooManyValues(AstrocpgError):
    """A grid axis that lists more values than a study could run (`MAX_TRIALS`)."""


class RepeatedValue(AstrocpgError):
    """A grid axis that lists a value twice (its cells would run the same walks twice)."""


def _check_distinct(values: Sequence[Any], param: str, text: Any, unit: str = "",
                    written: Sequence[str] | None = None) -> None:
    """No value twice (``30,30``; ``20,20.0``), refused naming the first repeated one (and,
    when ``written`` differs from the value, how it was written: ``elevator+posture+heading is on``)."""
    seen: dict[Any, int] = {}
    for i, v in enumerate(values):
        if v in seen:
            shown = f"{v:g}" if isinstance(v, float) else str(v)
            also = [w for w in (written[seen[v]], written[i]) if w != shown] if written is not None else []
            note = f" ({' and '.join(also)} {'is' if len(also) == 1 else 'are'} {shown})" if also else ""
            raise RepeatedValue(param=param, value=text, reason=f"names {shown}{unit} twice{note}: each value once")
        seen[v] = i


def parse_values(text: str, what: str) -> tuple[Any, ...]:
    """``LO:HI:STEP`` (HI included; integers stay integers), or ``a,b,c`` (numbers or names).

    A range of more than `MAX_TRIALS` values is refused before it is listed (``0:1e9:1e-9``
    would not fit in memory), as no study could run one walk per value."""
    text = text.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            if all(_is_int(p) for p in parts):
                lo, hi, st = (int(p) for p in parts)
                if st <= 0 or hi < lo:
                    raise ValueError
                _check_grid_length((hi - lo) // st + 1, what, text)  # (len(range) overflows past 2**63)
                return tuple(range(lo, hi + 1, st))
            a, b, s = (float(p) for p in parts)
            if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(s)) or s <= 0 or b < a:
                raise ValueError
            span = (b - a) / s  # inf when HI - LO overflows a float: more values than any grid
            n = int(math.floor(span + 1e-9)) + 1 if math.isfinite(span) else None
            _check_grid_length(n, what, text)
            assert n is not None
            return tuple(float(round(a + k * s, 9)) for k in range(n))
        items = [x.strip() for x in text.split(",")]
        if not items or any(not x for x in items):
            raise ValueError
        out = tuple(_number_or_name(x) for x in items)
        _check_distinct(out, what, text, " Hz" if what == "rates" else "")
        return out
    except (TooManyValues, RepeatedValue):
        raise
    except ValueError:
        raise AstrocpgError(param=what, value=text,
                            reason="expected LO:HI:STEP (HI >= LO, STEP > 0) or a list a,b,...") from None


def _check_grid_length(n: int | None, what: str, text: Any) -> None:
    """At most `MAX_RATES` rates, or `MAX_TRIALS` values of any other axis (``n`` None: too
    many to count)."""
    many = "more than 10^12" if n is None or n > 10**12 else f"{n:,}"
    if what == "rates" and (n is None or n > MAX_RATES):
        raise TooManyValues(param=what, value=text, reason=f"lists {many} rates: a grid holds at most {MAX_RATES} "
                                                           "(every 5 Hz over 0..1000 Hz)")
    if n is None or n > MAX_TRIALS:
        raise TooManyValues(param=what, value=text,
                            reason=f"lists {many} values: a grid axis holds at most {MAX_TRIALS:,}")


def _is_int(s: str) -> bool:
    try:
        int(s)
        return True
    except ValueError:
        return False


def _number_or_name(s: str) -> Any:
    if _is_int(s):
        return int(s)
    try:
        x = float(s)
    except ValueError:
        return s
    if not math.isfinite(x):
        raise ValueError
    return x


def parse_param(text: str) -> Axis:
    """``KEY=LO:HI:STEP`` or ``KEY=a,b,c`` -> an Axis (the key is checked against the set later)."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise AstrocpgError(param="param", value=text, reason="expected KEY=LO:HI:STEP, e.g. motor.coxa_delay=2:10:2")
    try:
        return Axis(key, parse_values(values, "param"), text=text)
    except (TooManyValues, RepeatedValue) as e:
        raise type(e)(param="param", value=text, reason=e.reason) from None
    except AstrocpgError:
        raise AstrocpgError(param="param", value=text,
                            reason="expected KEY=LO:HI:STEP (HI >= LO, STEP > 0) or KEY=a,b,...") from None


def check_axis_name(name: str) -> None:
    """A swept input is a dotted key of the set (``motor.coxa_delay``) or one of `PLAIN_AXES`."""
    if "." not in name and name not in PLAIN_AXES:
        raise AstrocpgError(param="param", value=name,
                            reason="is not a parameter of the set (a dotted key such as motor.coxa_delay)")


def parse_swept_param(text: str) -> Axis:
    """`parse_param` and `check_axis_name`: what a sweep's ``--param`` must pass before its values are tried."""
    axis = parse_param(text)
    check_axis_name(axis.name)
    return axis


def parse_rates(text: str | list[float] | tuple[float, ...]) -> list[float]:
    """``"20:50:5"`` (start:stop:step, stop included), ``"20,30,45"``, or a list of rates."""
    values: Sequence[Any] = list(text) if isinstance(text, (list, tuple)) else parse_values(str(text), "rates")
    if not values:
        raise AstrocpgError(param="rates", value=text, reason="names no rate")
    _check_grid_length(len(values), "rates", text)
    for v in values:
        if isinstance(v, str):
            raise AstrocpgError(param="rates", value=text, reason="must be numbers of Hz")
    rates = []
    for r in values:
        try:
            rates.append(check_rate(r, "rates"))
        except AstrocpgError as e:  # the list as written, naming the rate that is refused
            shown = f"{r:g}" if isinstance(r, float) else str(r)
            raise AstrocpgError(param="rates", value=text, reason=f"names {shown}, which {e.reason}") from None
    _check_distinct(rates, "rates", text, " Hz")
    return rates


def _list_items(text: str | Sequence[str], param: str, what: str) -> list[str]:
    """``"a,b"`` (or a list) -> its stripped items; an empty one is refused, naming ``param``."""
    items = [t.strip() for t in text.split(",")] if isinstance(text, str) else [str(t).strip() for t in text]
    if not items or any(not t for t in items):
        raise AstrocpgError(param=param, value=text, reason=f"names no {what}")
    return items


def _each(items: list[str], parse: Any, param: str, text: Any) -> tuple[str, ...]:
    """Each item through its own parser; a refusal shows the list as written (``tripod,WAVE``)
    and names the item, and an item given twice (as written or canonically) is refused."""
    out = []
    for t in items:
        try:
            out.append(parse(t))
        except AstrocpgError as e:
            if len(items) == 1 or e.reason is None:
                raise
            said = repr(t) in e.reason  # ("names no reflex 'bogus'"): the reason names the item already
            raise AstrocpgError(param=param, value=text,
                                reason=e.reason if said else f"names {t!r}, which {e.reason}") from None
    _check_distinct(out, param, text, written=items)
    return tuple(out)


def parse_gaits(text: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """``"tripod,wave"`` (or a list) -> checked gait names; None = the paper's network, no gait column."""
    if text is None:
        return None
    from ..cpg.commands import check_gait

    return _each(_list_items(text, "gait", "gait"), check_gait, "gait", text)


def parse_terrains(text: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """``"flat,rough:15"`` (or a list) -> checked terrain specs; None = flat, no terrain column."""
    if text is None:
        return None
    from ..robot.terrain import Terrain

    return _each(_list_items(text, "terrain", "terrain"), lambda t: str(Terrain.parse(t)), "terrain", text)


def parse_senses(text: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """``"off,on"`` (or a list) -> the senses of a study's axis, each as the walk's ``--senses``
    takes it (off, on, all, or reflexes joined by ``+``: ``elevator+heading``, as a grid value
    holds no comma); None = off, no senses column. Each value is written canonically."""
    if text is None:
        return None
    from ..cpg.senses import SensesConfig

    def one(t: str) -> str:
        try:
            return str(SensesConfig.parse(t.replace("+", ","))).replace(",", "+")
        except AstrocpgError as e:  # the value as written (elevator+elevator), not as the walk's list
            if e.reason is None or e.value != t.replace("+", ","):
                raise
            raise AstrocpgError(param="senses", value=t, reason=e.reason) from None

    items = _list_items(text, "senses", "senses (off, on, all or e.g. elevator+heading)")
    return _each(items, one, "senses", text)


#: Addresses a Dask scheduler can be given.
SCHEDULER_PROTOCOLS = ("tcp://", "tls://", "ucx://", "inproc://")


def check_placement(processes: int | None = None, workers: int | None = None, scheduler: str | None = None) -> None:
    """At most one of ``processes``, ``workers``, ``scheduler``; counts >= 1; a scheduler address."""
    chosen = {"processes": processes, "workers": workers, "scheduler": scheduler}
    given = [n for n, v in chosen.items() if v is not None]
    if len(given) > 1:
        raise AstrocpgError(param=given[-1], value=chosen[given[-1]],
                            reason=f"cannot be combined with {given[0]}: choose one",
                            mentions=tuple(chosen))
    for name, v in (("processes", processes), ("workers", workers)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_WORKERS):
            raise AstrocpgError(param=name, value=v, reason=f"must be an integer 1..{MAX_WORKERS}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.startswith(SCHEDULER_PROTOCOLS)
                                      and len(scheduler) > 6):
        raise AstrocpgError(param="scheduler", value=scheduler, reason="must be an address like tcp://HOST:PORT")


def check_planned(walks_per_trial: int, trials: int, what: str = "grid cells", param: str = "trials") -> None:
    """A study of ``trials`` trials (or seeds) of ``walks_per_trial`` walks each plans at most
    `MAX_TRIALS` walks (the rule of ``--trials`` applied to the whole study); refused naming
    ``param``."""
    total = walks_per_trial * trials
    if total > MAX_TRIALS:
        raise AstrocpgError(param=param, value=trials,
                            reason=f"gives {total:,} walks ({walks_per_trial:,} {what} x {trials:,} {param}): a study "
                                   f"runs at most {MAX_TRIALS:,}")


def _count_items(text: str | Sequence[Any] | None) -> int:
    if text is None:
        return 1
    return len(text.split(",")) if isinstance(text, str) else len(text)


def check_sweep_size(rates: Any, trials: int, param: Sequence[str] = (), terrain: Any = None, gait: Any = None,
                     senses: Any = None) -> None:
    """The command line's sweep plans at most `MAX_TRIALS` walks (checked before the studies
    are imported; `sweep` checks its grid again with `check_planned`)."""
    cells = len(parse_rates(rates)) * _count_items(terrain) * _count_items(gait) * _count_items(senses)
    for t in param or ():
        cells *= len(parse_param(t).values)
    check_planned(cells, trials)


def check_swept_values(axes: Sequence[Axis], base: Any) -> None:
    """Every value of every dotted-key axis is one the base set (a `CpgParams`) accepts, by
    the set's own checks; the error shows the axis as swept and the value that failed. A key
    may name one element of a list-valued parameter (``decoder.coxa_range[1]``), as tune's does."""
    from .tune.space import apply, current_value

    for a in axes:
        if "." not in a.name or not a.values:
            continue
        shown = a.text or f"{a.name}=" + ",".join(f"{x:g}" if isinstance(x, float) else str(x) for x in a.values)
        if "[" in a.name:  # an element of a list: the list and the element must exist
            try:
                current_value(base, a.name)
            except AstrocpgError as e:
                raise AstrocpgError(param="param", value=shown, reason=e.reason or str(e)) from None
        values = (a.values[0], a.values[-1]) + tuple(a.values[1:-1])  # the ends first: the likeliest to fail
        if _integer_param(base, a.name):  # a decimal of an integer parameter: the first not whole is named
            values = tuple(sorted(values, key=lambda x: not (isinstance(x, float) and not x.is_integer())))
        for v in values:
            try:
                apply(base, {a.name: v})
            except AstrocpgError as e:
                if isinstance(v, float) and v.is_integer() and _integer_param(base, a.name):
                    try:  # (2.0: refused as a decimal; whole, is it in range?)
                        apply(base, {a.name: int(v)})
                    except AstrocpgError as whole:
                        e = whole
                    else:
                        raise AstrocpgError(param="param", value=shown,
                                            reason=f"lists {v:g} as a decimal ({v!r}): {a.name} takes integers; "
                                                   "write whole numbers (a,b or LO:HI:STEP)") from None
                where = "" if len(a.values) == 1 else f" (at the value {v!r})"
                raise AstrocpgError(param="param", value=shown, reason=f"is refused{where}: {e}") from None


def _integer_param(base: Any, key: str) -> bool:
    """Whether the base set's value at ``key`` is an integer (a register, a delay, a count)."""
    from .tune.space import current_value

    try:
        v = current_value(base, key)
    except AstrocpgError:  # no such parameter: the caller's own check says so, with the axis as swept
        return False
    return isinstance(v, int) and not isinstance(v, bool)


def check_read(keys: Sequence[tuple[str, str]], *, senses: bool, gaits: bool, senses_hint: str,
               gaits_hint: str) -> None:
    """Each swept or searched key (``(shown, dotted key)``) is one the study's walks read: a
    [senses] value only with the senses on in some walk (``senses``), a [gaits] value only in
    the multi-gait network (``gaits``: a gait axis). Any other would change no walk, and the
    study would compare its walks' seeds alone; AstrocpgError naming the key as written and
    ``*_hint`` (how to make the walks read it) otherwise."""
    for shown, key in keys:
        section = key.split(".", 1)[0]
        if section == "senses" and not senses:
            raise AstrocpgError(param="param", value=shown,
                                reason=f"is a [senses] value, which no walk here reads: they walk with the "
                                       f"senses off, so it would change nothing ({senses_hint})")
        if section == "gaits" and not gaits:
            raise AstrocpgError(param="param", value=shown,
                                reason=f"is a [gaits] value, which only the multi-gait network reads, and "
                                       f"these walks are the paper's network: it would change nothing ({gaits_hint})")


def check_distinct_axes(axes: Sequence[Axis]) -> None:
    """Each input swept once: the second axis of a name is refused as written (``--param``)."""
    names = [a.name for a in axes]
    for i, a in enumerate(axes):
        if a.name in names[:i]:
            written = [b for b in axes[:i + 1] if b.name == a.name and b.text]  # the user's own --param
            b = written[-1] if written else a
            shown = b.text or f"{b.name}=" + ",".join(f"{x:g}" if isinstance(x, float) else str(x) for x in b.values)
            raise AstrocpgError(param="param", value=shown, reason=f"sweeps {a.name} again: each input once")


def check_sweep_params(param: Sequence[str] | None = None, params: str | None = None) -> None:
    """The command line's ``--param`` values against its ``--params`` set (or the default),
    before the studies are imported: the parameter set loads without numpy."""
    if not param:
        return
    from ..cpg.params import as_params

    axes = [parse_swept_param(t) for t in param]
    check_distinct_axes(axes)
    base = as_params(params)
    if base.senses is None and any(a.name.split(".", 1)[0] == "senses" for a in axes):
        from ..cpg.senses import with_senses

        base = with_senses(base)  # the [senses] a set without them walks with (a study's params_for)
    check_swept_values(axes, base)
