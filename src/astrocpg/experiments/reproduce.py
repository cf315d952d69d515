"""`astrocpg reproduce`: the paper's figures and claims in one command, and a report.

Runs each part (Fig. 2C's network size, Fig. 3 to Fig. 7, and the newer experiments where
they exist), checks the paper's claims against what was measured, and writes
``DIR/report.html`` (one self-contained page), ``DIR/report.md`` and ``DIR/claims.json``.
Each part keeps its files in ``DIR/parts/NAME/`` with ``part.json``, keyed by a hash of its
inputs, the parameter set and the code version: a second run with the same arguments
reuses the finished parts and reruns only what changed or is missing (Fig. 6 also resumes
inside its study, trial by trial). ``--quick`` runs fewer seeds and trials (a few minutes
on 2 cores); the default uses the paper's trial counts (Fig. 6: 7 rates x 10 trials x 60 s).

Unlike the other experiments, this one writes as it goes (that is how it resumes);
`reproduce()` returns a result whose ``save(dir)`` writes the report files.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..errors import AstrocpgError
from .results import ExperimentResult
from .study import Axis, DaskExecutor, LocalExecutor, StudySpec, code_fingerprint, make_executor, run_study

PAPER = "Polykretis, Tang and Michmizos, An astrocyte-modulated neuromorphic central pattern generator " \
        "for hexapod robot locomotion on Intel's Loihi (ICONS 2020)"
#: Compartments of one Loihi 1 core.
CORE_COMPARTMENTS = 1024
#: The rates of Fig. 6 (and of the rhythm checks): 20 to 50 Hz in 5 Hz steps.
FIG6_RATES = (20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
#: A phase ending this close to the end of a run may have lost BN_T bursts.
END_MARGIN_MS = 250


@dataclass
class Context:
    """What every part may use: the parameter set, quick or full, the study executor."""

    params: Any
    quick: bool
    executor: LocalExecutor | DaskExecutor
    progress: bool = False


@dataclass(frozen=True)
class Part:
    """One piece of the report: its inputs (quick or full), how to run it, and when it can."""

    name: str
    figure: str
    title: str
    inputs: Callable[[bool], dict[str, Any]]
    run: Callable[[dict[str, Any], Path, Context], dict[str, Any]]
    unavailable: Callable[[], str | None] = lambda: None
    #: The paper's claim, in its words, shown when the part could not run.
    claim_words: str = ""


def claim(figure: str, words: str, measured: str, holds: bool | None) -> dict[str, Any]:
    return {"figure": figure, "claim": words, "measured": measured,
            "holds": None if holds is None else bool(holds)}


# -- Fig. 2C: the network's size -------------------------------------------------------------

def _network_inputs(quick: bool) -> dict[str, Any]:
    return {}


def _network_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from ..cpg.hexapod import build_cpg

    net, conns = build_cpg(ctx.params)
    n = len(net.compartments)
    syn = sum(c.synapses for c in conns)
    share = 100.0 * n / CORE_COMPARTMENTS
    return {"claims": [claim(
        "Fig. 2C",
        "Our SNN CPG controller utilized less than 10% of resources of a single Loihi core "
        "(64 compartments and 68 connections).",
        f"{n} compartments ({share:.2f} % of a core's {CORE_COMPARTMENTS}), {len(conns)} connections "
        f"(the paper's 68 and 2 burst handovers, docs/cpg.md), {syn} compartment-level synapses",
        n == 64 and share < 10.0)], "images": [], "seeds": []}


# -- Fig. 3: one bursting neuron ------------------------------------------------------------

def _fig3_inputs(quick: bool) -> dict[str, Any]:
    return {"seeds": list(range(8 if quick else 32)), "adjusted_burst_spikes": 60, "figure_seed": 0}


def _fig3_bursts(params: Any, seeds: list[int]) -> dict[int, tuple[list[Any], float | None]]:
    from ..cpg.analysis import find_bursts
    from ..cpg.schedule import RateSchedule
    from ..loihi import Emulator
    from .burst import FIG3_SCHEDULE, INPUT, run_schedule, single_bn_network

    net, bn = single_bn_network(params, 0)
    emu = Emulator(net, batch=len(seeds), probes=[f"{bn.S}.spikes", f"{bn.AM}.flag"], seeds={INPUT: list(seeds)})
    run_schedule(emu, INPUT, RateSchedule.parse(FIG3_SCHEDULE + ",4:5"), 8.0)
    data = emu.probe_data()
    out = {}
    for k, s in enumerate(seeds):
        flag = np.nonzero(data[f"{bn.AM}.flag"][k])[0]
        out[s] = (find_bursts(data[f"{bn.S}.spikes"][k]), float(flag[0] + 1) if flag.size else None)
    return out


def _fig3_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from .burst import burst

    burst(seed=inp["figure_seed"], params=ctx.params).save(d)
    seeds = inp["seeds"]
    res = _fig3_bursts(ctx.params, seeds)
    n = ctx.params.triplet_bn.burst_spikes
    quiet, gated, counts, am = [], [], [], []
    for s, (bursts, am_ms) in res.items():
        during = [b for b in bursts if 500 < b.start_ms <= 3500]
        if any(b.start_ms <= 500 for b in bursts) or am_ms is None or am_ms <= 500:
            quiet.append(s)
        if len(during) < 3 or (am_ms is not None and during and am_ms >= during[0].start_ms):
            gated.append(s)
        counts += [b.spikes for b in during[:-1]]
        if am_ms is not None:
            am.append(am_ms)
    stopped = [s for s, (bursts, _) in res.items() if any(b.end_ms > 5000 for b in bursts)]
    per_seed = [len([b for b in bursts if 500 < b.start_ms <= 3500]) for bursts, _ in res.values()]
    adj = inp["adjusted_burst_spikes"]
    res2 = _fig3_bursts(ctx.params.replace({"triplet_bn.burst_spikes": adj}), seeds)
    counts2 = [b.spikes for bursts, _ in res2.values() for b in [x for x in bursts if 500 < x.start_ms <= 3500][:-1]]
    claims = [
        claim("Fig. 3",
              "This allowed for the sensory noise to be filtered out, as it was only when the frequency increased "
              "to 40 Hz that CI started integrating the voltage of its child node, Inp, into its own.",
              f"{len(seeds)} seeds: no burst in the first 0.5 s at 5 Hz for {len(seeds) - len(quiet)}; AM crossed its "
              f"threshold at {min(am):.0f}-{max(am):.0f} ms (after the switch to 40 Hz at 500 ms); "
              f"{min(per_seed)}-{max(per_seed)} bursts per seed at 40 Hz"
              if am else f"{len(seeds)} seeds: AM never crossed its threshold",
              not quiet and not gated),
        claim("Fig. 3",
              "By modifying the number of spikes from S that were necessary to make the IN compartment spike and "
              "reset CI, we obtained a bursting neuron with adjustable burst duration.",
              f"complete bursts at 40 Hz have {sorted(set(counts))} S spikes with N = {n}, and "
              f"{sorted(set(counts2))} with N = {adj}",
              bool(counts) and set(counts) == {n} and bool(counts2) and set(counts2) == {adj}),
        claim("Fig. 3",
              "A Bursting Neuron Responding Only to Meaningful Stimuli",
              f"back at 5 Hz from 3.5 s: bursting over by 5.0 s for {len(seeds) - len(stopped)} of {len(seeds)} "
              "seeds (run to 8 s)",
              not stopped),
    ]
    return {"claims": claims, "seeds": seeds,
            "images": [{"file": "fig3.png", "caption": f"Fig. 3 protocol (5 Hz, 40 Hz 0.5-3.5 s, 5 Hz), "
                                                       f"seed {inp['figure_seed']}"}]}


# -- Fig. 4: the CPG's rhythm ---------------------------------------------------------------

def _fig4_inputs(quick: bool) -> dict[str, Any]:
    return {"rates_hz": list(FIG6_RATES), "seeds": list(range(3 if quick else 10)),
            "duration_s": 20.0, "noise_seeds": list(range(100, 116 if quick else 164)),
            "noise_duration_s": 20.0 if quick else 60.0, "figure_rate_hz": 40.0, "figure_seed": 5}


def _fig4_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from ..anatomy import LEGS, MOTOR_NEURONS, TRIPLETS
    from ..cpg.analysis import alternates, bursts_within, cycle_period_ms, find_bursts, fit_inverse
    from ..cpg.hexapod import SENSORY, build_cpg
    from ..loihi import Emulator
    from .gait import gait

    gait(inp["figure_rate_hz"], duration_s=3.0, seed=inp["figure_seed"], params=ctx.params).save(d)
    names = ("BN_L", "BN_R") + tuple(f"BN_T_{leg}" for leg in LEGS)
    net, _ = build_cpg(ctx.params)
    pairs = [(r, s) for r in inp["rates_hz"] for s in inp["seeds"]]
    steps = int(round(inp["duration_s"] * 1000))
    emu = Emulator(net, batch=len(pairs), probes=[f"{n}.S.spikes" for n in names],
                   rates={SENSORY: [float(r) for r, _ in pairs]}, seeds={SENSORY: [s for _, s in pairs]})
    emu.run(steps)
    data = emu.probe_data()
    bad_alt: list[Any] = []
    bad_bnt: list[Any] = []
    periods: dict[float, list[float]] = {r: [] for r in inp["rates_hz"]}
    for k, (r, s) in enumerate(pairs):
        b = {n: find_bursts(data[f"{n}.S.spikes"][k]) for n in names}
        L, R = b["BN_L"][1:], b["BN_R"][1:]
        if len(L) < 3 or len(R) < 3 or any(x.overlaps(y) for x in L for y in R) or not alternates(L, R):
            bad_alt.append((r, s))
        for bn, legs in TRIPLETS.items():
            whole = [ph for ph in b[bn][1:] if ph.end_ms + END_MARGIN_MS < steps]
            for leg in legs:
                if any(bursts_within(ph, b[f"BN_T_{leg}"]) != 2 for ph in whole) or not whole:
                    bad_bnt.append((r, s, leg))
        p = cycle_period_ms(b["BN_L"], b["BN_R"])
        if p is not None:
            periods[r].append(p)
    mean_p = [float(np.mean(periods[r])) if periods[r] else float("nan") for r in inp["rates_hz"]]
    ok_p = all(periods[r] for r in inp["rates_hz"])
    a, bcoef, r2 = fit_inverse(np.array(inp["rates_hz"], float), np.array(mean_p)) if ok_p else (0.0, 0.0, 0.0)
    table = ", ".join(f"{r:g} Hz: {p:.0f} ms" for r, p in zip(inp["rates_hz"], mean_p))
    # Noise: 5 Hz on the whole network, many seeds; AM never flags, no motor neuron spikes.
    seeds5 = inp["noise_seeds"]
    net5, _ = build_cpg(ctx.params, rate_hz=5.0)
    emu5 = Emulator(net5, batch=len(seeds5), probes=["BN_L.AM.flag", "BN_R.AM.flag"], seeds={SENSORY: seeds5})
    emu5.run(int(round(inp["noise_duration_s"] * 1000)))
    d5 = emu5.probe_data()
    flagged = sorted({s for p in ("BN_L.AM.flag", "BN_R.AM.flag") for s, row in zip(seeds5, d5[p]) if row.any()})
    mot = [emu5.index(m) for m in MOTOR_NEURONS]
    moving = int(emu5.total_counts[:, mot].sum())
    n_pairs = len(pairs)
    claims = [
        claim("Fig. 4",
              "we connected two mutually inhibiting bursting neurons (BN_L and BN_R), which fired in an alternating "
              "fashion and each of them controlled the movement of one triplet. Hence, the two triplets never moved "
              "simultaneously",
              f"{n_pairs - len(bad_alt)} of {n_pairs} runs ({len(inp['rates_hz'])} rates x {len(inp['seeds'])} seeds "
              f"x {inp['duration_s']:g} s): BN_L and BN_R bursts never overlap and strictly take turns (after each "
              "one's first burst)",
              not bad_alt),
        claim("Fig. 4",
              "We designed the BN_Ti to have a bursting frequency that is double the frequency of the triplet cycle. "
              "As a result, the BN_Ti completed one full leg cycle before BN_L and BN_R alternated.",
              f"every BN_T bursts exactly twice in each whole phase of its triplet's BN in "
              f"{n_pairs - len({(r, s) for r, s, _ in bad_bnt})} of {n_pairs} runs",
              not bad_bnt),
        claim("Fig. 4",
              "The network's architecture also ensured a range of linear dependence, in which the period of the gait "
              "cycle was inversely proportional to the frequency of the sensory input.",
              f"triplet cycle {table}; period = {a:.0f} + {bcoef:.0f}/rate ms, R^2 = {r2:.3f}",
              ok_p and bcoef > 0 and r2 >= 0.98 and all(q > p for p, q in zip(mean_p[1:], mean_p))),
        claim("Fig. 5",
              "we first drove our CPG network with a 5Hz Poisson train that simulated sensory noise, as in the case of "
              "the single BN (section 3.1). As expected, this baseline sensory activity was insufficient to depolarize "
              "the AM compartment of the BN_L and BN_R, and consequently, could not generate any robot motion.",
              f"{len(seeds5)} seeds x {inp['noise_duration_s']:g} s at 5 Hz: AM crossed its threshold for "
              f"{len(flagged)} seeds, {moving} motor-neuron spikes",
              not flagged and moving == 0),
    ]
    return {"claims": claims, "seeds": sorted(set(inp["seeds"]) | {inp["figure_seed"]}),
            "images": [{"file": "raster.png",
                        "caption": f"the CPG at {inp['figure_rate_hz']:g} Hz, seed {inp['figure_seed']}, 3 s"}]}


# -- Fig. 5: the walk --------------------------------------------------------------------------

def _fig5_inputs(quick: bool) -> dict[str, Any]:
    from ..cpg.schedule import FIG5_DURATION_S, FIG5_SCHEDULE

    return {"schedule": FIG5_SCHEDULE, "duration_s": FIG5_DURATION_S, "seeds": [1] if quick else [1, 2, 3]}


def _fig5_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from ..loihi.energy import walk_energy
    from .walk import walk

    sums = []
    for k, seed in enumerate(inp["seeds"]):
        r = walk(inp["schedule"], duration_s=inp["duration_s"], seed=seed, params=ctx.params, progress=False)
        if k == 0:
            r.save(d)
        sums.append(r.summary)
    noise, rising, falls, unsupported = [], [], 0, 0
    for s in sums:
        segs = s["segments"]
        noise += [abs(g["mean_speed_m_s"]) for g in segs if g["rate_hz"] <= 5.0]
        up = [g["mean_speed_m_s"] for g in segs if g["rate_hz"] > 5.0]
        rates = [g["rate_hz"] for g in segs if g["rate_hz"] > 5.0]
        # The paper's rising steps: 20 -> 30 -> 45 Hz (the schedule's first three rhythmic segments).
        first = [(rt, v) for rt, v in zip(rates, up)][:3]
        rising.append(all(b[1] > a[1] for a, b in zip(first, first[1:])) and [rt for rt, _ in first] == sorted(
            rt for rt, _ in first))
        falls += int(bool(s["fell"]))
        unsupported += int(s["ticks_with_fewer_than_3_feet_down"])
    s0 = sums[0]
    segs_txt = ", ".join(f"{g['rate_hz']:g} Hz: {100 * g['mean_speed_m_s']:.2f} cm/s" for g in s0["segments"])
    e = walk_energy(s0["chip_energy_estimate"], s0["duration_s"], s0["distance_m"])
    dav, san = e["davies2018"], e["sanafe2025"]
    budget_uw = 0.005 * 9000.0  # the paper's comparison: < 0.5 % of a 9 mW network
    claims = [
        claim("Fig. 5",
              "This resulted in a smooth increase of the robot's average speed (Fig. 5, second panel; red dotted line).",
              f"seed {inp['seeds'][0]}: {segs_txt}; the speed rises over the 20, 30, 45 Hz steps for "
              f"{sum(rising)} of {len(sums)} seeds; at 5 Hz |speed| <= {100 * max(noise):.2f} cm/s",
              all(rising) and max(noise) < 0.005),
        claim("Fig. 5",
              "To achieve a tripod gait, in which at least three of the robot's legs were always in contact with the "
              "ground for stability",
              f"{len(sums)} walks of {inp['duration_s']:g} s: {unsupported} ticks with fewer than three loaded feet, "
              f"{falls} falls",
              unsupported == 0 and falls == 0),
        claim("Energy",
              "Although we did not measure the power consumption of our network, the asynchronous computation on "
              "Loihi that consumes power proportionally to the utilized resources make it reasonable to expect "
              "significant power efficiency.",
              f"estimated (not measured) dynamic chip energy of the seed-{inp['seeds'][0]} walk: "
              f"{dav['uJ_per_s']:.2f} uJ/s (uW) and {_per_m(dav)} by Davies et al. 2018; "
              f"{san['uJ_per_s']:.2f} uJ/s and {_per_m(san)} by SANA-FE (Boyle et al. 2025); both below "
              f"{budget_uw:g} uW, 0.5 % of the 9 mW the paper cites for a 15K-compartment network. "
              "Left out: host, I/O, static power (docs/energy.md)",
              dav["uJ_per_s"] < budget_uw and san["uJ_per_s"] < budget_uw),
    ]
    energy = {k: {kk: v[kk] for kk in ("uJ_per_s", "uJ_per_m", "label", "leaves_out")} for k, v in e.items()}
    return {"claims": claims, "seeds": inp["seeds"], "energy": energy,
            "images": [{"file": "walk.png", "caption": f"schedule {inp['schedule']} (s:Hz), seed {inp['seeds'][0]}"}]}


def _per_m(m: dict[str, Any]) -> str:
    return "n/a per metre" if m["uJ_per_m"] is None else f"{m['uJ_per_m']:.1f} uJ/m"


# -- Fig. 6: speed against rate (a study) --------------------------------------------------------

def _fig6_inputs(quick: bool) -> dict[str, Any]:
    return {"rates_hz": list(FIG6_RATES), "trials": 2 if quick else 10, "duration_s": 20.0 if quick else 60.0,
            "seed": 1}


def _fig6_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    spec = StudySpec(axes=(Axis("rate_hz", tuple(inp["rates_hz"])),), trials=inp["trials"],
                     duration_s=inp["duration_s"], seed=inp["seed"],
                     base_params=None if ctx.params.version == _default_version() else ctx.params.to_dict())
    res = run_study(spec, d, ctx.executor, progress=ctx.progress)
    res.save(d)
    s = res.by_axis("rate_hz", "speed_m_s")
    means = [float(v) for v in s["mean"]]
    rho = _spearman(inp["rates_hz"], means)
    falls = int(np.nansum(res.values("fell")))
    unsupported = int(np.nansum(res.values("ticks_fewer_than_3_feet")))
    ticks = res.spec.n_trials * int(round(inp["duration_s"] * 100))
    m = res.values("support_margin_N")
    margin = float(np.nanmin(m)) if np.isfinite(m).any() else None
    txt = ", ".join(f"{r:g} Hz: {100 * m:.2f} cm/s ({100 * lo:.2f}-{100 * hi:.2f})"
                    for r, m, lo, hi in zip(inp["rates_hz"], means, s["min"], s["max"]))
    claims = [
        claim("Fig. 6",
              "We tracked the robot's speed as a function of input frequency over the whole functional range of our "
              "CPG network. [...] This plot describes the effective range of the movement speed as a function of "
              "the input sensory frequency.",
              f"mean (min-max) of {inp['trials']} trials of {inp['duration_s']:g} s: {txt}; rank correlation of "
              f"speed with rate {rho:.2f}; criterion: speed rises over the range (rank correlation >= 0.9, "
              "50 Hz faster than 20 Hz)",
              rho >= 0.9 and means[-1] > means[0]),
        claim("Fig. 6",
              "a Loihi-run CPG can be used to control a walking robot with robustness to sensory noise and varying "
              "speed profiles",
              f"{res.spec.n_trials} trials of {inp['duration_s']:g} s under Poisson input at 20-50 Hz: {falls} falls",
              falls == 0),
        claim("Fig. 6",
              "To achieve a tripod gait, in which at least three of the robot's legs were always in contact with the "
              "ground for stability",
              f"{unsupported} of {ticks} ticks ({res.spec.n_trials} trials) with fewer than three loaded feet"
              + (f"; least loaded support foot down to {margin:.2f} N" if margin is not None else ""),
              unsupported == 0),
    ]
    return {"claims": claims, "seeds": [inp["seed"]], "executor": res.executor,
            "images": [{"file": res.files.get("rate_hz", "study_rate_hz.png"),
                        "caption": f"mean speed per rate, band: range over {inp['trials']} trials"}]}


def _default_version() -> str:
    from ..cpg.params import default_params

    return str(default_params().version)


def _spearman(x: list[float], y: list[float]) -> float:
    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    if np.std(rx) == 0 or np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


# -- Fig. 7: real time over ROS -------------------------------------------------------------------

RTF_CLAIM = ("When averaged over all the iterations, we obtained an RTF of 1.6, which is far above the minimum "
             "requirement of a real-time system")


def _fig7_unavailable() -> str | None:
    if shutil.which("roscore") is None or importlib.util.find_spec("rospy") is None:
        return "ROS 1 is not installed here (no roscore, or rospy not importable); `make ros` installs it"
    return None


def _fig7_inputs(quick: bool) -> dict[str, Any]:
    return {"duration_s": 10.0 if quick else 60.0, "lockstep_duration_s": 5.0 if quick else 10.0, "seed": 1}


def _fig7_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from ..ros.rtf import run_rtf

    s = run_rtf(str(d), duration_s=inp["duration_s"], seed=inp["seed"],
                lockstep_duration_s=inp["lockstep_duration_s"])
    ls = s.get("lockstep_real_time_factor")
    claims = [claim(
        "Fig. 7",
        RTF_CLAIM,
        f"paced at 100 Hz for {inp['duration_s']:g} s: {s['iterations']} iterations, mean t_exec "
        f"{s['mean_ms']:.3f} ms of the 10 ms budget ({s['headroom_twc_over_texec']:.0f}x headroom), p99 "
        f"{s['p99_ms']:.3f} ms, {s['deadline_misses']} deadline misses"
        + (f"; lockstep {ls:.1f}x faster than real time" if ls else "")
        + "; criterion: mean t_exec < t_wc and lockstep faster than real time",
        s["mean_ms"] < s["t_wc_ms"] and (ls is None or ls > 1.0))]
    return {"claims": claims, "seeds": [inp["seed"]],
            "images": [{"file": "rtf.png", "caption": "CPG node iteration times over ROS"}]}


# -- gaits, steering, walking backward (issue 9) ----------------------------------------------------

GAIT_COMMANDS = "0:rate=35,gait=tripod;15:gait=tetrapod;30:gait=wave;45:gait=tripod,turn=0.6;60:turn=0,direction=backward"


def _gaits_unavailable() -> str | None:
    import inspect

    from .walk import walk

    if importlib.util.find_spec("astrocpg.cpg.gaits") is None or "commands" not in inspect.signature(walk).parameters:
        return "this version has no gait commands (astrocpg.cpg.gaits, walk(commands=...))"
    return None


def _gaits_inputs(quick: bool) -> dict[str, Any]:
    return {"commands": GAIT_COMMANDS, "duration_s": 75.0, "seeds": [1] if quick else [1, 2, 3]}


def _gaits_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    from .walk import walk

    runs = []
    for k, seed in enumerate(inp["seeds"]):
        r = walk(duration_s=inp["duration_s"], seed=seed, params=ctx.params, commands=inp["commands"],
                 progress=False)
        if k == 0:
            r.save(d)
        runs.append(r.summary["segments"])
    wrong, falls, yaw_turn, yaw_straight, back = [], 0, [], [], []
    for segs in runs:
        for g in segs:
            falls += int(bool(g["fell"]))
            if g["turn"] == 0.0 and g["direction"] == "forward" and g["gait_detected"] != g["gait_run"]:
                wrong.append(f"{g['gait_run']} seen as {g['gait_detected']}")
            if g["turn"] > 0:
                yaw_turn.append(g["yaw_rate_rad_s"])
            elif g["direction"] == "forward":
                yaw_straight.append(abs(g["yaw_rate_rad_s"]))
            if g["direction"] == "backward":
                back.append(g["mean_speed_m_s"])
    seg0 = runs[0]
    speeds = ", ".join(f"{g['gait_run']} {100 * g['mean_speed_m_s']:.1f} cm/s" for g in seg0
                       if g["turn"] == 0.0 and g["direction"] == "forward")
    n = len(runs)
    claims = [
        claim("Gaits",
              "we propose a brain-morphic CPG controler based on a comprehensive spiking neural-astrocytic network "
              "that generates two gait patterns for a hexapod robot",
              f"{n} walk(s) commanding tripod, tetrapod and wave at 35 Hz (docs/gaits.md): the gait recognised from "
              f"the feet's contacts matches the command in {3 * n - len(wrong)} of {3 * n} segments ({speeds}); "
              f"{falls} falls",
              not wrong and falls == 0),
        claim("Steering",
              "astrocpg (docs/gaits.md): turn -1..1, positive = counter-clockwise seen from above",
              f"turn=0.6: yaw rate {min(yaw_turn):.3f}-{max(yaw_turn):.3f} rad/s; straight: |yaw rate| <= "
              f"{max(yaw_straight):.3f} rad/s",
              bool(yaw_turn) and min(yaw_turn) > 0.05 and max(yaw_straight) < 0.05),
        claim("Steering",
              "astrocpg (docs/gaits.md): direction forward or backward",
              f"direction=backward: mean speed {', '.join(f'{100 * v:.1f}' for v in back)} cm/s (negative = backward)",
              bool(back) and max(back) < -0.01),
    ]
    images = [{"file": f, "caption": c} for f, c in (("gait.png", "gait diagram"), ("path.png", "path from above"),
                                                      ("walk.png", "speed and motor spikes"))
              if (d / f).is_file()]
    return {"claims": claims, "seeds": inp["seeds"], "images": images}


# -- approach: walking to targets by rate-coded distance (issue 10) ----------------------------------

APPROACH_CLAIM = ("The representation of the distance from a desirable target using the input frequency (rate "
                  "encoding) would lead to a robotic speed that depends on how close the robot is to the perceived "
                  "target: A large distance would be encoded as high input frequency and cause the robot to move fast "
                  "towards its target; As the robot approaches the target, the speed decreases.")


def _approach_unavailable() -> str | None:
    if importlib.util.find_spec("astrocpg.experiments.approach") is None:
        return "this version has no approach experiment (astrocpg.experiments.approach)"
    return None


def _approach_inputs(quick: bool) -> dict[str, Any]:
    return {"targets": ["1.5,0.5"] if quick else ["1.5,0.5", "1.5,-1.0"], "duration_s": 40.0 if quick else 90.0,
            "seeds": [1] if quick else [1, 2, 3], "startup_s": 2.0}


def _approach_run(inp: dict[str, Any], d: Path, ctx: Context) -> dict[str, Any]:
    # Imported by name: the module is newer than this part and may be missing from a checkout.
    approach = importlib.import_module("astrocpg.experiments.approach").approach
    reached = total = falls = 0
    bands: dict[str, list[tuple[float, float]]] = {"far": [], "mid": [], "near": []}
    after: list[float] = []
    stop_m = far_m = 0.0
    for k, seed in enumerate(inp["seeds"]):
        r = approach(inp["targets"], duration_s=inp["duration_s"], seed=seed, params=ctx.params)
        if k == 0:
            r.save(d)
        s = r.summary
        stop_m, far_m = float(s["sensing"]["stop_m"]), float(s["sensing"]["far_m"])
        reached += sum(1 for t in s["targets"] if t["reached"])
        total += len(s["targets"])
        falls += int(bool(s["fell"]))
        t = r.time_s
        speed = np.hypot(np.gradient(r.position[:, 0], t), np.gradient(r.position[:, 1], t))
        dist, drive = r.distance_m, r.drive_hz
        going = t >= inp["startup_s"]  # from rest, the first seconds are the start-up
        for name, m in (("far", dist >= far_m), ("mid", (dist >= stop_m) & (dist < far_m)), ("near", dist < stop_m)):
            sel = m & going
            if sel.any():
                bands[name].append((float(speed[sel].mean()), float(drive[sel].mean())))
        if s["moved_after_last_target_m"] is not None:
            after.append(float(s["moved_after_last_target_m"]))
    n = len(inp["seeds"])

    def band(name: str) -> str:
        v = bands[name]
        return (", ".join(f"{100 * sp:.1f} cm/s at {hz:.0f} Hz" for sp, hz in v)) or "n/a"

    measured = (f"{n} run(s) to {' then '.join(inp['targets'])} m: {reached} of {total} targets reached, {falls} falls; "
                f"mean speed and drive farther than {far_m:g} m: {band('far')}; between {stop_m:g} and {far_m:g} m: "
                f"{band('mid')}; within {stop_m:g} m: {band('near')}; moved after the last target: "
                + (", ".join(f"{v:.2f}" for v in after) or "n/a") + " m. The drive falls with the distance; the "
                "speed follows it where the rate is below Fig. 6's saturation (about 30 Hz) and drops to a stop at "
                "the target")
    ok = all(len(bands[b]) == n for b in bands) and all(
        f[1] > m[1] > q[1] and q[0] < 0.5 * f[0] for f, m, q in zip(bands["far"], bands["mid"], bands["near"]))
    holds = reached == total and falls == 0 and ok and len(after) == n and max(after) < 0.25
    return {"claims": [claim("Approach", APPROACH_CLAIM, measured, holds)], "seeds": inp["seeds"],
            "images": [{"file": "path.png", "caption": "the path from above, the targets and their radius"}]
            if (d / "path.png").is_file() else []}


PARTS: tuple[Part, ...] = (
    Part("network", "Fig. 2C", "the CPG on one Loihi core", _network_inputs, _network_run),
    Part("fig3", "Fig. 3", "a bursting neuron responding only to meaningful stimuli", _fig3_inputs, _fig3_run),
    Part("fig4", "Fig. 4", "the CPG's rhythm: alternating triplets, tibia bursts, rate to period",
         _fig4_inputs, _fig4_run),
    Part("fig5", "Fig. 5", "walking under a changing input rate, and the chip's estimated energy",
         _fig5_inputs, _fig5_run),
    Part("fig6", "Fig. 6", "mean speed against input rate", _fig6_inputs, _fig6_run),
    Part("fig7", "Fig. 7", "real time over ROS", _fig7_inputs, _fig7_run, _fig7_unavailable, RTF_CLAIM),
    Part("gaits", "Gaits", "three gaits, steering and walking backward (issue 9)", _gaits_inputs, _gaits_run,
         _gaits_unavailable, "generates two gait patterns for a hexapod robot"),
    Part("approach", "Approach", "walking to targets by rate-coded distance and bearing (issue 10)",
         _approach_inputs, _approach_run, _approach_unavailable, APPROACH_CLAIM),
)


# -- running, caching, reporting -------------------------------------------------------------------

def part_key(part: Part, inputs: dict[str, Any], params: Any) -> str:
    blob = json.dumps({"part": part.name, "inputs": inputs, "params": params.to_dict(), "code": code_fingerprint()},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def run_part(part: Part, root: Path, ctx: Context, log: Callable[[str], None]) -> dict[str, Any]:
    """Run one part, or reuse its cached result; returns the report's entry for it."""
    d = root / "parts" / part.name
    entry: dict[str, Any] = {"name": part.name, "figure": part.figure, "title": part.title,
                             "dir": f"parts/{part.name}", "claims": [], "images": [], "seeds": [],
                             "claim_summary": part.claim_words or part.title}
    reason = part.unavailable()
    if reason:
        log(f"{part.figure}: not run ({reason})")
        return {**entry, "status": "not run", "reason": reason, "run_s": 0.0}
    inputs = part.inputs(ctx.quick)
    key = part_key(part, inputs, ctx.params)
    cache = d / "part.json"
    if cache.is_file():
        try:
            old = json.loads(cache.read_text())
        except ValueError:
            old = {}
        if old.get("key") == key and all((d / im["file"]).is_file() for im in old["result"].get("images", [])):
            log(f"{part.figure}: reused ({old['run_s']:.1f} s when it ran)")
            return {**entry, **old["result"], "status": "reused", "run_s": old["run_s"], "inputs": _brief(inputs)}
    # A part started with other inputs or code is started afresh (a part interrupted with the same
    # key keeps what it had: Fig. 6's study resumes trial by trial).
    started = d / "key"
    if d.exists() and (not started.is_file() or started.read_text().strip() != key):
        shutil.rmtree(d)
    d.mkdir(parents=True, exist_ok=True)
    started.write_text(key + "\n")
    log(f"{part.figure}: running {part.title} ...")
    t0 = time.perf_counter()
    try:
        result = part.run(inputs, d, ctx)
    except Exception as e:  # a part that fails is reported, the others still run
        run_s = time.perf_counter() - t0
        log(f"{part.figure}: failed after {run_s:.1f} s: {type(e).__name__}: {e}")
        return {**entry, "status": "failed", "reason": f"{type(e).__name__}: {e}", "run_s": run_s,
                "inputs": _brief(inputs)}
    run_s = time.perf_counter() - t0
    cache.write_text(json.dumps({"key": key, "inputs": inputs, "run_s": run_s, "result": result}, indent=2,
                                default=str) + "\n")
    held = sum(1 for c in result["claims"] if c["holds"])
    log(f"{part.figure}: done in {run_s:.1f} s, {held} of {len(result['claims'])} claims hold")
    return {**entry, **result, "status": "ran", "run_s": run_s, "inputs": _brief(inputs)}


