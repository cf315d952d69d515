"""Faults injected on purpose into a walk: their spec, their checks and their schedule.

A fault is written ``T:KIND:TARGET[:VALUE]`` (``astrocpg walk --fault``, repeatable):

| kind | target | value | effect from T s on |
|---|---|---|---|
| ``silence`` | a spiking compartment of the CPG (``F_C_LF``, ``BN_T_RM.S``, ``BN_L.S``) | none | it never spikes again (a dead motor or bursting neuron) |
| ``stuck`` | a joint (``LF_coxa``, ``RM_tibia``) | none | the servo holds the angle it has at T |
| ``limp`` | a joint | none | the servo gives no torque |
| ``dropout`` | ``sensory`` | seconds, > 0 | the sensory input is silent for VALUE s |
| ``noise`` | ``sensory`` | Hz, > 0 | VALUE Hz of extra Poisson noise on the sensory input (rates add) |

Parsing checks the syntax, the kind, a joint's name and the value; the compartment
of a ``silence`` is checked against the built network (`FaultSchedule.check_network`)
before the walk starts. The closed loop's `FaultInput` (`astrocpg.loop.inputs`) applies
it: the sensory rate of each tick (the rule of `tick_rates`) and, before each tick,
`before_tick`, which silences a compartment (`astrocpg.loihi.faults`) or sets a servo
fault (`Hexapod.set_joint_fault`). It imports no robot code: the body is duck-typed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, Sequence

from .anatomy import JOINTS
from .checks import MAX_DURATION_S, MAX_RATE_HZ, case_hint
from .errors import AstrocpgError
from .lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: parsing a spec needs none (the CLI checks specs while parsing)
    np = lazy_module("numpy")

FAULT_KINDS: tuple[str, ...] = ("silence", "stuck", "limp", "dropout", "noise")
#: The kinds that act on the sensory input, and the one input they act on.
INPUT_KINDS: tuple[str, ...] = ("dropout", "noise")
SENSORY_TARGET = "sensory"
SERVO_KINDS: tuple[str, ...] = ("stuck", "limp")
SYNTAX = "T:KIND:TARGET[:VALUE]"
#: The astrocytic membranes of the paper's two half-centres: their flags gate the rhythm.
ASTROCYTES: tuple[str, ...] = ("BN_L.AM", "BN_R.AM")
#: The tibia bursting neurons' AMs follow their half-centre, not the input.
_TIBIA_BN_PREFIXES = ("BN_T_", "BN_TG_")


def astrocytes(names: Sequence[str]) -> list[str]:
    """The rhythm's astrocytes in a network: the paper's BN_L/BN_R AMs, or those of every
    half-centre of a gait ring (`cpg.gaits`); the tibia BNs' AMs are left out."""
    return [n for n in names if n.endswith(".AM") and not n.startswith(_TIBIA_BN_PREFIXES)]


#: Most compartment names a refused ``silence`` target is shown beside.
MAX_SIMILAR: int = 8


def similar_names(target: str, names: Sequence[str], most: int = MAX_SIMILAR) -> str:
    """The names like ``target``, whole and comma-separated (``""`` for none): first those that
    extend it (``BN_L`` -> ``BN_L.S, BN_L.IN``), then those sharing its first three characters;
    at most ``most`` of them, ``...`` saying that there are more."""
    ext = [n for n in names if n.startswith(target)]
    near = [n for n in names if n.startswith(target[:3]) and n not in ext]
    like = ext + near
    return ", ".join(like[:most]) + (", ..." if len(like) > most else "")


def _err(text: object, reason: str) -> AstrocpgError:
    return AstrocpgError(param="fault", value=text, reason=reason)


@dataclass(frozen=True)
class Fault:
    """One fault: from ``time_s`` on, ``kind`` acts on ``target`` (``value``: s or Hz)."""

    time_s: float
    kind: str
    target: str
    value: float | None = None

    @property
    def end_s(self) -> float:
        """When it stops acting (a dropout's end; the others last to the end of the run)."""
        if self.kind == "dropout" and self.value is not None:
            return self.time_s + self.value
        return math.inf

    def __str__(self) -> str:
        v = "" if self.value is None else f":{self.value:g}"
        return f"{self.time_s:g}:{self.kind}:{self.target}{v}"

    def as_dict(self) -> dict[str, Any]:
        return {"spec": str(self), "time_s": self.time_s, "kind": self.kind, "target": self.target,
                "value": self.value, "end_s": None if math.isinf(self.end_s) else self.end_s}


def _number(text: str, part: str, what: str) -> float:
    try:
        x = float(part)
    except ValueError:
        raise _err(text, f"has {what} {part!r}, not a number") from None
    if not math.isfinite(x):
        raise _err(text, f"has {what} {part!r}, not a finite number")
    return x


