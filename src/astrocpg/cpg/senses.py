"""The body's senses as spike inputs of the network, sent by the host as Loihi's SNIP would.

Each tick the host reads the body's signals (per-foot contact load, per-servo tracking
error, the IMU's roll, pitch and yaw rate) and sets the rate of one Poisson input per
signal for the next tick's T_epoch steps. Foot load, tracking error, roll and pitch are
**rate coded**:

    rate_hz = min(max_hz, gain * max(0, signal - floor))

with the gains and floors of the parameter set's ``[senses]`` section (the coxa error
magnitudes of the stroke extension's fault gate, ``cerr_<leg>``, likewise from
|commanded - measured|, both directions in one input). The yaw rate is
**event coded** (send-on-delta, as an incremental encoder does): the host integrates it,
and each time the body has turned ``yaw_event_rad`` further one way, that way's input
runs one tick at 1000 Hz, i.e. exactly T_epoch spikes (a Poisson input at 1000 Hz fires at
every step); otherwise it is silent. The heading the network integrates from these events
is then off by at most one event however long the walk, where a rate code's Poisson count
would wander like a random walk. Signed signals are split into two inputs (``roll_pos`` /
``roll_neg``, ``yaw_left`` / ``yaw_right``, ...), one per direction, as a pair of sensory
neurons codes them. The trains come from the emulator's counter-based generator keyed by
(seed, step), like every other input, so a run is the same bit for bit however it is split. The encoder knows nothing of the body:
it reads plain numbers (a `BodyReading`: the robot's ``Measurement`` has those fields).

Which inputs exist depends on the reflexes switched on (`SensesConfig`); with every
reflex off there are none, and the network is today's, spike for spike.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable, Protocol, Sequence

from ..anatomy import JOINTS, LEGS
from ..errors import AstrocpgError
from ..lazy import lazy_module
from .params import CpgParams, SensesParams, load_params

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: parsing a senses spec needs none (the CLI checks --senses while parsing)
    np = lazy_module("numpy")

#: The reflexes, each a circuit in the network (cpg/reflexes.py).
REFLEXES: tuple[str, ...] = ("elevator", "load", "posture", "heading")
#: ``--senses on``: the reflexes that help on every terrain measured (docs/senses.md);
#: ``load`` slows the robot on rough ground as it stands, so it runs only when named
#: (or with ``all``).
ON: tuple[str, ...] = ("elevator", "posture", "heading")

LOAD_INPUTS: tuple[str, ...] = tuple(f"load_{leg}" for leg in LEGS)
ERR_INPUTS: tuple[str, ...] = tuple(f"err_{j}" for j in JOINTS)
TILT_INPUTS: tuple[str, ...] = ("roll_pos", "roll_neg", "pitch_pos", "pitch_neg")
YAW_INPUTS: tuple[str, ...] = ("yaw_left", "yaw_right")
#: Every sense input, in a fixed order (an input's seed comes from its place here).
SENSE_INPUTS: tuple[str, ...] = (*LOAD_INPUTS, *ERR_INPUTS, *TILT_INPUTS, *YAW_INPUTS)
#: The coxa error magnitudes of the stroke extension's fault gate (``fault_hz_per_rad`` > 0):
#: |commanded - measured| of each coxa, both directions in one input. Not in SENSE_INPUTS, so
#: every other input's seed is as it was; their seeds follow the danger inputs'.
COXA_ERR_INPUTS: tuple[str, ...] = tuple(f"cerr_{leg}" for leg in LEGS)
#: The incline gate's input (``w_incline_stumble`` or ``w_incline_posture`` < 0): the nose-up pitch
#: above ``incline_deadband_rad``. Its seed follows the cerr inputs'.
INCLINE_INPUT = "incline_up"
#: The elevator's rear guard (``w_rear_guard`` set): the nose-up pitch beyond its own floor
#: (``rear_guard_floor_rad``); after the incline input in the seeds.
REAR_INPUTS: tuple[str, ...] = ("rear",)
#: The inputs each reflex reads.
REFLEX_INPUTS: dict[str, tuple[str, ...]] = {
    "elevator": (*LOAD_INPUTS, *ERR_INPUTS),
    "load": LOAD_INPUTS,
    "posture": TILT_INPUTS,
    "heading": YAW_INPUTS,
}


def input_names(params: SensesParams, config: SensesConfig) -> tuple[str, ...]:
    """The sense inputs a network with these reflexes has (no pitch inputs at a pitch gain of 0)."""
    names = config.inputs
    if params.pitch_hz_per_rad == 0.0:
        names = tuple(n for n in names if not n.startswith("pitch_"))
    if fault_gate_on(params, config):
        names = (*names, *COXA_ERR_INPUTS)
    if incline_gate_on(params, config):
        names = (*names, INCLINE_INPUT)
    if rear_guard_input_on(params, config):
        names = (*names, *REAR_INPUTS)
    return names


def incline_gate_on(params: SensesParams, config: SensesConfig) -> bool:
    """Whether the network has the incline gate (and so the incline input): a reflex it reaches
    (the elevator's stumble, the posture's pitch branch) with a weight of its own."""
    if params.incline_hz_per_rad <= 0.0:
        return False
    return (("elevator" in config and params.w_incline_stumble != 0)
            or ("posture" in config and params.w_incline_posture != 0 and params.pitch_hz_per_rad > 0.0))


def rear_guard_input_on(params: SensesParams, config: SensesConfig) -> bool:
    """Whether the network has the elevator's rear guard (and so the ``rear`` input)."""
    return "elevator" in config and params.w_rear_guard != 0


