"""The measurements behind the paper's claims: one `Part` per figure, each calling the
experiments' own functions (`astrocpg.burst`, `gait`, `walk`, `sweep`, `approach` and
ROS's real-time-factor run) and reducing their results to the plain numbers that the
rules of ``claims.py`` read.

A part's ``measure(inputs, folder, ctx)`` saves the figure it shows into ``folder`` and
returns ``{"measurements": {...}, "images": [...], "seeds": [...]}``; the measurements
are JSON values (None where a value does not exist), cached in ``part.json``.
``inputs(quick)`` gives the run's size: ``--quick`` or the paper's trial counts.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

#: The rates of Fig. 6 (and of the rhythm checks): 20 to 50 Hz in 5 Hz steps.
FIG6_RATES = (20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0)
#: A phase ending this close to the end of a run may have lost BN_T bursts.
END_MARGIN_MS = 250
#: Fig. 3's runs: the figure's protocol, with the final 5 Hz held to here to see bursting end.
FIG3_RUN_S = 8.0
#: Fig. 3: a second burst length (S spikes per burst) to show it is adjustable.
ADJUSTED_BURST_SPIKES = 60
#: The gaits part's command schedule (docs/gaits.md): three gaits, a turn, backward.
GAIT_COMMANDS = "0:rate=35,gait=tripod;15:gait=tetrapod;30:gait=wave;45:gait=tripod,turn=0.6;60:turn=0,direction=backward"


@dataclass
class Context:
    """What every part may use: the parameter set, quick or full, where Fig. 6's trials run."""

    params: Any
    quick: bool
    processes: int | None = None
    workers: int | None = None
    scheduler: str | None = None
    #: The reflexes the senses part compares with senses off (``--senses``).
    senses: str = "on"


Result = dict[str, Any]


@dataclass(frozen=True)
class Part:
    """One measurement of the report: its inputs (quick or full), how to run it, and when it can."""

    name: str
    figure: str
    title: str
    inputs: Callable[[bool], dict[str, Any]]
    measure: Callable[[dict[str, Any], Path, Context], Result]
    unavailable: Callable[[], str | None] = lambda: None
    #: Fields of the `Context` that are inputs of this part too (in its cache key and report).
    uses: tuple[str, ...] = ()


def _num(x: Any) -> float | None:
    """A finite float, or None (JSON has no NaN)."""
    if x is None:
        return None
    f = float(x)
    return f if math.isfinite(f) else None


# -- Fig. 2C: the network's size -------------------------------------------------------------

def _network_inputs(quick: bool) -> dict[str, Any]:
    return {}


