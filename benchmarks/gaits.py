"""The measured tables of docs/gaits.md: gaits, turning, backward, the 20 Hz stall.

    .venv/bin/python benchmarks/gaits.py [--processes 2] [--part gaits,turn,back,switch,stall,fig3]

Every walk is the real closed loop (run_walk with a command schedule); the stall and
Fig. 3 parts run the networks alone in the emulator's batch mode. Prints Markdown tables.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from astrocpg import measures as M
from astrocpg.cpg import gaits as G
from astrocpg.cpg.analysis import cycle_period_ms, find_bursts
from astrocpg.cpg.commands import CommandSchedule
from astrocpg.cpg.params import load_params
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loihi import Emulator
from astrocpg.loop import run_walk

SEEDS = tuple(range(1, 9))


def one(args: tuple[str, float, int, str | None]) -> dict[str, Any]:
    text, duration, seed, version = args
    cmds = CommandSchedule.parse(text)
    log = run_walk(None, duration, seed=seed, params=load_params(version) if version else None, commands=cmds)
    segs = M.segment_summaries(log.time_s, log.position, log.heading_rad, log.foot_contacts, log.com_xy,
                               log.feet_xy, log.fallen, cmds)
    return {"segments": segs, "rtf": log.real_time_factor}


def runs(pool: ProcessPoolExecutor, jobs: list[tuple[str, float, int, str | None]]) -> list[dict[str, Any]]:
    return list(pool.map(one, jobs))


def part_gaits(pool: ProcessPoolExecutor) -> None:
    print("\n### Gaits, 60 s, 8 seeds (mean; range of the speed)\n")
    print("| gait | rate (Hz) | detected | speed (cm/s) | duty factor | ticks with 0/1/2/3/4 legs in swing (%) "
          "| statically stable ticks (%) | falls |")
    print("|---|---|---|---|---|---|---|---|")
    for gait in G.GAITS:
        for rate in (20, 35, 50):
            res = [r["segments"][0] for r in runs(pool, [(f"0:rate={rate},gait={gait}", 60.0, s, None) for s in SEEDS])]
            det = {d: sum(r["gait_detected"] == d for r in res) for d in {r["gait_detected"] for r in res}}
            v = np.array([100 * r["mean_speed_m_s"] for r in res])
            sw = np.mean([[r["share_ticks_by_legs_in_swing"][str(k)] for k in range(5)] for r in res], axis=0)
            print(f"| {gait} | {rate} | {', '.join(f'{k} {n}/8' for k, n in sorted(det.items()))} | "
                  f"{v.mean():.1f} ({v.min():.1f}-{v.max():.1f}) | {np.mean([r['duty_factor'] for r in res]):.2f} | "
                  f"{' / '.join(f'{100 * x:.1f}' for x in sw)} | "
                  f"{100 * min(r['statically_stable_share'] for r in res):.1f} (min) | {sum(r['fell'] for r in res)} |")


def part_turn(pool: ProcessPoolExecutor) -> None:
    print("\n### Turning at 35 Hz, 60 s, 8 seeds: yaw rate (rad/s, + = counter-clockwise), mean (min-max)\n")
    print("| gait | turn -1 | turn -0.5 | turn 0 | turn 0.5 | turn 1 | half / full turn | speed at turn +-1 (cm/s) |")
    print("|---|---|---|---|---|---|---|---|")
    for gait in G.GAITS:
        row: dict[float, np.ndarray] = {}
        vfull: list[float] = []
        for turn in (-1.0, -0.5, 0.0, 0.5, 1.0):
            res = [r["segments"][0] for r in runs(pool, [(f"0:rate=35,gait={gait},turn={turn}", 60.0, s, None)
                                                         for s in SEEDS])]
            y = np.array([r["yaw_rate_rad_s"] for r in res])
            row[turn] = y
            if abs(turn) == 1:
                vfull += [100 * r["mean_speed_m_s"] for r in res]
        ratio = np.concatenate([row[0.5] / row[1.0], row[-0.5] / row[-1.0]])
        cells = " | ".join(f"{row[t].mean():+.3f} ({row[t].min():+.3f}..{row[t].max():+.3f})" for t in row)
        print(f"| {gait} | {cells} | {ratio.mean():.2f} ({ratio.min():.2f}-{ratio.max():.2f}) | {np.mean(vfull):.1f} |")


def part_back(pool: ProcessPoolExecutor) -> None:
    print("\n### Backward, 60 s, 8 seeds\n")
    print("| gait | rate (Hz) | speed (cm/s), mean (range) | yaw (rad/s), max abs | detected | falls |")
    print("|---|---|---|---|---|---|")
    for gait in G.GAITS:
        for rate in (20, 35, 50):
            res = [r["segments"][0] for r in runs(pool, [(f"0:rate={rate},gait={gait},direction=backward", 60.0, s, None)
                                                         for s in SEEDS])]
            v = np.array([100 * r["mean_speed_m_s"] for r in res])
            det = {d: sum(r["gait_detected"] == d for r in res) for d in {r["gait_detected"] for r in res}}
            print(f"| {gait} | {rate} | {v.mean():.1f} ({v.min():.1f}..{v.max():.1f}) | "
                  f"{max(abs(r['yaw_rate_rad_s']) for r in res):.3f} | "
                  f"{', '.join(f'{k} {n}/8' for k, n in sorted(det.items()))} | {sum(r['fell'] for r in res)} |")


README_COMMANDS = "0:rate=35,gait=tripod;20:gait=wave;40:turn=0.6;60:turn=-0.6;80:direction=backward"


def part_switch(pool: ProcessPoolExecutor) -> None:
    print(f"\n### The README's command line ({README_COMMANDS!r}, 100 s), 8 seeds\n")
    print("| segment | commanded | detected | speed (cm/s) | yaw (rad/s) | duty | stable (%) | falls |")
    print("|---|---|---|---|---|---|---|---|")
    res = runs(pool, [(README_COMMANDS, 100.0, s, None) for s in SEEDS])
    for k, seg in enumerate(res[0]["segments"]):
        rows = [r["segments"][k] for r in res]
        det = {d: sum(r["gait_detected"] == d for r in rows) for d in {r["gait_detected"] for r in rows}}
        print(f"| {seg['t0_s']:g}-{seg['t1_s']:g} s | {seg['gait']}, turn {seg['turn']:g}, {seg['direction']} | "
              f"{', '.join(f'{d} {n}/8' for d, n in sorted(det.items()))} | "
              f"{np.mean([100 * r['mean_speed_m_s'] for r in rows]):.1f} | "
              f"{np.mean([r['yaw_rate_rad_s'] for r in rows]):+.3f} | {np.mean([r['duty_factor'] for r in rows]):.2f} | "
              f"{100 * min(r['statically_stable_share'] for r in rows):.1f} | {sum(r['fell'] for r in rows)} |")
    print(f"\nreal-time factor of the 191-compartment loop: {np.mean([r['rtf'] for r in res]):.0f}x")


def _cycles(version: str, rate: float, seeds: list[int]) -> tuple[dict[int, float], float]:
    p = load_params(version)
    gn = G.build_gait_cpg(p)
    emu = Emulator(gn.net, batch=len(seeds), probes=["BN_L.S.spikes", "BN_R.S.spikes"],
                   seeds={G.SENSORY: seeds}, rates={G.SENSORY: rate, G.GAIT_INPUTS["tripod"]: G.gaits_params(p).command_hz})
    emu.run(60_000)
    d = emu.probe_data()
    worst, allv = {}, []
    for k, s in enumerate(seeds):
        iv: list[float] = []
        for bn in ("BN_L", "BN_R"):
            st = [b.start_ms for b in find_bursts(d[f"{bn}.S.spikes"][k])][1:]
            iv += list(np.diff(st).astype(float))
        worst[s] = max(iv) / float(np.median(iv))
        allv += iv
    return worst, float(np.median(allv))


def part_stall(pool: ProcessPoolExecutor) -> None:
    print("\n### Cycle lengths of the tripod over 60 s, 16 seeds (first burst of each BN skipped)\n")
    print("| set | rate (Hz) | median cycle (ms) | worst cycle / median (max over seeds) | seeds with a cycle > 1.5 x median |")
    print("|---|---|---|---|---|")
    for version in ("astrocpg-cpg-1.2", "astrocpg-cpg-1.3"):
        for rate in (20.0, 25.0, 30.0, 35.0, 50.0):
            worst, med = _cycles(version, rate, list(range(16)))
            print(f"| {version[-3:]} | {rate:g} | {med:.0f} | {max(worst.values()):.2f} | "
                  f"{sum(w > 1.5 for w in worst.values())}/16 |")


def part_fig3(pool: ProcessPoolExecutor) -> None:
    from astrocpg.experiments.burst import FIG3_SCHEDULE, INPUT, run_schedule, single_bn_network

    print("\n### Fig. 3 protocol (one BN, 5 Hz / 40 Hz from 0.5 to 3.5 s / 5 Hz), 16 seeds; 5 Hz margin over 128 seeds\n")
    print("| set | AM first flag (ms), min-max | bursts in 0.5-3.5 s, min | last burst start (ms), max | "
          "AM max / threshold at 5 Hz (128 seeds x 60 s) | period 20/35/50 Hz (ms) |")
    print("|---|---|---|---|---|---|")
    for version in ("astrocpg-cpg-1.2", "astrocpg-cpg-1.3"):
        p = load_params(version)
        net, bn = single_bn_network(p, 0)
        seeds = list(range(16))
        emu = Emulator(net, batch=16, probes=[f"{bn.S}.spikes", f"{bn.AM}.flag"], seeds={INPUT: seeds})
        run_schedule(emu, INPUT, RateSchedule.parse(FIG3_SCHEDULE + ",4:5"), 12.0)
        d = emu.probe_data()
        flags, nb, last = [], [], []
        for k in range(16):
            f = np.nonzero(d[f"{bn.AM}.flag"][k])[0]
            b = find_bursts(d[f"{bn.S}.spikes"][k])
            flags.append(int(f[0]) + 1)
            nb.append(sum(500 < x.start_ms <= 3500 for x in b))
            last.append(max(x.start_ms for x in b))
        gn = G.build_gait_cpg(p)
        s5 = list(range(100, 228))
        e5 = Emulator(gn.net, batch=128, probes=["BN_L.AM.v"], seeds={G.SENSORY: s5},
                      rates={G.SENSORY: 5.0, G.GAIT_INPUTS["tripod"]: G.gaits_params(p).command_hz})
        e5.run(60_000)
        m5 = e5.probe_data()["BN_L.AM.v"].max() / (p.triplet_bn.am.vth_mant * 64)
        per = []
        for rate in (20.0, 35.0, 50.0):
            e = Emulator(gn.net, batch=8, probes=["BN_L.S.spikes", "BN_R.S.spikes"], seeds={G.SENSORY: list(range(8))},
                         rates={G.SENSORY: rate, G.GAIT_INPUTS["tripod"]: G.gaits_params(p).command_hz})
            e.run(20_000)
            dd = e.probe_data()
            per.append(np.mean([cycle_period_ms(find_bursts(dd["BN_L.S.spikes"][k]), find_bursts(dd["BN_R.S.spikes"][k]))
                                for k in range(8)]))
        print(f"| {version[-3:]} | {min(flags)}-{max(flags)} | {min(nb)} | {max(last)} | {m5:.3f} | "
              f"{' / '.join(f'{x:.0f}' for x in per)} |")


def part_set13(pool: ProcessPoolExecutor) -> None:
    print("\n### Set 1.3 on the body, 60 s, 8 seeds\n")
    print("| gait | rate (Hz) | detected | speed (cm/s), mean (range) | duty | longest standstill (s) | stable (%) | falls |")
    print("|---|---|---|---|---|---|---|---|")
    for gait in G.GAITS:
        for rate in (20, 35):
            jobs = [(f"0:rate={rate},gait={gait}", 60.0, s, "astrocpg-cpg-1.3") for s in SEEDS]
            res = list(pool.map(_one_still, jobs))
            segs = [r[0] for r in res]
            det = {d: sum(r["gait_detected"] == d for r in segs) for d in {r["gait_detected"] for r in segs}}
            v = np.array([100 * r["mean_speed_m_s"] for r in segs])
            print(f"| {gait} | {rate} | {', '.join(f'{k} {n}/8' for k, n in sorted(det.items()))} | "
                  f"{v.mean():.1f} ({v.min():.1f}-{v.max():.1f}) | {np.mean([r['duty_factor'] for r in segs]):.2f} | "
                  f"{max(r[1] for r in res):.2f} | {100 * min(r['statically_stable_share'] for r in segs):.1f} | "
                  f"{sum(r['fell'] for r in segs)} |")


def _one_still(args: tuple[str, float, int, str | None]) -> tuple[dict[str, Any], float]:
    """One walk's segment and its longest stretch without a foot leaving the floor after 5 s (s)."""
    text, duration, seed, version = args
    cmds = CommandSchedule.parse(text)
    log = run_walk(None, duration, seed=seed, params=load_params(version) if version else None, commands=cmds)
    seg = M.segment_summaries(log.time_s, log.position, log.heading_rad, log.foot_contacts, log.com_xy,
                              log.feet_xy, log.fallen, cmds)[0]
    all_down = np.asarray(np.all(log.foot_contacts, axis=1))[log.time_s > 5.0]
    longest = run = 0
    for x in all_down:
        run = run + 1 if x else 0
        longest = max(longest, run)
    return seg, longest * 0.01


