"""Three gaits from the paper's primitives: rings of astrocyte-gated half-centres.

The paper's CPG is a pair of half-centres (BN_L, BN_R) that inhibit each other and
hand the rhythm over when a burst ends. A *ring* of N such half-centres generalises
it: each BN's soma inhibits every other BN's CI while it bursts, and the IN that ends
its burst lifts the CI of the next BN of the ring part of the way to threshold, so the
N groups of legs take turns in a fixed order. N = 2 is the paper's tripod, N = 3 the
tetrapod (legs in three pairs), N = 6 the wave (one leg at a time, back to front on
each side). All three rings run on the same sensory input; descending command inputs
(Poisson, like the sensory drive) decide what the network does:

- ``gait_<name>`` (one input per gait): opens that ring's gate. Each ring BN gets two
  compartments in front of its CI: ``G`` (a leaky integrator of the gait command that
  flags while the command is on) and ``X = PASS(gate=G, value=Inp)``; CI integrates X
  instead of Inp, so only the selected ring's half-centres can climb to a burst. With
  the gate open, X carries Inp's voltage of the same step, so an open ring behaves
  exactly as it would without the gate.
- ``turn_left`` / ``turn_right``: rate-coded inhibition of one side's coxa motor
  neurons F_C and E_C; each inhibitory spike vetoes the coxa spike of its step, so a
  leg's strokes shrink in proportion to the rate (smaller strokes on the inner side).
- ``backward``: opens the gates of per-leg relay neurons (``AND`` joins over a gate
  compartment) that fire with every coxa command and swap it onto the antagonist
  (inhibit the flexor, excite the extensor, and vice versa), so the swing leg strokes
  backward and the stance legs forward.

The tripod ring keeps the paper's half-centres and tibia BNs (BN_L, BN_R, BN_T_*),
connections and names; the two other rings share a second set of six tibia BNs
(BN_TG_*) without the paper's opposite-leg stance stroke, and push their stance legs
back through per-leg stance counters (SC, one E_C spike per a fixed number of ring
spikes, so that a leg's back stroke spreads over the N - 1 phases it stands).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..anatomy import JOINTS, LEGS, MOTOR_NEURONS, OPPOSITE
from ..checks import check_rate, check_seed
from ..loihi import Emulator, Join, Network
from .hexapod import add_motor_neurons
from .commands import Command
from .controller import ChipInputs, TickOutput
from .decoder import JointDecoder
from .params import REGISTER_DEFAULTS, CpgParams, GaitsParams, Registers, as_params, default_params
from .reflexes import SenseLink, add_danger, add_reflexes
from .senses import BodyReading, SensesConfig, senses_params

SENSORY = "sensory"
GAITS: tuple[str, ...] = ("tripod", "tetrapod", "wave")
#: Each ring: (BN name, the legs it swings), in firing order (BN k hands over to k + 1).
RINGS: dict[str, tuple[tuple[str, tuple[str, ...]], ...]] = {
    "tripod": (("BN_L", ("LF", "LH", "RM")), ("BN_R", ("RF", "RH", "LM"))),
    "tetrapod": (("BN_Q0", ("LH", "RM")), ("BN_Q1", ("LM", "RF")), ("BN_Q2", ("LF", "RH"))),
    "wave": (("BN_W0", ("LH",)), ("BN_W1", ("LM",)), ("BN_W2", ("LF",)),
             ("BN_W3", ("RH",)), ("BN_W4", ("RM",)), ("BN_W5", ("RF",))),
}
GAIT_INPUTS: dict[str, str] = {g: f"gait_{g}" for g in GAITS}
TURN_LEFT, TURN_RIGHT, BACKWARD = "turn_left", "turn_right", "backward"
COMMAND_INPUTS: tuple[str, ...] = (*GAIT_INPUTS.values(), TURN_LEFT, TURN_RIGHT, BACKWARD)
BN_PARTS = ("Inp", "AM", "CI", "S", "IN")


def _regs(**kw: int) -> Registers:
    return Registers(**{**REGISTER_DEFAULTS, **kw})


#: The [gaits] values used when a set has none (1.2): those of astrocpg-cpg-1.3.
DEFAULT_GAITS = GaitsParams(
    command_hz=500.0,
    turn_max_hz=1000.0,
    gate=_regs(decay_u=4096, decay_v=205, vth_mant=8),  # ~20 ms: opens/closes within ~30 ms
    w_gate=4,
    ring_delay=8,
    w_cross=-120,
    stance=_regs(decay_u=4096, decay_v=0, vth_mant=1000),
    w_stance_tetrapod=91,  # 1000 / 91: one E_C spike per 11 S spikes, ~8.4 per 92-spike burst
    w_stance_wave=36,  # 1000 / 36: one per 28 S spikes, ~3.3 per burst (x5 phases ~ 16 = T_j)
    w_turn=-31,
    relay=_regs(decay_u=4096, decay_v=4096, vth_mant=47),
    w_relay_in=60,
    w_relay_veto=-255,
    w_relay_out=60,
)


def gaits_params(params: CpgParams) -> GaitsParams:
    """A set's [gaits] section, or the defaults (1.3's values) for a set without one."""
    return params.gaits if params.gaits is not None else DEFAULT_GAITS


@dataclass(frozen=True)
class GaitNetwork:
    """A built multi-gait network and its size (``cores``: Loihi 1 neuro-cores it needs)."""

    net: Network
    rings: dict[str, tuple[str, ...]]

    @property
    def compartments(self) -> int:
        return self.net.n_compartments

    @property
    def synapses(self) -> int:
        """Compartment-level synapses (one per target of every synapse group)."""
        return sum(len(s.post) for s in self.net.synapses)

    @property
    def cores(self) -> int:
        return cores_needed(self.compartments)


#: Compartments per Loihi 1 neuro-core.
COMPARTMENTS_PER_CORE = 1024


def cores_needed(n_compartments: int) -> int:
    return -(-n_compartments // COMPARTMENTS_PER_CORE)


def _add_bn(net: Network, name: str, p: Any, gate: Registers | None) -> None:
    """One BN (paper Fig. 2A); ``gated`` puts G and X = PASS(G, Inp) in front of CI."""
    net.add_compartment(f"{name}.Inp", threshold="pass", **p.inp.as_kwargs())
    net.add_compartment(f"{name}.AM", threshold="pass", **p.am.as_kwargs())
    value = f"{name}.Inp"
    if gate is not None:
        net.add_compartment(f"{name}.G", threshold="pass", **gate.as_kwargs())
        net.add_compartment(f"{name}.X", threshold="pass", decay_u=4096, decay_v=4096, vth_mant=0,
                            join=Join("pass", gate=f"{name}.G", value=f"{name}.Inp"))
        value = f"{name}.X"
    net.add_compartment(f"{name}.CI", threshold="pass", join=Join("pass", gate=f"{name}.AM", value=value),
                        **p.ci.as_kwargs())
    net.add_compartment(f"{name}.S", threshold="spike", join=Join("or", dendrites=(f"{name}.CI",)),
                        **p.s.as_kwargs())
    net.add_compartment(f"{name}.IN", threshold="spike",
                        **{**p.in_.as_kwargs(), "vth_mant": p.burst_spikes * p.w_s_in - 1})
    net.add_synapse(f"{name}.S", [f"{name}.IN"], p.w_s_in)
    net.add_synapse(f"{name}.IN", [f"{name}.CI"], p.w_in_ci, exp=p.exp_in_ci)


def build_gait_cpg(params: CpgParams | None = None, *, rate_hz: float = 0.0, seed: int = 0,
                   gaits: tuple[str, ...] = GAITS) -> GaitNetwork:
    """The multi-gait CPG: the rings of ``gaits``, their tibia BNs, relays and 24 motor neurons.

    ``gaits=("tripod",)`` builds the paper's 64-compartment network (no gates, relays or
    command inputs) from the same code."""
    params = params or default_params()
    gp = gaits_params(params)
    tb, ti, mo, inp, nw = params.triplet_bn, params.tibia_bn, params.motor, params.input, params.network
    net = Network()

    def syn(pre: str, posts: list[str], w: int, exp: int = 0, delay: int = 0) -> None:
        net.add_synapse(pre, posts, w, exp=exp, delay=delay)

    net.add_input(SENSORY, rate_hz=rate_hz, seed=seed)
    for k, name in enumerate(COMMAND_INPUTS):
        net.add_input(name, rate_hz=0.0, seed=(seed * 16 + 1000 + k) % 2**63)  # every legal seed (0..2**63-1)
    multi = len(gaits) > 1 or gaits != ("tripod",)
    rings = {g: RINGS[g] for g in gaits}
    ring_bns = [bn for g in gaits for bn, _ in rings[g]]
    # Half-centres of every ring, gated by their gait command.
    for g in gaits:
        for k, (bn, _) in enumerate(rings[g]):
            _add_bn(net, bn, tb, gp.gate if multi else None)
            delay = (inp.delay_r if k == 1 else 0) if g == "tripod" else k * gp.ring_delay
            syn(SENSORY, [f"{bn}.Inp"], inp.w_inp, inp.exp, delay)
            syn(SENSORY, [f"{bn}.AM"], inp.w_am, inp.exp, delay)
            if multi:
                syn(GAIT_INPUTS[g], [f"{bn}.G"], gp.w_gate)
    # Mutual inhibition (every other BN, in every ring) and the handover to the next BN.
    for g in gaits:
        ring = rings[g]
        for k, (bn, _) in enumerate(ring):
            same = [f"{b}.CI" for b, _ in ring if b != bn]
            other = [f"{b}.CI" for b in ring_bns if b not in dict(ring)]
            syn(f"{bn}.S", same, nw.w_mutual, nw.exp_mutual)
            if other:
                syn(f"{bn}.S", other, gp.w_cross, nw.exp_mutual)
            nxt = ring[(k + 1) % len(ring)][0]
            syn(f"{bn}.IN", [f"{nxt}.CI"], nw.w_handover, nw.exp_handover)
            # ... and to the first BN of every other ring: after a gait change the new ring
            # starts one ordinary inter-burst climb after the old ring's last burst. While a
            # ring is deselected its CI does not integrate, and the next burst of the running
            # ring pushes it back to vmin, so the lift never adds up to a burst.
            firsts = [f"{rings[h][0][0]}.CI" for h in gaits if h != g]
            if firsts:
                syn(f"{bn}.IN", firsts, nw.w_handover, nw.exp_handover)
    # Tibia BNs: the paper's BN_T for the tripod ring, BN_TG shared by the other rings.
    tibia_sets: dict[str, tuple[str, ...]] = {}
    if "tripod" in gaits:
        tibia_sets["BN_T"] = ("tripod",)
    if any(g != "tripod" for g in gaits):
        tibia_sets["BN_TG"] = tuple(g for g in gaits if g != "tripod")
    for prefix in tibia_sets:
        for leg in LEGS:
            _add_bn(net, f"{prefix}_{leg}", ti, None)
    # Motor neurons (the paper's 24, same names and registers).
    add_motor_neurons(net, mo)
    e, cd = mo.exp, mo.coxa_delay
    # Pacing of the tibia BNs and lowering of the feet at the end of each phase.
    for g in gaits:
        prefix = "BN_T" if g == "tripod" else "BN_TG"
        for bn, legs in rings[g]:
            for leg in legs:
                syn(f"{bn}.S", [f"{prefix}_{leg}.Inp"], ti.w_drive_inp, ti.exp_drive)
                syn(f"{bn}.S", [f"{prefix}_{leg}.AM"], ti.w_drive_am, ti.exp_drive)
                syn(f"{bn}.IN", [f"E_T_{leg}"], mo.w_lower, mo.exp_lower)
    for prefix in tibia_sets:
        for leg in LEGS:
            t = f"{prefix}_{leg}"
            syn(f"{t}.S", [f"F_T_{leg}"], mo.w_bnt_fmn, e)
            syn(f"{t}.S", [f"E_T_{leg}"], mo.w_bnt_emn, mo.exp_inh)
            syn(f"{t}.S", [f"F_C_{leg}"], mo.w_bnt_coxa, e, cd)
            if prefix == "BN_T":  # the paper's stance stroke of the opposite leg
                syn(f"{t}.S", [f"E_C_{OPPOSITE[leg]}"], mo.w_bnt_coxa, e, cd)
    for leg in LEGS:
        opp = OPPOSITE[leg]
        syn(f"F_T_{leg}", [f"E_T_{opp}"], mo.w_contra_emn, mo.exp_inh)
        syn(f"E_T_{leg}", [f"E_T_{opp}"], mo.w_contra_emn, mo.exp_inh)
    if not multi:
        return GaitNetwork(net, {g: tuple(b for b, _ in rings[g]) for g in gaits})
    # Stance counters of the N >= 3 rings: one E_C spike per w_stance-th share of a burst.
    for leg in LEGS:
        net.add_compartment(f"SC_{leg}", threshold="spike", **gp.stance.as_kwargs())
        syn(f"SC_{leg}", [f"E_C_{leg}"], mo.w_bnt_coxa, e, cd)
    for g in gaits:
        if g == "tripod":
            continue
        for bn, legs in rings[g]:
            stance = [f"SC_{leg}" for leg in LEGS if leg not in legs]
            syn(f"{bn}.S", stance, gp.w_stance_tetrapod if g == "tetrapod" else gp.w_stance_wave)
    # Turning: rate-coded veto of one side's coxa spikes.
    for name, sidechar in ((TURN_LEFT, "L"), (TURN_RIGHT, "R")):
        posts = [f"{m}_{leg}" for leg in LEGS if leg[0] == sidechar for m in ("F_C", "E_C")]
        syn(name, posts, gp.w_turn, 0, cd)
    # Backward: relays that swap each coxa command onto the antagonist.
    for leg in LEGS:
        for kind, src, fwd, rev in (
            ("swing", [f"{p}_{leg}.S" for p in tibia_sets], f"F_C_{leg}", f"E_C_{leg}"),
            ("stance", ([f"BN_T_{OPPOSITE[leg]}.S"] if "BN_T" in tibia_sets else []) + [f"SC_{leg}"],
             f"E_C_{leg}", f"F_C_{leg}"),
        ):
            r = f"RV_{kind}_{leg}"
            net.add_compartment(f"{r}.D", threshold="pass", **gp.gate.as_kwargs())
            net.add_compartment(r, threshold="spike", join=Join("and", dendrites=(f"{r}.D",)),
                                **gp.relay.as_kwargs())
            syn(BACKWARD, [f"{r}.D"], gp.w_gate)
            for s in src:
                syn(s, [r], gp.w_relay_in)
            syn(r, [fwd], gp.w_relay_veto, 0, cd - 1)
            syn(r, [rev], gp.w_relay_out, e, cd - 1)
    return GaitNetwork(net, {g: tuple(b for b, _ in rings[g]) for g in gaits})


def command_rates(cmd: Command, gp: GaitsParams) -> dict[str, float]:
    """The command inputs' Poisson rates for a resolved (not ``auto``) command."""
    rates = {name: 0.0 for name in COMMAND_INPUTS}
    rates[GAIT_INPUTS[cmd.resolved_gait]] = gp.command_hz
    back = cmd.backward
    if back:
        rates[BACKWARD] = gp.command_hz
    # Counter-clockwise (turn > 0) forward = smaller strokes on the left; walking
    # backward, the same yaw needs the right side's strokes smaller.
    inner = TURN_LEFT if (cmd.turn > 0) != back else TURN_RIGHT
    if cmd.turn != 0:
        rates[inner] = min(1000.0, abs(cmd.turn) * gp.turn_max_hz)
    return rates


