"""The CPG's one parameter set, typed: a frozen dataclass per section, a doc per field.

The schema *is* the dataclasses below: the TOML loader, the strictness (unknown or
missing names are errors), the range checks, dotted access for studies
(``params.get("motor.coxa_delay")``) come from their fields, and a test checks
docs/parameters.md against them. Shipped sets live in ``sets/<version>.toml`` and load by version
(``load_params("astrocpg-cpg-1.2")``); any other TOML file loads by path.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import tomli_w

from ..errors import AstrocpgError
from ..loihi import registers as R
from ..loihi.toml_io import read_toml

SETS_DIR = Path(__file__).with_name("sets")
#: The set every command uses unless told otherwise.
DEFAULT_VERSION = "astrocpg-cpg-1.2"
#: The only values the loop, the decoder and the ROS nodes honour (see TimingParams).
SUPPORTED_T_EPOCH = 10
SUPPORTED_STEP_MS = 1.0
#: One control tick (s): T_epoch steps of 1 ms, the 100 Hz period of the loop, the decoder
#: and the ROS nodes. The one definition; every other module imports it.
TICK_S: float = SUPPORTED_T_EPOCH * SUPPORTED_STEP_MS / 1000.0


class ParamsError(AstrocpgError):
    """A parameter set that is malformed, incomplete or out of range; names the key."""


def doc(text: str, *, lo: float | None = None, hi: float | None = None, toml: str | None = None,
        rng: R.Range | None = None) -> Any:
    """A dataclass field carrying its one-line doc, its allowed range and its TOML name."""
    if rng is not None:
        lo, hi = rng.lo, rng.hi
    return field(metadata={"doc": text, "lo": lo, "hi": hi, "toml": toml})


def later(text: str, default: Any, *, lo: float | None = None, hi: float | None = None,
          rng: R.Range | None = None) -> Any:
    """A field added after sets that lack it had shipped: a set that does not name it takes
    ``default`` (which builds what those sets built), and a value equal to ``default`` is left
    out of the set's tables, so the older sets' dumps and fingerprints stay as they were."""
    f = doc(text, lo=lo, hi=hi, rng=rng)
    return field(default=default, metadata={**f.metadata, "later": True})


def _is_later(f: dataclasses.Field) -> bool:
    return bool(f.metadata.get("later"))


# -- registers of one compartment kind ------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class Registers:
    """A compartment's Loihi 1 registers (docs/loihi.md); unset ones take the chip's defaults."""

    decay_u: int = doc("current decay, 0 (keep) .. 4096 (forget each step)", rng=R.DECAY)
    decay_v: int = doc("voltage decay, 0 (perfect integrator) .. 4096", rng=R.DECAY)
    vth_mant: int = doc("threshold mantissa (threshold = vth_mant << 6)", rng=R.VTH_MANT)
    bias_mant: int = doc("constant input mantissa added every step", rng=R.BIAS_MANT)
    bias_exp: int = doc("bias exponent", rng=R.BIAS_EXP)
    refractory: int = doc("steps held after a spike (1 = no hold)", rng=R.REFRACTORY)
    vmin: int = doc("lower voltage limit", rng=R.VMIN)
    vmax: int = doc("upper voltage limit", rng=R.VMAX)

    def as_kwargs(self) -> dict[str, int]:
        """Keyword arguments for `Network.add_compartment`."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def to_toml(self) -> dict[str, int]:
        """Only the registers that differ from the chip's defaults (decays always)."""
        d = REGISTER_DEFAULTS
        return {k: v for k, v in self.as_kwargs().items() if k in ("decay_u", "decay_v") or v != d[k]}


#: The chip's defaults of the optional registers (decay_u and decay_v are required).
REGISTER_DEFAULTS: dict[str, int] = {
    "vth_mant": 0, "bias_mant": 0, "bias_exp": 0, "refractory": 1, "vmin": -R.V_LIMIT, "vmax": R.V_LIMIT,
}
REQUIRED_REGISTERS = ("decay_u", "decay_v")


# -- the sections ----------------------------------------------------------------------

@dataclass(frozen=True, kw_only=True)
class TimingParams:
    """The chip's clock against the control loop."""

    t_epoch: int = doc("emulator steps per control tick (the paper's T_epoch); only 10 is supported: "
                       "the loop, decoder and ROS nodes tick at 100 Hz", lo=SUPPORTED_T_EPOCH, hi=SUPPORTED_T_EPOCH)
    step_ms: float = doc("one Loihi step in ms; only 1.0 is supported: Poisson rates are per 1 ms step",
                         lo=SUPPORTED_STEP_MS, hi=SUPPORTED_STEP_MS)


@dataclass(frozen=True, kw_only=True)
class InputParams:
    """The sensory Poisson input onto BN_L and BN_R."""

    w_inp: int = doc("weight onto each triplet BN's Inp (the fast drive CI integrates)", rng=R.WEIGHT_MANT)
    w_am: int = doc("weight onto each triplet BN's AM (the slow astrocytic drive)", rng=R.WEIGHT_MANT)
    exp: int = doc("weight exponent of both", rng=R.WEIGHT_EXP)
    delay_r: int = doc("extra delay (steps) of BN_R's copy: breaks the start-up symmetry", rng=R.DELAY)


@dataclass(frozen=True, kw_only=True)
class BurstingNeuronParams:
    """One astrocyte-gated bursting neuron: Inp, AM, CI, S, IN (docs/cpg.md)."""

    inp: Registers = doc("Inp: filters the input into a voltage")
    am: Registers = doc("AM: the astrocyte, a slow integrator that gates CI")
    ci: Registers = doc("CI: integrates Inp's voltage while AM flags; bursts while above threshold")
    s: Registers = doc("S: spikes via OR whenever CI flags")
    in_: Registers = doc("IN: counts S spikes; its threshold is burst_spikes * w_s_in - 1", toml="in")
    burst_spikes: int = doc("N: S spikes per burst (IN fires on the N-th)", lo=1, hi=R.VTH_MANT.hi)
    w_s_in: int = doc("S -> IN weight (one count per spike)", lo=1, hi=R.WEIGHT_MANT.hi)
    w_in_ci: int = doc("IN -| CI weight: the burst reset", rng=R.WEIGHT_MANT)
    exp_in_ci: int = doc("exponent of the reset weight", rng=R.WEIGHT_EXP)