def fault_gate_on(params: SensesParams, config: SensesConfig) -> bool:
    """Whether the network has the stroke extension's fault gate (and so the cerr inputs)."""
    return "heading" in config and params.stroke_max_rad > 0.0 and params.fault_hz_per_rad > 0.0


def sense_seed(seed: int, name: str) -> int:
    """The Poisson seed of a sense input: distinct from the CPG's sensory input (``seed``)
    and the command inputs (``seed * 16 + 1000 + k``) for every seed >= 0."""
    if name in REAR_INPUTS:  # after the incline input's
        return (int(seed) * 64 + 5000 + len(SENSE_INPUTS) + len(DANGER_INPUTS) + len(COXA_ERR_INPUTS)
                + 1 + REAR_INPUTS.index(name)) % 2**63
    if name == INCLINE_INPUT:  # after the cerr inputs': still within the 64 numbers a seed owns
        return (int(seed) * 64 + 5000 + len(SENSE_INPUTS) + len(DANGER_INPUTS) + len(COXA_ERR_INPUTS)) % 2**63
    if name in COXA_ERR_INPUTS:  # after the danger inputs': still within the 64 numbers a seed owns
        return (int(seed) * 64 + 5000 + len(SENSE_INPUTS) + len(DANGER_INPUTS) + COXA_ERR_INPUTS.index(name)) % 2**63
    return (int(seed) * 64 + 5000 + SENSE_INPUTS.index(name)) % 2**63


