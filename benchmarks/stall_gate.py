"""The 20 Hz stall of set 1.2 with the senses: what a sensory circuit could bridge (docs/senses.md).

Three measurements, on set 1.2 (the paper's) or the shipped set ``--params`` names:

1. the closed loop at 20 Hz, senses off vs on, the same seeds: each leg's step cycles
   (from the onsets of its F_T bursts, the first skipped), the worst over the median, the
   seeds with a cycle over 1.5 x the median, and whether the onsets are the same on and off;
2. the chip alone at 20 Hz: each triplet BN's cycles (burst start to burst start), and in
   the long ones (over 1.5 x the median) how long the BN's astrocyte (AM) stays below
   g x its threshold, for several g: a circuit gated by AM above g could not end those
   cycles sooner;
3. the chip alone under Fig. 3's schedule (40 Hz, then 5 Hz from 10 s): how long after the
   switch AM stays above g x its threshold: a circuit gated at g would keep the rhythm
   going that long;
4. the bound on any detector of the input's rate (no walk: Poisson counts): the shortest
   counting window that reads 20 Hz as "walk" and 5 Hz as "stand" with errors under 1 in
   1,000, and how long after a 40 -> 5 Hz switch its expected count takes to fall below
   its threshold.

Usage: python benchmarks/stall_gate.py [--seeds 16] [--duration 60] [--workers 2] [--params SET] [--out FILE.md]
"""

from __future__ import annotations

import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

GATES = (1.0, 0.9, 0.8, 0.7, 0.6, 0.5)
VERSION = "astrocpg-cpg-1.2"


def poisson_cdf(k: int, mean: float) -> float:
    """P(N <= k) for N ~ Poisson(mean), summed exactly (no scipy in the project's deps)."""
    if k < 0:
        return 0.0
    term, total = math.exp(-mean), 0.0
    for i in range(k + 1):
        total += term
        term *= mean / (i + 1)
    return min(total, 1.0)


def counting_detector(window_s: float, high_hz: float = 20.0, low_hz: float = 5.0) -> dict[str, float]:
    """The best count threshold k for a window: it reads "walk" at k or more spikes. Its two
    errors (20 Hz read as stand, 5 Hz read as walk), the larger one as small as it goes, and
    the seconds after a switch from 40 Hz to ``low_hz`` until the window's expected count
    falls below k."""
    best = min(range(1, int(4 * high_hz * window_s) + 2),
               key=lambda k: max(poisson_cdf(k - 1, high_hz * window_s), 1 - poisson_cdf(k - 1, low_hz * window_s)))
    return {"window_s": window_s, "k": best, "false_stand": poisson_cdf(best - 1, high_hz * window_s),
            "false_walk": 1 - poisson_cdf(best - 1, low_hz * window_s),
            "letgo_s": max(0.0, (40.0 * window_s - best) / (40.0 - low_hz))}


def shortest_reliable_window(max_error: float = 1e-3, step_s: float = 0.05) -> dict[str, float]:
    """The shortest window (a multiple of ``step_s``) whose best threshold keeps both errors
    under ``max_error``: about one in the ~1,000 step cycles of sixteen 60 s walks at 20 Hz."""
    w = step_s
    while True:
        d = counting_detector(round(w, 6))
        if max(d["false_stand"], d["false_walk"]) <= max_error:
            return d
        w += step_s


def loop_run(seed: int, senses: str, duration_s: float, version: str = VERSION) -> dict[str, Any]:
    """One closed-loop walk at 20 Hz: each leg's F_T burst onsets (ticks)."""
    from astrocpg.anatomy import LEGS, MOTOR_NEURONS
    from astrocpg.cpg.params import load_params
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import run_walk

    log = run_walk(RateSchedule.parse("0:20"), duration_s, seed=seed, senses=senses, params=load_params(version))
    onsets = []
    for leg in LEGS:
        nz = np.flatnonzero(log.counts[:, MOTOR_NEURONS.index(f"F_T_{leg}")] > 0)
        # a swing's two BN_T bursts are ~90 ms apart; swings are ~1 s apart at 20 Hz
        onsets.append(nz[np.r_[True, np.diff(nz) > 20]].tolist() if nz.size else [])
    return {"seed": seed, "senses": senses, "onsets": onsets}


