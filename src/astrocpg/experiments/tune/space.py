"""The search space of a tune: ``KEY=LO:HI[:log]`` over dotted keys of a parameter set.

A key is a dotted parameter (``motor.coxa_delay``, ``triplet_bn.am.vth_mant``) or one
element of a list-valued one (``decoder.coxa_range[1]``: the forward end of the coxa
stroke). An integer parameter is searched over the integers LO..HI, a float one over
the interval; ``:log`` searches on a log scale (LO > 0). Both ends are tried on the base
set before anything runs, so a range the set refuses is named at once.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from ...errors import AstrocpgError

_INDEXED = re.compile(r"^(?P<key>[A-Za-z_][\w.]*)\[(?P<i>\d+)\]$")


@dataclass(frozen=True)
class Dim:
    """One searched parameter: its key, bounds, scale and kind (integers or floats)."""

    key: str
    lo: float
    hi: float
    log: bool = False
    integer: bool = False

    def to_dict(self) -> dict[str, Any]:
        return {"key": self.key, "lo": self.lo, "hi": self.hi, "log": self.log, "integer": self.integer}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Dim":
        return cls(str(d["key"]), float(d["lo"]), float(d["hi"]), bool(d["log"]), bool(d["integer"]))

    def clip(self, v: float) -> float | int:
        """``v`` brought inside the bounds (an integer for an integer dimension)."""
        x = min(max(float(v), self.lo), self.hi)
        return int(round(x)) if self.integer else x

    def distribution(self) -> Any:
        """The Optuna distribution of this dimension."""
        import optuna

        if self.integer:
            return optuna.distributions.IntDistribution(int(self.lo), int(self.hi), log=self.log)
        return optuna.distributions.FloatDistribution(self.lo, self.hi, log=self.log)

    def __str__(self) -> str:
        lo, hi = (int(self.lo), int(self.hi)) if self.integer else (self.lo, self.hi)
        return f"{self.key}={lo:g}:{hi:g}{':log' if self.log else ''}"


def split_key(key: str) -> tuple[str, int | None]:
    """``"decoder.coxa_range[1]"`` -> (``"decoder.coxa_range"``, 1); a plain key -> (key, None)."""
    m = _INDEXED.match(key)
    return (m["key"], int(m["i"])) if m else (key, None)


def current_value(params: Any, key: str) -> Any:
    """The base set's value at ``key`` (list element included); AstrocpgError naming the key if none."""
    base, index = split_key(key)
    try:
        v = params.get(base)
    except Exception as e:  # ParamsError: unknown key or section
        raise AstrocpgError(param="param", value=key, reason=f"is not a parameter of the set: {e}") from None
    if index is not None:
        if not isinstance(v, (list, tuple)) or index >= len(v):
            raise AstrocpgError(param="param", value=key, reason=f"indexes {base} = {v!r}, which has no element {index}")
        v = v[index]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise AstrocpgError(param="param", value=key, reason=f"is {v!r}, not a number (search numbers only)")
    return v


def apply(params: Any, values: dict[str, Any], version: str | None = None) -> Any:
    """``params`` with every searched key set (list elements set in their list)."""
    updates: dict[str, Any] = {}
    for key, v in values.items():
        base, index = split_key(key)
        if index is None:
            updates[base] = v
        else:
            cur = list(updates.get(base, params.get(base)))
            cur[index] = v
            updates[base] = cur
    return params.replace(updates, version=version) if updates or version else params


def parse_dim(text: str, params: Any) -> Dim:
    """``KEY=LO:HI`` or ``KEY=LO:HI:log``, checked against ``params`` (the base set)."""
    key, sep, rng = str(text).partition("=")
    key = key.strip()
    parts = [x.strip() for x in rng.split(":")]
    usage = "expected KEY=LO:HI or KEY=LO:HI:log, e.g. decoder.coxa_range[1]=0.2:0.5"
    if not sep or not key or len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] != "log"):
        raise AstrocpgError(param="param", value=text, reason=usage)
    try:
        lo, hi = float(parts[0]), float(parts[1])
    except ValueError:
        raise AstrocpgError(param="param", value=text, reason=usage) from None
    log = len(parts) == 3
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        raise AstrocpgError(param="param", value=text, reason="needs finite bounds with HI > LO")
    if log and lo <= 0:
        raise AstrocpgError(param="param", value=text, reason="searches on a log scale, which needs LO > 0")
    cur = current_value(params, key)
    integer = isinstance(cur, int)
    if integer and not (lo.is_integer() and hi.is_integer()):
        raise AstrocpgError(param="param", value=text, reason=f"is an integer parameter ({key} = {cur}): "
                                                              "give integer bounds")
    dim = Dim(key, lo, hi, log, integer)
    for end in (lo, hi):
        v: Any = int(end) if integer else end
        try:
            apply(params, {key: v})
        except AstrocpgError as e:
            raise AstrocpgError(param="param", value=text, reason=f"is refused by the set at {key} = {v:g}: "
                                                                  f"{e.reason or e}") from None
        except Exception as e:  # the set's own checks
            raise AstrocpgError(param="param", value=text,
                                reason=f"is refused by the set at {key} = {v:g}: {e}") from None
    return dim


def check_space(dims: list[Dim]) -> None:
    keys = [d.key for d in dims]
    if not dims:
        raise AstrocpgError(param="param", reason="is needed: at least one KEY=LO:HI to search")
    if len(set(keys)) != len(keys):
        again = next(d for i, d in enumerate(dims) if d.key in keys[:i])
        raise AstrocpgError(param="param", value=str(again), reason=f"names {again.key} again: each key once")


def params_from_dict(d: dict[str, Any]) -> Any:
    """A parameter set from the plain dict a study's storage keeps of it."""
    from ...cpg.params import params_from_dict as from_dict

    return from_dict(d)


def trial_params(base_params: dict[str, Any] | None, values: dict[str, Any]) -> Any:
    """The parameter set a trial ran: the base set (the default one when None) with the trial's values."""
    from ...cpg.params import default_params

    base = default_params() if base_params is None else params_from_dict(base_params)
    return apply(base, values)
