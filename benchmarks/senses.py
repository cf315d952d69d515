"""Senses on vs off, side by side: the targets of docs/senses.md, measured on the real loop.

Every run is the closed loop (`astrocpg.loop.run_walk`) with the tripod at 35 Hz unless a
case says otherwise, once with ``senses="off"`` (the paper's network, spike for spike)
and once with ``senses=ON`` (``--reflexes`` to choose), on the same seeds (seed k drives
the Poisson inputs and places the rough terrain's bumps). Figures per run:

- ``x_m``: world-x reached (the walking direction); ``fell``; ``speed``: world-x speed
  from ``--skip`` s to the end; ``stall``: some 5 s window (after ``--skip``) in which the
  torso moved less than 5 cm (1 cm/s);
- ``roll``: mean |roll| after ``--skip``; ``yaw``: mean yaw rate from unwrapped headings;
- faults: the heading's largest deviation from the command (0 rad) after the fault, and
  the progress along it (x from the fault on) over the same seed's fault-free walk;
- ``min_feet``: the fewest loaded feet at any tick; ``motor``: motor-neuron spikes (5 Hz);
  ``letgo_s``: the last motor spike after 40 Hz falls to 5 Hz.

Usage: python benchmarks/senses.py [--seeds 10] [--duration 60] [--workers 2]
       [--groups steps,rough,bank,slope,heading,faults,paper] [--reflexes on] [--out OUT]
       [--senses-set stroke_max_rad=0.3] [--senses-of astrocpg-cpg-1.5,astrocpg-cpg-1.7]

``--senses-set`` changes the [senses] of the senses-on runs: those of SENSES_VERSION, the
paper's set (1.2) having none, or with ``--senses-of`` those of each named set.
``--senses-of`` makes one senses-on column per named set, each the paper's set with that
set's [senses] (as ``--senses on`` uses SENSES_VERSION's), beside one senses-off column.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, Callable

import numpy as np

RATE = 35.0
LEGS = ("LF", "LM", "LH", "RF", "RM", "RH")


def _roll(qwxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = qwxyz.T
    return np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))


def parse_senses_set(items: list[str], error: Callable[[str], Any]) -> dict[str, float]:
    """``--senses-set KEY=NUMBER`` items as [senses] values (``error``: the parser's, one line).
    An integer field (a weight, a delay) takes an integer: "60" is 60, "0.3" stays a float."""
    out: dict[str, float] = {}  # int values are floats to the type checker
    for item in items:
        key, sep, value = item.partition("=")
        try:
            out[key.strip()] = int(value) if value.strip().lstrip("+-").isdigit() else float(value)
        except ValueError:
            sep = ""
        if not sep or not key.strip():
            error(f"--senses-set {item!r}: must be KEY=NUMBER, e.g. stroke_max_rad=0.3")
    return out


def one_run(case: dict[str, Any], senses: str, seed: int, duration_s: float, skip_s: float,
            senses_set: dict[str, float] | None = None, senses_of: str | None = None,
            label: str | None = None, walked: str | None = None, rate: float = RATE) -> dict[str, Any]:
    """One walk; returns its figures (runs in a worker process). ``senses_set``: [senses]
    values for the senses-on runs (`cpg.senses.with_senses`, keys without the section);
    ``senses_of``: a set whose [senses] the senses-on runs take (the walked set's otherwise);
    ``label``: the run's column (its ``senses`` figure; ``senses`` itself if None);
    ``walked``: the set walked in every column (the paper's if None); ``rate``: the tripod's
    rate (Hz) where a case names none."""
    from astrocpg.cpg.commands import CommandSchedule
    from astrocpg.cpg.schedule import RateSchedule
    from astrocpg.faults import FaultSchedule
    from astrocpg.loop import run_walk
    from astrocpg.measures import yaw_rate

    t0 = time.perf_counter()
    dur = float(case.get("duration_s", duration_s))
    kw: dict[str, Any] = {"seed": seed, "terrain": case.get("terrain", "flat"), "senses": senses}
    if walked:
        from astrocpg.cpg.params import load_params

        kw["params"] = load_params(walked)
    if (senses_set or senses_of) and senses != "off":
        from astrocpg.cpg.params import default_params
        from astrocpg.cpg.senses import senses_of as with_senses_of, with_senses

        own = kw.get("params")
        base = with_senses_of(senses_of, own) if senses_of else (own or default_params())
        kw["params"] = with_senses(base, {f"senses.{k}": v for k, v in (senses_set or {}).items()})
    if case.get("obstacle"):
        from astrocpg.experiments.approach import approach

        from astrocpg.cpg.senses import SensesConfig, steered

        on = senses != "off"
        # approach steers by the bearing and leaves the heading hold out (a list naming it is refused)
        r = approach([case["target"]], duration_s=dur, seed=seed, senses=steered(SensesConfig.parse(senses)),
                     obstacles=[case["obstacle"]], danger=on, params=kw.get("params"))
        s = r.summary
        t = s["targets"][0]
        return {"case": case["name"], "senses": label or senses, "seed": seed, "reached": bool(t["reached"]),
                "time_to_reach_s": t["time_to_reach_s"], "clearance_m": s["closest_obstacle_clearance_m"],
                "touched_ticks": s["obstacle_touched_ticks"], "fell": bool(s["fell"]), "x_m": 0.0, "speed": 0.0,
                "roll": 0.0, "yaw": 0.0, "min_feet": 3, "motor": 0, "stall": False,
                "wall_s": time.perf_counter() - t0}
    if case.get("fault"):
        kw["faults"] = FaultSchedule([case["fault"]])
    if case.get("gait"):
        log = run_walk(None, dur, commands=CommandSchedule.parse(f"0:rate={rate:g},gait={case['gait']}"), **kw)
    else:
        log = run_walk(RateSchedule.parse(case.get("schedule", f"0:{rate:g}")), dur, **kw)
    t, p = log.time_s, log.position
    n = len(t)
    fell_at = int(np.argmax(log.fallen)) if log.fell else n
    i0 = int(np.searchsorted(t, skip_s))
    end = max(i0 + 1, fell_at - 1)
    out: dict[str, Any] = {
        "case": case["name"], "senses": label or senses, "seed": seed,
        "x_m": float(p[min(fell_at, n) - 1, 0]), "fell": bool(log.fell),
        "speed": float((p[end, 0] - p[i0, 0]) / max(t[end] - t[i0], 1e-9)),
        "roll": float(np.mean(np.abs(_roll(log.orientation_wxyz[i0:end])))),
        "yaw": yaw_rate(t[i0:end], log.heading_rad[i0:end]),
        "min_feet": int(log.foot_contacts[i0:].sum(axis=1).min()),
        "motor": int(log.counts.sum()),
    }
    w = 500  # 5 s windows
    if end - i0 > w:
        d = np.hypot(p[i0 + w:end, 0] - p[i0:end - w, 0], p[i0 + w:end, 1] - p[i0:end - w, 1])
        out["stall"] = bool((d < 0.05).any())
    else:
        out["stall"] = False
    if case.get("fault"):
        tf = float(case["fault"].split(":")[0])
        k = min(int(np.searchsorted(t, tf)), n - 1)  # a walk that ends before its fault: its last tick
        h = np.unwrap(log.heading_rad)
        out["heading_dev_rad"] = float(np.max(np.abs(h[k:])))
        out["x_after_fault_m"] = float(p[-1, 0] - p[k, 0])
    if case.get("letgo"):
        tl = float(case["letgo"])
        k = min(int(np.searchsorted(t, tl)), n - 1)
        spikes = np.flatnonzero(log.counts[k:].sum(axis=1))
        out["letgo_s"] = float(t[k + spikes[-1]] - tl) if spikes.size else 0.0
    if case.get("flat_x_from"):
        k = min(int(np.searchsorted(t, float(case["flat_x_from"]))), n - 1)
        out["x_after_fault_m"] = float(p[-1, 0] - p[k, 0])
    out["wall_s"] = time.perf_counter() - t0
    return out


#: When the faults group's coxa servos fail (s).
FAULT_AT_S = 10.0


#: The case groups, in the order their rows are made.
GROUPS = ("steps", "rough", "bank", "slope", "heading", "faults", "obstacle", "paper")


def cases(groups: set[str], duration_s: float) -> list[dict[str, Any]]:
    # the flat walk: the reference of the rough, fault and paper targets
    c: list[dict[str, Any]] = [{"name": "flat", "flat_x_from": 10.0}] if groups - {"obstacle"} else []
    if "steps" in groups:
        c += [{"name": "steps:40", "terrain": "steps:40"}, {"name": "steps:50", "terrain": "steps:50"}]
    if "rough" in groups:
        c += [{"name": f"rough:{h}", "terrain": f"rough:{h}"} for h in (25, 35, 50)]
    if "bank" in groups:
        c += [{"name": "bank:10", "terrain": "bank:10"}]
    if "slope" in groups:
        c += [{"name": "slope:20", "terrain": "slope:20"}, {"name": "slope:-20", "terrain": "slope:-20"}]
    if "heading" in groups:
        c += [{"name": f"gait:{g}", "gait": g} for g in ("tripod", "tetrapod", "wave")]
    if "faults" in groups:
        c += [{"name": f"stuck:{leg}_coxa", "fault": f"{FAULT_AT_S:g}:stuck:{leg}_coxa"} for leg in LEGS]
    if "obstacle" in groups:
        c += [{"name": "obstacle", "target": "3,0", "obstacle": "1.5,0,0.15", "duration_s": 90.0}]
    if "paper" in groups:
        c += [{"name": "5Hz", "schedule": "0:5", "duration_s": 10.0, "seeds": 128},
              {"name": "letgo", "schedule": "0:40,10:5", "duration_s": 14.0, "letgo": 10.0}]
    return c


def summarise(rows: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """{case: {senses: aggregated figures}}."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for r in rows:
        out.setdefault(r["case"], {}).setdefault(r["senses"], {"runs": []})["runs"].append(r)
    for by in out.values():
        for s, d in by.items():
            runs = d["runs"]
            d["n"] = len(runs)
            for k in ("x_m", "speed", "roll", "yaw", "heading_dev_rad", "x_after_fault_m", "letgo_s"):
                v = [r[k] for r in runs if k in r]
                if v:
                    d[k] = (float(np.min(v)), float(np.median(v)), float(np.max(v)))
            d["falls"] = sum(r["fell"] for r in runs)
            d["stalls"] = sum(r["stall"] for r in runs)
            d["min_feet"] = min(r["min_feet"] for r in runs)
            d["motor_max"] = max(r["motor"] for r in runs)
            d["mean_abs_yaw"] = float(np.mean([abs(r["yaw"]) for r in runs]))
            d["max_abs_yaw"] = float(np.max([abs(r["yaw"]) for r in runs]))
            d["mean_speed"] = float(np.mean([r["speed"] for r in runs]))
            d["mean_roll"] = float(np.mean([r["roll"] for r in runs]))
    return out


def targets(S: dict[str, dict[str, dict[str, Any]]], on: str, rows: list[dict[str, Any]]) -> list[tuple[str, str, str, str]]:
    """(target, off, on, met) rows."""
    T: list[tuple[str, str, str, str]] = []

    def get(case: str, s: str) -> dict[str, Any] | None:
        return S.get(case, {}).get(s)

    def f3(x: tuple[float, float, float], scale: float = 1.0, fmt: str = "{:.2f}") -> str:
        return "-".join(fmt.format(v * scale) for v in (x[0], x[2])) + f" (median {fmt.format(x[1] * scale)})"

    flat_off, flat_on = get("flat", "off"), get("flat", on)
    for case in ("steps:40", "steps:50"):
        a, b = get(case, "off"), get(case, on)
        if a and b:
            def ok(d: dict[str, Any]) -> int:
                return sum(1 for r in d["runs"] if r["x_m"] >= 1.5 and not r["fell"])
            T.append((f"{case}: x >= 1.5 m in 60 s, no fall (seeds meeting it)" + ("" if case == "steps:40" else ", reported"),
                      f"{ok(a)}/{a['n']}; x {f3(a['x_m'])} m; falls {a['falls']}",
                      f"{ok(b)}/{b['n']}; x {f3(b['x_m'])} m; falls {b['falls']}",
                      ("yes" if ok(b) == b["n"] else "no") if case == "steps:40" else "-"))
    for h, need in ((25, 0.9), (35, 0.8), (50, 0.6)):
        a, b = get(f"rough:{h}", "off"), get(f"rough:{h}", on)
        if a and b and flat_off and flat_on:
            ra, rb = a["mean_speed"] / flat_off["mean_speed"], b["mean_speed"] / flat_on["mean_speed"]
            T.append((f"rough:{h}: speed >= {need} of flat, no stall, no fall",
                      f"{ra:.2f} of flat ({100 * a['mean_speed']:.1f} cm/s); stalls {a['stalls']}; falls {a['falls']}",
                      f"{rb:.2f} of flat ({100 * b['mean_speed']:.1f} cm/s); stalls {b['stalls']}; falls {b['falls']}",
                      "yes" if rb >= need and b["stalls"] == 0 and b["falls"] == 0 else "no"))
    a, b = get("bank:10", "off"), get("bank:10", on)
    if a and b:
        T.append(("bank:10: mean abs(roll) <= half of off",
                  f"{a['mean_roll']:.3f} rad; {100 * a['mean_speed']:.1f} cm/s; falls {a['falls']}",
                  f"{b['mean_roll']:.3f} rad ({b['mean_roll'] / a['mean_roll']:.2f} of off); "
                  f"{100 * b['mean_speed']:.1f} cm/s; falls {b['falls']}",
                  "yes" if b["mean_roll"] <= 0.5 * a["mean_roll"] else "no"))
    for case in ("slope:20", "slope:-20"):
        a, b = get(case, "off"), get(case, on)
        if a and b:
            T.append((f"{case}: no slower than off", f"{100 * a['mean_speed']:.2f} cm/s; falls {a['falls']}",
                      f"{100 * b['mean_speed']:.2f} cm/s; falls {b['falls']}",
                      "yes" if b["mean_speed"] >= a["mean_speed"] and b["falls"] == 0 else "no"))
    for g in ("tripod", "tetrapod", "wave"):
        a, b = get(f"gait:{g}", "off"), get(f"gait:{g}", on)
        if a and b:
            T.append((f"{g} (multi-gait network) straight: abs(mean yaw rate) <= 0.003 rad/s (every seed)",
                      f"largest {a['max_abs_yaw']:.4f}, mean {a['mean_abs_yaw']:.4f} rad/s",
                      f"largest {b['max_abs_yaw']:.4f}, mean {b['mean_abs_yaw']:.4f} rad/s",
                      "yes" if b["max_abs_yaw"] <= 0.003 else "no"))
    if flat_off and flat_on:
        T.append(("paper (tripod 35 Hz, flat) straight: abs(mean yaw rate) <= 0.003 rad/s (every seed)",
                  f"largest {flat_off['max_abs_yaw']:.4f} rad/s", f"largest {flat_on['max_abs_yaw']:.4f} rad/s",
                  "yes" if flat_on["max_abs_yaw"] <= 0.003 else "no"))
    for leg in LEGS:
        case = f"stuck:{leg}_coxa"
        a, b = get(case, "off"), get(case, on)
        if not (a and b and flat_off and flat_on):
            continue
        ff = {r["seed"]: r["x_after_fault_m"] for r in rows if r["case"] == "flat"}

        def figs(d: dict[str, Any], s: str) -> tuple[float, float, int]:
            ref = {r["seed"]: r["x_after_fault_m"] for r in rows if r["case"] == "flat" and r["senses"] == s}
            prog = min(r["x_after_fault_m"] / ref[r["seed"]] for r in d["runs"])
            dev = max(r["heading_dev_rad"] for r in d["runs"])
            return math.degrees(dev), prog, d["falls"]
        del ff
        da, pa, fa = figs(a, "off")
        db, pb, fb = figs(b, on)
        T.append((f"{case} at 10 s: heading within 15 deg, progress >= 0.6 of fault-free (worst seed)",
                  f"{da:.0f} deg; {pa:.2f}; falls {fa}", f"{db:.0f} deg; {pb:.2f}; falls {fb}",
                  "yes" if db <= 15 and pb >= 0.6 and fb == 0 else "no"))
    a, b = get("obstacle", "off"), get("obstacle", on)
    if a and b:
        def ob(d: dict[str, Any]) -> str:
            runs = d["runs"]
            return (f"reached {sum(r['reached'] for r in runs)}/{len(runs)}; torso centre within R on "
                    f"{sum(r['clearance_m'] < 0 for r in runs)}; closest clearance {min(r['clearance_m'] for r in runs):.2f} m; "
                    f"legs touched it on {sum(r['touched_ticks'] > 0 for r in runs)} (most {max(r['touched_ticks'] for r in runs)} ticks)")
        reached = all(r["reached"] and r["clearance_m"] >= 0 for r in b["runs"])
        T.append(("obstacle r 0.15 m on the line to a target at 3 m: reached, torso never within R (danger loop)",
                  ob(a) + " (no danger loop)", ob(b), "yes" if reached else "no"))
    a, b = get("5Hz", "off"), get("5Hz", on)
    if a and b:
        T.append((f"5 Hz: the CPG silent (no motor spike, {b['n']} seeds x 10 s)", f"max {a['motor_max']} spikes",
                  f"max {b['motor_max']} spikes", "yes" if b["motor_max"] == 0 else "no"))
    a, b = get("letgo", "off"), get(on and "letgo", on)
    if a and b:
        T.append(("Fig. 3 let-go: last motor spike <= 1 s after 40 -> 5 Hz", f"{f3(a['letgo_s'])} s",
                  f"{f3(b['letgo_s'])} s", "yes" if b["letgo_s"][2] <= 1.0 else "no"))
    if flat_off and flat_on:
        r = flat_on["mean_speed"] / flat_off["mean_speed"]
        T.append(("flat: speed within 3 % of off", f"{100 * flat_off['mean_speed']:.2f} cm/s",
                  f"{100 * flat_on['mean_speed']:.2f} cm/s ({100 * (r - 1):+.1f} %)", "yes" if abs(r - 1) <= 0.03 else "no"))
        T.append(("flat: three loaded feet at every tick (after the start)", f"fewest {flat_off['min_feet']}",
                  f"fewest {flat_on['min_feet']}", "yes" if flat_on["min_feet"] >= 3 else "no"))
    return T


def main(argv: list[str] | None = None) -> int:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10,
                    help="seeds per case (the paper group's 5 Hz row always walks its own 128 seeds x 10 s)")
    ap.add_argument("--first-seed", type=int, default=1, help="the first seed; seeds run from it on")
    ap.add_argument("--duration", type=float, default=60.0, help="seconds walked per run (obstacle: 90, paper: its own)")
    ap.add_argument("--skip", type=float, default=5.0, help="settling seconds the speed, roll and yaw figures leave out")
    ap.add_argument("--workers", type=int, default=2, help="worker processes")
    ap.add_argument("--groups", default="steps,rough,bank,slope,heading,faults,paper",
                    help=f"comma-separated, of: {', '.join(GROUPS)}")
    ap.add_argument("--reflexes", default="on", help="the senses of the 'on' column: on, all or a list")
    ap.add_argument("--out", default=None,
                    help="also write the table to OUT.md and every run's figures to OUT.json")
    ap.add_argument("--senses-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a [senses] value for the senses-on runs, e.g. stroke_max_rad=0.3 (repeatable)")
    ap.add_argument("--senses-of", default="", metavar="SET[,SET...]",
                    help="one senses-on column per shipped set, the walked set with that set's [senses]")
    ap.add_argument("--params", default=None, metavar="SET",
                    help="the shipped set walked in every column (default: the paper's); senses on takes its "
                         "[senses], or SENSES_VERSION's where it has none")
    ap.add_argument("--rate", type=float, default=RATE, help="the tripod's rate (Hz) where a case names none")
    a = ap.parse_args(argv)
    from astrocpg.checks import MAX_DURATION_S, MAX_SEED, MAX_TRIALS, MAX_WORKERS

    for flag, value, low in (("--seeds", a.seeds, 1), ("--first-seed", a.first_seed, 0), ("--workers", a.workers, 1)):
        if value < low:
            ap.error(f"{flag} = {value}: must be at least {low}")
    if a.workers > MAX_WORKERS:  # (each worker is a process, started at once)
        ap.error(f"--workers = {a.workers}: must be at most {MAX_WORKERS}")
    if not (math.isfinite(a.rate) and 0 < a.rate <= 100):
        ap.error(f"--rate = {a.rate:g}: must be a rate in Hz above 0 and at most 100")
    if a.params is not None:
        from astrocpg.cpg.params import shipped_versions as _shipped

        if a.params not in _shipped():
            ap.error(f"--params {a.params!r}: must name a shipped set ({', '.join(_shipped())})")
    if not (math.isfinite(a.skip) and a.skip >= 0):
        ap.error(f"--skip = {a.skip:g}: must be a number of seconds, 0 or more")
    if not (math.isfinite(a.duration) and a.skip < a.duration):
        ap.error(f"--duration ({a.duration:g} s) must be longer than --skip ({a.skip:g} s, the settling "
                 "time the figures leave out)")
    if a.duration > MAX_DURATION_S:
        ap.error(f"--duration = {a.duration:g}: must be at most {MAX_DURATION_S:g} s (a walk's longest)")
    groups = {g.strip() for g in a.groups.split(",") if g.strip()}
    if not groups or groups - set(GROUPS):
        ap.error(f"--groups = {a.groups!r}: {', '.join(sorted(groups - set(GROUPS))) or 'empty'} "
                 f"is not a group; use {', '.join(GROUPS)}")
    if "faults" in groups and a.duration <= FAULT_AT_S:
        ap.error(f"--duration ({a.duration:g} s) must be longer than {FAULT_AT_S:g} s with the faults group "
                 f"(its servos fail at {FAULT_AT_S:g} s)")
    from astrocpg.cpg.senses import SensesConfig
    from astrocpg.errors import AstrocpgError

    try:
        SensesConfig.parse(a.reflexes)
    except AstrocpgError as e:
        ap.error(f"--reflexes: {e}")
    senses_set = parse_senses_set(a.senses_set, ap.error)
    if senses_set:  # every key and value checked once here, before any run
        from astrocpg.cpg.params import default_params
        from astrocpg.cpg.senses import check_senses, with_senses

        try:
            checked = with_senses(default_params(), {f"senses.{k}": v for k, v in senses_set.items()})
            assert checked.senses is not None
            check_senses(checked.senses)
        except AstrocpgError as e:
            ap.error(f"--senses-set: {e}")
    sets = [v.strip() for v in a.senses_of.split(",") if v.strip()]
    planned = cases(groups, a.duration)
    n_seeds = max(int(c.get("seeds", a.seeds)) for c in planned)
    if a.first_seed + n_seeds - 1 > MAX_SEED:
        ap.error(f"--first-seed = {a.first_seed}: must be at most {MAX_SEED - n_seeds + 1} "
                 f"(the {n_seeds} seed{'s' if n_seeds > 1 else ''} from it end at 2**63-1 at most)")
    n_runs = sum(int(c.get("seeds", a.seeds)) for c in planned) * (1 + max(1, len(sets)))
    if n_runs > MAX_TRIALS:
        ap.error(f"--seeds = {a.seeds}: {n_runs:,} runs, more than the {MAX_TRIALS:,} a study may plan")
    if a.out is not None:  # both files can be written, before any run
        from astrocpg.checks import check_file_to_write

        # a name with a dot of its own (senses-1.8) keeps it: only .md / .json are a suffix here
        out = Path(a.out)
        base = out.with_suffix("") if out.suffix in (".md", ".json") else out
        if not a.out or not base.name:
            ap.error(f"--out = {a.out!r}: is not a file name (e.g. results/senses, for results/senses.md and .json)")
        for name in (base.with_name(base.name + ".md"), base.with_name(base.name + ".json")):
            try:
                check_file_to_write(str(name), "--out", "results/senses")
            except AstrocpgError as e:
                ap.error(f"--out = {a.out!r}: {str(name)!r} {e.reason}")
    if sets:
        from astrocpg.cpg.params import load_params, shipped_versions

        for v in sets:
            if v not in shipped_versions() or load_params(v).senses is None:
                ap.error(f"--senses-of {v!r}: must name a shipped set with a [senses] section")
    # the columns: (label, senses, the set whose [senses] the runs take)
    columns: list[tuple[str, str, str | None]] = [("off", "off", None)]
    columns += [(f"{a.reflexes} ({v.removeprefix('astrocpg-cpg-')})", a.reflexes, v) for v in sets] \
        or [(a.reflexes, a.reflexes, None)]
    jobs = []
    for c in planned:
        n = int(c.get("seeds", a.seeds))
        for s in (a.first_seed + k for k in range(n)):
            for label, senses, of in columns:
                jobs.append((c, senses, s, a.duration, a.skip, senses_set, of, label, a.params, a.rate))
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(a.workers) as ex:
        futs = [ex.submit(one_run, *j) for j in jobs]
        for k, f in enumerate(futs):
            rows.append(f.result())
            if k % 20 == 19:
                print(f"  {k + 1}/{len(jobs)} runs, {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    S = summarise(rows)
    ons = [label for label, _, _ in columns[1:]]
    per = [targets(S, on, rows) for on in ons]  # the same targets, in the same order, for each column
    from machine import cpu_model  # benchmarks/machine.py

    cpu = cpu_model()
    walked = f"set {a.params}" if a.params else "the paper's set"
    head = (f"senses off vs {', '.join(ons)}{''.join(f' ({k} = {v:g})' for k, v in senses_set.items())}; {walked}; tripod {a.rate:g} Hz unless said; seeds {a.first_seed}..{a.first_seed + a.seeds - 1}; "
            f"{a.duration:g} s walks; {len(jobs)} runs in {time.perf_counter() - t0:.0f} s on {a.workers} worker{'s' if a.workers > 1 else ''} ({cpu})")
    if len(ons) == 1:
        lines = [head, "", "| target | senses off | senses on | met |", "|---|---|---|---|"]
        lines += [f"| {t} | {x} | {y} | {m} |" for t, x, y, m in per[0]]
    else:
        lines = [head, "", f"| target | senses off | {' | '.join(ons)} | met ({' / '.join(ons)}) |",
                 "|---|---|" + "---|" * len(ons) + "---|"]
        for rows_k in zip(*per):
            t, x = rows_k[0][0], rows_k[0][1]
            lines.append(f"| {t} | {x} | {' | '.join(r[2] for r in rows_k)} | {' / '.join(r[3] for r in rows_k)} |")
    lines += ["", "| case | senses | runs | x (min-max) m | speed median cm/s | falls | stalls | mean roll rad | mean yaw rad/s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for case, by in S.items():
        for s, d in by.items():
            lines.append(f"| {case} | {s} | {d['n']} | {round(d['x_m'][0], 2) + 0.0:.2f}-{round(d['x_m'][2], 2) + 0.0:.2f} | {100 * d['speed'][1]:.2f} | "
                         f"{d['falls']} | {d['stalls']} | {d['mean_roll']:.3f} | {np.mean([r['yaw'] for r in d['runs']]):+.4f} |")
    text = "\n".join(lines)
    print(text)
    if a.out is not None:  # (checked before the runs)
        base.parent.mkdir(parents=True, exist_ok=True)
        base.with_name(base.name + ".md").write_text(text + "\n")
        base.with_name(base.name + ".json").write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