@dataclass(frozen=True, kw_only=True)
class TibiaBnParams(BurstingNeuronParams):
    """The six BN_T, paced by their triplet's BN."""

    w_drive_inp: int = doc("triplet BN's S -> BN_T's Inp (the pacing drive)", rng=R.WEIGHT_MANT)
    w_drive_am: int = doc("triplet BN's S -> BN_T's AM", rng=R.WEIGHT_MANT)
    exp_drive: int = doc("exponent of both drive weights", rng=R.WEIGHT_EXP)


@dataclass(frozen=True, kw_only=True)
class NetworkParams:
    """The half-centres' coupling."""

    w_mutual: int = doc("BN_L.S -| BN_R.CI and back: mutual inhibition during a burst", rng=R.WEIGHT_MANT)
    exp_mutual: int = doc("its exponent", rng=R.WEIGHT_EXP)
    w_handover: int = doc("BN_L.IN -> BN_R.CI and back: the ending burst hands over", rng=R.WEIGHT_MANT)
    exp_handover: int = doc("its exponent", rng=R.WEIGHT_EXP)


@dataclass(frozen=True, kw_only=True)
class MotorParams:
    """The 24 motor neurons and their drive."""

    fmn: Registers = doc("flexor motor neurons F_C, F_T")
    emn: Registers = doc("coxa extensor E_C")
    et: Registers = doc("tibia extensor E_T (a slow current: one input spike fires a train)")
    tonic_bias_mant: int = doc("tonic depolarization of every extensor, below threshold alone", rng=R.BIAS_MANT)
    w_bnt_fmn: int = doc("BN_T.S -> F_T (lift)", rng=R.WEIGHT_MANT)
    w_bnt_emn: int = doc("BN_T.S -| E_T: no extension while lifting", rng=R.WEIGHT_MANT)
    w_bnt_coxa: int = doc("BN_T.S -> own F_C and the opposite leg's E_C", rng=R.WEIGHT_MANT)
    w_contra_emn: int = doc("F_T and E_T -| the opposite leg's E_T", rng=R.WEIGHT_MANT)
    w_lower: int = doc("triplet BN's IN -> E_T of its legs: lower the feet at the end of the phase",
                       rng=R.WEIGHT_MANT)
    exp_lower: int = doc("exponent of w_lower", rng=R.WEIGHT_EXP)
    exp: int = doc("exponent of the excitatory motor weights", rng=R.WEIGHT_EXP)
    exp_inh: int = doc("exponent of the inhibitory motor weights", rng=R.WEIGHT_EXP)
    coxa_delay: int = doc("axonal delay (steps) of BN_T -> F_C and E_C", rng=R.DELAY)


@dataclass(frozen=True, kw_only=True)
class DecoderParams:
    """The paper's eq. 4: each spike moves a joint by range / T_j."""

    coxa_range: tuple[float, float] = doc("coxa range [lo, hi] in rad; + swings the foot forward", lo=-1.0, hi=1.0)
    tibia_range: tuple[float, float] = doc("tibia range [lo, hi] in rad; + lifts the foot", lo=-1.0, hi=1.0)
    coxa_tolerance: int = doc("T_j: F_C/E_C spikes for the full coxa range", lo=1, hi=1000)
    tibia_tolerance: int = doc("T_j: F_T/E_T spikes for the full tibia range", lo=1, hi=1000)


@dataclass(frozen=True, kw_only=True)
class GaitsParams:
    """The multi-gait network of cpg/gaits.py (docs/gaits.md): rings, commands, relays."""

    command_hz: float = doc("rate (Hz) of a gait or backward command input while it is on", lo=1.0, hi=1000.0)
    turn_max_hz: float = doc("rate (Hz) of the inner side's turn input at turn = +-1", lo=0.0, hi=1000.0)
    gate: Registers = doc("G and D: leaky integrators of a command input; flag while it is on")
    w_gate: int = doc("command input -> G / D weight", rng=R.WEIGHT_MANT)
    ring_delay: int = doc("sensory delay step (steps) between successive BNs of a ring: start-up order", rng=R.DELAY)
    w_cross: int = doc("S -| CI of every BN of the other rings (exponent network.exp_mutual)", rng=R.WEIGHT_MANT)
    stance: Registers = doc("SC: per-leg stance counters, perfect integrators of ring spikes")
    w_stance_tetrapod: int = doc("tetrapod BN's S -> SC of its stance legs (one E_C spike per ~11 S spikes)",
                                 rng=R.WEIGHT_MANT)
    w_stance_wave: int = doc("wave BN's S -> SC of its stance legs (one E_C spike per ~28 S spikes)",
                             rng=R.WEIGHT_MANT)
    w_turn: int = doc("turn input -| F_C and E_C of one side: vetoes the coxa spike of its step", rng=R.WEIGHT_MANT)
    relay: Registers = doc("RV: backward relays, AND(D) over their own input")
    w_relay_in: int = doc("coxa command (BN_T, BN_TG, SC) -> its relay", rng=R.WEIGHT_MANT)
    w_relay_veto: int = doc("relay -| the forward path's motor neuron", rng=R.WEIGHT_MANT)
    w_relay_out: int = doc("relay -> the antagonist motor neuron", rng=R.WEIGHT_MANT)


@dataclass(frozen=True, kw_only=True)
class SensingParams:
    """The target sensor of cpg/sensing.py (docs/terrain.md): distance -> drive, bearing -> turn."""

    noise_hz: float = doc("drive (Hz) nearer than stop_m: the sensory noise level", lo=0.0, hi=1000.0)
    walk_hz: float = doc("drive (Hz) at stop_m: the lowest rate that walks without pauses", lo=0.0, hi=1000.0)
    far_hz: float = doc("drive (Hz) from far_m on", lo=0.0, hi=1000.0)
    stop_m: float = doc("distance (m) under which the drive is noise_hz", lo=0.0, hi=10.0)
    far_m: float = doc("distance (m) from which the drive is far_hz", lo=0.0, hi=100.0)
    deadband_rad: float = doc("bearings (rad) within +-deadband_rad give no turn", lo=0.0, hi=3.1416)
    full_rad: float = doc("bearing (rad) of the strongest turn", lo=0.0, hi=3.1416)
    turn_max: float = doc("the strongest turn command (0..1)", lo=0.0, hi=1.0)