def _brief(inputs: dict[str, Any]) -> dict[str, Any]:
    """The inputs worth a line in the report (long seed lists are shown as a count)."""
    out: dict[str, Any] = {}
    for k, v in inputs.items():
        if k in ("seeds", "noise_seeds") and isinstance(v, list) and len(v) > 6:
            out[k] = f"{len(v)} seeds ({v[0]}-{v[-1]})"
        else:
            out[k] = v
    return out


def versions() -> dict[str, str]:
    out = {"astrocpg": __version__, "code": code_fingerprint(), "python": platform.python_version()}
    for mod in ("numpy", "numba", "mujoco", "matplotlib", "dask", "distributed", "tqdm"):
        try:
            out[mod] = str(importlib.import_module(mod).__version__)
        except Exception:  # not installed: say so
            out[mod] = "not installed"
    try:
        root = Path(__file__).resolve().parents[3]
        rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        if rev.returncode == 0:
            dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                                   capture_output=True, text=True, timeout=10).stdout.strip()
            out["git"] = rev.stdout.strip() + (" (with local changes)" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def machine() -> dict[str, str]:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        kb = int(next(x for x in Path("/proc/meminfo").read_text().splitlines() if x.startswith("MemTotal")).split()[1])
        mem = f"{kb / 2**20:.1f} GiB"
    except (OSError, StopIteration, ValueError):
        pass
    return {"platform": platform.platform(), "cpu": cpu, "cores": str(os.cpu_count()), "memory": mem,
            "hostname": platform.node()}


@dataclass(kw_only=True)
class ReproduceResult(ExperimentResult):
    """The report (``summary``); ``save(dir)`` writes report.html, report.md and claims.json."""

    root: Path
    files = ("report.html", "report.md", "claims.json")

    def write_files(self, outdir: Path) -> None:
        from .report import write_report

        if outdir.resolve() != self.root.resolve():
            dst = outdir / "parts"
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(self.root / "parts", dst)
        write_report(self.summary, outdir)

    @property
    def claims(self) -> list[dict[str, Any]]:
        from .report import all_claims

        return all_claims(self.summary)


def reproduce(out: str | Path, *, quick: bool = False, params: Any = None,
              executor: LocalExecutor | DaskExecutor | None = None, parts: tuple[str, ...] | None = None,
              log: Callable[[str], None] | None = None, command: str = "") -> ReproduceResult:
    """Run (or reuse) every part into ``out/parts``; returns the report (``save(out)`` writes it)."""
    from .outdir import prepare_outdir
    from .results import resolve_params

    p = resolve_params(params)
    chosen = PARTS if parts is None else tuple(x for x in PARTS if x.name in parts)
    if parts is not None:
        unknown = sorted(set(parts) - {x.name for x in PARTS})
        if unknown:
            raise AstrocpgError(param="parts", value=unknown, reason=f"are not parts ({[x.name for x in PARTS]})")
    root = prepare_outdir(out)
    ctx = Context(params=p, quick=quick, executor=executor or make_executor(), progress=False)
    say = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    entries = [run_part(part, root, ctx, say) for part in chosen]
    report = {
        "title": "astrocpg reproduces the paper",
        "subtitle": PAPER,
        "created_utc": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "command": command or f"astrocpg reproduce --out {out}" + (" --quick" if quick else ""),
        "quick": quick,
        "total_s": time.perf_counter() - t0,
        "parts": entries,
        "params": {"version": p.version, "values": {k: v for k, v in p.items()}},
        "versions": versions(),
        "machine": machine(),
        "executor": ctx.executor.description,
    }
    return ReproduceResult(summary=report, root=root)


# -- command line ------------------------------------------------------------------------------------

def _cmd(a: argparse.Namespace) -> int:
    ex = make_executor(None, a.workers, a.scheduler)
    params = a.params
    if params is not None:
        from .results import resolve_params

        params = resolve_params(params)
    parts = tuple(x.strip() for x in a.parts.split(",")) if a.parts else None
    command = " ".join(["astrocpg reproduce", "--out", str(a.out)] + (["--quick"] if a.quick else [])
                       + ([f"--workers {a.workers}"] if a.workers else [])
                       + ([f"--scheduler {a.scheduler}"] if a.scheduler else [])
                       + ([f"--params {a.params}"] if a.params else []) + ([f"--parts {a.parts}"] if a.parts else []))
    res = reproduce(a.out, quick=a.quick, params=params, executor=ex, parts=parts, command=command)
    res.save(a.out)
    claims = res.claims
    checked = [c for c in claims if c["holds"] is not None]
    failed = [c for c in checked if not c["holds"]]
    print(f"{len(checked) - len(failed)} of {len(checked)} claims hold"
          + (f" ({len(claims) - len(checked)} not checked)" if len(claims) > len(checked) else "")
          + f"; report in {Path(a.out) / 'report.html'}")
    for c in failed:
        print(f"  does not hold: {c['figure']}: {c['measured']}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reproduce", help="run the paper's figures, check its claims, write report.html")
    p.add_argument("--out", required=True, help="output folder (reused parts are kept in OUT/parts)")
    p.add_argument("--quick", action="store_true", help="fewer seeds and trials: a few minutes on 2 cores")
    p.add_argument("--workers", type=int, help="run Fig. 6's trials on a local Dask cluster of N workers")
    p.add_argument("--scheduler", help="run Fig. 6's trials on an existing Dask cluster, tcp://HOST:PORT")
    p.add_argument("--params", metavar="FILE", help="a parameter set (TOML or shipped version); default: the package's")
    p.add_argument("--parts", help=f"only these parts, comma-separated ({','.join(x.name for x in PARTS)})")
    p.set_defaults(func=_cmd)
