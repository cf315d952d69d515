"""The astrocyte-gated bursting neuron (BN) as five Loihi compartments (paper Fig. 2A).

- ``Inp``: non-spiking; turns the input current into a voltage.
- ``AM``: the astrocytic membrane; non-spiking; integrates the input slowly and
  flags when above its threshold.
- ``CI``: the conditional integrator; non-spiking; parent of Inp and AM through
  PASS (gate=AM, value=Inp): it integrates Inp's voltage only while AM flags.
- ``S``: the soma; spikes through OR for as long as CI is above threshold.
- ``IN``: counts S's spikes; on the N-th it fires and inhibits CI, ending the burst.
"""

from __future__ import annotations

from dataclasses import dataclass
from ..loihi import Join, Network
from .params import BurstingNeuronParams

PARTS = ("Inp", "AM", "CI", "S", "IN")


@dataclass(frozen=True)
class BurstingNeuron:
    """Compartment names of one BN inside a network."""

    name: str

    def __getattr__(self, part: str) -> str:
        if part in PARTS:
            return f"{self.name}.{part}"
        raise AttributeError(part)

    @property
    def compartments(self) -> tuple[str, ...]:
        return tuple(f"{self.name}.{p}" for p in PARTS)


def in_threshold_mant(burst_spikes: int, w_s_in: int) -> int:
    """IN's threshold mantissa so that it fires on exactly the N-th spike of S.

    IN is a perfect integrator (decay_v = 0) of one-step currents (decay_u = 4096):
    after k spikes v = k * w * 64, and it fires when v > vth = vth_mant * 64.
    """
    return burst_spikes * w_s_in - 1


def add_bursting_neuron(net: Network, name: str, p: BurstingNeuronParams) -> BurstingNeuron:
    """Add one BN with the registers of a parameter section (``triplet_bn`` or ``tibia_bn``)."""
    bn = BurstingNeuron(name)
    net.add_compartment(bn.Inp, threshold="pass", **p.inp.as_kwargs())
    net.add_compartment(bn.AM, threshold="pass", **p.am.as_kwargs())
    net.add_compartment(bn.CI, threshold="pass", join=Join("pass", gate=bn.AM, value=bn.Inp), **p.ci.as_kwargs())
    net.add_compartment(bn.S, threshold="spike", join=Join("or", dendrites=(bn.CI,)), **p.s.as_kwargs())
    net.add_compartment(
        bn.IN,
        threshold="spike",
        **{**p.in_.as_kwargs(), "vth_mant": in_threshold_mant(p.burst_spikes, p.w_s_in)},
    )
    net.add_synapse(bn.S, bn.IN, p.w_s_in)
    net.add_synapse(bn.IN, bn.CI, p.w_in_ci, exp=p.exp_in_ci)
    return bn
