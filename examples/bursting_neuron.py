"""One astrocyte-gated bursting neuron built in Python and probed: the paper's Fig. 3.

The neuron's five compartments (Inp, AM, CI, S, IN) come from the CPG's parameter set;
a Poisson input runs at 5 Hz, then 40 Hz, then 5 Hz again. The astrocyte (AM) must
cross its threshold before CI can integrate, so there is no burst under 5 Hz noise,
bursts follow within a second of the 40 Hz onset, and they stop soon after it ends.

    python examples/bursting_neuron.py [--seed N] [--plot FILE.png]
"""

from __future__ import annotations

import numpy as np

import astrocpg
from astrocpg.checks import check_file_to_write
from astrocpg.commandline import Parser, checked, parse_script, seed
from astrocpg.cpg.analysis import find_bursts
from astrocpg.cpg.bursting import add_bursting_neuron


def run(seed: int = 0) -> dict[str, object]:
    params = astrocpg.default_params()
    net = astrocpg.Network()
    net.add_input("sensory", rate_hz=5.0, seed=seed)
    bn = add_bursting_neuron(net, "BN", params.triplet_bn)
    net.add_synapse("sensory", [bn.Inp], params.input.w_inp, exp=params.input.exp)
    net.add_synapse("sensory", [bn.AM], params.input.w_am, exp=params.input.exp)

    emu = astrocpg.Emulator(net, probes=[f"{bn.S}.spikes", f"{bn.AM}.v", f"{bn.AM}.flag", f"{bn.CI}.v"])
    for rate, steps in ((5.0, 500), (40.0, 3000), (5.0, 500)):  # 1 step = 1 ms
        emu.set_rate("sensory", rate)
        emu.run(steps)
    traces = {k: v[0] for k, v in emu.probe_data().items()}
    bursts = find_bursts(traces[f"{bn.S}.spikes"])
    flag = np.flatnonzero(traces[f"{bn.AM}.flag"])
    return {"traces": traces, "bursts": bursts, "am_crossing_ms": int(flag[0]) + 1 if flag.size else None}


def main() -> None:
    # the command line's argument types: a bad value is one line naming the option, exit status 2
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=seed, default=0)
    ap.add_argument("--plot", type=checked(str, check_file_to_write, param="plot", example="fig3.png"),
                    help="also save the AM and spike traces as a PNG")
    a = parse_script(ap)
    r = run(a.seed)
    bursts = r["bursts"]
    assert isinstance(bursts, list)
    print(f"AM crossed its threshold at {r['am_crossing_ms']} ms")
    print(f"{len(bursts)} burst{'' if len(bursts) == 1 else 's'}, first at {bursts[0].start_ms} ms, last ends at {bursts[-1].end_ms} ms"
          if bursts else "no bursts")
    print("bursts before the 40 Hz onset (500 ms):", sum(b.start_ms < 500 for b in bursts))
    if a.plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        traces = r["traces"]
        assert isinstance(traces, dict)
        fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 4))
        ax[0].plot(traces["BN.AM.v"], lw=0.7)
        ax[0].set_ylabel("AM v")
        ax[1].plot(traces["BN.S.spikes"], lw=0.5)
        ax[1].set_ylabel("S spikes")
        ax[1].set_xlabel("step (ms)")
        a.plot.parent.mkdir(parents=True, exist_ok=True)  # (checked: missing folders are made)
        fig.savefig(a.plot)
        print("wrote", a.plot)


if __name__ == "__main__":
    main()