@dataclass(frozen=True)
class SensesConfig:
    """Which reflexes are on. ``SensesConfig.parse("on" | "all" | "off" | "elevator,posture")``."""

    reflexes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        bad = [r for r in self.reflexes if r not in REFLEXES]
        words = [r for r in bad if r in ("on", "all", "off")]
        if words and len(self.reflexes) > 1:  # "on,bogus": the list is what is wrong
            raise AstrocpgError(param="senses", value=",".join(self.reflexes),
                                reason=f"puts {words[0]!r} in a list: on, all and off stand alone; a list names "
                                       f"reflexes of {', '.join(REFLEXES)}")
        if bad:
            hint = f" (names are case-sensitive: {bad[0].lower()!r})" if bad[0].lower() in REFLEXES else ""
            if "+" in bad[0] and all(r in REFLEXES for r in bad[0].split("+")):  # sweep's axis joins with +
                hint = (f" (a list here is comma-separated: {bad[0].replace('+', ',')!r}; + joins reflexes in "
                        "sweep's --senses, whose commas separate its values)")
            raise AstrocpgError(param="senses", value=",".join(self.reflexes),
                                reason=f"names no reflex {bad[0]!r}: use on, all, off or a list of "
                                       f"{', '.join(REFLEXES)}{hint}")
        twice = [r for i, r in enumerate(self.reflexes) if r in self.reflexes[:i]]
        if twice:  # "elevator,elevator": a slip (a study's axis refuses a repeated value alike)
            raise AstrocpgError(param="senses", value=",".join(self.reflexes),
                                reason=f"names {twice[0]} twice: each reflex once")
        object.__setattr__(self, "reflexes", tuple(r for r in REFLEXES if r in self.reflexes))

    @classmethod
    def parse(cls, text: "str | Sequence[str] | SensesConfig | bool | None") -> "SensesConfig":
        """``on`` (the reflexes of ON), ``all`` (every reflex), ``off`` (none; also None/False),
        or a comma list of reflexes (in Python also a list of their names)."""
        if text is None or text is False:
            return cls()
        if text is True:
            return cls(ON)
        if isinstance(text, SensesConfig):
            return text
        if isinstance(text, (list, tuple)) and text and all(isinstance(t, str) for t in text):
            try:  # the API's list of reflexes, ["elevator", "heading"], as the command line's "elevator,heading"
                return cls.parse(",".join(text))
            except AstrocpgError as e:
                raise AstrocpgError(param="senses", value=list(text), reason=e.reason or str(e)) from None
        if not isinstance(text, str):
            raise AstrocpgError(param="senses", value=text, reason=f"must be on, all, off or a list of {', '.join(REFLEXES)}")
        t = text.strip()
        if t.lower() in ("on", "all", "off") and t != t.lower():  # one case rule for every name
            raise AstrocpgError(param="senses", value=text, reason=f"is not one of on, all, off or a list of "
                                f"{', '.join(REFLEXES)} (names are case-sensitive: {t.lower()!r})")
        if t == "on":
            return cls(ON)
        if t == "all":
            return cls(REFLEXES)
        if t == "off":
            return cls()
        parts = [p.strip() for p in t.split(",")]
        names = tuple(p for p in parts if p)
        if not names:  # "" or ",": an unset variable, most likely; off must be said
            raise AstrocpgError(param="senses", value=text, reason=f"is empty: use on, all, off or a list of "
                                f"{', '.join(REFLEXES)}")
        if len(names) != len(parts):  # "elevator,,heading" or "elevator,": a name left out, most likely
            raise AstrocpgError(param="senses", value=text, reason=f"has an empty name in its list: name each "
                                f"reflex once, of {', '.join(REFLEXES)}")
        return cls(names)

    @property
    def on(self) -> bool:
        return bool(self.reflexes)

    def __contains__(self, reflex: object) -> bool:
        return reflex in self.reflexes

    def __str__(self) -> str:
        if not self.reflexes:
            return "off"
        if self.reflexes == ON:
            return "on"
        return "all" if self.reflexes == REFLEXES else ",".join(self.reflexes)

    @property
    def inputs(self) -> tuple[str, ...]:
        """The sense inputs these reflexes read, in SENSE_INPUTS order."""
        used = {n for r in self.reflexes for n in REFLEX_INPUTS[r]}
        return tuple(n for n in SENSE_INPUTS if n in used)


#: The reflexes a walk steered by a target's bearing (`astrocpg approach`) leaves out: the
#: heading hold would hold the old heading against the bearing it steers by (docs/senses.md:
#: 2 of 10 seeds reached the target beyond an obstacle with it, 10 of 10 without).
STEERED_WITHOUT: tuple[str, ...] = ("heading",)


def steered(config: SensesConfig) -> SensesConfig:
    """The reflexes of ``config`` that a target-steered walk runs: ``on`` is elevator,posture
    and ``all`` elevator,load,posture there."""
    return SensesConfig(tuple(r for r in config.reflexes if r not in STEERED_WITHOUT))


def parse_steered(text: "str | SensesConfig | bool | None") -> SensesConfig:
    """`approach`'s ``--senses``: as `SensesConfig.parse`, then `steered`; a list that names
    the heading reflex is refused (on and all run without it), not silently cut short."""
    config = SensesConfig.parse(text)
    named = (isinstance(text, str) and text.strip() not in ("on", "all")) \
        or (isinstance(text, (list, tuple)) and ",".join(map(str, text)).strip() not in ("on", "all"))
    left = [r for r in STEERED_WITHOUT if r in config]
    if named and left:
        raise AstrocpgError(param="senses", value=text,
                            reason=f"names {left[0]}, which approach leaves out: it steers by the target's bearing "
                                   f"(on runs {steered(SensesConfig(ON))}, all {steered(SensesConfig(REFLEXES))})")
    return steered(config)


