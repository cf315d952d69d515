"""A custom multi-compartment network from TOML, run on the bit-accurate emulator.

The shipped network `gated_integrator` (src/astrocpg/loihi/networks/gated_integrator.toml) has a PASS join (an integrator that only
integrates while a gate is above threshold) and an OR join (a soma that spikes while
the integrator is above its threshold). Then the same network is stepped in a batch
of 4 copies with Poisson drive, one seed per copy.

    python examples/custom_network.py [--steps N]
"""

from __future__ import annotations


import numpy as np

import astrocpg
from astrocpg.commandline import Parser, count, parse_script

#: A day of 1 ms steps, the longest run the commands accept.
MAX_STEPS = 86_400_000


def run(steps: int = 60) -> dict[str, object]:
    net = astrocpg.load_network("gated_integrator")
    emu = astrocpg.Emulator(net, probes=["integ.v", "soma.spikes"])
    emu.run(steps)
    d = emu.probe_data()
    spikes = (np.flatnonzero(d["soma.spikes"][0]) + 1).tolist()  # steps are numbered from 1

    # The same structure under Poisson drive, 4 copies at once (batch mode).
    poisson = astrocpg.Network()
    for name, c in net.compartments.items():
        poisson.add_compartment(name, decay_u=c.decay_u, decay_v=c.decay_v, vth_mant=c.vth_mant,
                                threshold=c.threshold, join=c.join)
    poisson.add_input("drive", rate_hz=100.0, seed=7)
    poisson.add_synapse("drive", ["gate", "src"], 20)
    poisson.add_synapse("soma", ["src"], -100)
    batch = astrocpg.Emulator(poisson, batch=4)
    batch.set_rate("drive", [50.0, 100.0, 200.0, 400.0])
    batch.run(1000)
    per_copy = batch.total_counts[:, batch.index("soma")].tolist()
    return {"soma_spike_steps": spikes, "peak_integ_v": int(d["integ.v"][0].max()), "batch_soma_spikes": per_copy}


def main() -> None:
    # the command line's argument types: a bad value is one line naming the option, exit status 2
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=count("steps", hi=MAX_STEPS), default=60, help="steps of the TOML network's run")
    a = parse_script(ap)
    r = run(a.steps)
    print("soma spikes at steps", r["soma_spike_steps"])
    print("peak integ.v", r["peak_integ_v"])
    print("soma spikes in 1 s at 50/100/200/400 Hz drive:", r["batch_soma_spikes"])


if __name__ == "__main__":
    main()
