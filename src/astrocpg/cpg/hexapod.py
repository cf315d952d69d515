"""The hexapod CPG of the paper's Fig. 2C: 8 bursting neurons and 24 motor neurons.

BN_L and BN_R inhibit each other and alternate; each paces one triplet of legs
(right triplet: RF, RH, LM; left triplet: LF, LH, RM) through the legs' tibia
bursting neurons BN_T, which burst twice during each of their triplet's phases.
Per leg: tibia flexor/extensor (F_T, E_T) and coxa flexor/extensor (F_C, E_C).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..loihi import Network
from .bursting import add_bursting_neuron
from .handover import lift_delay, smooth_stance, smooth_swing
from ..checks import check_rate, check_seed
from .params import CpgParams, MotorParams, as_params, default_params

from ..anatomy import JOINTS, LEGS, MOTOR_KINDS, MOTOR_NEURONS, OPPOSITE, TRIPLET_OF, TRIPLETS

__all__ = ["JOINTS", "LEGS", "MOTOR_NEURONS", "OPPOSITE", "SENSORY", "TRIPLETS", "TRIPLET_OF", "Connection",
           "add_motor_neurons", "build_cpg"]
SENSORY = "sensory"


@dataclass(frozen=True)
class Connection:
    """One neuron-level connection, as the paper counts them."""

    pre: str
    post: str
    sign: str  # "+" excitatory, "-" inhibitory
    role: str
    synapses: int  # compartment-level synapses it is made of


def add_motor_neurons(net: Network, mo: MotorParams) -> None:
    """The 24 motor neurons (MOTOR_NEURONS), flexors and extensors with their registers;
    the extensors carry the tonic, subthreshold bias."""
    for leg in LEGS:
        for m in MOTOR_KINDS:
            regs = (mo.fmn if m.startswith("F") else mo.et if m == "E_T" else mo.emn).as_kwargs()
            if m.startswith("E"):
                regs["bias_mant"] = mo.tonic_bias_mant
            net.add_compartment(f"{m}_{leg}", threshold="spike", **regs)


def build_cpg(params: CpgParams | None = None, *, rate_hz: float = 0.0, seed: int = 0) -> tuple[Network, list[Connection]]:
    """The 64-compartment network and its connection list."""
    p = as_params(params)
    rate_hz = check_rate(rate_hz)
    seed = check_seed(seed)
    net = Network()
    conns: list[Connection] = []

    def connect(pre: str, posts: list[str], w: int, exp: int, role: str, pre_label: str, post_label: str, delay: int = 0) -> None:
        net.add_synapse(pre, posts, w, exp=exp, delay=delay)
        conns.append(Connection(pre_label, post_label, "+" if w > 0 else "-", role, len(posts)))

    net.add_input(SENSORY, rate_hz=rate_hz, seed=seed)
    tb, ti, mo, inp = p.triplet_bn, p.tibia_bn, p.motor, p.input
    bns = {name: add_bursting_neuron(net, name, tb) for name in ("BN_L", "BN_R")}
    for name, bn in bns.items():
        conns.append(Connection(bn.S, bn.IN, "+", "burst counter", 1))
        conns.append(Connection(bn.IN, bn.CI, "-", "burst reset", 1))
    bnt = {leg: add_bursting_neuron(net, f"BN_T_{leg}", ti) for leg in LEGS}
    for leg, bn in bnt.items():
        conns.append(Connection(bn.S, bn.IN, "+", "burst counter", 1))
        conns.append(Connection(bn.IN, bn.CI, "-", "burst reset", 1))

    # Sensory input to both triplet BNs; BN_R's copy arrives delay_r steps later, which
    # breaks the symmetry of two identical neurons under one input at the start.
    for name, bn in bns.items():
        net.add_synapse(SENSORY, [bn.Inp], inp.w_inp, exp=inp.exp, delay=inp.delay_r if name == "BN_R" else 0)
        net.add_synapse(SENSORY, [bn.AM], inp.w_am, exp=inp.exp, delay=inp.delay_r if name == "BN_R" else 0)
        conns.append(Connection(SENSORY, name, "+", "sensory input", 2))
    # Mutual inhibition of the half-centres.
    net_p = p.network
    for a, b in (("BN_L", "BN_R"), ("BN_R", "BN_L")):
        connect(bns[a].S, [bns[b].CI], net_p.w_mutual, net_p.exp_mutual, "mutual inhibition", a, b)
        # The IN that ends a's burst lifts b's CI part of the way to threshold, so that
        # b, not a, bursts next whatever the input did meanwhile (see docs/cpg.md).
        connect(bns[a].IN, [bns[b].CI], net_p.w_handover, net_p.exp_handover, "burst handover", bns[a].IN, b)

    # Motor neurons; the extensors carry a tonic (subthreshold) depolarization. The tibia
    # extensor E_T has its own registers (a slow current): one spike of its triplet's IN
    # at the end of the phase makes it fire a train that lowers the foot.
    add_motor_neurons(net, mo)

    e = mo.exp
    ld = lift_delay(p)  # 0, or the [handover] section's lift held back (cpg/handover.py)
    for leg in LEGS:
        trip = TRIPLET_OF[leg]
        t, opp = bnt[leg], OPPOSITE[leg]
        net.add_synapse(bns[trip].S, [t.Inp], ti.w_drive_inp, exp=ti.exp_drive)
        net.add_synapse(bns[trip].S, [t.AM], ti.w_drive_am, exp=ti.exp_drive)
        conns.append(Connection(trip, t.name, "+", "triplet pacing", 2))
        connect(t.S, [f"F_T_{leg}"], mo.w_bnt_fmn, e, "tibia flexion (lift)", t.name, f"F_T_{leg}", ld)
        connect(t.S, [f"E_T_{leg}"], mo.w_bnt_emn, mo.exp_inh, "tibia extensor off during lift", t.name, f"E_T_{leg}",
                ld)
        # The coxa strokes arrive coxa_delay steps (an axonal delay) after the lift has
        # begun, when the swing feet are unloaded: a stroke with all six feet still down
        # would fight the floor's friction.
        cd = mo.coxa_delay
        if not smooth_swing(p):  # (with cpg/handover.py's swing pacer the swing stroke comes from there)
            connect(t.S, [f"F_C_{leg}"], mo.w_bnt_coxa, e, "coxa forward (swing)", t.name, f"F_C_{leg}", cd)
        if not smooth_stance(p):  # (with cpg/handover.py's stance pacer the push comes from there)
            connect(t.S, [f"E_C_{opp}"], mo.w_bnt_coxa, e, "opposite coxa back (stance)", t.name, f"E_C_{opp}", cd)
        connect(f"F_T_{leg}", [f"E_T_{opp}"], mo.w_contra_emn, mo.exp_inh, "contralateral tibia inhibition", f"F_T_{leg}", f"E_T_{opp}")
        connect(f"E_T_{leg}", [f"E_T_{opp}"], mo.w_contra_emn, mo.exp_inh, "contralateral tibia inhibition", f"E_T_{leg}", f"E_T_{opp}")
        # The foot stays lifted through both BN_T bursts of the phase (both coxa strokes)
        # and is lowered when the phase ends: the triplet BN's IN fires on its last spike.
        connect(bns[trip].IN, [f"E_T_{leg}"], mo.w_lower, mo.exp_lower, "end of phase: lower the foot",
                bns[trip].IN, f"E_T_{leg}")
    return net, conns