#: A per-joint stumble error weight that takes w_err_stumble's (below any weight mantissa).
AS_W_ERR_STUMBLE = R.WEIGHT_MANT.lo - 1


@dataclass(frozen=True, kw_only=True)
class SensesParams:
    """The body's senses as spike inputs and the reflex circuits they drive (cpg/senses.py,
    cpg/reflexes.py; docs/senses.md). Every input is a Poisson train whose rate the host sets
    each tick from the body's signals: rate = min(max_hz, gain * max(0, |signal| - floor))."""

    max_hz: float = doc("highest rate (Hz) of any sense input (1000 = one spike every 1 ms step)", lo=0.0, hi=1000.0)
    load_hz_per_n: float = doc("foot load: Hz per N of contact normal force above load_floor_n", lo=0.0, hi=1000.0)
    load_floor_n: float = doc("foot load (N) that gives no spikes (a grazing contact)", lo=0.0, hi=100.0)
    err_hz_per_rad: float = doc("tracking error: Hz per rad of commanded-minus-measured angle above err_floor_rad",
                                lo=0.0, hi=100000.0)
    err_floor_rad: float = doc("tracking error (rad) that gives no spikes: the servo's ordinary lag", lo=0.0, hi=3.0)
    tilt_hz_per_rad: float = doc("roll: Hz per rad beyond tilt_deadband_rad", lo=0.0, hi=100000.0)
    tilt_deadband_rad: float = doc("roll (rad) that gives no spikes", lo=0.0, hi=1.0)
    pitch_hz_per_rad: float = doc("pitch: Hz per rad beyond pitch_deadband_rad (0: the posture reflex levels the "
                                  "roll only, and the network has no pitch inputs)", lo=0.0, hi=100000.0)
    pitch_deadband_rad: float = doc("nose-down pitch (rad) that gives no spikes", lo=0.0, hi=1.0)
    pitch_up_deadband_rad: float = doc("nose-up pitch (rad) that gives no spikes: an uphill slope's own pitch is left "
                                       "alone, a body rearing up is not", lo=0.0, hi=1.0)
    yaw_event_rad: float = doc("yaw: the turn (rad) one event stands for; an event is one tick of its input at 1000 Hz "
                               "(T_epoch spikes), sent when the integrated yaw rate has turned that far", lo=1e-5, hi=1.0)
    # elevator
    swing_window: Registers = doc("LW: the lift window, up from the leg's F_T spikes, shut by its first E_T spike")
    w_lift_window: int = doc("F_T -> LW", rng=R.WEIGHT_MANT)
    w_lift_window_shut: int = doc("E_T -| LW (exponent 7: shuts it at once)", rng=R.WEIGHT_MANT)
    stumble_window: Registers = doc("SW: the stumble window, a leaky copy of F_T arriving stumble_delay later")
    w_stumble_window: int = doc("F_T -> SW", rng=R.WEIGHT_MANT)
    stumble_delay: int = doc("axonal delay (steps) of F_T -> SW: lift-off's own load is not a stumble", rng=R.DELAY)
    stumble: Registers = doc("ST: AND(SW) relay of the foot's load and coxa error spikes: a swing foot that hits something")
    w_load_stumble: int = doc("load input -> ST", rng=R.WEIGHT_MANT)
    w_err_stumble: int = doc("coxa and tibia tracking error inputs -> ST (unless w_err_stumble_coxa / _tibia give a "
                             "joint its own weight)", rng=R.WEIGHT_MANT)
    unload: Registers = doc("UL: fires every step once the foot's load spikes have been silent for a few steps "
                            "(the foot has let go)")
    w_load_unload: int = doc("load input -| UL", rng=R.WEIGHT_MANT)
    unload_window: Registers = doc("UW: a leaky latch of UL's spikes (open for some 300 ms once the foot has let go, "
                                   "shut long before the next swing): the foot has unloaded in this swing; ST becomes "
                                   "AND(SW, UW)")
    w_unload_window: int = doc("UL -> UW (0: no unload gate, ST is AND(SW) and a lift-off still loaded inside the "
                               "stumble window reads as a stumble)", rng=R.WEIGHT_MANT)
    memory: Registers = doc("MEM: slow integrator of the leg's stumbles (and its anterior neighbour's)")
    w_memory: int = doc("ST -> own MEM", rng=R.WEIGHT_MANT)
    w_spread: int = doc("ST -> MEM of the ipsilateral legs behind it", rng=R.WEIGHT_MANT)
    elevator: Registers = doc("EL: reflex tibia flexor; PASS(gate=LW, value=MEM) fires at a rate set by MEM while the leg swings")
    w_stumble_lift: int = doc("ST -> EL: the stumble lifts at once", rng=R.WEIGHT_MANT)
    release: Registers = doc("ER: tonic release of the extra lift (bias-driven, a fixed rate)")
    lift_max_rad: float = doc("largest extra tibia lift (rad) of the elevator channel", lo=0.0, hi=1.5)
    lift_tolerance: int = doc("EL/ER spikes for the full extra lift (eq. 4's T_j)", lo=1, hi=1000)
    ride: Registers = doc("RD: reflex tibia extensor; BLOCK(gate=LS, value=MR) fires at a rate set by MEM's copy while the leg stands")
    ride_max_rad: float = doc("largest stance extension (rad) of the ride channel: the torso rides higher", lo=0.0, hi=0.5)
    ride_tolerance: int = doc("RD/RU spikes for the full stance extension", lo=1, hi=1000)
    # load and coordination
    unloaded: Registers = doc("U: fires every step unless the foot's load spikes hold it down")
    w_load_unloaded: int = doc("load input -| U", rng=R.WEIGHT_MANT)
    w_support_veto: int = doc("U -| F_T of the leg's neighbours (ipsilateral and opposite): no lift while a supporter is unloaded",
                              rng=R.WEIGHT_MANT)
    # posture
    posture: Registers = doc("PF / PX: relays of the tilt inputs onto one leg's tibia (flex / extend)")
    w_posture: int = doc("tilt input -> PF / PX", rng=R.WEIGHT_MANT)
    posture_max_rad: float = doc("largest posture offset (rad) of a tibia, either way", lo=0.0, hi=1.0)
    posture_tolerance: int = doc("PF/PX spikes for the full posture offset (one side)", lo=1, hi=10000)
    posture_return: Registers = doc("QF / QX: ADD(PI) / ADD(PN) integrate-and-fire over a copy of the posture offset; "
                                    "they fire at a rate proportional to it (vth_mant steps per spike and spike of "
                                    "offset) and undo it through PX / PF: the offset returns to 0 once the body is "
                                    "level, with a time constant of vth_mant steps")
    w_posture_return: int = doc("QF / QX -> PF / PX (0: no return circuit, the offset is a pure integral)",
                                rng=R.WEIGHT_MANT)
    # heading hold
    heading: Registers = doc("HL / HR: perfect integrators of the yaw events, of opposite signs: the heading error and its negative")
    w_heading: int = doc("yaw input -> its side's integrator (+) and the other's (-)", rng=R.WEIGHT_MANT)
    steer: Registers = doc("TL / TR: ADD(H) integrate-and-fire; a negative bias is the deadband: fire at a rate proportional to the heading error beyond it")
    w_steer_veto: int = doc("TL / TR -| one side's F_C and E_C (as a turn input's spike)", rng=R.WEIGHT_MANT)
    stroke_window: Registers = doc("GF / GE: a leg's stroke windows, open for the step after each of its F_C (GF) or E_C (GE) spikes")
    w_stroke_window: int = doc("F_C -> GF, E_C -> GE", rng=R.WEIGHT_MANT)
    boost: Registers = doc("VF / VE: leaky integrators of the other side's steer spikes: how far this side lags")
    w_boost: int = doc("TR -> VF / VE of the left legs, TL -> those of the right legs", rng=R.WEIGHT_MANT)
    stroke: Registers = doc("XF / XE: PASS(gate=GF|GE, value=VF|VE) integrate-and-fire: at each of the leg's coxa spikes "
                            "a share (VF / vth) of one more spike in the same direction")
    stroke_max_rad: float = doc("largest extra coxa stroke (rad) each way of the lagging side's legs (0: no stroke "
                                "extension, the heading held by the veto alone)", lo=0.0, hi=0.4)
    stroke_tolerance: int = doc("XF (XE) spikes for the full extra stroke forward (back); the leg's own E_C (F_C) "
                                "spikes release it as fast", lo=1, hi=1000)
    # the stroke extension's fault gate: only a failed coxa servo lets the extension act
    fault_hz_per_rad: float = doc("coxa error magnitude (the cerr inputs): Hz per rad of |commanded - measured| coxa "
                                  "angle above fault_floor_rad (0: no cerr inputs and no fault gate, the stroke "
                                  "extension acts wherever the hold steers)", lo=0.0, hi=1000000.0)
    fault_floor_rad: float = doc("coxa error magnitude (rad) that gives no cerr spikes: above a healthy servo's lag "
                                 "at the end of a stroke, below a stuck one's", lo=0.0, hi=3.0)
    sustain: Registers = doc("SE: per coxa, a counter of its cerr spikes that its negative bias empties while they "
                             "stop: it fires once the error has stayed above the floor for vth / (w - bias) steps "
                             "(a stuck servo's whole stroke hold; a healthy servo's lag decays sooner)")
    w_sustain: int = doc("cerr input -> SE", rng=R.WEIGHT_MANT)
    fault_memory: Registers = doc("FL / FR: leaky integrators (a few s) of the SE spikes of the left / right coxae; their flag (v > vth) "
                                  "is the fault gate: a servo has failed")
    w_fault: int = doc("SE of a front or middle coxa -> its side's FL or FR", rng=R.WEIGHT_MANT)
    w_fault_hind: int = doc("SE of a hind coxa -> its side's FL or FR (0: a failed hind coxa leaves the gate shut; "
                            "the veto alone holds its heading)", rng=R.WEIGHT_MANT)
    fault_relay: Registers = doc("SL / SR: AND(FL) / AND(FR) relays of TR / TL: the steer spikes that charge the "
                                 "lagging side's VF / VE, passed only while the fault gate is open")
    w_fault_relay: int = doc("TR -> SL, TL -> SR", rng=R.WEIGHT_MANT)
    w_stroke_damp: int = doc("TL -| VF / VE of the left legs, TR -| those of the right legs: steering back the other "
                             "way discharges the extension, so the heading does not settle past the command "
                             "(the overshoot; 0: none)", rng=R.WEIGHT_MANT)
    w_stumble_reset: int = later("ST -| SE of the same leg (exponent 7; set 1.9): a stumble (the elevator's ST: a "
                                 "swing foot loaded, or held back) empties the leg's error counter, so a leg held by "
                                 "the ground is not taken for a failed coxa (0: no reset, SE counts every error as "
                                 "1.8's)", 0, rng=R.WEIGHT_MANT)
    # danger: the obstacle loop
    danger_near_m: float = doc("danger: clearance (m, obstacle surface to torso centre) at which the danger "
                               "input runs at max_hz", lo=0.0, hi=10.0)
    danger_far_m: float = doc("danger: clearance (m) from which the danger input is silent", lo=0.0, hi=10.0)
    danger_cone_rad: float = doc("danger: obstacles within this bearing (rad) of the heading are seen", lo=0.0, hi=3.1416)
    # keys added after sets 1.4-1.9 shipped (`later`): a set that leaves one out builds what it built
    # the elevator's release at touchdown (set 1.7; w_touchdown_release = 0: not built)
    touchdown: Registers = later("TD: BLOCK(gate=LT, value=LD) integrate-and-fire: fires while the foot is loaded and "
                                 "its lift window is shut (LT: a copy of the lift window LW; LD: a leaky copy of the "
                                 "foot's load spikes), at a rate set by the load",
                                 Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 0, "vth_mant": 850,
                                              "vmin": 0}))
    touchdown_load: Registers = later("LD: a leaky copy of the foot's load spikes, TD's value",
                                      Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 410,
                                                   "vth_mant": 100, "vmin": 0}))
    w_touchdown_load: int = later("load input -> LD", 60, rng=R.WEIGHT_MANT)
    w_touchdown_release: int = later("TD -> ER: a landed foot releases its extra lift faster than ER's tonic rate "
                                     "(0: no touchdown release, nothing of it built)", 0, rng=R.WEIGHT_MANT)
    touchdown_delay: int = later("axonal delay (steps) of load -> LD: how long a foot must have been down before "
                                 "its load releases the lift", 0, rng=R.DELAY)
    # the elevator's rear guard (set 1.12; w_rear_guard = 0: not built, no rear input): while the
    # body rears up (nose up beyond rear_guard_floor_rad) the hind legs take no extra lift
    rear_guard_hz_per_rad: float = later("the rear input: Hz per rad of nose-up pitch beyond rear_guard_floor_rad",
                                         10000.0, lo=0.0, hi=1000000.0)
    rear_guard_floor_rad: float = later("nose-up pitch (rad) that gives the rear input no spikes (a riser's own pitch "
                                        "under a straddling torso is some 0.2 rad)", 0.3, lo=0.0, hi=1.0)
    rear_guard: Registers = later("RG: the rearing flag, one for the body: a slow current (decay_u) of the rear input's "
                                  "spikes; it spikes every step while that current is above vth_mant, some 180 ms "
                                  "after each input spike",
                                  Registers(**{**REGISTER_DEFAULTS, "decay_u": 41, "decay_v": 4096, "vth_mant": 10,
                                               "vmin": 0}))
    w_rear_guard_input: int = later("rear input -> RG", 60, rng=R.WEIGHT_MANT)
    w_rear_guard: int = later("RG -> ER of each hind leg: a rearing body releases the hind legs' extra lift, one "
                              "release spike a step (0: no rear guard, nothing of it built)", 0, rng=R.WEIGHT_MANT)
    w_rear_guard_block: int = later("RG -| EL of each hind leg (exponent 7): no extra lift, from the memory or a "
                                    "stumble, while the body rears", -255, rng=R.WEIGHT_MANT)
    # the stumble's error input per joint (set 1.10; -256, below any weight: as w_err_stumble)
    w_err_stumble_coxa: int = later("coxa tracking error input -> ST (-256: w_err_stumble's weight)", AS_W_ERR_STUMBLE,
                                    lo=AS_W_ERR_STUMBLE, hi=R.WEIGHT_MANT.hi)
    w_err_stumble_tibia: int = later("tibia tracking error input -> ST (-256: w_err_stumble's weight)", AS_W_ERR_STUMBLE,
                                     lo=AS_W_ERR_STUMBLE, hi=R.WEIGHT_MANT.hi)

    # the stumble's load onset (set 1.10; w_onset_stumble = 0: not built, the load input drives ST itself)
    onset: Registers = later("OD: the load onset, ADD(LN) spiking: u a fast trace of the foot's load spikes, J the "
                             "negative of a slow one (LN), v their difference each step (decay_v 4096): fires while "
                             "the load rises, never while it holds or falls",
                             Registers(**{**REGISTER_DEFAULTS, "decay_u": 256, "decay_v": 4096, "vth_mant": 64}))
    onset_slow: Registers = later("LN: the negative slow trace of the foot's load spikes, OD's dendrite",
                                  Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 64, "vth_mant": 0}))
    w_onset_fast: int = later("load input -> OD (its fast trace, in u)", 16, rng=R.WEIGHT_MANT)
    w_onset_slow: int = later("load input -> LN (the slow trace, negative; w_onset_fast / onset.decay_u = "
                              "-w_onset_slow / onset_slow.decay_v: a steady load gives OD 0)", -4, rng=R.WEIGHT_MANT)
    w_onset_stumble: int = later("OD -> ST: a rising load is a stumble (0: no onset circuit, the load input drives "
                                 "ST with w_load_stumble)", 0, rng=R.WEIGHT_MANT)

    # the handover gate (set 1.16; w_handover_hold = 0: not built): a leg's tibia lift is
    # held while one of its supporters is unloaded, and released once they are all loaded
    handover_unload: Registers = later("UQ: per leg, fires every step once the foot's load input has been silent a "
                                       "few steps (a fast unload detector, as the unload gate's UL)",
                                       Registers(**{**REGISTER_DEFAULTS, "decay_u": 1024, "decay_v": 4096,
                                                    "vth_mant": 47, "bias_mant": 4000, "vmin": 0}))
    w_handover_load: int = later("load input -| UQ", -255, rng=R.WEIGHT_MANT)
    handover_gate: Registers = later("HG: per leg, a pass compartment whose flag is set while a UQ spike of one of "
                                     "the leg's supporters (ipsilateral neighbours and opposite leg) has just arrived",
                                     Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 4096,
                                                  "vth_mant": 1}))
    w_handover_gate: int = later("UQ of a supporter -> HG", 64, rng=R.WEIGHT_MANT)
    handover_hold: Registers = later("HA: per leg, a perfect integrator (vmin 0) of the leg's F_T spikes, emptied by "
                                     "its first E_T spike and drained by HT's spikes: the lift spikes still pending",
                                     Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 0, "vmin": 0,
                                                  "vmax": 16 * 64 * 16}))
    w_handover_hold: int = later("F_T -> HA: one pending lift spike (0: no handover gate, nothing of it built, the "
                                 "decoder reads F_T)", 0, rng=R.WEIGHT_MANT)
    handover_prelift: int = later("lift spikes of each swing that go out at once, supporters loaded or not (the "
                                  "tibia starts up but the foot, through the servo's lag, has not let go); the rest "
                                  "waits for the supporters (0: the whole lift waits)", 0, lo=0, hi=16)
    handover_held_windows: int = later("1: the elevator's lift windows (LW, SW, LS, and LU, LT where built) open on "
                                       "the held lift HT; 0: on F_T, as without the gate", 0, lo=0, hi=1)
    w_handover_drop: int = later("E_T -| HA (exponent 7): the leg's lowering drops a lift still pending", -255,
                                 rng=R.WEIGHT_MANT)
    handover_release: Registers = later("HT: per leg, BLOCK(gate=HG, value=HA) spiking: fires once per pending lift "
                                        "spike (vth_mant = w_handover_hold - 1; its spike takes one back from HA) "
                                        "while every supporter is loaded; the decoder reads it as the leg's tibia "
                                        "flexor",
                                        Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 4096,
                                                     "vth_mant": 15}))

    # the incline gate (set 1.11; w_incline_stumble = w_incline_posture = 0: not built): a nose-up
    # pitch that lasts is the ground's own, so it is no stumble and no tilt to level
    incline_hz_per_rad: float = later("incline: Hz per rad of nose-up pitch above incline_deadband_rad (the incline "
                                      "gate's input; 100,000: a spike every step from 0.01 rad above it, the input "
                                      "says whether the body is pitched up beyond it)", 100000.0, lo=0.0, hi=1000000.0)
    incline_deadband_rad: float = later("nose-up pitch (rad) that gives no incline spikes: below an uphill slope's "
                                        "own pitch, which a climb up stairs passes only part of the time", 0.22,
                                        lo=0.0, hi=1.0)
    incline: Registers = later("IC: leaky integrator (~2 s) of the incline input; its flag (v > vth) is a nose-up "
                               "pitch beyond the deadband for most of the last seconds: the ground itself rises "
                               "(vth 1434: 0.7 of the steps)",
                               Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 2, "vth_mant": 1434,
                                            "vmin": 0, "vmax": 1000000}))
    w_incline: int = later("incline input -> IC", 1, rng=R.WEIGHT_MANT)
    incline_flag: Registers = later("IK: AND(IC) spiking, bias-driven: fires every step while IC's flag is up",
                                    Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 4096,
                                                 "vth_mant": 47, "bias_mant": 4000, "vmin": 0}))
    w_incline_stumble: int = later("IK -| every ST: on a lasting incline no swing foot stumbles (0: IK does not reach "
                                   "the elevator)", 0, rng=R.WEIGHT_MANT)
    w_incline_posture: int = later("IK -| the posture's nose-up relays (PF of the front legs, PX of the hind legs): "
                                   "on a lasting incline the body is not levelled nose down, and the offset already "
                                   "built returns (0: IK does not reach the posture)", 0, rng=R.WEIGHT_MANT)

    def err_stumble_weights(self) -> tuple[int, int]:
        """The (coxa, tibia) error inputs' weights onto ST: each its own key, or w_err_stumble's."""
        return tuple(self.w_err_stumble if w == AS_W_ERR_STUMBLE else w  # type: ignore[return-value]
                     for w in (self.w_err_stumble_coxa, self.w_err_stumble_tibia))


