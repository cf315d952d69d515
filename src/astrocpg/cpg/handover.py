"""The handover: a stance push spread over the phase, and the swing triplet lowered early.

In the paper's tripod network a swing triplet is lowered when its phase ends: the triplet
BN's IN fires on the burst's last spike and drives the legs' tibia extensors E_T. The
other triplet lifts in the same steps, and through the servos' command filter a lowered
foot needs some 100 ms to land, so at the fastest cycles the lifting triplet can let go
before the landing one bears load, and the robot stands on two feet for a tick. A set with
a ``[handover]`` section adds one compartment per triplet, PL: an integrate-and-fire
counter of the triplet BN's S spikes (as IN is) that fires on spike ``lower_at`` of the
burst, before IN, and drives the triplet's E_T as IN does: the swing feet start down while
the phase still runs and land as the other triplet lifts. The triplet's IN resets PL
(its v to vmin = 0), so every phase counts afresh. ``lift_delay`` (steps, an axonal
delay on BN_T's lift synapses) holds the lifting triplet's feet down a little longer.

What limits the fastest strokes, though, is mostly the stance push: the stance legs'
strokes come from the swing legs' two BN_T bursts, so the stance coxae step half their
stroke in some 40 ms twice a phase; the body's forward jerk pitches it back and the stance
front foot lets go. SP, the stance pacer (``stance_every`` > 0), one per triplet, counts the
swing triplet BN's S spikes as PL does and fires on every ``stance_every``-th, driving the
stance legs' coxa extensors E_C in place of the BN_T bursts: the same stroke, pushed evenly
over the phase (set 1.2-stroke-fast).
LH, the landing hold (``hold_steps`` > 0, set 1.2-stroke-pace), one per triplet, ties the lift
to the other triplet's lowering: its IN (the lowering command) opens LH, which holds the
triplet's tibia BNs from bursting until a timer TM has counted ``hold_steps`` steps, so that a
foot lowered through the servos' command filter has landed before the other triplet lets go.
Without the section the network is the one it was, spike for spike.
"""

from __future__ import annotations

from ..loihi import Network
from ..anatomy import LEGS, TRIPLET_OF
from .bursting import BurstingNeuron, in_threshold_mant
from .params import CpgParams, HandoverParams

def pl_name(triplet: str) -> str:
    """PL's compartment name for the triplet BN ``triplet`` (``BN_L`` -> ``PL_L``)."""
    return "PL_" + triplet.split("_", 1)[1]


def lift_delay(params: CpgParams) -> int:
    """The axonal delay (steps) of BN_T's lift synapses: 0 without a [handover] section."""
    return 0 if params.handover is None else params.handover.lift_delay


def smooth_swing(params: CpgParams) -> bool:
    """Whether the swing strokes come from SW (a [handover] section with ``swing_every`` > 0)
    rather than from the swing legs' BN_T bursts."""
    return params.handover is not None and params.handover.swing_every > 0


def smooth_stance(params: CpgParams) -> bool:
    """Whether the stance strokes come from SP (a [handover] section with ``stance_every`` > 0)
    rather than from the swing legs' BN_T bursts."""
    return params.handover is not None and params.handover.stance_every > 0


def add_handover(net: Network, p: HandoverParams, params: CpgParams) -> None:
    """PL_L and PL_R: each counts its triplet BN's S spikes, fires on spike ``lower_at`` and
    drives the triplet's tibia extensors (the lowering); the triplet's IN resets it. With
    ``lower_at`` 0 there is no PL (only the lift delay acts)."""
    tb = params.triplet_bn
    if p.stance_every > 0:
        add_stance_pacer(net, p, params)
    if p.swing_every > 0:
        add_swing_pacer(net, p, params)
    if p.hold_steps > 0:
        add_landing_hold(net, p, params)
    if p.lower_at == 0:  # no early lowering: IN lowers the feet as without the section
        return
    if not 1 < p.lower_at < tb.burst_spikes:
        from ..errors import AstrocpgError

        raise AstrocpgError(param="handover.lower_at", value=p.lower_at,
                            reason=f"must lie within the triplet's burst (2..{tb.burst_spikes - 1} spikes)",
                            who="parameters")
    for trip in ("BN_L", "BN_R"):
        bn, pl = BurstingNeuron(trip), pl_name(trip)
        net.add_compartment(pl, threshold="spike", decay_u=4096, decay_v=0, vmin=0,
                            vth_mant=in_threshold_mant(p.lower_at, tb.w_s_in))
        net.add_synapse(bn.S, [pl], tb.w_s_in)
        net.add_synapse(bn.IN, [pl], tb.w_in_ci, exp=tb.exp_in_ci)
        net.add_synapse(pl, [f"E_T_{leg}" for leg in LEGS if TRIPLET_OF[leg] == trip], p.w_lower, exp=p.exp_lower)


