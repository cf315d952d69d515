"""A small study with the typed parameter API: how the coxa stroke sets the walking speed.

`params.replace({"decoder.coxa_range": ...})` gives a checked copy of the parameter set
with one value changed; `astrocpg.walk` runs the closed loop with it and returns the
result without writing anything. Larger studies: `astrocpg sweep --param KEY=LO:HI:STEP`.

    python examples/parameter_study.py [--seconds S] [--seeds N]
"""

from __future__ import annotations

import numpy as np

import astrocpg
from astrocpg.checks import MAX_TRIALS
from astrocpg.commandline import Parser, count, duration, parse_script

STROKES_RAD = (0.18, 0.27)  # half-range of the coxa stroke; 0.27 is the default set's


def speed(stroke: float, seconds: float, seed: int) -> float:
    params = astrocpg.default_params().replace({"decoder.coxa_range": (-stroke, stroke)})
    r = astrocpg.walk("0:35", duration_s=seconds, seed=seed, params=params, progress=False)
    return float(r.summary["segments"][0]["mean_speed_m_s"])


def run(seconds: float = 20.0, seeds: int = 2) -> dict[float, float]:
    return {s: float(np.mean([speed(s, seconds, seed) for seed in range(1, seeds + 1)])) for s in STROKES_RAD}


def main() -> None:
    # the command line's argument types: a bad value is one line naming the option, exit status 2
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=duration(param="seconds"), default=20.0)
    ap.add_argument("--seeds", type=count("seeds", hi=MAX_TRIALS), default=2, help="walks per stroke (seeds 1..N)")
    a = parse_script(ap)
    speeds = run(a.seconds, a.seeds)
    for stroke, v in speeds.items():
        print(f"coxa stroke +-{stroke:.2f} rad: {100 * v:.2f} cm/s")
    lo, hi = (speeds[s] for s in STROKES_RAD)
    print(f"ratio {hi / lo:.2f} (longer strokes walk faster)" if lo > 0 else "the short stroke did not walk")


if __name__ == "__main__":
    main()
