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
