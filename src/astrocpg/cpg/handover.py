"""The handover: the landing triplet lowered before its phase ends (set 1.2-stroke-fast).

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


def add_handover(net: Network, p: HandoverParams, params: CpgParams) -> None:
    """PL_L and PL_R: each counts its triplet BN's S spikes, fires on spike ``lower_at`` and
    drives the triplet's tibia extensors (the lowering); the triplet's IN resets it. With
    ``lower_at`` 0 there is no PL (only the lift delay acts)."""
    tb = params.triplet_bn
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