@dataclass(frozen=True, kw_only=True)
class StrokeParams:
    """A stroke that grows with the drive (cpg/stroke.py, docs/tune.md): the stroke-gain neuron
    SG codes the sensory rate above a floor into its own rate; the decoder's ranges (and
    steps) are scaled by 1 + gain * SG's spikes per step over the last window."""

    sg: Registers = doc("SG: slow filter of the sensory input in u, an integrate-and-fire soma in v; its negative "
                        "bias is the floor (the rate below which it is silent), vmin 0 so it starts afresh")
    w_sg: int = doc("sensory input -> SG weight", rng=R.WEIGHT_MANT)
    exp_sg: int = doc("exponent of w_sg", rng=R.WEIGHT_EXP)
    window_ticks: int = doc("ticks over which the decoder reads SG's rate (spikes per step)", lo=1, hi=1000)
    coxa_gain: float = doc("coxa range scaled by 1 + coxa_gain * SG's spikes per step", lo=0.0, hi=100.0)
    tibia_gain: float = doc("tibia range (the lift) scaled by 1 + tibia_gain * SG's spikes per step", lo=0.0, hi=100.0)


@dataclass(frozen=True, kw_only=True)
class HandoverParams:
    """The handover (cpg/handover.py, docs/tune.md): PL, one per triplet, counts the triplet BN's
    spikes and lowers the swing triplet's feet on spike ``lower_at``, before the phase ends, so that
    they land as the other triplet lifts; ``lift_delay`` holds the lifting feet down longer; SP spreads
    the stance push over the phase (``stance_every``)."""

    lower_at: int = doc("the triplet BN's S spike of its burst on which PL lowers the swing feet (IN lowers "
                        "them on the last, burst_spikes; 0: no PL)", lo=0, hi=R.VTH_MANT.hi)
    w_lower: int = doc("PL -> the triplet's E_T (tibia extensors): the early lowering", rng=R.WEIGHT_MANT)
    exp_lower: int = doc("exponent of w_lower", rng=R.WEIGHT_EXP)
    lift_delay: int = doc("axonal delay (steps) of BN_T -> F_T and BN_T -| E_T (the lift; 0: as without "
                          "the section)", rng=R.DELAY)
    stance_every: int = doc("SP, the stance pacer: one stance stroke spike (E_C of the other triplet's legs) per "
                            "stance_every spikes of the swing triplet's BN, spread over the phase, in place of "
                            "BN_T's two bursts (0: the bursts, as without the section)", lo=0, hi=R.VTH_MANT.hi)
    stance_delay: int = doc("axonal delay (steps) of SP -> E_C", rng=R.DELAY)
    swing_every: int = later("SW, the swing pacer (set 1.2-stroke-pace): one swing stroke spike (F_C of its own "
                             "triplet's legs) per swing_every spikes of the triplet's BN, spread over the phase, in "
                             "place of BN_T's two bursts (0: the bursts, as without the key)", 0, lo=0,
                             hi=R.VTH_MANT.hi)
    swing_delay: int = later("axonal delay (steps) of SW -> F_C", 0, rng=R.DELAY)
    hold_steps: int = later("LH, the landing hold (set 1.2-stroke-pace): a triplet's tibia BNs may not start a "
                            "burst (its lift) until hold_steps steps after the other triplet's IN fired (that "
                            "triplet's lowering command); a timer TM counts the steps exactly. 0: no LH",
                            0, lo=0, hi=R.VTH_MANT.hi)
    w_hold: int = later("LH -| each tibia BN's CI of its triplet, every step of the hold", -255, rng=R.WEIGHT_MANT)
    exp_hold: int = later("exponent of w_hold", 2, rng=R.WEIGHT_EXP)


