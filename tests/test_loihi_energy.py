"""The energy estimate counts what the emulator did, and says it is an estimate."""

from astrocpg.loihi import Emulator, Network
from astrocpg.loihi.energy import SYNOP_PJ, UPDATE_ACTIVE_PJ, UPDATE_INACTIVE_PJ, energy_estimate


def test_counts_synaptic_ops_and_updates() -> None:
    net = Network()
    # 'a' spikes on every step it receives an input (3 times); it reaches two targets.
    net.add_compartment("a", decay_u=4096, decay_v=4096, vth_mant=1)
    net.add_compartment("b", decay_u=4096, decay_v=4096, vth_mant=1000)
    net.add_compartment("c", decay_u=4096, decay_v=4096, vth_mant=1000)
    net.add_input("x", spikes=[1, 4, 7])
    net.add_synapse("x", "a", 100)
    net.add_synapse("a", ["b", "c"], 1)
    emu = Emulator(net)
    emu.run(10)
    e = energy_estimate(emu)
    assert e["compartment_spikes"] == 3
    assert e["synaptic_ops"] == 6
    assert e["compartment_updates"] == 30
    pj = 6 * SYNOP_PJ + 3 * UPDATE_ACTIVE_PJ + 27 * UPDATE_INACTIVE_PJ
    assert abs(e["energy_uJ"] - pj * 1e-6) < 1e-15
    assert "estimate" in str(e["label"])
