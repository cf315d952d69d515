"""How the steps:40 walks with senses on fall (docs/senses.md, the rear guard).

Per seed one closed-loop walk (tripod at 35 Hz, 60 s, the paper's set with a shipped set's
[senses]), and for each walk that falls one line: when and where (the torso centre's distance
past the last riser it crossed), what ended it (a torso contact, or the pitch or roll past 60
degrees: the robot's fall rule), the pitch, roll and body height then, and about the nose-up
excursion before it (from the last tick the body was within 0.25 rad nose up): how long it
lasted, the feet loaded and the hind legs' extra lift when it began, and the largest posture
offset at the fall. First the count the target takes: walks past x = 1.5 m without a fall
(the x of a walk that falls is its last before the fall, as benchmarks/senses.py takes it).

Usage: python benchmarks/steps_falls.py [--seeds 4,14,18] [--first-seed 1 --count 40]
       [--senses-of astrocpg-cpg-1.9] [--terrain steps:40] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

LEGS = ("LF", "LM", "LH", "RF", "RM", "RH")
FIRST_RISER_X_M, TREAD_M = 0.25, 0.30  # astrocpg.robot.terrain's steps


def _rp(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    w, x, y, z = q.T
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))  # + = nose down
    return roll, pitch


def one(args: tuple[int, str, str]) -> dict[str, Any]:
    seed, senses_of, terrain = args
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.cpg.senses import senses_of as with_senses_of
    from astrocpg.loop import run_walk

    log = run_walk(RateSchedule.constant(35), 60, seed=seed, terrain=terrain, senses="on",
                   params=with_senses_of(senses_of))
    out: dict[str, Any] = {"seed": seed, "fell": log.fell, "x_m": float(log.position[-1, 0])}
    if not log.fell:
        return out
    k = int(np.argmax(log.fallen))
    roll, pitch = _rp(log.orientation_wxyz)
    x = float(log.position[k, 0])
    j = k
    while j > 0 and pitch[j] < -0.25:
        j -= 1
    if pitch[k] < -math.radians(59.9):
        kind = "tips back (pitch past 60 deg nose up)"
    elif pitch[k] > math.radians(59.9) or abs(roll[k]) > math.radians(59.9):
        kind = "tips over"
    else:
        kind = "torso contact"
    out.update(t_s=float(log.time_s[k]), x_m=x, past_riser_m=(x - FIRST_RISER_X_M) % TREAD_M, kind=kind,
               pitch=float(pitch[k]), roll=float(roll[k]), h=float(log.body_height_m[k]),
               excursion_ms=(k - j) * 10, excursion_x_m=float(log.position[j, 0]),
               excursion_past_riser_m=(float(log.position[j, 0]) - FIRST_RISER_X_M) % TREAD_M,
               feet=" ".join(leg for leg, f in zip(LEGS, log.foot_forces[j]) if f > 0.5) or "none",
               hind_lift=[float(log.reflex_lift_rad[j, LEGS.index(leg)]) for leg in ("LH", "RH")],
               posture_max=float(np.abs(log.reflex_posture_rad[k]).max()))
    return out


def seed_list(text: str) -> list[int]:
    """``--seeds 4,14,18``: whole seeds, each once (AstrocpgError naming ``seeds`` otherwise)."""
    from astrocpg.checks import MAX_TRIALS, check_seed
    from astrocpg.errors import AstrocpgError

    items = [s.strip() for s in text.split(",")]
    if not text.strip() or "" in items:
        raise AstrocpgError(param="seeds", value=text, reason="must be a comma list of seeds, e.g. 4,14,18")
    seeds = []
    for s in items:
        try:
            seeds.append(check_seed(int(s)))
        except (ValueError, AstrocpgError):
            raise AstrocpgError(param="seeds", value=text,
                                reason=f"names {s!r}, which is not a seed (an integer in 0..2**63-1)") from None
    if len(set(seeds)) < len(seeds):
        raise AstrocpgError(param="seeds", value=text, reason="names a seed twice: each once")
    if len(seeds) > MAX_TRIALS:
        raise AstrocpgError(param="seeds", value=text, reason=f"names more than {MAX_TRIALS:,} seeds")
    return seeds


def main() -> None:
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS, check_seed
    from astrocpg.commandline import Parser, checked, count, duration, parse_script, validated

    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    ap = Parser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--seeds", type=checked(str, seed_list), default=None,
                    help="a comma list of seeds (instead of --first-seed/--count)")
    ap.add_argument("--first-seed", type=checked(int, check_seed, param="first_seed"), default=1)
    ap.add_argument("--count", type=count("count", MAX_TRIALS), default=10)
    ap.add_argument("--senses-of", default="astrocpg-cpg-1.9", help="the shipped set whose [senses] the walks take",
                    action=validated("astrocpg.cpg.senses:senses_of", param="senses_of"))
    ap.add_argument("--terrain", default="steps:40", action=validated("astrocpg.robot.terrain:Terrain.parse"))
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    a = parse_script(ap)
    seeds = a.seeds if a.seeds else list(range(a.first_seed, a.first_seed + a.count))
    with ProcessPoolExecutor(max(1, a.workers)) as ex:
        rows = list(ex.map(one, [(s, a.senses_of, a.terrain) for s in seeds]))
    falls = [r for r in rows if r["fell"]]
    climbed = sum(1 for r in rows if r["x_m"] >= 1.5 and not r["fell"])
    print(f"{a.terrain}, senses on with {a.senses_of}'s [senses], seeds {seeds[0]}-{seeds[-1]}" if not a.seeds else
          f"{a.terrain}, senses on with {a.senses_of}'s [senses], seeds {','.join(map(str, a.seeds))}")
    print(f"past 1.5 m in 60 s without a fall: {climbed}/{len(rows)}; falls {len(falls)} "
          f"(seeds {', '.join(str(r['seed']) for r in falls) or 'none'})")
    print("| seed | fall (s) | x (m; past a riser) | what ends it | pitch / roll (rad, + = nose down) | height (m) "
          "| nose-up excursion: ms; centre past a riser (m); feet loaded; hind extra lift (LH, RH) | largest posture offset (rad) |")
    print("|---|---:|---|---|---|---:|---|---:|")
    for r in falls:
        print(f"| {r['seed']} | {r['t_s']:.2f} | {r['x_m']:.2f}; {r['past_riser_m']:.2f} | {r['kind']} | "
              f"{r['pitch']:+.2f} / {r['roll']:+.2f} | {r['h']:.3f} | {r['excursion_ms']}; "
              f"{r['excursion_past_riser_m']:.2f}; {r['feet']}; {r['hind_lift'][0]:.2f}, {r['hind_lift'][1]:.2f} | "
              f"{r['posture_max']:.2f} |")


if __name__ == "__main__":
    main()