#: Section name in the TOML file -> its dataclass, in file order.
SECTIONS: dict[str, type] = {
    "timing": TimingParams,
    "input": InputParams,
    "triplet_bn": BurstingNeuronParams,
    "tibia_bn": TibiaBnParams,
    "network": NetworkParams,
    "motor": MotorParams,
    "decoder": DecoderParams,
}
#: Sections a set may leave out (then None): added after 1.2, so 1.2 loads and dumps as it was.
OPTIONAL_SECTIONS: dict[str, type] = {
    "gaits": GaitsParams,
    "sensing": SensingParams,
    "senses": SensesParams,
    "stroke": StrokeParams,
    "handover": HandoverParams,
}


@dataclass(frozen=True, kw_only=True)
class CpgParams:
    """A checked, immutable parameter set; ``version`` names it in every summary."""

    version: str
    timing: TimingParams
    input: InputParams
    triplet_bn: BurstingNeuronParams
    tibia_bn: TibiaBnParams
    network: NetworkParams
    motor: MotorParams
    decoder: DecoderParams
    gaits: GaitsParams | None = None
    sensing: SensingParams | None = None
    senses: SensesParams | None = None
    stroke: StrokeParams | None = None
    handover: HandoverParams | None = None
    #: Where the set was read from: a shipped version's name, a file's path, or None (built
    #: in code, e.g. by ``replace``). Not part of the values: equal sets compare equal.
    source: str | None = field(default=None, compare=False)

    @property
    def t_epoch(self) -> int:
        return self.timing.t_epoch

    def fingerprint(self) -> str:
        """SHA-256 of the set's values as canonical TOML: equal values, equal fingerprint."""
        return hashlib.sha256(tomli_w.dumps(self.to_dict()).encode()).hexdigest()

    def provenance(self) -> dict[str, Any]:
        """What a summary records of the set: version, source, content hash, and whether the
        values differ from the shipped set of the same version (a file edited but not renamed)."""
        shipped = SETS_DIR / f"{self.version}.toml"
        if shipped.is_file():
            modified: bool | None = params_from_dict(read_toml(shipped, "parameter file")).fingerprint() \
                != self.fingerprint()
        else:
            modified = None  # no shipped set of that name to compare with
        return {"version": self.version, "source": self.source, "sha256": self.fingerprint(),
                "differs_from_shipped": modified}

    def get(self, key: str) -> Any:
        """A value by dotted key: ``"motor.coxa_delay"``, ``"triplet_bn.am.vth_mant"``."""
        sec, rest = _split_key(key)
        obj: Any = getattr(self, sec)
        if obj is None:
            raise ParamsError(f"parameters: set {self.version!r} has no [{sec}] section ({key!r}){_with_section(sec)}")
        for part in rest:
            obj = getattr(obj, _attr(type(obj), part, key))
        return obj

    def replace(self, updates: dict[str, Any], version: str | None = None) -> "CpgParams":
        """A checked copy with values replaced by dotted key; the version stays unless given."""
        d = self.to_dict()
        for key, value in updates.items():
            sec, rest = _split_key(key)
            if not rest:
                raise ParamsError(f"parameters: {key!r} names a section, not a value")
            if sec not in d:
                raise ParamsError(f"parameters: set {self.version!r} has no [{sec}] section to change ({key!r})"
                                  f"{_with_section(sec)}")
            node, cls = d[sec], {**SECTIONS, **OPTIONAL_SECTIONS}[sec]
            for part in rest[:-1]:  # into a register table
                f = _fields(cls)[_attr(cls, part, key)]
                cls = _field_type(cls, f.name)
                if cls is not Registers:
                    raise ParamsError(f"parameters: {key!r}: {part!r} is not a table")
                if part not in node and _is_later(f):  # a later key left out at its default
                    node[part] = _section_value(f.default)
                node = node[part]
            _attr(cls, rest[-1], key)  # the name exists
            node[rest[-1]] = list(value) if isinstance(value, tuple) else value
        if version is not None:
            d["version"] = version
        return params_from_dict(d)

    def items(self) -> Iterator[tuple[str, Any]]:
        """Every scalar value by dotted key, in file order (registers expanded)."""
        for sec in (*SECTIONS, *OPTIONAL_SECTIONS):
            if getattr(self, sec) is not None:
                yield from _flatten(sec, getattr(self, sec))

    def to_dict(self) -> dict[str, Any]:
        """The TOML tables (plain dicts and lists), ``version`` first."""
        out: dict[str, Any] = {"version": self.version}
        for sec in (*SECTIONS, *OPTIONAL_SECTIONS):
            if getattr(self, sec) is not None:
                out[sec] = _section_to_dict(getattr(self, sec))
        return out

    def dump(self, path: str | Path) -> None:
        Path(path).write_text(tomli_w.dumps(self.to_dict()))