def _network(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    from ..cpg.hexapod import build_cpg
    from .claims import CORE_COMPARTMENTS

    net, conns = build_cpg(ctx.params)
    n = len(net.compartments)
    return {"measurements": {
        "compartments": n,
        "connections": len(conns),
        "handovers": sum(1 for c in conns if c.role == "burst handover"),
        "synapses": sum(c.synapses for c in conns),
        "core_share_pct": 100.0 * n / CORE_COMPARTMENTS,
    }, "images": [], "seeds": []}


# -- Fig. 3: one bursting neuron ------------------------------------------------------------

def _fig3_inputs(quick: bool) -> dict[str, Any]:
    return {"seeds": list(range(32 if quick else 256)), "run_s": FIG3_RUN_S,
            "adjusted_burst_spikes": ADJUSTED_BURST_SPIKES, "figure_seed": 0}


def _fig3(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    from .burst import burst
    from .claims import FIG3_OFF_MS, FIG3_ON_MS, FIG3_OVER_MS

    burst(seed=inp["figure_seed"], params=ctx.params).save(d)
    adjusted = ctx.params.replace({"triplet_bn.burst_spikes": inp["adjusted_burst_spikes"]})
    m: dict[str, Any] = {"seeds": inp["seeds"], "duration_s": inp["run_s"],
                         "burst_spikes": ctx.params.triplet_bn.burst_spikes,
                         "adjusted_spikes": inp["adjusted_burst_spikes"],
                         "early_bursts": [], "am_crossing_ms": [], "first_burst_ms": [], "bursts_40hz": [],
                         "late_bursts": []}
    sizes: set[int] = set()
    adjusted_sizes: set[int] = set()
    for seed in inp["seeds"]:
        s = burst(seed=seed, params=ctx.params, duration_s=inp["run_s"]).summary
        bursts = s["bursts"]
        during = [b for b in bursts if FIG3_ON_MS < b["start_ms"] <= FIG3_OFF_MS]
        m["early_bursts"].append(sum(1 for b in bursts if b["start_ms"] <= FIG3_ON_MS))
        m["am_crossing_ms"].append(s["am_crossing_ms"])
        m["first_burst_ms"].append(during[0]["start_ms"] if during else None)
        m["bursts_40hz"].append(len(during))
        m["late_bursts"].append(sum(1 for b in bursts if b["end_ms"] > FIG3_OVER_MS))
        sizes |= {b["spikes"] for b in during[:-1]}  # the last may be cut by the return to 5 Hz
        a = burst(seed=seed, params=adjusted, duration_s=inp["run_s"]).summary["bursts"]
        adjusted_sizes |= {b["spikes"] for b in [x for x in a if FIG3_ON_MS < x["start_ms"] <= FIG3_OFF_MS][:-1]}
    m["burst_sizes"], m["adjusted_sizes"] = sorted(sizes), sorted(adjusted_sizes)
    return {"measurements": m, "seeds": inp["seeds"],
            "images": [{"file": "fig3.png", "caption": f"Fig. 3 protocol (5 Hz, 40 Hz 0.5-3.5 s, 5 Hz), "
                                                       f"seed {inp['figure_seed']}"}]}


# -- Fig. 4: the CPG's rhythm ---------------------------------------------------------------

def _fig4_inputs(quick: bool) -> dict[str, Any]:
    return {"rates_hz": list(FIG6_RATES), "seeds": list(range(3 if quick else 10)), "duration_s": 20.0,
            "noise_seeds": list(range(100, 116 if quick else 164)), "noise_duration_s": 20.0 if quick else 60.0,
            "figure_rate_hz": 40.0, "figure_seed": 5}


def _fig4(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    import numpy as np

    from ..anatomy import TRIPLETS
    from ..cpg.analysis import alternates, bursts_within, cycle_period_ms, fit_inverse
    from .gait import gait

    gait(inp["figure_rate_hz"], duration_s=3.0, seed=inp["figure_seed"], params=ctx.params).save(d)
    steps = int(round(inp["duration_s"] * 1000))
    alternation: list[list[float]] = []
    tibia: list[list[float]] = []
    periods: dict[float, list[float]] = {r: [] for r in inp["rates_hz"]}
    rhythm = 0
    for r in inp["rates_hz"]:
        for s in inp["seeds"]:
            b = gait(r, duration_s=inp["duration_s"], seed=s, params=ctx.params).bursts
            left, right = b["BN_L"][1:], b["BN_R"][1:]
            if (len(left) < 3 or len(right) < 3 or any(x.overlaps(y) for x in left for y in right)
                    or not alternates(left, right)):
                alternation.append([r, s])
            bad = False
            for bn, legs in TRIPLETS.items():
                whole = [ph for ph in b[bn][1:] if ph.end_ms + END_MARGIN_MS < steps]
                bad = bad or not whole or any(bursts_within(ph, b[f"BN_T_{leg}"]) != 2 for ph in whole for leg in legs)
            if bad:
                tibia.append([r, s])
            p = cycle_period_ms(b["BN_L"], b["BN_R"])
            if p is not None:
                periods[r].append(p)
                rhythm += 1
    mean_p = [_num(np.mean(periods[r])) if periods[r] else None for r in inp["rates_hz"]]
    fit = None
    if all(p is not None for p in mean_p):
        a, bcoef, r2 = fit_inverse(np.array(inp["rates_hz"], float), np.array(mean_p, float))
        fit = {"a_ms": _num(a), "b_ms_hz": _num(bcoef), "r2": _num(r2)}
    # Noise: the whole network at 5 Hz over many seeds: the half-centres and the motor neurons stay silent.
    bn_spikes = motor = 0
    for s in inp["noise_seeds"]:
        g = gait(5.0, duration_s=inp["noise_duration_s"], seed=s, params=ctx.params)
        bn_spikes += int(g.trains["BN_L.S.spikes"].sum() + g.trains["BN_R.S.spikes"].sum())
        motor += int(g.summary["motor_spikes"])
    m = {"rates_hz": inp["rates_hz"], "seeds": inp["seeds"], "duration_s": inp["duration_s"],
         "runs": len(inp["rates_hz"]) * len(inp["seeds"]), "alternation_failures": alternation,
         "tibia_failures": tibia, "rhythm_runs": rhythm, "period_ms": mean_p, "fit": fit,
         "noise_seeds": len(inp["noise_seeds"]), "noise_duration_s": inp["noise_duration_s"],
         "noise_bn_spikes": bn_spikes, "noise_motor_spikes": motor}
    return {"measurements": m, "seeds": sorted(set(inp["seeds"]) | {inp["figure_seed"]}),
            "images": [{"file": "raster.png",
                        "caption": f"the CPG at {inp['figure_rate_hz']:g} Hz, seed {inp['figure_seed']}, 3 s"}]}


# -- Fig. 5: the walk, and the chip's estimated energy ----------------------------------------------------

def _fig5_inputs(quick: bool) -> dict[str, Any]:
    from ..cpg.schedule import FIG5_DURATION_S, FIG5_SCHEDULE

    return {"schedule": FIG5_SCHEDULE, "duration_s": FIG5_DURATION_S, "seeds": [1] if quick else [1, 2, 3]}


def _fig5(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    from ..loihi.energy import UPDATE_INACTIVE_PJ, walk_energy
    from .walk import walk

    sums = []
    for k, seed in enumerate(inp["seeds"]):
        r = walk(inp["schedule"], duration_s=inp["duration_s"], seed=seed, params=ctx.params, progress=False)
        if k == 0:
            r.save(d)
        sums.append(r.summary)
    still: list[float] = []
    rising: list[bool] = []
    rates: list[float] = []
    walking: list[float] = []
    for s in sums:
        segs = s["segments"]
        still += [abs(g["mean_speed_m_s"]) for g in segs if g["rate_hz"] <= 5.0]
        walking += [g["mean_speed_m_s"] for g in segs if g["rate_hz"] > 5.0]
        # The paper's rising steps: 20 -> 30 -> 45 Hz, the schedule's first three rhythmic segments.
        first = [(g["rate_hz"], g["mean_speed_m_s"]) for g in segs if g["rate_hz"] > 5.0][:3]
        rates = [rt for rt, _ in first]
        rising.append(len(first) == 3 and rates == sorted(rates)
                      and all(b[1] > a[1] for a, b in zip(first, first[1:])))
    s0 = sums[0]
    est = s0["chip_energy_estimate"]
    e = walk_energy(est, s0["duration_s"], s0["distance_m"])
    fixed = est["compartment_updates"] * UPDATE_INACTIVE_PJ * 1e-6 / e["davies2018"]["energy_uJ"]
    ticks = sum(int(round(s["duration_s"] * 100)) for s in sums)
    m = {"seeds": inp["seeds"], "duration_s": inp["duration_s"], "walks": len(sums),
         "segments": [[g["rate_hz"], _num(g["mean_speed_m_s"])] for g in s0["segments"]],
         "rising_rates": rates, "rising": rising, "still_speed_max_m_s": _num(max(still)) if still else None,
         "slowest_walking_m_s": _num(min(walking)) if walking else None,
         "unsupported_ticks": sum(int(s["ticks_with_fewer_than_3_feet_down"]) for s in sums), "ticks": ticks,
         "falls": sum(int(bool(s["fell"])) for s in sums),
         "compartments": int(est["compartments"]), "fixed_share": _num(fixed),
         "energy": {k: {"uJ_per_s": _num(v["uJ_per_s"]), "uJ_per_m": _num(v["uJ_per_m"]), "label": v["label"],
                        "leaves_out": v["leaves_out"]} for k, v in e.items()}}
    return {"measurements": m, "seeds": inp["seeds"],
            "images": [{"file": "walk.png", "caption": f"schedule {inp['schedule']} (s:Hz), seed {inp['seeds'][0]}"}]}


# -- Fig. 6: speed against rate (a sweep) --------------------------------------------------------

def _fig6_inputs(quick: bool) -> dict[str, Any]:
    return {"rates_hz": list(FIG6_RATES), "trials": 2 if quick else 10, "duration_s": 20.0 if quick else 60.0,
            "seed": 1}


def _fig6(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    import numpy as np

    from .sweep import sweep

    r = sweep(rates=inp["rates_hz"], trials=inp["trials"], duration_s=inp["duration_s"], seed=inp["seed"],
              params=ctx.params, processes=ctx.processes, workers=ctx.workers, scheduler=ctx.scheduler, out=d,
              progress=False)
    r.save(d)
    s = r.summary
    means = s["mean_speed_m_s"]
    margin = r.study.values("support_margin_N")
    m = {"rates_hz": inp["rates_hz"], "trials": inp["trials"], "duration_s": inp["duration_s"],
         "trials_total": int(s["trials_total"]), "mean_m_s": [_num(v) for v in means],
         "min_m_s": [_num(v) for v in s["min_speed_m_s"]], "max_m_s": [_num(v) for v in s["max_speed_m_s"]],
         "rank_correlation": _spearman(inp["rates_hz"], means), "falls": int(s["falls"]),
         "unsupported_ticks": int(sum(s["ticks_with_fewer_than_3_feet_down"])),
         "ticks": int(s["ticks_per_rate"]) * len(inp["rates_hz"]),
         "min_support_N": _num(np.nanmin(margin)) if np.isfinite(margin).any() else None,
         "executor": s["executor"]}
    return {"measurements": m, "seeds": [inp["seed"]], "executor": s["executor"],
            "images": [{"file": "sweep.png", "caption": f"mean speed per rate, bars: range over {inp['trials']} "
                                                        "trials"}]}


def _spearman(x: list[float], y: list[float]) -> float:
    """Rank correlation (no ties expected); 0 when either side is constant."""
    import numpy as np

    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    if np.std(rx) == 0 or np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


# -- Fig. 7: real time over ROS -------------------------------------------------------------------

def _fig7_unavailable() -> str | None:
    if shutil.which("roscore") is None or importlib.util.find_spec("rospy") is None:
        from ..ros.master import ROS1_INSTALL

        return (f"ROS 1 is not installed here (no roscore, or rospy not importable): {ROS1_INSTALL} "
                "(in the source repository, `make ros` does it)")
    return None


def _fig7_inputs(quick: bool) -> dict[str, Any]:
    return {"duration_s": 10.0 if quick else 60.0, "lockstep_duration_s": 5.0 if quick else 10.0, "seed": 1}


def _fig7(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    from ..ros.config import Ros1Launch
    from ..ros.rtf import run_rtf

    s = run_rtf(str(d), Ros1Launch(duration_s=inp["duration_s"], seed=inp["seed"]), inp["lockstep_duration_s"])
    m = {"duration_s": inp["duration_s"], "iterations": int(s["iterations"]), "mean_ms": _num(s["mean_ms"]),
         "p99_ms": _num(s["p99_ms"]), "deadline_misses": int(s["deadline_misses"]), "t_wc_ms": _num(s["t_wc_ms"]),
         "headroom": _num(s["headroom_twc_over_texec"]), "texec_over_twc": _num(s["paper_rtf_texec_over_twc"]),
         "lockstep_real_time_factor": _num(s.get("lockstep_real_time_factor")),
         "lockstep_duration_s": inp["lockstep_duration_s"]}
    return {"measurements": m, "seeds": [inp["seed"]],
            "images": [{"file": "rtf.png", "caption": "CPG node iteration times over ROS"}]}


# -- beyond the paper: gaits, steering, walking backward --------------------------------------------

def _gaits_unavailable() -> str | None:
    if importlib.util.find_spec("astrocpg.cpg.gaits") is None:
        return "this version has no gait commands (astrocpg.cpg.gaits)"
    return None


def _gaits_inputs(quick: bool) -> dict[str, Any]:
    return {"commands": GAIT_COMMANDS, "duration_s": 75.0, "seeds": [1] if quick else [1, 2, 3]}


def _gaits(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    from .walk import walk

    runs = []
    for k, seed in enumerate(inp["seeds"]):
        r = walk(duration_s=inp["duration_s"], seed=seed, params=ctx.params, commands=inp["commands"], progress=False)
        if k == 0:
            r.save(d)
        runs.append(r.summary["segments"])
    wrong: list[str] = []
    falls, checked = 0, 0
    yaw_turn: list[float] = []
    yaw_straight: list[float] = []
    back: list[float] = []
    for segs in runs:
        for g in segs:
            falls += int(bool(g["fell"]))
            if g["turn"] == 0.0 and g["direction"] == "forward":
                checked += 1
                yaw_straight.append(abs(g["yaw_rate_rad_s"]))
                if g["gait_detected"] != g["gait_run"]:
                    wrong.append(f"{g['gait_run']} seen as {g['gait_detected']}")
            elif g["turn"] > 0:
                yaw_turn.append(g["yaw_rate_rad_s"])
            if g["direction"] == "backward":
                back.append(g["mean_speed_m_s"])
    speeds = ", ".join(f"{g['gait_run']} {100 * g['mean_speed_m_s']:.1f} cm/s" for g in runs[0]
                       if g["turn"] == 0.0 and g["direction"] == "forward")
    m = {"walks": len(runs), "segments_checked": checked, "wrong_gaits": wrong, "falls": falls, "speeds": speeds,
         "yaw_turn": [_num(v) for v in yaw_turn], "yaw_straight": [_num(v) for v in yaw_straight],
         "backward_m_s": [_num(v) for v in back]}
    images = [{"file": f, "caption": c} for f, c in (("gait.png", "gait diagram"), ("path.png", "path from above"),
                                                      ("walk.png", "speed and motor spikes")) if (d / f).is_file()]
    return {"measurements": m, "seeds": inp["seeds"], "images": images}


# -- beyond the paper: walking to targets by rate-coded distance ----------------------------------------

def _approach_unavailable() -> str | None:
    if importlib.util.find_spec("astrocpg.experiments.approach") is None:
        return "this version has no approach experiment (astrocpg.experiments.approach)"
    return None


def _approach_inputs(quick: bool) -> dict[str, Any]:
    return {"targets": ["1.5,0.5"] if quick else ["1.5,0.5", "1.5,-1.0"], "duration_s": 40.0 if quick else 90.0,
            "seeds": [1] if quick else [1, 2, 3], "startup_s": 2.0}


def _approach(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    import numpy as np

    approach = importlib.import_module("astrocpg.experiments.approach").approach
    reached = total = falls = 0
    bands: dict[str, list[list[float]]] = {"far": [], "mid": [], "near": []}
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
        for name, sel in (("far", dist >= far_m), ("mid", (dist >= stop_m) & (dist < far_m)), ("near", dist < stop_m)):
            sel = sel & going
            if sel.any():
                bands[name].append([float(speed[sel].mean()), float(drive[sel].mean())])
        if s["moved_after_last_target_m"] is not None:
            after.append(float(s["moved_after_last_target_m"]))
    m = {"runs": len(inp["seeds"]), "target_specs": inp["targets"], "reached": reached, "targets": total,
         "falls": falls, "bands": bands, "moved_after_m": after, "stop_m": stop_m, "far_m": far_m}
    return {"measurements": m, "seeds": inp["seeds"],
            "images": [{"file": "path.png", "caption": "the path from above, the targets and their radius"}]
            if (d / "path.png").is_file() else []}


# -- beyond the paper: the senses and reflexes, off against on -------------------------------------------

#: The senses part's ground: the riser the open loop stops at, and rough ground.
SENSES_STEPS, SENSES_ROUGH = "steps:40", "rough:25"


def _senses_inputs(quick: bool) -> dict[str, Any]:
    return {"rate_hz": 35.0, "duration_s": 20.0, "seeds": [1, 2] if quick else [1, 2, 3, 4, 5]}


def _senses(inp: dict[str, Any], d: Path, ctx: Context) -> Result:
    """The paper's tripod at 35 Hz, each seed on steps:40 and rough:25 with senses off and on,
    and on flat with senses on (rough ground's speed as a share of it)."""
    from .walk import walk

    def run(terrain: str, senses: str, seed: int, save: bool = False) -> dict[str, Any]:
        r = walk(f"0:{inp['rate_hz']:g}", duration_s=inp["duration_s"], seed=seed, params=ctx.params,
                 terrain=terrain, senses=senses, progress=False)
        if save:
            r.save(d)
        s = r.summary
        return {"x_m": _num(r.log.position[-1, 0]), "speed_m_s": _num(s["distance_m"] / inp["duration_s"]),
                "fell": bool(s["fell"])}

    on = inp["senses"]
    m: dict[str, Any] = {"senses": on, "rate_hz": inp["rate_hz"], "duration_s": inp["duration_s"]}
    for key, terrain in (("steps", SENSES_STEPS), ("rough", SENSES_ROUGH)):
        for side, senses in (("off", "off"), ("on", on)):
            runs = [run(terrain, senses, seed, save=(key == "steps" and side == "on" and k == 0))
                    for k, seed in enumerate(inp["seeds"])]
            m[f"{key}_{side}_x_m"] = [r["x_m"] for r in runs]
            m[f"{key}_{side}_m_s"] = [r["speed_m_s"] for r in runs]
            m[f"{key}_{side}_falls"] = sum(r["fell"] for r in runs)
    flat = [run("flat", on, seed) for seed in inp["seeds"]]
    m["flat_on_m_s"] = [r["speed_m_s"] for r in flat]
    m["terrains"] = [SENSES_STEPS, SENSES_ROUGH]
    images = [{"file": f, "caption": c} for f, c in (("path.png", f"{SENSES_STEPS}, senses {on}: the path"),
                                                      ("walk.png", f"{SENSES_STEPS}, senses {on}: speed and spikes"))
              if (d / f).is_file()]
    return {"measurements": m, "seeds": inp["seeds"], "images": images}


PARTS: tuple[Part, ...] = (
    Part("network", "Fig. 2C", "the CPG on one Loihi core", _network_inputs, _network),
    Part("fig3", "Fig. 3", "a bursting neuron responding only to meaningful stimuli", _fig3_inputs, _fig3),
    Part("fig4", "Fig. 4", "the CPG's rhythm: alternating triplets, tibia bursts, rate to period, silence at 5 Hz",
         _fig4_inputs, _fig4),
    Part("fig5", "Fig. 5", "walking under a changing input rate, and the chip's estimated energy", _fig5_inputs,
         _fig5),
    Part("fig6", "Fig. 6", "mean speed against input rate", _fig6_inputs, _fig6),
    Part("fig7", "Fig. 7", "real time over ROS", _fig7_inputs, _fig7, _fig7_unavailable),
    Part("gaits", "Gaits", "three gaits, steering and walking backward", _gaits_inputs, _gaits, _gaits_unavailable),
    Part("approach", "Approach", "walking to targets by rate-coded distance and bearing", _approach_inputs, _approach,
         _approach_unavailable),
    Part("senses", "Senses", "the body's senses and reflexes on the chip, off against on (steps, rough ground)",
         _senses_inputs, _senses, uses=("senses",)),
)
