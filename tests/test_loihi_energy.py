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


def test_sanafe_model_side_by_side() -> None:
    from astrocpg.loihi import energy as E

    net = Network()
    net.add_compartment("a", decay_u=4096, decay_v=4096, vth_mant=1)
    net.add_compartment("b", decay_u=4096, decay_v=4096, vth_mant=1000)
    net.add_compartment("c", decay_u=4096, decay_v=4096, vth_mant=1000)
    net.add_input("x", spikes=[1, 4, 7])
    net.add_synapse("x", "a", 100)
    net.add_synapse("a", ["b", "c"], 1)
    emu = Emulator(net)
    emu.run(10)
    e = energy_estimate(emu)
    assert e["spike_messages"] == 3  # 'a' has synapses; one message per spike
    m = e["models"]
    assert set(m) == {"davies2018", "sanafe2025"}
    pj = (30 * (E.SANAFE_ACCESS_PJ + E.SANAFE_UPDATE_PJ) + 3 * E.SANAFE_SPIKE_OUT_PJ
          + 6 * E.SANAFE_SYNAPSE_PJ + 3 * E.SANAFE_MESSAGE_OUT_PJ)
    assert abs(m["sanafe2025"]["energy_uJ"] - pj * 1e-6) < 1e-15
    assert m["davies2018"]["energy_uJ"] == e["energy_uJ"]
    for model in m.values():
        assert "estimate" in model["label"] and model["leaves_out"]
    # Per second and per metre walked; nothing per metre for a robot that stood still.
    w = E.walk_energy(e, duration_s=0.01, distance_m=0.5)
    assert abs(w["sanafe2025"]["uJ_per_m"] - 2 * m["sanafe2025"]["energy_uJ"]) < 1e-12
    assert abs(w["davies2018"]["uJ_per_s"] - 100 * e["energy_uJ"]) < 1e-12
    assert E.walk_energy(e, 1.0, 0.001)["davies2018"]["uJ_per_m"] is None