# -- loading and checking --------------------------------------------------------------

def _fields(cls: type) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(cls)}


def _toml_key(f: dataclasses.Field) -> str:
    return f.metadata.get("toml") or f.name


def _attr(cls: type, toml_key: str, full: str) -> str:
    """The attribute behind a TOML key of ``cls`` (``in`` -> ``in_``), or an error."""
    for f in dataclasses.fields(cls):
        if _toml_key(f) == toml_key:
            return f.name
    raise ParamsError(f"parameters: unknown parameter {full!r}")


def _field_type(cls: type, name: str) -> type:
    return typing.get_type_hints(cls)[name]


def _split_key(key: str) -> tuple[str, list[str]]:
    if not isinstance(key, str) or not key:
        raise ParamsError(f"parameters: key {key!r} is not 'section.name'")
    sec, *rest = key.split(".")
    if sec not in SECTIONS and sec not in OPTIONAL_SECTIONS:
        raise ParamsError(f"parameters: unknown section {sec!r} in {key!r}; "
                          f"known: {', '.join((*SECTIONS, *OPTIONAL_SECTIONS))}")
    return sec, rest


def _section_value(v: Any) -> Any:
    """A value as its TOML table writes it."""
    if isinstance(v, Registers):
        return v.to_toml()
    if isinstance(v, tuple):
        return list(v)
    return v


