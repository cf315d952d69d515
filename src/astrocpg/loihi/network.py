"""Describing a network: compartments, dendritic joins, inputs and synapses.

This layer only *describes* (names and register values, each checked as it is
given); `compile.py` turns a description into the flat integer arrays the kernel
steps, and checks the structure as a whole (unknown names, cycles, two parents).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterable, Sequence

from . import registers as R
from ..checks import check_rate, check_seed
from ..errors import AstrocpgError
from ..lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: describing and checking a network needs none (the CLI checks files while parsing)
    np = lazy_module("numpy")
from .registers import NetworkError

THRESHOLDS = ("spike", "pass")
JOIN_OPS = ("add", "pass", "block", "or", "and")


@dataclass(frozen=True)
class Join:
    """How a parent compartment combines its dendrites (its child compartments).

    ``add``: J = sum of the dendrites' v. ``pass`` / ``block``: J = v of ``value``
    if the flag of ``gate`` is (is not) set. ``or`` / ``and``: the parent fires if
    its own v > vth or (and) any (every) dendrite's flag is set; J = 0.
    """

    op: str
    dendrites: tuple[str, ...] = ()
    gate: str | None = None
    value: str | None = None

    def __post_init__(self) -> None:
        if self.op not in JOIN_OPS:
            raise NetworkError(f"join: op = {self.op!r} is not one of {', '.join(JOIN_OPS)}")
        object.__setattr__(self, "dendrites", _names("join", "dendrites", self.dendrites))
        for fld in ("gate", "value"):
            v = getattr(self, fld)
            if v is not None and not isinstance(v, str):
                raise NetworkError(f"join: {fld} = {v!r} must be a compartment name (a string)")
        if self.op in ("pass", "block"):
            if self.gate is None or self.value is None:
                raise NetworkError(
                    f"join: op = {self.op!r} needs both gate and value (got gate={self.gate!r}, "
                    f"value={self.value!r})"
                )
            if self.dendrites:
                raise NetworkError(
                    f"join: op = {self.op!r} takes gate and value, not dendrites={list(self.dendrites)!r}"
                )
            if self.gate == self.value:
                raise NetworkError(f"join: gate and value are the same compartment {self.gate!r}")
        else:
            if self.gate is not None or self.value is not None:
                raise NetworkError(f"join: op = {self.op!r} takes dendrites, not gate/value")
            if not self.dendrites:
                raise NetworkError(f"join: op = {self.op!r} needs at least one dendrite")
            if len(set(self.dendrites)) != len(self.dendrites):
                raise NetworkError(f"join: dendrites = {list(self.dendrites)!r} names one twice")

    @property
    def children(self) -> tuple[str, ...]:
        """The compartments this join reads, in a fixed order."""
        if self.op in ("pass", "block"):
            return (str(self.gate), str(self.value))
        return self.dendrites


@dataclass(frozen=True)
class Compartment:
    """One Loihi 1 compartment's registers (CUBA LIF)."""

    name: str
    decay_u: int
    decay_v: int
    vth_mant: int
    bias_mant: int = 0
    bias_exp: int = 0
    refractory: int = 1
    vmin: int = -R.V_LIMIT
    vmax: int = R.V_LIMIT
    threshold: str = "spike"
    join: Join | None = None

    def __post_init__(self) -> None:
        who = f"compartment {self.name!r}"
        for fld, rng in (
            ("decay_u", R.DECAY),
            ("decay_v", R.DECAY),
            ("vth_mant", R.VTH_MANT),
            ("bias_mant", R.BIAS_MANT),
            ("bias_exp", R.BIAS_EXP),
            ("refractory", R.REFRACTORY),
            ("vmin", R.VMIN),
            ("vmax", R.VMAX),
        ):
            object.__setattr__(self, fld, rng.check(who, fld, getattr(self, fld)))
        if self.threshold not in THRESHOLDS:
            raise NetworkError(
                f"{who}: threshold = {self.threshold!r} is not one of {', '.join(THRESHOLDS)}"
            )
        if self.join is not None and not isinstance(self.join, Join):
            raise NetworkError(f"{who}: join = {self.join!r} is not a Join")
        if self.join is not None and self.name in self.join.children:
            raise NetworkError(f"{who}: its join names itself (a dendrite cycle)")


#: The registers every compartment sets (the others have defaults): decay_u, decay_v, vth_mant.
REQUIRED_REGISTERS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(Compartment)
    if f.name != "name" and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)