def _longest_run(mask: np.ndarray) -> int:
    if not mask.any():
        return 0
    edges = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return int((np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)).max())


def chip_parts(seeds: list[int], duration_s: float, version: str = VERSION) -> dict[str, Any]:
    from astrocpg.cpg.analysis import find_bursts
    from astrocpg.cpg.hexapod import build_cpg
    from astrocpg.cpg.params import load_params
    from astrocpg.loihi import Emulator

    p = load_params(version)
    vth = p.triplet_bn.am.vth_mant * 64
    net, _ = build_cpg(p)
    n = len(seeds)
    emu = Emulator(net, batch=n, probes=["BN_L.AM.v", "BN_R.AM.v", "BN_L.S.spikes", "BN_R.S.spikes"],
                   seeds={"sensory": seeds}, rates={"sensory": 20.0})
    emu.run(int(duration_s * 1000))
    d = emu.probe_data()
    cycles: list[list[tuple[float, int, int, str]]] = []
    for k in range(n):
        c: list[tuple[float, int, int, str]] = []
        for bn in ("BN_L", "BN_R"):
            st = [b.start_ms for b in find_bursts(d[f"{bn}.S.spikes"][k])][1:]
            c += [(float(b - a), int(a), int(b), bn) for a, b in zip(st[:-1], st[1:])]
        cycles.append(c)
    med = float(np.median([x[0] for c in cycles for x in c]))
    long = [[x for x in c if x[0] > 1.5 * med] for c in cycles]
    unflagged = max((_longest_run(d[f"{x[3]}.AM.v"][k, x[1]:x[2]] <= vth) for k, lc in enumerate(long) for x in lc),
                    default=0)
    gates = []
    for g in GATES:
        blocked = [[x for x in lc if _longest_run(d[f"{x[3]}.AM.v"][k, x[1]:x[2]] <= g * vth) > 0.5 * med]
                   for k, lc in enumerate(long)]
        gates.append({"g": g, "blocked": sum(len(b) for b in blocked), "seeds": sum(1 for b in blocked if b)})
    # Fig. 3's schedule: 10 s of 40 Hz, then 5 Hz
    emu = Emulator(net, batch=n, probes=["BN_L.AM.v", "BN_R.AM.v"], seeds={"sensory": seeds}, rates={"sensory": 40.0})
    emu.run(10_000)
    emu.set_rate("sensory", 5.0)
    emu.run(5_000)
    e = emu.probe_data()
    am = np.maximum(e["BN_L.AM.v"], e["BN_R.AM.v"])[:, 10_000:]
    letgo = []
    for g in GATES:
        last = [int(np.flatnonzero(am[k] > g * vth)[-1]) + 1 if (am[k] > g * vth).any() else 0 for k in range(n)]
        letgo.append({"g": g, "min_ms": min(last), "max_ms": max(last)})
    return {"median_ms": med, "cycles": sum(len(c) for c in cycles), "long": sum(len(x) for x in long),
            "seeds_long": sum(1 for x in long if x), "worst": max(max(x[0] for x in c) for c in cycles) / med,
            "gates": gates, "letgo": letgo, "longest_unflagged_ms": unflagged}