class GaitController(ChipInputs):
    """The multi-gait CPG on the emulator with its decoder: the `CpgController` surface
    (``step_counts(rate_hz)``, ``decode(counts)``) plus ``set_command`` for gait, turn and
    direction (the command's rate is the caller's: pass it to ``step_counts``)."""

    joint_names = JOINTS
    motor_names = MOTOR_NEURONS

    def __init__(self, params: CpgParams | None = None, seed: int = 1, probes: tuple[str, ...] = (),
                 senses: "SensesConfig | str | None" = None, danger: bool = False) -> None:
        self.params = as_params(params)
        self.gp = gaits_params(self.params)
        self.seed = check_seed(seed)
        self.network = build_gait_cpg(self.params, rate_hz=0.0, seed=self.seed)
        # the body's senses and the reflex circuits (docs/senses.md); a commanded turn or
        # backward walking clears the heading hold
        self.senses = SensesConfig.parse(senses)
        sp = senses_params(self.params)
        add_reflexes(self.network.net, sp, self.senses, self.seed, coxa_delay=self.params.motor.coxa_delay,
                     turn_inputs=(TURN_LEFT, TURN_RIGHT, BACKWARD), command_gate=self.gp.gate, w_gate=self.gp.w_gate)
        if danger:  # the obstacle loop's inputs (docs/senses.md)
            add_danger(self.network.net, sp, self.seed, coxa_delay=self.params.motor.coxa_delay, w_gate=self.gp.w_gate)
        self.emulator = Emulator(self.network.net, probes=probes)
        self.link = SenseLink(self.emulator, sp, self.senses) if self.senses.on else None
        self._motor_idx = np.array([self.emulator.index(n) for n in MOTOR_NEURONS])
        self.decoder = JointDecoder(self.params)
        self.t_epoch = self.params.t_epoch
        self.input_names = tuple(self.emulator.net.input_names)
        self._rates = {}
        self.command: Command | None = None
        self.ticks = 0

    def set_command(self, cmd: Command) -> None:
        """Set the gait, turn and direction inputs from the next step on."""
        for name, r in command_rates(cmd, self.gp).items():
            if self._rates.get(name) != r:
                self.emulator.set_rate(name, r)
                self._rates[name] = r
        self.command = cmd

    def step_counts(self, rate_hz: float) -> np.ndarray:
        """T_epoch steps at sensory ``rate_hz``, one read of the motor counts (MOTOR_NEURONS order)."""
        if self._rates.get(SENSORY) != rate_hz:
            r = check_rate(rate_hz, who="controller")
            self.emulator.set_rate(SENSORY, r)
            self._rates[SENSORY] = r
        return self.step()

    def step(self) -> np.ndarray:
        """T_epoch steps at the rates set (`set_rates`, `set_command`), one read of the motor counts."""
        self.ticks += 1
        if self.link is None:
            return self.emulator.epoch_counts(self.t_epoch, self._motor_idx)
        self.link.counts = self.emulator.run_epoch(self.t_epoch)[0]
        return self.link.counts[self._motor_idx]

    def decode(self, counts: np.ndarray) -> np.ndarray:
        """The host side of a tick: spike counts to joint targets (a copy), plus the reflex channels."""
        if self.link is None:
            return self.decoder.targets(counts)
        return self.link.add_to(self.decoder.targets(self.link.decoded_motor(counts)))

    def feel(self, reading: BodyReading) -> None:
        """The body's reading of this tick sets the sense inputs of the next (no-op with senses off)."""
        if self.link is not None:
            self.link.feel(reading)

    def tick(self, rate_hz: float) -> TickOutput:
        """One control period at sensory ``rate_hz`` under the current command (as
        `CpgController.tick`, so that the ROS CPG node can drive either)."""
        counts = self.step_counts(rate_hz)
        return TickOutput(self.decode(counts), counts)

    def reset(self) -> None:
        """Back to step 0 (the command inputs are set again by the next ``set_command``)."""
        self.emulator.reset()
        self.decoder.reset()
        self._rates = {}
        self.command = None
        self.ticks = 0
        if self.link is not None:
            self.link.reset()