@dataclass(frozen=True)
class Input:
    """A spike generator: explicit spike steps (numbered from 1) or Poisson at a rate.

    A Poisson input draws one independent uniform number per step from a
    counter-based generator keyed by (seed, step), so its train does not depend on
    how the run is split into epochs, nor on any other input.
    """

    name: str
    spikes: tuple[int, ...] | None = None
    rate_hz: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        who = f"input {self.name!r}"
        if (self.spikes is None) == (self.rate_hz is None):
            raise NetworkError(f"{who}: give exactly one of spikes or rate_hz")
        if self.spikes is not None:
            object.__setattr__(self, "spikes", check_spike_steps(who, self.spikes))
        else:
            object.__setattr__(self, "rate_hz", check_rate(self.rate_hz, "rate_hz", who))
        try:
            object.__setattr__(self, "seed", check_seed(self.seed, "seed", who))
        except AstrocpgError as e:  # the project's one seed check, as the chip's error type
            raise NetworkError(param=e.param, value=e.value, reason=e.reason, who=e.who) from None

    @property
    def poisson(self) -> bool:
        return self.rate_hz is not None


#: The largest step number an explicit spike may name (kept well inside int64).
MAX_STEP = 2**62


def _names(who: str, fld: str, names: object) -> tuple[str, ...]:
    """A list (or tuple) of names, each a string; anything else names the field and value."""
    if isinstance(names, str) or not isinstance(names, (list, tuple)):
        raise NetworkError(f"{who}: {fld} = {names!r} must be a list of names")
    for n in names:
        if not isinstance(n, str):
            raise NetworkError(f"{who}: {fld} contains {n!r}, not a name (a string)")
    return tuple(names)


def check_spike_steps(who: str, steps: Iterable[object]) -> tuple[int, ...]:
    """Spike steps: positive integers, strictly increasing once sorted (no duplicates)."""
    if isinstance(steps, (str, bytes, dict)) or not hasattr(steps, "__iter__"):
        raise NetworkError(f"{who}: spikes = {steps!r} must be a list of integer steps")
    out = []
    for s in steps:
        if isinstance(s, bool) or not isinstance(s, int):
            if isinstance(s, float) and s.is_integer():
                s = int(s)
            else:
                raise NetworkError(f"{who}: spikes contains {s!r}, not an integer step")
        if s < 1:
            raise NetworkError(f"{who}: spikes contains step {s}; steps are numbered from 1")
        if s > MAX_STEP:
            raise NetworkError(f"{who}: spikes contains step {s}, beyond the last step 2**62")
        out.append(int(s))
    out.sort()
    for a, b in zip(out, out[1:]):
        if a == b:
            raise NetworkError(f"{who}: spikes names step {a} twice (one spike a step at most)")
    return tuple(out)


@dataclass(frozen=True)
class Synapse:
    """A synapse group: one presynaptic source, its targets, one weight each."""

    pre: str
    post: tuple[str, ...]
    weight: tuple[int, ...]
    exp: int = 0
    delay: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.pre, str):
            raise NetworkError(f"synapse: pre = {self.pre!r} must be a compartment or input name (a string)")
        who = f"synapse {self.pre!r} -> {list(self.post)!r}"
        object.__setattr__(self, "post", _names(who, "post", self.post))
        if not isinstance(self.weight, tuple):
            raise NetworkError(f"{who}: weight = {self.weight!r} must be an integer or a list of them")
        if not self.post:
            raise NetworkError(f"{who}: post is empty")
        if len(self.weight) != len(self.post):
            raise NetworkError(
                f"{who}: weight has {len(self.weight)} entries for {len(self.post)} targets"
            )
        object.__setattr__(
            self, "weight", tuple(R.WEIGHT_MANT.check(who, "weight", w) for w in self.weight)
        )
        object.__setattr__(self, "exp", R.WEIGHT_EXP.check(who, "exp", self.exp))
        object.__setattr__(self, "delay", R.DELAY.check(who, "delay", self.delay))