def loop_figures(rows: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for s in ("off", "on"):
        rs = [r for r in rows if r["senses"] == s]
        iv = {r["seed"]: np.concatenate([np.diff(o[1:]) for o in r["onsets"] if len(o) > 2]) * 10.0 for r in rs}
        med = float(np.median(np.concatenate(list(iv.values()))))
        out[s] = {"median_ms": med, "worst": max(float(v.max()) for v in iv.values()) / med,
                  "seeds_long": sum(1 for v in iv.values() if (v > 1.5 * med).any()), "n": len(rs)}
    on = {r["seed"]: r["onsets"] for r in rows if r["senses"] == "on"}
    out["same_onsets"] = sum(1 for r in rows if r["senses"] == "off" and on.get(r["seed"]) == r["onsets"])
    return out


def main(argv: list[str] | None = None) -> int:
    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    from astrocpg.checks import MAX_WORKERS
    from astrocpg.commandline import Parser, count, parse_script

    ap = Parser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=count("seeds", 1024), default=16)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    ap.add_argument("--params", default=VERSION, metavar="SET", help="the shipped set walked (default: the paper's)")
    ap.add_argument("--out", type=Path, default=None, help="also write the tables (markdown) and figures (json) here")
    a = parse_script(ap, argv)
    if not (10.0 <= a.duration <= 3600.0):
        ap.error(f"--duration = {a.duration:g}: must be 10 to 3600 s (a 20 Hz step cycle is about 1 s)")
    from astrocpg.cpg.params import shipped_versions

    if a.params not in shipped_versions():
        ap.error(f"--params {a.params!r}: must name a shipped set ({', '.join(shipped_versions())})")
    if a.out is not None:  # both files it writes at the end, checked before the walks
        from astrocpg.checks import check_file_to_write
        from astrocpg.errors import AstrocpgError

        try:
            for suffix in (".md", ".json"):
                check_file_to_write(str(a.out.with_suffix(suffix)), "--out", "docs/bench/stall-gate")
        except AstrocpgError as e:
            ap.error(e.render("--out", who=False))
    seeds = list(range(a.seeds))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        futs = [ex.submit(loop_run, s, m, a.duration, a.params) for s in seeds for m in ("off", "on")]
        chip = chip_parts(seeds, a.duration, a.params)
        rows = [f.result() for f in futs]
    lf = loop_figures(rows)
    from machine import cpu_model  # benchmarks/machine.py

    name = a.params.removeprefix("astrocpg-cpg-")
    lines = [f"set {name} at 20 Hz; seeds 0..{a.seeds - 1}; {a.duration:g} s; {time.perf_counter() - t0:.0f} s "
             f"on {a.workers} workers ({cpu_model()})", "",
             "| closed loop, 20 Hz | median step cycle (ms) | worst cycle / median | seeds with a cycle > 1.5 x median |",
             "|---|---|---|---|"]
    for s in ("off", "on"):
        f = lf[s]
        lines.append(f"| senses {s} | {f['median_ms']:.0f} | {f['worst']:.2f} | {f['seeds_long']}/{f['n']} |")
    lines += ["", f"Swing onsets the same with senses on as off: {lf['same_onsets']} of {a.seeds} seeds.", "",
              f"Chip alone, 20 Hz: median cycle {chip['median_ms']:.0f} ms; {chip['long']} of {chip['cycles']} cycles "
              f"over 1.5 x the median, on {chip['seeds_long']}/{a.seeds} seeds; the worst {chip['worst']:.2f} x the median; "
              f"in them AM below its threshold for up to {chip['longest_unflagged_ms']} ms at a stretch.", "",
              "| gate g (AM / its threshold) | long cycles with AM at or below g for over half a median cycle | seeds with one | "
              "after 40 -> 5 Hz, AM above g until (ms after the switch, min-max) |",
              "|---|---|---|---|"]
    for g, lg in zip(chip["gates"], chip["letgo"]):
        lines.append(f"| {g['g']:.1f} | {g['blocked']} of {chip['long']} | {g['seeds']}/{a.seeds} | "
                     f"{lg['min_ms']}-{lg['max_ms']} |")
    b = shortest_reliable_window()
    lines += ["", "Any detector of the input's rate (a count of its spikes in a window, read as walk at k or more; "
              "Poisson probabilities, no walk): the shortest window with both errors under 1 in 1,000 is "
              f"{b['window_s']:.2f} s (k = {b['k']}: 20 Hz read as stand {b['false_stand']:.1e}, 5 Hz read as walk "
              f"{b['false_walk']:.1e}); after 40 -> 5 Hz its expected count falls below k {b['letgo_s']:.2f} s later."]
    for w in (0.5, 1.0):
        d = counting_detector(w)
        lines.append(f"A {w:g} s window (k = {d['k']}): 20 Hz read as stand {d['false_stand']:.3f}, 5 Hz read as walk "
                     f"{d['false_walk']:.3f}; below k {d['letgo_s']:.2f} s after the switch.")
    text = "\n".join(lines)
    print(text)
    if a.out is not None:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.with_suffix(".md").write_text(text + "\n")
        a.out.with_suffix(".json").write_text(json.dumps({"loop": lf, "chip": chip}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