def gait_summary_text(params: CpgParams | None = None) -> str:
    """`astrocpg network --gaits`: the multi-gait network's size, rings and parts."""
    p = params or default_params()
    gn = build_gait_cpg(p)
    names = list(gn.net.compartments)

    def n(pred: Any) -> int:
        return sum(1 for x in names if pred(x))

    ring_bns = [b for r in gn.rings.values() for b in r]
    lines = [
        f"parameter set: {p.version}{'' if p.gaits is not None else ' (no [gaits] section: the defaults of 1.3)'}",
        f"compartments: {gn.compartments} ({COMPARTMENTS_PER_CORE} per Loihi 1 core: {gn.cores} core"
        f"{'s' if gn.cores != 1 else ''})",
        f"compartment-level synapses: {gn.synapses}",
        f"inputs: {', '.join(gn.net.inputs)}",
        "",
        *[f"ring {g}: " + " -> ".join(f"{b} ({' '.join(legs)})" for b, legs in RINGS[g]) for g in gn.rings],
        "",
        f"ring BNs (Inp, AM, G, X, CI, S, IN): {len(ring_bns)} x 7 = {n(lambda x: x.split('.')[0] in ring_bns)}",
        f"tibia BNs (BN_T_*, BN_TG_*): {n(lambda x: x.startswith('BN_T'))}",
        f"motor neurons: {n(lambda x: x in MOTOR_NEURONS)}",
        f"stance counters SC_*: {n(lambda x: x.startswith('SC_'))}",
        f"backward relays RV_* (relay + gate D): {n(lambda x: x.startswith('RV_'))}",
    ]
    return "\n".join(lines)
