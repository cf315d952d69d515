"""Terrain table: falls and speed of each gait on each terrain, over seeds (docs/terrain.md).

Every run is the real closed loop (`astrocpg.loop.run_walk`) at a constant input rate
for ``--duration`` seconds. Gait ``paper`` is the paper's two half-centres (the tripod
of `astrocpg walk`, `run_walk(schedule)`); ``tripod``, ``tetrapod`` and ``wave`` are the
multi-gait network's rings (`run_walk(commands=...)`) under a constant command; seed k drives the Poisson input and places the rough
terrain's bumps. Speed is the torso's horizontal straight-line displacement from
``--skip`` seconds to the end (or to the fall) over that time
(`astrocpg.measures.straight_line_speed`), so a robot that drifts off its heading is
credited for the distance it covers, not only for its progress along x
(`measures.progress_along`, the "x speed" column). "Relative" divides by the same gait's
mean flat-ground speed.

Usage: python benchmarks/terrain.py [--gaits paper,tripod,wave] [--terrains flat,rough:15,...]
       [--rate 35] [--seeds 10] [--duration 60] [--workers 1] [--out FILE.md]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

DEFAULT_TERRAINS = "flat,rough:0,rough:15,rough:25,rough:15:80,rough:25:80,slope:10,slope:-10,steps:15"


def one_run(gait: str, terrain: str, seed: int, rate_hz: float, duration_s: float, skip_s: float) -> dict[str, Any]:
    from astrocpg import measures
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.loop import TICK_S, run_walk

    t0 = time.perf_counter()
    if gait == "paper":
        log = run_walk(RateSchedule.constant(rate_hz), duration_s, seed=seed, terrain=terrain)
    else:
        from astrocpg.cpg.commands import Command, CommandSchedule

        cmds = CommandSchedule.constant(Command(rate_hz=rate_hz, gait=gait))
        log = run_walk(None, duration_s, seed=seed, terrain=terrain, commands=cmds)
    wall = time.perf_counter() - t0
    n = len(log.time_s)
    end = int(np.argmax(log.fallen)) if log.fell else n - 1
    i0 = min(int(round(skip_s / TICK_S)), end)
    w = slice(i0, end + 1)
    feet = measures.feet_down(log.foot_contacts)
    return {
        "gait": gait, "terrain": terrain, "seed": seed, "fell": log.fell,
        "fall_time_s": float(log.time_s[end]) if log.fell else None,
        "speed_m_s": measures.straight_line_speed(log.time_s[w], log.position[w]),
        "x_speed_m_s": measures.progress_along(log.time_s[w], log.position[w], 0.0),
        "final_y_m": float(log.position[-1, 1]),
        "min_body_height_m": float(log.body_height_m.min()),
        "ticks_under_3_feet": int((feet < 3).sum()),
        "wall_s": wall,
    }


def table(runs: list[dict[str, Any]], gait: str, terrains: list[str], seeds: int) -> list[str]:
    flat = [r["speed_m_s"] for r in runs if r["gait"] == gait and r["terrain"] == "flat"]
    ref = float(np.mean(flat)) if flat else float("nan")
    out = [f"**{gait}** (flat-ground mean speed {100 * ref:.2f} cm/s)", "",
           "| terrain | falls | speed (cm/s), mean [min-max] | relative to flat, mean [min] | x speed (cm/s) "
           "| runs without a fall at >= 1/2 flat speed | ticks with < 3 feet down |",
           "|---|---|---|---|---|---|---|"]
    for t in terrains:
        rs = [r for r in runs if r["gait"] == gait and r["terrain"] == t]
        if not rs:
            continue
        v = np.array([r["speed_m_s"] for r in rs])
        rel = v / ref
        falls = sum(r["fell"] for r in rs)
        ok = sum((not r["fell"]) and r["speed_m_s"] >= 0.5 * ref for r in rs)
        out.append(f"| `{t}` | {falls}/{len(rs)} | {100 * v.mean():.2f} [{100 * v.min():.2f}-{100 * v.max():.2f}] "
                   f"| {rel.mean():.2f} [{rel.min():.2f}] | {100 * np.mean([r['x_speed_m_s'] for r in rs]):.2f} "
                   f"| {ok}/{len(rs)} | {np.mean([r['ticks_under_3_feet'] for r in rs]):.0f} |")
    out.append("")
    return out


def main(argv: list[str] | None = None) -> int:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--gaits", default="paper", help="paper, tripod, tetrapod, wave (comma-separated)")
    ap.add_argument("--terrains", default=DEFAULT_TERRAINS)
    ap.add_argument("--rate", type=float, default=35.0)
    ap.add_argument("--seeds", type=int, default=10, help="seeds 1..N")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--skip", type=float, default=5.0, help="start-up seconds left out of the speed")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", help="write the markdown table here (and the runs as .json beside it)")
    a = ap.parse_args(argv)
    # every value checked before the first walk: a bad one is one line and exit status 2
    from astrocpg.checks import MAX_DURATION_S, MAX_TRIALS, MAX_WORKERS

    for flag, value, low in (("--seeds", a.seeds, 1), ("--workers", a.workers, 1)):
        if value < low:
            ap.error(f"{flag} = {value}: must be at least {low}")
    if a.workers > MAX_WORKERS:  # (each worker is a process, started at once)
        ap.error(f"--workers = {a.workers}: must be at most {MAX_WORKERS}")
    if not np.isfinite(a.rate) or not 0 <= a.rate <= 1000:
        ap.error(f"--rate = {a.rate:g}: must be a rate in 0..1000 Hz")
    if not np.isfinite(a.skip) or a.skip < 0:
        ap.error(f"--skip = {a.skip:g}: must be a number of seconds, 0 or more")
    if not np.isfinite(a.duration) or a.duration <= a.skip:
        ap.error(f"--duration ({a.duration:g} s) must be longer than --skip ({a.skip:g} s, the start-up "
                 "left out of the speed)")
    if a.duration > MAX_DURATION_S:
        ap.error(f"--duration = {a.duration:g}: must be at most {MAX_DURATION_S:g} s (a walk's longest)")
    gaits = [g.strip() for g in a.gaits.split(",") if g.strip()]
    terrains = [t.strip() for t in a.terrains.split(",") if t.strip()]
    from astrocpg.cpg.gaits import GAITS
    from astrocpg.errors import AstrocpgError
    from astrocpg.robot.terrain import Terrain

    wrong = [g for g in gaits if g != "paper" and g not in GAITS]
    if wrong or not gaits:
        ap.error(f"--gaits = {a.gaits!r}: {', '.join(wrong) or 'empty'}: each of paper, {', '.join(GAITS)}")
    if "flat" not in terrains:
        terrains.insert(0, "flat")
    for t in terrains:
        try:
            Terrain.parse(t)
        except AstrocpgError as e:
            ap.error(f"--terrains: {e}")
    if len(gaits) * len(terrains) * a.seeds > MAX_TRIALS:
        ap.error(f"--seeds = {a.seeds}: {len(gaits) * len(terrains) * a.seeds:,} runs, more than the "
                 f"{MAX_TRIALS:,} a study may plan")
    if a.out is not None:  # the table and the runs are written after every walk: both names checked first
        from astrocpg.checks import check_file_to_write

        out = Path(a.out)
        if not a.out or not out.name or out.suffix == ".json":
            ap.error(f"--out = {a.out!r}: is not a name for the table (e.g. table.md; the runs go beside it, "
                     "table.json)")
        for f in (out, out.with_suffix(".json")):
            try:
                check_file_to_write(str(f), "--out", "table.md")
            except AstrocpgError as e:
                ap.error(f"--out = {a.out!r}: {e.reason}" if f == out else f"--out = {a.out!r}: {str(f)!r} {e.reason}")
    jobs = [(g, t, s, a.rate, a.duration, a.skip) for g in gaits for t in terrains for s in range(1, a.seeds + 1)]
    t0 = time.perf_counter()
    if a.workers > 1:
        with ProcessPoolExecutor(a.workers) as ex:
            runs = list(ex.map(one_run, *zip(*jobs)))
    else:
        runs = [one_run(*j) for j in jobs]
    lines = [f"Command: `python benchmarks/terrain.py --gaits {a.gaits} --terrains {','.join(terrains)} "
             f"--rate {a.rate:g} --seeds {a.seeds} --duration {a.duration:g}` "
             f"({len(runs)} runs, {time.perf_counter() - t0:.0f} s wall, {a.workers} worker(s))", ""]
    for g in gaits:
        lines += table(runs, g, terrains, a.seeds)
    text = "\n".join(lines)
    print(text)
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text(text + "\n")
        Path(a.out).with_suffix(".json").write_text(json.dumps(runs, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