class BodyReading(Protocol):
    """What the encoder reads each tick (the robot's ``Measurement`` has these fields)."""

    @property
    def roll_rad(self) -> float: ...

    @property
    def pitch_rad(self) -> float: ...

    @property
    def yaw_rate_rad_s(self) -> float: ...

    @property
    def foot_forces_n(self) -> Sequence[float]: ...

    @property
    def tracking_error_rad(self) -> Sequence[float]: ...


#: The shipped set whose [senses] values are the senses of every set that has none (1.2,
#: 1.3), so `--senses on` with the paper's set uses them: 1.15's, the fault-gated stroke
#: extension with its stumble reset, the incline gate and the rear guard (1.13's), the gentler
#: heading hold (1.14's) and the stronger extension once a coxa servo has failed (docs/senses.md;
#: 1.13's before them, 1.9's before that, whose walks 1.13's equal wherever the body neither
#: stays pitched up nor rears up, and 1.5's before that, whose walks 1.9's equal wherever no
#: coxa fails).
SENSES_VERSION = "astrocpg-cpg-1.15"


def _newest_senses() -> SensesParams:
    sp = load_params(SENSES_VERSION).senses
    if sp is None:
        raise AstrocpgError(param="params", value=SENSES_VERSION, reason="has no [senses] section")
    return sp


#: The [senses] values used when a set has none: those of SENSES_VERSION, read from its file
#: (one source of truth).
DEFAULT_SENSES: SensesParams = _newest_senses()


def check_senses(p: SensesParams) -> SensesParams:
    """Cross-field rules of [senses] (each field's own range is the parameter set's)."""
    if not p.danger_near_m < p.danger_far_m:
        raise AstrocpgError(param="senses.danger_far_m", value=p.danger_far_m, reason="must be more than danger_near_m")
    for name in ("w_load_unloaded", "w_support_veto", "w_steer_veto", "w_lift_window_shut", "w_stroke_damp",
                 "w_stumble_reset", "w_handover_load", "w_handover_drop", "w_incline_stumble",
                 "w_incline_posture", "w_rear_guard_block"):
        if getattr(p, name) > 0:
            raise AstrocpgError(param=f"senses.{name}", value=getattr(p, name), reason="is an inhibition: must be <= 0")
    if p.w_handover_hold < 0:
        raise AstrocpgError(param="senses.w_handover_hold", value=p.w_handover_hold,
                            reason="counts the pending lift spikes: must be >= 0 (0: no handover gate)")
    if p.w_handover_hold and p.handover_release.vth_mant != p.w_handover_hold - 1:
        raise AstrocpgError(param="senses.handover_release.vth_mant", value=p.handover_release.vth_mant,
                            reason=f"must be w_handover_hold - 1 ({p.w_handover_hold - 1}): HT fires once per "
                                   "pending lift spike")
    return p


def senses_params(params: CpgParams | None) -> SensesParams:
    """A set's [senses] section, or the defaults (SENSES_VERSION's values) for a set without one."""
    sp = None if params is None else params.senses
    return DEFAULT_SENSES if sp is None else check_senses(sp)


