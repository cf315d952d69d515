"""The handover on flat ground, rule 1 at each let-go: the handover gate's measure (docs/senses.md).

Per walk (tripod at 35 Hz, flat, senses on with a set's [senses] and ``--senses-set`` on top):
the ticks on fewer than three loaded feet and the speed, both after ``--skip`` s (as
benchmarks/senses.py counts them), and at every let-go (a loaded foot, ``foot_contacts``,
that is unloaded the next tick) whether one of the leg's supporters (its ipsilateral
neighbours and the opposite leg) is unloaded; the margin of a let-go is the ticks since its
last supporter loaded (negative: the ticks until it loads).

Usage: python benchmarks/handover_gate.py [--seeds 10] [--first-seed 1] [--workers 2]
       [--senses-of astrocpg-cpg-1.9] [--senses-set w_handover_hold=16 ...] [--reflexes on]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from senses import parse_senses_set  # benchmarks/senses.py: one reading of --senses-set


def one_walk(seed: int, senses_of: str, senses_set: dict[str, Any], reflexes: str, duration_s: float,
             skip_s: float) -> dict[str, Any]:
    from astrocpg.anatomy import LEGS
    from astrocpg.cpg.reflexes import supporters
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.cpg.senses import senses_of as with_senses_of, with_senses
    from astrocpg.loop import run_walk
    from astrocpg.measures import feet_down

    p = with_senses(with_senses_of(senses_of), {f"senses.{k}": v for k, v in senses_set.items()})
    log = run_walk(RateSchedule.constant(35.0), duration_s, seed=seed, senses=reflexes, params=p)
    t, x = log.time_s, log.position[:, 0]
    i0 = int(np.searchsorted(t, skip_s))
    c = np.asarray(log.foot_contacts[i0:], dtype=bool)
    margins = []
    for m, leg in enumerate(LEGS):
        sup = [LEGS.index(s) for s in supporters(leg)]
        for k in np.flatnonzero(c[:-1, m] & ~c[1:, m]) + 1:
            mm = []
            for j in sup:
                if c[k, j]:
                    before = np.flatnonzero(~c[:k + 1, j])
                    mm.append(int(k - before[-1]) if before.size else k + 1)
                else:
                    after = np.flatnonzero(c[k:, j])
                    mm.append(-int(after[0]) if after.size else -(len(c) - k))
            margins.append(min(mm))
    feet = feet_down(c)
    return {"seed": seed, "fell": bool(log.fell), "speed": float((x[-1] - x[i0]) / (t[-1] - t[i0])),
            "below_three": int((feet < 3).sum()), "fewest": int(feet.min()), "margins": margins}


def main(argv: list[str] | None = None) -> int:
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS, check_seed
    from astrocpg.commandline import Parser, checked, count, duration, parse_script, validated

    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    ap = Parser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--seeds", type=count("seeds", MAX_TRIALS), default=10)
    ap.add_argument("--first-seed", type=checked(int, check_seed, param="first_seed"), default=1)
    ap.add_argument("--duration", type=duration(), default=60.0)
    ap.add_argument("--skip", type=float, default=5.0)
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    ap.add_argument("--reflexes", default="on",
                    action=validated("astrocpg.cpg.senses:SensesConfig.parse", param="reflexes"))
    ap.add_argument("--senses-of", default="astrocpg-cpg-1.9",
                    action=validated("astrocpg.cpg.senses:senses_of", param="senses_of"))
    ap.add_argument("--senses-set", action="append", default=[], metavar="KEY=VALUE")
    a = parse_script(ap, argv)
    if not 0.0 <= a.skip < a.duration:  # (nan too) the walk after it is what is measured
        ap.error(f"--skip = {a.skip:g}: must be 0 s or more and less than --duration ({a.duration:g} s)")
    kv = parse_senses_set(a.senses_set, ap.error)
    if kv:  # every key and value checked once here, on the walks' own set, before any walk
        from astrocpg.cpg.senses import senses_of as with_senses_of, with_senses
        from astrocpg.errors import AstrocpgError

        try:
            with_senses(with_senses_of(a.senses_of), {f"senses.{k}": v for k, v in kv.items()})
        except AstrocpgError as e:
            ap.error(f"--senses-set: {e}")
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    with ProcessPoolExecutor(max_workers=a.workers) as ex:
        rows = list(ex.map(one_walk, seeds, [a.senses_of] * len(seeds), [kv] * len(seeds),
                           [a.reflexes] * len(seeds), [a.duration] * len(seeds), [a.skip] * len(seeds)))
    for r in rows:
        print(json.dumps({k: (round(v, 5) if isinstance(v, float) else v) for k, v in r.items() if k != "margins"}))
    mg = np.array([m for r in rows for m in r["margins"]])
    print(json.dumps({
        "senses_of": a.senses_of, "senses_set": kv, "seeds": f"{seeds[0]}-{seeds[-1]}",
        "mean_speed_cm_s": round(100 * float(np.mean([r["speed"] for r in rows])), 2),
        "ticks_below_three": sum(r["below_three"] for r in rows),
        "walks_with_one": sum(r["below_three"] > 0 for r in rows), "falls": sum(r["fell"] for r in rows),
        "letgos": int(mg.size), "letgos_with_a_supporter_unloaded": int((mg <= 0).sum()),
        "margin_ticks_p1_p5_median": [float(np.percentile(mg, q)) for q in (1, 5, 50)],
    }))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