def add_stance_pacer(net: Network, p: HandoverParams, params: CpgParams) -> None:
    """SP_L and SP_R: each fires on every ``stance_every``-th spike of its triplet BN's S and drives
    the stance strokes (E_C) of the other triplet's legs, ``stance_delay`` steps later; the triplet's
    IN resets it. The push is then spread evenly over the phase instead of coming in BN_T's two
    bursts, whose second one pitched the body back and unloaded the stance front foot."""
    tb, mo = params.triplet_bn, params.motor
    for trip in ("BN_L", "BN_R"):
        bn, sp = BurstingNeuron(trip), "SP_" + trip.split("_", 1)[1]
        net.add_compartment(sp, threshold="spike", decay_u=4096, decay_v=0, vmin=0,
                            vth_mant=in_threshold_mant(p.stance_every, tb.w_s_in))
        net.add_synapse(bn.S, [sp], tb.w_s_in)
        net.add_synapse(bn.IN, [sp], tb.w_in_ci, exp=tb.exp_in_ci)
        net.add_synapse(sp, [f"E_C_{leg}" for leg in LEGS if TRIPLET_OF[leg] != trip], mo.w_bnt_coxa, exp=mo.exp,
                        delay=p.stance_delay)


def lh_name(triplet: str) -> str:
    """LH's compartment name for the triplet BN ``triplet`` (``BN_L`` -> ``LH_L``)."""
    return "LH_" + triplet.split("_", 1)[1]


def tm_name(triplet: str) -> str:
    """The hold's timer's compartment name for the triplet BN ``triplet`` (``BN_L`` -> ``TM_L``)."""
    return "TM_" + triplet.split("_", 1)[1]


def add_landing_hold(net: Network, p: HandoverParams, params: CpgParams) -> None:
    """LH_L, LH_R and their timers TM_L, TM_R: the other triplet's IN (its lowering command) sets
    LH's current (decay_u 0: it stays), so LH fires on every step and inhibits the CI of each of its
    triplet's tibia BNs (``w_hold``): no burst, so no lift, while the landing feet come down. TM
    counts LH's spikes (as IN counts S's) and on the ``hold_steps``-th takes LH's current away; the
    tibia BN's input kept charging meanwhile, so the held burst starts as soon as CI's current has
    decayed (some 10 steps). The lift is then never sooner than ``hold_steps`` after the landing
    triplet's lowering, and as it was when the rhythm's own onset comes later."""
    tb = params.triplet_bn
    for trip, other in (("BN_L", "BN_R"), ("BN_R", "BN_L")):
        lh, tm = lh_name(trip), tm_name(trip)
        net.add_compartment(lh, threshold="spike", decay_u=0, decay_v=4096, vth_mant=0, vmin=0)
        # refractory 2: LH's last spike, which reaches TM the step after it fired, is not counted
        net.add_compartment(tm, threshold="spike", decay_u=4096, decay_v=0, vmin=0, refractory=2,
                            vth_mant=in_threshold_mant(p.hold_steps - 1, 1))
        net.add_synapse(BurstingNeuron(other).IN, [lh], 1)
        net.add_synapse(lh, [tm], 1)
        net.add_synapse(tm, [lh], -1)
        net.add_synapse(lh, [BurstingNeuron(f"BN_T_{leg}").CI for leg in LEGS if TRIPLET_OF[leg] == trip],
                        p.w_hold, exp=p.exp_hold)


def sw_name(triplet: str) -> str:
    """SW's compartment name for the triplet BN ``triplet`` (``BN_L`` -> ``SW_L``)."""
    return "SW_" + triplet.split("_", 1)[1]


def add_swing_pacer(net: Network, p: HandoverParams, params: CpgParams) -> None:
    """SW_L and SW_R: each fires on every ``swing_every``-th spike of its triplet BN's S and drives
    the swing strokes (F_C) of its own triplet's legs, ``swing_delay`` steps later; the triplet's IN
    resets it. The swing legs' coxae then come forward evenly over the phase instead of in BN_T's
    two bursts of some 30 steps each, whose second one, at the fastest strokes, jerks the body
    while the stance tripod stands alone and unloads its front foot."""
    tb, mo = params.triplet_bn, params.motor
    for trip in ("BN_L", "BN_R"):
        bn, sw = BurstingNeuron(trip), sw_name(trip)
        net.add_compartment(sw, threshold="spike", decay_u=4096, decay_v=0, vmin=0,
                            vth_mant=in_threshold_mant(p.swing_every, tb.w_s_in))
        net.add_synapse(bn.S, [sw], tb.w_s_in)
        net.add_synapse(bn.IN, [sw], tb.w_in_ci, exp=tb.exp_in_ci)
        net.add_synapse(sw, [f"F_C_{leg}" for leg in LEGS if TRIPLET_OF[leg] == trip], mo.w_bnt_coxa, exp=mo.exp,
                        delay=p.swing_delay)