def parse_fault(text: object) -> Fault:
    """Parse and check one ``T:KIND:TARGET[:VALUE]``; errors name ``fault`` and the text."""
    if not isinstance(text, str) or not text.strip():
        raise _err(text, f"is not {SYNTAX}")
    parts = [p.strip() for p in text.strip().split(":")]
    if len(parts) not in (3, 4):
        raise _err(text, f"is not {SYNTAX} ({len(parts)} fields)")
    t = _number(text, parts[0], "time")
    if t < 0 or t > MAX_DURATION_S:
        raise _err(text, f"has time {parts[0]!r}; a fault starts at 0..{MAX_DURATION_S:g} s")
    kind, target = parts[1], parts[2]
    if kind not in FAULT_KINDS:
        raise _err(text, f"has kind {kind!r}, not one of {', '.join(FAULT_KINDS)}{case_hint(kind, FAULT_KINDS)}")
    value: float | None = None
    if len(parts) == 4:
        if kind not in INPUT_KINDS:
            raise _err(text, f"gives a value, but {kind!r} takes none")
        value = _number(text, parts[3], "value")
    if kind in SERVO_KINDS and target not in JOINTS:
        raise _err(text, f"has target {target!r}, not a joint ({JOINTS[0]}, ..., {JOINTS[-1]})"
                         f"{case_hint(target, JOINTS)}")
    if kind == "silence" and (not target or not target.replace("_", "a").replace(".", "a").isalnum()):
        raise _err(text, f"has target {target!r}, not a compartment name")
    if kind in INPUT_KINDS:
        if target != SENSORY_TARGET:
            raise _err(text, f"has target {target!r}; {kind} acts on {SENSORY_TARGET!r}"
                             f"{case_hint(target, (SENSORY_TARGET,))}")
        if value is None:
            unit = "seconds" if kind == "dropout" else "Hz"
            raise _err(text, f"needs a value ({unit}): {parts[0]}:{kind}:{SENSORY_TARGET}:VALUE")
        if value <= 0:
            raise _err(text, f"has value {parts[3]!r}; it must be positive")
        if kind == "dropout" and value > MAX_DURATION_S:
            raise _err(text, f"has value {parts[3]!r}; a dropout lasts at most {MAX_DURATION_S:g} s")
        if kind == "noise" and value > MAX_RATE_HZ:
            raise _err(text, f"has value {parts[3]!r}; noise adds at most {MAX_RATE_HZ:g} Hz")
    return Fault(t, kind, target, value)


class _Body(Protocol):
    def set_joint_fault(self, joint: str, kind: str | None) -> None: ...


