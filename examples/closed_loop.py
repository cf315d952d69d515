"""The closed loop by its parts: the CPG on the emulated chip drives the MuJoCo hexapod.

No `run_walk`: a controller (the paper's CPG), a body and one input (a constant rate
on the sensory input) in `astrocpg.loop.ClosedLoop`, ticked by hand. Each 10 ms tick
the input sets the sensory rate, the chip runs T_epoch = 10 emulator steps, the 24
motor neurons' spike counts are read once and decoded into 12 joint targets, and the
physics advances 10 ms, exactly the paper's 100 Hz loop.

    python examples/closed_loop.py [--rate HZ] [--seconds S] [--seed N]
"""

from __future__ import annotations

import astrocpg
from astrocpg.commandline import Parser, duration, parse_script, rate, seed
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import TICK_S, ClosedLoop, RateInput


def run(rate_hz: float = 35.0, seconds: float = 20.0, seed: int = 1) -> dict[str, float | bool]:
    controller = astrocpg.CpgController(seed=seed)
    body = astrocpg.Hexapod()
    loop = ClosedLoop(controller, body, [RateInput(RateSchedule.constant(rate_hz))])
    start = loop.start()                        # the body's first measurement
    fell = False
    m = start
    for _ in range(int(round(seconds / TICK_S))):
        m = loop.tick()                         # input -> chip -> decoder -> physics -> measurement
        fell |= m.fallen
    dx = m.position[0] - start.position[0]
    return {"distance_m": dx, "speed_m_s": dx / seconds, "fell": fell, "heading_rad": m.heading_rad}


def main() -> None:
    # the command line's argument types: a bad value is one line naming the option, exit status 2
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=rate, default=35.0, help="sensory drive (Hz)")
    ap.add_argument("--seconds", type=duration(param="seconds"), default=20.0)
    ap.add_argument("--seed", type=seed, default=1)
    a = parse_script(ap)
    r = run(a.rate, a.seconds, a.seed)
    print(f"walked {r['distance_m']:.3f} m in {a.seconds:g} s at {a.rate:g} Hz "
          f"({100 * r['speed_m_s']:.2f} cm/s); fell: {r['fell']}")


if __name__ == "__main__":
    main()