@dataclass
class Network:
    """A mutable description of a Loihi network, built up by name."""

    compartments: dict[str, Compartment] = field(default_factory=dict)
    inputs: dict[str, Input] = field(default_factory=dict)
    synapses: list[Synapse] = field(default_factory=list)

    def _new_name(self, name: str) -> str:
        if not isinstance(name, str) or not name or not name.replace("_", "a").replace(".", "a").isalnum():
            raise NetworkError(f"name {name!r} must be a non-empty identifier (letters, digits, _ or .)")
        if name.endswith((".u", ".v", ".spikes", ".flag")):
            raise NetworkError(f"name {name!r} ends like a probe")
        if name in self.compartments or name in self.inputs:
            raise NetworkError(f"name {name!r} is used twice")
        return name

    def add_compartment(self, name: str, **registers: object) -> Compartment:
        """Add a compartment; keyword arguments are `Compartment` fields."""
        self._new_name(name)
        join = registers.pop("join", None)
        if isinstance(join, dict):
            join = join_from_dict(name, join)
        fields = Compartment.__dataclass_fields__
        unknown = sorted(k for k in registers if k not in fields or k == "name")
        if unknown:
            raise NetworkError(f"compartment {name!r}: unknown register(s) {unknown}; "
                               f"allowed: {sorted(k for k in fields if k != 'name')}")
        missing = [k for k in REQUIRED_REGISTERS if k not in registers]
        if missing:
            raise NetworkError(f"compartment {name!r} needs {' and '.join(map(repr, missing))} "
                               f"(every compartment sets {', '.join(REQUIRED_REGISTERS)})")
        try:
            c = Compartment(name=name, join=join, **registers)  # type: ignore[arg-type]
        except TypeError as e:
            raise NetworkError(f"compartment {name!r}: {e}") from None
        self.compartments[name] = c
        return c

    def add_input(
        self,
        name: str,
        *,
        spikes: Sequence[int] | None = None,
        rate_hz: float | None = None,
        seed: int = 0,
    ) -> Input:
        """Add a spike generator."""
        self._new_name(name)
        if spikes is not None:
            spikes = check_spike_steps(f"input {name!r}", spikes)
        i = Input(name, None if spikes is None else tuple(spikes), rate_hz, seed)
        self.inputs[name] = i
        return i

    def add_synapse(
        self,
        pre: str,
        post: str | Sequence[str],
        weight: int | Sequence[int],
        *,
        exp: int = 0,
        delay: int = 0,
    ) -> Synapse:
        """Connect ``pre`` (a compartment or input) to one or more compartments."""
        if isinstance(post, str):
            posts: tuple[str, ...] = (post,)
        elif isinstance(post, (list, tuple)):
            posts = tuple(post)
        else:
            raise NetworkError(f"synapse {pre!r}: post = {post!r} must be a compartment name or a list of them")
        if isinstance(weight, (int, float)):
            weights = (weight,) * len(posts)
        elif isinstance(weight, (list, tuple)):
            weights = tuple(weight)
        else:
            raise NetworkError(f"synapse {pre!r} -> {list(posts)!r}: weight = {weight!r} must be an integer "
                               "or a list of them")
        s = Synapse(pre, posts, weights, exp, delay)
        self.synapses.append(s)
        return s

    @property
    def n_compartments(self) -> int:
        return len(self.compartments)


def join_from_dict(owner: str, d: dict[str, object]) -> Join:
    """A Join from its TOML/dict form ``{op=..., dendrites=[...]}`` or ``{op, gate, value}``."""
    allowed = {"op", "dendrites", "gate", "value"}
    unknown = set(d) - allowed
    if unknown:
        raise NetworkError(
            f"compartment {owner!r}: join has unknown key(s) {sorted(unknown)}; allowed: {sorted(allowed)}"
        )
    if "op" not in d:
        raise NetworkError(f"compartment {owner!r}: join needs an op")
    dend = d.get("dendrites", ())
    if isinstance(dend, str):
        dend = (dend,)
    if not isinstance(d["op"], str):
        raise NetworkError(f"compartment {owner!r}: join op = {d['op']!r} is not one of {', '.join(JOIN_OPS)}")
    if not isinstance(dend, (list, tuple)):
        raise NetworkError(f"compartment {owner!r}: join dendrites = {dend!r} must be a list of names")
    try:
        return Join(
            op=d["op"],
            dendrites=tuple(dend),
            gate=d.get("gate"),  # type: ignore[arg-type]
            value=d.get("value"),  # type: ignore[arg-type]
        )
    except NetworkError as e:
        raise NetworkError(f"compartment {owner!r}: {e}") from None


#: A probe trace holds one int64 per probe, step and copy.
PROBE_BYTES = 8
#: Traces up to this size are not compared with the memory available (cheap per call).
SMALL_BYTES = 64 * 2**20


def available_memory_bytes() -> int:
    """Memory the system can still give this process (MemAvailable), or 1/2 of RAM if unknown."""
    try:
        with open("/proc/meminfo", "rb") as f:
            for line in f:
                if line.startswith(b"MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")) // 2
    except (OSError, ValueError, AttributeError):
        return 2**34


def check_steps(steps: object, *, batch: int = 1, n_probes: int = 0, param: str = "steps",
                available: int | None = None) -> int:
    """A step count: a non-negative integer whose probe traces fit in memory.

    ``batch * steps * n_probes * 8`` bytes are allocated for the traces; a count
    that needs more than the memory available is refused before any step, stating
    both figures.
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise NetworkError(param=param, value=steps, reason="must be a non-negative integer")
    n = int(steps)
    if n > MAX_STEP:
        raise NetworkError(param=param, value=n, reason="is more than the 2**62 steps a run can count")
    need = int(batch) * n * int(n_probes) * PROBE_BYTES
    if need <= SMALL_BYTES and available is None:
        return n  # the common case (a tick, an epoch): no system call
    have = available_memory_bytes() if available is None else available
    if need > have:
        raise NetworkError(
            param=param, value=n,
            reason=f"would need {_gib(need)} of memory for {n_probes} probe trace(s) x {batch} "
                   f"cop{'y' if batch == 1 else 'ies'} (8 bytes a step), more than the {_gib(have)} available",
        )
    return n


def _gib(n: int) -> str:
    return f"{n / 2**30:.3g} GiB" if n >= 2**27 else f"{n / 2**20:.3g} MiB"