class SenseEncoder:
    """Body readings to the sense inputs' rates (Hz), in ``config.inputs`` order."""

    def __init__(self, params: SensesParams, config: SensesConfig, tick_s: float = 0.01) -> None:
        self.p = params
        self.tick_s = float(tick_s)
        self.yaw_turned = 0.0  # rad the body has turned (+ = left) since the last event
        self.config = config
        self.names = input_names(params, config)
        idx = {n: i for i, n in enumerate(SENSE_INPUTS)}
        self._sel = np.array([idx[n] for n in self.names if n in idx], dtype=np.intp)
        # the fault gate's coxa error magnitudes, appended after the other inputs (input_names' order)
        self._cerr = fault_gate_on(params, config)
        self._coxa = np.array([JOINTS.index(f"{leg}_coxa") for leg in LEGS], dtype=np.intp)
        self._incline = incline_gate_on(params, config)
        # the rear guard's nose-up pitch, appended after them
        self._rear = rear_guard_input_on(params, config)
        p = params
        # gains and floors per SENSE_INPUTS entry
        self._gain = np.array([p.load_hz_per_n] * len(LOAD_INPUTS) + [p.err_hz_per_rad] * len(ERR_INPUTS)
                              + [p.tilt_hz_per_rad] * 2 + [p.pitch_hz_per_rad] * 2 + [0.0] * len(YAW_INPUTS))
        self._floor = np.array([p.load_floor_n] * len(LOAD_INPUTS) + [p.err_floor_rad] * len(ERR_INPUTS)
                               + [p.tilt_deadband_rad] * 2 + [p.pitch_deadband_rad, p.pitch_up_deadband_rad]
                               + [0.0] * len(YAW_INPUTS))
        self._raw = np.zeros(len(SENSE_INPUTS))

    def signals(self, foot_forces_n: Iterable[float], tracking_error_rad: Iterable[float], roll_rad: float,
                pitch_rad: float, yaw_rate_rad_s: float) -> np.ndarray:
        """Every input's raw signal (before gain and floor), in SENSE_INPUTS order."""
        r = self._raw
        f = np.asarray(foot_forces_n, dtype=float)
        e = np.asarray(tracking_error_rad, dtype=float)
        if f.shape != (len(LEGS),) or e.shape != (len(JOINTS),):
            raise AstrocpgError(param="senses", value=f"{f.shape}, {e.shape}",
                                reason=f"needs {len(LEGS)} foot forces and {len(JOINTS)} tracking errors")
        nl, ne = len(LOAD_INPUTS), len(ERR_INPUTS)
        r[:nl] = f
        # the flexor direction of each servo: coxa forward, tibia up (a leg held back or down)
        r[nl:nl + ne] = e
        r[nl + ne:nl + ne + 4] = (roll_rad, -roll_rad, pitch_rad, -pitch_rad)
        r[nl + ne + 4:] = (yaw_rate_rad_s, -yaw_rate_rad_s)
        return r

    def reset(self) -> None:
        self.yaw_turned = 0.0

    def rates(self, foot_forces_n: Iterable[float], tracking_error_rad: Iterable[float], roll_rad: float,
              pitch_rad: float, yaw_rate_rad_s: float) -> np.ndarray:
        """The rates (Hz) of ``self.names`` for these signals."""
        raw = self.signals(foot_forces_n, tracking_error_rad, roll_rad, pitch_rad, yaw_rate_rad_s)
        if not np.isfinite(raw).all():
            i = int(np.flatnonzero(~np.isfinite(raw))[0])
            raise AstrocpgError(param=SENSE_INPUTS[i], value=float(raw[i]), reason="is not a finite body signal")
        hz = np.minimum(self.p.max_hz, self._gain * np.maximum(0.0, raw - self._floor))
        # the yaw events: one tick at 1000 Hz per yaw_event_rad turned (at most one a tick)
        self.yaw_turned += float(yaw_rate_rad_s) * self.tick_s
        q = self.p.yaw_event_rad
        ny = len(SENSE_INPUTS) - len(YAW_INPUTS)
        if self.yaw_turned >= q:
            hz[ny] = 1000.0
            self.yaw_turned -= q
        elif self.yaw_turned <= -q:
            hz[ny + 1] = 1000.0
            self.yaw_turned += q
        if not (self._cerr or self._incline or self._rear):
            return hz[self._sel]
        parts = [hz[self._sel]]
        if self._cerr:
            e = np.abs(np.asarray(tracking_error_rad, dtype=float)[self._coxa])
            parts.append(np.minimum(self.p.max_hz, self.p.fault_hz_per_rad * np.maximum(0.0, e - self.p.fault_floor_rad)))
        if self._incline:  # nose up is a negative pitch
            up = -float(pitch_rad) - self.p.incline_deadband_rad
            parts.append(np.array([min(self.p.max_hz, self.p.incline_hz_per_rad * max(0.0, up))]))
        if self._rear:  # the rear guard's, after it
            up = -float(pitch_rad) - self.p.rear_guard_floor_rad
            parts.append(np.array([min(self.p.max_hz, self.p.rear_guard_hz_per_rad * max(0.0, up))]))
        return np.concatenate(parts)

    def rates_for(self, m: BodyReading) -> np.ndarray:
        """The rates for one tick's reading (a robot ``Measurement``)."""
        return self.rates(m.foot_forces_n, m.tracking_error_rad, m.roll_rad, m.pitch_rad, m.yaw_rate_rad_s)