class FaultSchedule:
    """The faults of one walk, applied at their times by the loop's `FaultInput`."""

    def __init__(self, faults: Sequence[Fault | str] = ()) -> None:
        fs = [f if isinstance(f, Fault) else parse_fault(f) for f in faults]
        seen: dict[tuple[str, str], Fault] = {}
        for f in fs:
            if f.kind in ("silence", "stuck", "limp"):
                key = ("servo" if f.kind in SERVO_KINDS else f.kind, f.target)
                if key in seen:
                    raise _err(str(f), f"acts on {f.target!r}, which {str(seen[key])!r} already faults")
                seen[key] = f
        self.faults: tuple[Fault, ...] = tuple(sorted(fs, key=lambda f: f.time_s))
        self._pending: list[Fault] = []
        self.applied: list[tuple[int, Fault]] = []
        self._am: list[int] = []
        self.astrocyte_on = np.zeros(0, dtype=bool)

    def __bool__(self) -> bool:
        return bool(self.faults)

    def __len__(self) -> int:
        return len(self.faults)

    def check_run(self, duration_s: float) -> None:
        """Every fault must start inside the run (`check_fault_times`)."""
        check_fault_times(self.faults, duration_s)

    def check_network(self, names: Sequence[str], spiking: Sequence[str]) -> None:
        """Every ``silence`` names a spiking compartment of the network."""
        sp = set(spiking)
        for f in self.faults:
            if f.kind != "silence":
                continue
            if f.target not in names:
                hint = similar_names(f.target, spiking)
                raise _err(str(f), f"has target {f.target!r}, no compartment of the CPG"
                           + (f" (spiking ones like it: {hint})" if hint else "") + case_hint(f.target, spiking))
            if f.target not in sp:
                raise _err(str(f), f"has target {f.target!r}, a pass compartment (it never spikes)")

    # -- hooks of the loop ------------------------------------------------------------
    def tick_rates(self, tick_times_s: np.ndarray, rates_hz: np.ndarray) -> np.ndarray:
        """The sensory rate of every tick, with noise added and dropouts silenced."""
        r = np.asarray(rates_hz, dtype=np.float64).copy()
        t = np.asarray(tick_times_s, dtype=np.float64) + 1e-9
        for f in self.faults:
            if f.kind == "noise":
                r[t >= f.time_s] += float(f.value or 0.0)
        np.minimum(r, MAX_RATE_HZ, out=r)
        for f in self.faults:
            if f.kind == "dropout":
                r[(t >= f.time_s) & (t < f.end_s)] = 0.0
        return r

    def reset(self) -> None:
        self._pending = [f for f in self.faults if f.kind not in INPUT_KINDS]
        self.applied = []

    def start(self, emulator: Any, duration_s: float, n_ticks: int) -> None:
        """Check the faults against the run and the built network and rewind (before the
        first tick; the loop's `FaultInput` calls it)."""
        from .loihi.faults import spiking_compartments

        self.check_run(duration_s)
        self.check_network(emulator.names, spiking_compartments(emulator))
        self.reset()
        self._am = [emulator.names.index(a) for a in astrocytes(emulator.names)]
        self.astrocyte_on = np.zeros(n_ticks, dtype=bool)

    def prepare(self, emulator: Any, duration_s: float, tick_s: float, rates_hz: np.ndarray) -> np.ndarray:
        """`start`, and the sensory rate of every tick of a known rate plan with the input
        faults applied."""
        self.start(emulator, duration_s, len(rates_hz))
        return self.tick_rates(np.arange(len(rates_hz)) * tick_s, rates_hz)

    def after_tick(self, k: int, emulator: Any) -> None:
        """Record whether an astrocyte (a triplet BN's AM) flags at the end of tick ``k``."""
        if self._am:
            from .loihi.faults import pass_flags

            self.astrocyte_on[k] = bool(pass_flags(emulator, self._am).any())

    def before_tick(self, k: int, t_s: float, emulator: Any, body: _Body) -> None:
        """Apply the faults due by ``t_s`` (the tick's start) to the chip and the body."""
        if not self._pending or self._pending[0].time_s > t_s + 1e-9:
            return
        from .loihi.faults import silence

        while self._pending and self._pending[0].time_s <= t_s + 1e-9:
            f = self._pending.pop(0)
            if f.kind == "silence":
                silence(emulator, f.target)
            else:
                body.set_joint_fault(f.target, f.kind)
            self.applied.append((k, f))

    def boundaries(self, duration_s: float) -> list[float]:
        """The times at which what acts changes: 0, each fault's start (and end), the end."""
        ts = {0.0, float(duration_s)}
        for f in self.faults:
            for x in (f.time_s, f.end_s):
                if 0 < x < duration_s:
                    ts.add(float(x))
        return sorted(ts)

    def active(self, t0: float, t1: float) -> list[str]:
        """The faults acting over [t0, t1)."""
        return [str(f) for f in self.faults if f.time_s <= t0 + 1e-9 and f.end_s >= t1 - 1e-9]

    def as_list(self) -> list[dict[str, Any]]:
        return [f.as_dict() for f in self.faults]


def check_fault_times(faults: Sequence[Fault | str] | None, duration_s: float) -> None:
    """Every fault starts inside the run of ``duration_s`` seconds: the one rule of
    `FaultSchedule.check_run`, which walk's ``--fault`` with its ``--duration`` also applies
    while the command starts, before numpy or the simulators load (no arrays are made)."""
    for spec in faults or ():
        f = spec if isinstance(spec, Fault) else parse_fault(spec)
        if f.time_s >= duration_s:
            raise _err(str(f), f"starts at {f.time_s:g} s, at or after the end of the {duration_s:g} s walk")


def check_walk_faults(fault: Sequence[str] | None = None, duration: float = 0.0) -> None:
    """walk's ``--fault`` (repeated) against its ``--duration``, before its modules load."""
    check_fault_times(fault, duration)


def as_fault_schedule(faults: object) -> FaultSchedule:
    """A FaultSchedule from one, from a sequence of specs or Faults, or from None.

    A lone ``"T:KIND:TARGET[:VALUE]"`` spec (or Fault) is one fault, as a lone obstacle or
    target is one, not a sequence of characters; the CLI takes repeated ``--fault``.
    """
    if isinstance(faults, FaultSchedule):
        return faults
    if faults is None:
        return FaultSchedule(())
    if isinstance(faults, (str, Fault)):
        faults = [faults]
    if not isinstance(faults, (list, tuple)):
        raise AstrocpgError(param="faults", value=faults,
                            reason="must be a list of 'T:KIND:TARGET[:VALUE]' specs, e.g. ['5:stuck:LM_coxa']")
    return FaultSchedule(faults)