def _section_to_dict(obj: Any) -> dict[str, Any]:
    """A section's TOML table; a `later` key at its default is left out (the sets that
    predate it dump, and hash, as they did)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if _is_later(f) and v == f.default:
            continue
        out[_toml_key(f)] = _section_value(v)
    return out


def _flatten(prefix: str, obj: Any) -> Iterator[tuple[str, Any]]:
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        key = f"{prefix}.{_toml_key(f)}"
        if isinstance(v, Registers):
            yield from _flatten(key, v)
        else:
            yield key, v


def _check_number(where: str, f: dataclasses.Field, kind: type, val: Any) -> Any:
    lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
    rng = f" in {lo:g}..{hi:g}" if lo is not None and hi is not None else ""
    if lo is not None and lo == hi:
        rng = f" equal to {lo:g}"
    if kind is int:
        if isinstance(val, bool) or not isinstance(val, int):
            raise ParamsError(param=where, value=val, reason=f"must be an integer{rng}", who="parameters")
    else:
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise ParamsError(param=where, value=val, reason=f"must be a finite number{rng}", who="parameters")
        val = float(val)
    if (lo is not None and val < lo) or (hi is not None and val > hi):
        reason = f"is out of range {lo:g}..{hi:g}"
        if lo == hi:
            reason = f"is not supported; {f.metadata['doc'].split(';', 1)[-1].strip()}"
        raise ParamsError(param=where, value=val, reason=reason, who="parameters")
    return val


def _build(cls: type, where: str, table: Any) -> Any:
    """One dataclass from its TOML table, every key checked; errors name the dotted key."""
    if not isinstance(table, dict):
        raise ParamsError(f"parameters: {where} must be a table, not {table!r}")
    hints = typing.get_type_hints(cls)
    fields = dataclasses.fields(cls)
    known = {_toml_key(f) for f in fields}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ParamsError(f"parameters: unknown parameter(s) {[f'{where}.{k}' for k in unknown]}")
    if cls is Registers:
        missing = [k for k in REQUIRED_REGISTERS if k not in table]
        table = {**REGISTER_DEFAULTS, **table}
    else:
        # a key added after a set shipped (`later`) takes its default when the set leaves it out
        table = {**{_toml_key(f): _section_value(f.default) for f in fields if _is_later(f)}, **table}
        missing = sorted(known - set(table))
    if missing:
        raise ParamsError(f"parameters: missing parameter(s) {[f'{where}.{k}' for k in missing]}")
    kw: dict[str, Any] = {}
    for f in fields:
        key, kind, val = _toml_key(f), hints[f.name], table[_toml_key(f)]
        sub = f"{where}.{key}"
        if kind is Registers:
            kw[f.name] = _build(Registers, sub, val)
        elif kind in (int, float):
            kw[f.name] = _check_number(sub, f, kind, val)
        else:  # tuple[float, float]: a range in radians
            ok = isinstance(val, (list, tuple)) and len(val) == 2
            if ok:
                lo, hi = (_check_number(sub, f, float, x) for x in val)
                ok = lo < hi
            if not ok:
                raise ParamsError(param=sub, value=val, reason="must be [lo, hi] with lo < hi (radians, within -1..1)",
                                  who="parameters")
            kw[f.name] = (lo, hi)
    return cls(**kw)


def params_from_dict(d: dict[str, Any]) -> CpgParams:
    """Check every section and key; unknown or missing names are errors naming them."""
    if not isinstance(d, dict):
        raise ParamsError(f"parameters: expected tables, not {type(d).__name__}")
    d = dict(d)
    version = d.pop("version", None)
    if not isinstance(version, str) or not version.strip():
        raise ParamsError("parameters: a non-empty string 'version' is required")
    extra = sorted(set(d) - set(SECTIONS) - set(OPTIONAL_SECTIONS))
    if extra:
        raise ParamsError(f"parameters: unknown section(s) {extra}; known: {sorted((*SECTIONS, *OPTIONAL_SECTIONS))}")
    missing = [s for s in SECTIONS if s not in d]
    if missing:
        raise ParamsError(f"parameters: missing section(s) {['[' + s + ']' for s in missing]}")
    built = {sec: _build(cls, sec, d[sec]) for sec, cls in SECTIONS.items()}
    built.update({sec: _build(cls, sec, d[sec]) for sec, cls in OPTIONAL_SECTIONS.items() if sec in d})
    return CpgParams(version=version, **built)


def _with_section(sec: str) -> str:
    """For an error about a missing section: the first shipped set that has one, as a hint."""
    for v in shipped_versions():
        if re.search(rf"^\[{re.escape(sec)}[\].]", (SETS_DIR / f"{v}.toml").read_text(), flags=re.M):
            return f"; set {v!r} has one"
    return ""


def shipped_versions() -> list[str]:
    """The versions of the sets that ship with the package, in version order (1.9 before 1.10)."""
    def order(name: str) -> tuple[tuple[int, str], ...]:
        return tuple((int(part), "") if part.isdigit() else (-1, part) for part in re.split(r"(\d+)", name))

    return sorted((p.stem for p in SETS_DIR.glob("*.toml")), key=order)


def _is_file(p: Path) -> bool:
    """``p.is_file()``, False for a name the system refuses to look up (too long, ...)."""
    try:
        return p.is_file()
    except OSError:
        return False


def load_params(source: str | Path | None = None) -> CpgParams:
    """A parameter set: None = the default, a shipped version name, or a TOML file's path."""
    if source is None:
        source = DEFAULT_VERSION
    if not isinstance(source, (str, Path)) or str(source) == "" or "\x00" in str(source):
        raise ParamsError(param="params", value=source,
                          reason="must be a shipped version name or the path of a TOML file")
    p = Path(source)
    shipped = isinstance(source, str) and _is_file(SETS_DIR / f"{source}.toml")
    if shipped:
        p = SETS_DIR / f"{source}.toml"
    elif not _is_file(p):
        known = ", ".join(shipped_versions())
        raise ParamsError(param="params", value=str(source),
                          reason=f"is neither a readable file nor a shipped set ({known})")
    try:
        d = read_toml(p, "parameter file")  # the project's one TOML reader: size, UTF-8, truncation
        loaded = params_from_dict(d)
    except AstrocpgError as e:
        if shipped:
            raise
        # a user's file: the message names the option and the file, then what is wrong inside it
        why = str(e)
        for head in ("parameters: ", f"{p.name}: "):
            why = why.removeprefix(head)
        raise ParamsError(param="params", value=str(source), reason=f"is not a usable parameter set: {why}") from None
    return dataclasses.replace(loaded, source=str(source) if shipped else str(p))


def as_params(params: object, param: str = "params") -> CpgParams:
    """A parameter set from a CpgParams, a shipped version name, a TOML path, or None (the default)."""
    if isinstance(params, CpgParams):
        return params
    if params is None:
        return default_params()
    if not isinstance(params, (str, Path)):
        raise ParamsError(param=param, value=params, reason="must be a CpgParams (astrocpg.load_params), "
                                                            "a shipped version name or a TOML file's path")
    return load_params(params)


_DEFAULT: CpgParams | None = None


def default_params() -> CpgParams:
    """The default set (loaded once; it is immutable)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_params()
    return _DEFAULT