def describe(params: SensesParams) -> dict[str, float]:
    """The encoding's numbers, for summaries."""
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)
            if isinstance(getattr(params, f.name), float) and not math.isnan(getattr(params, f.name))}


def with_senses(params: CpgParams, updates: dict[str, object] | None = None) -> CpgParams:
    """``params`` with a [senses] section (its own, or the defaults of SENSES_VERSION) and ``updates``
    applied by dotted key (``{"senses.lift_max_rad": 0.4}``): how a study varies the senses
    on a set that has none (the paper's 1.2)."""
    from .params import _section_to_dict, params_from_dict

    d = params.to_dict()
    if "senses" not in d:
        d["senses"] = _section_to_dict(DEFAULT_SENSES)
    out = params_from_dict(d)
    return out.replace(dict(updates)) if updates else out


def senses_source(params: CpgParams) -> str:
    """Which shipped set's [senses] values ``params`` walks with (SENSES_VERSION's for a set
    without a section; a set's own otherwise, named by the shipped set that has the same
    values, as `senses_of` gives them), or ``"own"`` when no shipped set has them."""
    from .params import shipped_versions

    sp = senses_params(params)
    if sp == DEFAULT_SENSES:
        return SENSES_VERSION
    for v in reversed(shipped_versions()):
        if load_params(v).senses == sp:
            return v
    return "own"


def senses_of(version: str, params: CpgParams | None = None) -> CpgParams:
    """``params`` (the paper's set by default) with the [senses] section of shipped set
    ``version``: one set's senses measured on another's CPG, as ``--senses on`` puts
    SENSES_VERSION's on the paper's set."""
    from .params import default_params

    sp = load_params(version).senses
    if sp is None:
        raise AstrocpgError(param="params", value=version, reason="has no [senses] section")
    return dataclasses.replace(default_params() if params is None else params, senses=sp)


#: The danger loop's inputs: an obstacle on the left / on the right of the heading.
DANGER_INPUTS: tuple[str, ...] = ("danger_left", "danger_right")


def danger_seed(seed: int, name: str) -> int:
    """The Poisson seed of a danger input (after every sense input's)."""
    return (int(seed) * 64 + 5000 + len(SENSE_INPUTS) + DANGER_INPUTS.index(name)) % 2**63


class DangerSensor:
    """The paper's second perception-action loop: a dangerous object's distance drives the
    robot away. Each obstacle (x, y, r) within ``danger_cone_rad`` of the heading adds to the
    input of its side (bearing + = left) a rate that grows from 0 at a clearance of
    ``danger_far_m`` to ``max_hz`` at ``danger_near_m`` (clearance = distance from the torso
    centre to the obstacle's surface), times 1 - |bearing| / danger_cone_rad (dead ahead
    counts fully, beside the path not at all); the network turns away from the side that spikes.
    An obstacle dead ahead counts as left: any asymmetry decides, and the turn it starts
    moves the obstacle further to that side."""

    def __init__(self, obstacles: Sequence[tuple[float, float, float]], params: SensesParams) -> None:
        self.obstacles = [(float(x), float(y), float(r)) for x, y, r in obstacles]
        self.p = params

    def rates(self, x: float, y: float, heading_rad: float) -> tuple[float, float]:
        """(danger_left, danger_right) rates (Hz) for a torso at (x, y) with ``heading_rad``."""
        p = self.p
        left = right = 0.0
        for ox, oy, r in self.obstacles:
            d = math.hypot(ox - x, oy - y) - r
            b = (math.atan2(oy - y, ox - x) - heading_rad + math.pi) % (2.0 * math.pi) - math.pi
            if abs(b) > p.danger_cone_rad or d >= p.danger_far_m:
                continue
            # nearer and more nearly ahead is more dangerous: an obstacle beside the path is passed
            s = min(1.0, (p.danger_far_m - d) / (p.danger_far_m - p.danger_near_m)) * (1.0 - abs(b) / p.danger_cone_rad)
            if b >= 0.0:
                left += s * p.max_hz
            else:
                right += s * p.max_hz
        return min(left, p.max_hz), min(right, p.max_hz)