def part_transitions(pool: ProcessPoolExecutor) -> None:
    import itertools

    print("\n### Gait changes (emulator alone, 8 seeds, command at 10 s)\n")
    print("| set | rate (Hz) | old ring's last burst ends (ms after the command), max | "
          "new ring's first burst starts (ms), mean (max) | that / the new gait's cycle, max over the 6 changes |")
    print("|---|---|---|---|---|")
    for version, rate in (("astrocpg-cpg-1.2", 20.0), ("astrocpg-cpg-1.2", 35.0), ("astrocpg-cpg-1.2", 50.0),
                          ("astrocpg-cpg-1.3", 20.0), ("astrocpg-cpg-1.3", 35.0), ("astrocpg-cpg-1.3", 50.0)):
        p = load_params(version)
        gn = G.build_gait_cpg(p)
        seeds = list(range(1, 9))
        probes = [f"{b}.S.spikes" for g in G.GAITS for b in gn.rings[g]]
        lasts, firsts, ratios = [], [], []
        for a, b in itertools.permutations(G.GAITS, 2):
            emu = Emulator(gn.net, batch=8, probes=probes, seeds={G.SENSORY: seeds},
                           rates={G.SENSORY: rate, G.GAIT_INPUTS[a]: 500.0})
            emu.run(10_000)
            emu.set_rate(G.GAIT_INPUTS[a], 0.0)
            emu.set_rate(G.GAIT_INPUTS[b], 500.0)
            emu.run(10_000)
            d = emu.probe_data()
            for k in range(8):
                old = [x for bn in gn.rings[a] for x in find_bursts(d[f"{bn}.S.spikes"][k])]
                new = sorted(x.start_ms for bn in gn.rings[b] for x in find_bursts(d[f"{bn}.S.spikes"][k])
                             if x.start_ms > 10_000)
                first = [x.start_ms for x in find_bursts(d[f"{gn.rings[b][0]}.S.spikes"][k])]
                lasts.append(max(x.end_ms for x in old) - 10_000)
                firsts.append(new[0] - 10_000)
                ratios.append(firsts[-1] / float(np.median(np.diff(first[1:]))))
        print(f"| {version[-3:]} | {rate:g} | {max(lasts)} | {np.mean(firsts):.0f} ({max(firsts)}) | {max(ratios):.2f} |")


PARTS = {"gaits": part_gaits, "turn": part_turn, "back": part_back, "switch": part_switch, "stall": part_stall,
         "fig3": part_fig3, "set13": part_set13, "transitions": part_transitions}


def main() -> None:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description="The tables of docs/gaits.md, measured on the real loop.")
    ap.add_argument("--processes", type=int, default=2, help="worker processes, 1..64")
    ap.add_argument("--part", default=",".join(PARTS), help=f"comma-separated, of: {', '.join(PARTS)}")
    a = ap.parse_args()
    from astrocpg.checks import MAX_WORKERS

    # checked before any walk: a bad value is one line and exit status 2
    if not 1 <= a.processes <= MAX_WORKERS:
        ap.error(f"--processes = {a.processes}: must be 1..{MAX_WORKERS}")
    names = [n.strip() for n in a.part.split(",")]
    wrong = [n for n in names if n not in PARTS]
    if wrong:
        ap.error(f"--part = {a.part!r}: {wrong[0] or 'an empty name'} is not a part; use {', '.join(PARTS)}")
    with ProcessPoolExecutor(a.processes) as pool:
        for name in names:
            PARTS[name](pool)


if __name__ == "__main__":
    main()
