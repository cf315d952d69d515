"""Your own controller in astrocpg's closed loop: an open-loop sine tripod, no chip.

`astrocpg.loop.ClosedLoop` steps any object with the `Controller` surface
(``input_names``, ``motor_names``, ``set_rates``, ``step``, ``decode``). This one is a
hand-written tripod: each leg's coxa swings +-0.3 rad at 1 Hz, the tibia lifts 0.5 rad
while the coxa swings forward, and the two tripods (LF LH RM, RF RH LM) are half a cycle
apart. Its only input is the rate schedule's ``sensory`` rate, read as an on/off drive:
below 10 Hz it stands. The loop, the rate input, the recorder and the measures are the
ones `astrocpg walk` uses.

    python examples/sine_tripod.py [--seconds S] [--schedule T:HZ,...] [--terrain SPEC]
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from astrocpg import measures
from astrocpg.anatomy import JOINTS, LEGS
from astrocpg.commandline import Parser, duration, parse_script, validated
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import TICK_S, ClosedLoop, RateInput, WalkRecorder, walk_log
from astrocpg.robot import Hexapod

TRIPOD_A = ("LF", "LH", "RM")


class SineTripod:
    """An open-loop tripod: targets from a clock, no spikes (``motor_names`` is empty)."""

    input_names: tuple[str, ...] = ("sensory",)
    motor_names: tuple[str, ...] = ()

    def __init__(self, freq_hz: float = 1.0, coxa_rad: float = 0.3, lift_rad: float = 0.5,
                 on_hz: float = 10.0) -> None:
        self.freq_hz, self.coxa_rad, self.lift_rad, self.on_hz = freq_hz, coxa_rad, lift_rad, on_hz
        self.phase = np.array([0.0 if leg in TRIPOD_A else math.pi for leg in LEGS])
        self.t = 0.0
        self.walking = False
        self._no_counts = np.zeros(0, dtype=np.int64)

    def set_rates(self, rates: Mapping[str, float]) -> None:
        self.walking = rates.get("sensory", 0.0) >= self.on_hz

    def step(self) -> np.ndarray:
        if self.walking:
            self.t += TICK_S
        return self._no_counts

    def decode(self, counts: np.ndarray) -> np.ndarray:
        q = np.zeros(len(JOINTS))
        if self.t > 0.0:
            ph = 2.0 * math.pi * self.freq_hz * self.t + self.phase
            q[0::2] = self.coxa_rad * np.sin(ph)  # coxa: + swings the foot forward
            q[1::2] = np.where(np.cos(ph) > 0.0, self.lift_rad, 0.0)  # tibia lifts while the coxa swings forward
        return q


def run(seconds: float, schedule: str, terrain: str) -> dict[str, object]:
    sched = RateSchedule.parse(schedule)
    n = int(round(seconds / TICK_S))
    body = Hexapod(terrain=terrain)
    body.reset()
    recorder = WalkRecorder(body, n, 0)
    loop = ClosedLoop(SineTripod(), body, [RateInput(sched)], recorder=recorder)
    loop.run(n)
    log = walk_log(loop, recorder, terrain=terrain, terrain_seed=1)
    segments: list[dict[str, object]] = []
    for t0, t1, rate in sched.segments(log.duration_s + 1e-9):
        seg = (log.time_s > t0 + measures.GAIT_SETTLE_S + 1e-9) & (log.time_s <= t1 + 1e-9)
        if t1 - t0 < 2 * measures.GAIT_SETTLE_S:
            seg = (log.time_s > t0 + 1e-9) & (log.time_s <= t1 + 1e-9)
        idx = np.flatnonzero(seg)
        segments.append({
            "t0_s": t0, "t1_s": t1, "rate_hz": rate,
            "speed_m_s": measures.body_frame_speed(log.time_s[idx], log.position[idx], log.heading_rad[idx]),
            "gait": measures.detect_gait(log.foot_contacts[idx]),
        })
    cost = measures.cost_of_transport(log)
    out: dict[str, object] = {"segments": segments}
    out.update(fell=log.fell, distance_m=float(log.position[-1, 0] - log.position[0, 0]),
               cost_of_transport=cost["cost_of_transport"])
    return out


def main() -> None:
    # the command line's argument types and specs: a bad value is one line naming the option, exit status 2
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=duration(param="seconds"), default=12.0)
    ap.add_argument("--schedule", default="0:5,4:30", action=validated("astrocpg.cpg.schedule:RateSchedule.parse"),
                    help="'t:rate,...': stands below 10 Hz")
    ap.add_argument("--terrain", default="flat", action=validated("astrocpg.robot.terrain:Terrain.parse"))
    a = parse_script(ap)
    r = run(a.seconds, a.schedule, a.terrain)
    for s in r["segments"]:  # type: ignore[attr-defined]
        print(f"{s['t0_s']:g}-{s['t1_s']:g} s at {s['rate_hz']:g} Hz: {100 * s['speed_m_s']:.2f} cm/s, "
              f"gait {s['gait']}")
    cot = r["cost_of_transport"]
    print(f"walked {r['distance_m']:.3f} m; fell: {r['fell']}; cost of transport "
          f"{'n/a' if cot is None else format(cot, '.2f')}")


if __name__ == "__main__":
    main()
