"""A hand-written closed loop: the CPG on the emulated chip drives the MuJoCo hexapod.

No `run_walk`: each 10 ms tick runs T_epoch = 10 emulator steps at the sensory rate,
reads the 24 motor neurons' spike counts once, decodes them into 12 joint targets
and advances the physics 10 ms, exactly the paper's 100 Hz loop.

    python examples/closed_loop.py [--rate HZ] [--seconds S] [--seed N]
"""

from __future__ import annotations

import argparse

import astrocpg

TICK_S = 0.01


def run(rate_hz: float = 35.0, seconds: float = 20.0, seed: int = 1) -> dict[str, float | bool]:
    controller = astrocpg.CpgController(seed=seed)
    body = astrocpg.Hexapod()
    start = body.reset()
    fell = False
    m = start
    for _ in range(int(round(seconds / TICK_S))):
        out = controller.tick(rate_hz)          # chip: spikes in, spike counts out, decoded
        body.set_targets(out.targets)           # 12 servo targets (rad)
        body.advance(TICK_S)                    # physics
        m = body.measure()
        fell |= m.fallen
    dx = m.position[0] - start.position[0]
    return {"distance_m": dx, "speed_m_s": dx / seconds, "fell": fell, "heading_rad": m.heading_rad}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rate", type=float, default=35.0, help="sensory drive (Hz)")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    r = run(a.rate, a.seconds, a.seed)
    print(f"walked {r['distance_m']:.3f} m in {a.seconds:g} s at {a.rate:g} Hz "
          f"({100 * r['speed_m_s']:.2f} cm/s); fell: {r['fell']}")


if __name__ == "__main__":
    main()
