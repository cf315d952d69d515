"""What the body allows at the CPG's cycle: the fastest open-loop tripod that keeps three feet loaded.

An open-loop tripod (no chip: targets from a clock, through `astrocpg.loop.ClosedLoop` on the
same MJCF as every walk) at a fixed cycle frequency, its shape searched with Optuna's TPE for
speed under two constraints counted as `astrocpg tune` counts them (`objectives.measure_walk`
and the tune's ``no_fall`` and ``three_feet`` checks, given to the sampler as its
``constraints_func``): no fall, and no tick with fewer than three loaded feet (contact normal
force above 0.1 N). The best feasible trial of each search is then judged on seeds no search
used, and its gait's shape (duty factor, overlap, command timing, strokes) measured with the
same function as a CPG set's walks at the same rate.

The gait, per leg (phase 0: the leg's lift command; the two tripods half a cycle apart):

- tibia: lifted to ``lift`` rad over the first ``1 - duty`` of the cycle (a trapezoid whose
  ramps take ``lift_ramp`` of that window at each end; 0 is a step), ``press`` rad (<= 0)
  in stance;
- coxa: from ``coxa_back`` to ``coxa_front`` (a half-cosine over ``coxa_swing`` cycles,
  starting ``coxa_start`` cycles after the lift command), then back to ``coxa_back`` at
  constant speed over the rest of the cycle (the stance stroke);
- ``precomp_coxa`` / ``precomp_tibia`` in 0..1: the command is the shape plus that share of
  the servo's command filter undone (shape + k tau d(shape)/dt, tau = 0.15 s; the joint
  range clips it).

The first ``--ramp-cycles`` cycles scale the shape up from the standing pose. A walk's seed
sets its starting phase and, with ``--jitter`` > 0, a per-cycle change of the period (its
standard deviation that share of the period), for a rhythm as uneven as a CPG's. With
``--jitter 0`` the seeds differ only in their start.

    python benchmarks/open_loop_bound.py [--freq HZ|auto] [--search-seeds 1,2] [--trials 150]
        [--duration 20] [--judge-seeds 10] [--judge-duration 60] [--judge-seed 1001] [--judge-first 60] [--jitter 0]
        [--judge-top 3] [--compare astrocpg-cpg-1.2-stroke-pace] [--compare-walks 10] [--processes 2]
        [--gait KEY=V,...] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, Mapping

import numpy as np

from astrocpg import measures
from astrocpg.anatomy import JOINTS, LEGS
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.study.spec import trial_seed
from astrocpg.experiments.tune.objectives import CHECKS, walk_measures, walk_seed
from astrocpg.loop import TICK_S, run_walk

#: The two tripods (docs/robot.md's triplets): left LF LH RM, right RF RH LM.
TRIPODS = (("LF", "LH", "RM"), ("RF", "RH", "LM"))
#: The servos' command filter (the MJCF's timeconst, docs/robot.md).
FILTER_TAU_S = 0.15
#: The joints' ranges (the MJCF's ctrlrange: MuJoCo clips targets there).
COXA_RANGE, TIBIA_RANGE = (-0.7, 0.7), (-0.5, 1.3)
#: The condition every walk is measured under: the rate that switches the gait on, as the CPG's.
RATE_HZ = 50.0
CONSTRAINTS = ("no_fall", "three_feet")


@dataclass(frozen=True)
class Gait:
    """The open-loop tripod's shape (module docstring)."""

    duty: float = 0.65
    lift: float = 0.45
    lift_ramp: float = 0.0
    press: float = 0.0
    coxa_back: float = -0.45
    coxa_front: float = 0.30
    coxa_start: float = 0.0
    coxa_swing: float = 0.35
    precomp_coxa: float = 0.0
    precomp_tibia: float = 0.0


#: The search space: name -> (low, high). Its edges are reported with the best trial.
SPACE: dict[str, tuple[float, float]] = {
    "duty": (0.45, 0.85),
    "lift": (0.1, 0.9),
    "lift_ramp": (0.0, 0.5),
    "press": (-0.15, 0.0),
    "coxa_back": (-0.7, -0.05),
    "coxa_front": (0.0, 0.7),
    "coxa_start": (-0.1, 0.3),
    "coxa_swing": (0.12, 0.6),
    "precomp_coxa": (0.0, 1.0),
    "precomp_tibia": (0.0, 1.0),
}


def check_gait(g: Gait) -> Gait:
    """A gait inside the search space's limits, or ValueError naming the value."""
    for f in fields(Gait):
        v = getattr(g, f.name)
        lo, hi = SPACE[f.name]
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"gait {f.name}={v!r} must be a number in {lo:g}..{hi:g}")
    return g


def parse_gait(text: str) -> Gait:
    """``"duty=0.6,lift=0.4"``: the default gait with those values."""
    known = {f.name for f in fields(Gait)}
    values: dict[str, float] = {}
    for item in (t.strip() for t in text.split(",")):
        key, eq, val = item.partition("=")
        if not eq or key.strip() not in known:
            raise ValueError(f"gait item {item!r} must be KEY=VALUE with KEY one of {', '.join(sorted(known))}")
        try:
            values[key.strip()] = float(val)
        except ValueError:
            raise ValueError(f"gait item {item!r}: {val!r} is not a number") from None
    return check_gait(replace(Gait(), **values))


class OpenLoopTripod:
    """The gait as a `astrocpg.loop.Controller`: joint targets from a clock, no spikes.

    Walks while the ``sensory`` rate is at least ``on_hz`` (the rate schedule switches it on,
    as it does the CPG). ``seed`` draws the starting phase and, with ``jitter``, each cycle's
    period.
    """

    input_names: tuple[str, ...] = ("sensory",)
    motor_names: tuple[str, ...] = ()

    def __init__(self, gait: Gait, freq_hz: float, *, seed: int = 1, jitter: float = 0.0,
                 ramp_cycles: float = 1.0, on_hz: float = 10.0) -> None:
        self.g, self.freq_hz, self.jitter, self.ramp_cycles, self.on_hz = gait, freq_hz, jitter, ramp_cycles, on_hz
        self.rng = np.random.default_rng(seed)
        self.phase = float(self.rng.uniform())  # the clock's phase (cycles): tripod 0's lift command at 0
        self.cycles = 0.0  # cycles walked (the start-up ramp)
        self.f = self._next_freq()
        self.offset = np.array([0.0 if leg in TRIPODS[0] else 0.5 for leg in LEGS])
        self.walking = False
        self.prev: np.ndarray | None = None
        self._no_counts = np.zeros(0, dtype=np.int64)

    def _next_freq(self) -> float:
        if self.jitter <= 0.0:
            return self.freq_hz
        return self.freq_hz / float(np.clip(1.0 + self.jitter * self.rng.standard_normal(), 0.5, 1.5))

    def set_rates(self, rates: Mapping[str, float]) -> None:
        self.walking = rates.get("sensory", 0.0) >= self.on_hz

    def step(self) -> np.ndarray:
        if self.walking:
            before = self.phase
            self.phase += self.f * TICK_S
            self.cycles += self.f * TICK_S
            if math.floor(self.phase) > math.floor(before):
                self.f = self._next_freq()
        return self._no_counts

    def shape(self) -> np.ndarray:
        """The gait's targets now, before the filter's compensation (12, `JOINTS` order)."""
        g = self.g
        q = np.zeros(len(JOINTS))
        if self.cycles <= 0.0:
            return q
        p = np.mod(self.phase + self.offset, 1.0)
        w = 1.0 - g.duty
        x = p / w
        ramp = np.ones_like(x) if g.lift_ramp <= 0.0 else np.clip(np.minimum(x, 1.0 - x) / g.lift_ramp, 0.0, 1.0)
        tibia = np.where(p < w, g.press + (g.lift - g.press) * ramp, g.press)
        c = np.mod(p - g.coxa_start, 1.0)
        a, b, s = g.coxa_front, g.coxa_back, g.coxa_swing
        coxa = np.where(c < s, b + (a - b) * 0.5 * (1.0 - np.cos(np.pi * c / s)), a + (b - a) * (c - s) / (1.0 - s))
        scale = min(1.0, self.cycles / self.ramp_cycles) if self.ramp_cycles > 0 else 1.0
        q[0::2], q[1::2] = scale * coxa, scale * tibia
        return q

    def decode(self, counts: np.ndarray) -> np.ndarray:
        q = self.shape()
        prev = q if self.prev is None else self.prev
        self.prev = q
        k = np.zeros(len(JOINTS))
        k[0::2], k[1::2] = self.g.precomp_coxa, self.g.precomp_tibia
        u = q + k * FILTER_TAU_S * (q - prev) / TICK_S
        u[0::2] = np.clip(u[0::2], *COXA_RANGE)
        u[1::2] = np.clip(u[1::2], *TIBIA_RANGE)
        return u


# -- one walk and its figures ------------------------------------------------------------------

def condition() -> dict[str, Any]:
    return {"rate_hz": RATE_HZ, "terrain": "flat", "gait": None, "rep": 0}


def walk(gait: Gait, freq_hz: float, seed: int, duration_s: float, jitter: float = 0.0,
         ramp_cycles: float = 1.0) -> tuple[dict[str, Any], Any]:
    """One open-loop walk: the tune's figures of it (`objectives.walk_measures`, what
    `measure_walk` counts) and its log."""
    ctl = OpenLoopTripod(gait, freq_hz, seed=seed, jitter=jitter, ramp_cycles=ramp_cycles)
    log = run_walk(RateSchedule.constant(RATE_HZ), duration_s, seed=seed, controller=ctl)
    return walk_measures(log, condition(), seed, 0.0), log


def violations(walks: list[dict[str, Any]]) -> dict[str, int]:
    """The tune's constraint counts (`objectives.CHECKS`) over the walks: <= 0 is met."""
    return {name: int(CHECKS[name](None, walks, [])) for name in CONSTRAINTS}


def _events(on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ticks at which a boolean series turns on / off."""
    d = np.diff(on.astype(np.int8))
    return np.flatnonzero(d == 1) + 1, np.flatnonzero(d == -1) + 1


def gait_shape(log: Any, settle_s: float = measures.GAIT_SETTLE_S) -> dict[str, Any]:
    """The shape of a walk's tripod from its log, the same for a CPG set and an open-loop gait.

    After ``settle_s`` (or, in a shorter walk, its second half): the cycle (1 / the mean
    interval between a leg's lift commands, `measures.swing_onsets`, each leg's first
    skipped) and its coefficient of variation, the loaded feet's duty factor
    (`measures.duty_factors`, contact normal force above 0.1 N) and the tibia command's
    (ticks with no lift commanded), shares of ticks by feet off the floor
    (`measures.swing_shares`), and per triplet handover, medians in ms from the landing
    triplet's lowering command (the tick its last tibia target returns to rest): the other
    triplet's next lift command (its first tibia target above rest; negative: before the
    lowering), the landing triplet's three feet all loaded, the other triplet's first foot
    off the floor; the overlap is the last minus the touchdown (negative: a foot of the
    other triplet left before all three landing feet were down). Strokes, commanded and
    measured, peak to peak (2nd-98th percentile, mean over the legs), and the coxa's measured
    travel per cycle while its foot is loaded, backward (the stroke that carries the body) and
    forward (a foot dragged).
    """
    k = min(int(round(settle_s / TICK_S)), len(log.targets) // 2)  # a walk shorter than twice that: its second half
    tg, q, c = np.asarray(log.targets)[k:], np.asarray(log.joint_positions)[k:], np.asarray(log.foot_contacts)[k:]
    onsets = measures.swing_onsets(tg)
    gaps = np.concatenate([np.diff(o[1:]) for o in onsets if len(o) > 2] or [np.zeros(0)])
    legs = {leg: i for i, leg in enumerate(LEGS)}
    lifted = tg[:, 1::2] > 1e-9
    lower_to_lift, lower_to_down, lower_to_off = [], [], []
    for me, other in ((0, 1), (1, 0)):
        mine = [legs[x] for x in TRIPODS[me]]
        theirs = [legs[x] for x in TRIPODS[other]]
        ons, offs = _events(lifted[:, mine].any(axis=1))
        lifts, _ = _events(lifted[:, theirs].any(axis=1))
        down_all = c[:, mine].all(axis=1)
        off_any = ~c[:, theirs].all(axis=1)
        for on in ons:
            end = offs[offs > on]
            nxt = lifts[lifts > on]
            if len(end) == 0 or len(nxt) == 0:
                continue
            t0, t_lift = int(end[0]), int(nxt[0])  # my lowering command, the other's next lift command
            down = np.flatnonzero(down_all[t0:])
            off = np.flatnonzero(off_any[t_lift:])
            if len(down) == 0 or len(off) == 0:
                continue
            lower_to_lift.append(t_lift - t0)
            lower_to_down.append(int(down[0]))
            lower_to_off.append(t_lift - t0 + int(off[0]))
    # the coxa's travel per cycle on a loaded foot: backward (the stroke that carries the body) and forward (dragged)
    dq = np.diff(q[:, 0::2], axis=0)
    loaded = c[1:] & c[:-1]
    cycles = len(dq) * TICK_S * (1.0 / (gaps.mean() * TICK_S) if len(gaps) else 0.0)
    back = float(np.clip(-dq, 0, None)[loaded].sum() / (6 * cycles)) if cycles else None
    drag = float(np.clip(dq, 0, None)[loaded].sum() / (6 * cycles)) if cycles else None
    ms = lambda x: float(np.median(x) * 1000.0 * TICK_S) if len(x) else None  # noqa: E731
    ptp = lambda a: float(np.mean(np.percentile(a, 98, axis=0) - np.percentile(a, 2, axis=0)))  # noqa: E731
    shares = measures.swing_shares(c)
    overlap = [o - d for o, d in zip(lower_to_off, lower_to_down)]
    return {
        "cycle_hz": 1.0 / (gaps.mean() * TICK_S) if len(gaps) else None,
        "cycle_cv": float(gaps.std() / gaps.mean()) if len(gaps) else None,
        "duty_loaded": float(measures.duty_factors(c).mean()),
        "duty_commanded": float(1.0 - lifted.mean()),
        "share_6_down": shares[0], "share_3_off": shares[3],
        "share_4plus_off": float(sum(shares[j] for j in (4, 5, 6))),
        "lower_to_other_lift_ms": ms(lower_to_lift), "lower_to_all_down_ms": ms(lower_to_down),
        "lower_to_other_liftoff_ms": ms(lower_to_off), "overlap_ms": ms(overlap),
        "overlap_min_ms": float(min(overlap) * 1000.0 * TICK_S) if overlap else None,
        "coxa_commanded_rad": ptp(tg[:, 0::2]), "coxa_measured_rad": ptp(q[:, 0::2]),
        "tibia_commanded_rad": float(np.mean(np.percentile(tg[:, 1::2], 98, axis=0))),
        "tibia_measured_rad": float(np.mean(np.percentile(q[:, 1::2], 98, axis=0) - np.percentile(q[:, 1::2], 2,
                                                                                                      axis=0))),
        "coxa_back_loaded_rad": back, "coxa_forward_loaded_rad": drag,
        "handovers": len(overlap),
    }


def cpg_walk(params: str, seed: int, duration_s: float) -> tuple[dict[str, Any], dict[str, Any]]:
    """A CPG set's walk at the same rate: the tune's figures and the gait's shape."""
    log = run_walk(RateSchedule.constant(RATE_HZ), duration_s, seed=seed, params=params)
    return walk_measures(log, condition(), seed, 0.0), gait_shape(log)


# -- the search ------------------------------------------------------------------------------

def search(search_seed: int, trials: int, freq_hz: float, duration_s: float, walks_per_trial: int, jitter: float,
           ramp_cycles: float, startup: int, fixed: Mapping[str, float] | None = None) -> dict[str, Any]:
    """One TPE search (sequential ask and tell: deterministic for its seed); ``fixed``: gait
    values held, not searched."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    fixed = dict(fixed or {})
    # TPE reads each trial's constraints (Trial.set_constraint, as `astrocpg tune` records them)
    sampler = optuna.samplers.TPESampler(seed=search_seed, n_startup_trials=startup, multivariate=True)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    base = replace(Gait(), **fixed)
    study.enqueue_trial({k: v for k, v in asdict(base).items() if k not in fixed})  # trial 0: a plain tripod
    rows = []
    t0 = time.perf_counter()
    for number in range(trials):
        t = study.ask()
        g = replace(base, **{k: t.suggest_float(k, lo, hi) for k, (lo, hi) in SPACE.items() if k not in fixed})
        ws = [walk(g, freq_hz, walk_seed(search_seed, number, j), duration_s, jitter, ramp_cycles)[0]
              for j in range(walks_per_trial)]
        v = violations(ws)
        for name in CONSTRAINTS:
            t.set_constraint(name, float(v[name]))
        speed = float(np.mean([w["speed_m_s"] for w in ws]))
        study.tell(t, speed)
        rows.append({"number": number, "gait": asdict(g), "speed_m_s": speed, **v,
                     "support_margin_N": float(min(w["support_margin_N"] for w in ws))})
    feasible = [r for r in rows if all(r[n] <= 0 for n in CONSTRAINTS)]
    best = max(feasible, key=lambda r: r["speed_m_s"]) if feasible else None
    fastest = max(rows, key=lambda r: r["speed_m_s"])
    return {"search_seed": search_seed, "trials": rows, "feasible": len(feasible), "best": best,
            "fastest_any": fastest, "wall_s": time.perf_counter() - t0}


def judge_one(args: tuple[Gait, float, int, float, float, float]) -> dict[str, Any]:
    g, freq, seed, dur, jitter, ramp = args
    w, log = walk(g, freq, seed, dur, jitter, ramp)
    return {"seed": seed, **{k: w[k] for k in ("speed_m_s", "cot", "support_margin_N", "fell",
                                                "ticks_fewer_than_3_feet")}, "shape": gait_shape(log)}


def cpg_one(args: tuple[str, int, float]) -> dict[str, Any]:
    params, seed, dur = args
    w, shape = cpg_walk(params, seed, dur)
    return {"seed": seed, **{k: w[k] for k in ("speed_m_s", "cot", "support_margin_N", "fell",
                                                "ticks_fewer_than_3_feet")}, "shape": shape}


def summarise(walks: list[dict[str, Any]]) -> dict[str, Any]:
    v = np.array([w["speed_m_s"] for w in walks])
    shapes = [w["shape"] for w in walks]
    mean_shape = {}
    for key in shapes[0]:
        xs = [s[key] for s in shapes if s[key] is not None]
        mean_shape[key] = (float(min(xs)) if key == "overlap_min_ms" else float(np.mean(xs))) if xs else None
    return {"mean_speed_m_s": float(v.mean()), "min_speed_m_s": float(v.min()), "max_speed_m_s": float(v.max()),
            "ticks_fewer_than_3_feet": int(sum(w["ticks_fewer_than_3_feet"] for w in walks)),
            "ticks": None, "falls": int(sum(w["fell"] for w in walks)),
            "min_support_margin_N": float(min(w["support_margin_N"] for w in walks)), "shape": mean_shape,
            "seeds": [w["seed"] for w in walks]}


# -- the command line --------------------------------------------------------------------------

def _positive(kind: type, name: str, zero: bool = False):
    def parse(text: str) -> Any:
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a {'whole number' if kind is int else 'number'}")
        if not math.isfinite(v) or v < 0 or (v == 0 and not zero):
            raise argparse.ArgumentTypeError(f"{name} must be {'>= 0' if zero else '> 0'}, got {text}")
        return v
    parse.__name__ = name
    return parse


def _seeds(text: str) -> list[int]:
    try:
        out = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} must be comma-separated whole numbers")
    if not out or any(s < 0 for s in out) or len(set(out)) != len(out):
        raise argparse.ArgumentTypeError(f"{text!r} must be distinct whole numbers >= 0")
    return out


def _freq(text: str) -> float | str:
    if text == "auto":
        return text
    v = _positive(float, "--freq")(text)
    if not 0.2 <= v <= 5.0:
        raise argparse.ArgumentTypeError(f"--freq must be auto or 0.2..5 Hz, got {text}")
    return v


def _gait(text: str) -> Gait:
    try:
        return parse_gait(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _fixed(text: str) -> dict[str, float]:
    g = _gait(text)
    keys = [t.partition("=")[0].strip() for t in text.split(",")]
    return {k: getattr(g, k) for k in keys}


def parser() -> argparse.ArgumentParser:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(prog="open_loop_bound.py", description=__doc__.splitlines()[0])
    ap.add_argument("--freq", type=_freq, default="auto",
                    help="the cycle (Hz), or auto: measured on a walk of --compare at 50 Hz (default)")
    ap.add_argument("--compare", default="astrocpg-cpg-1.2-stroke-pace",
                    help="the CPG set whose cycle is measured and whose walks' shape is set beside the bound")
    ap.add_argument("--search-seeds", type=_seeds, default=[1, 2], help="one TPE search per sampler seed")
    ap.add_argument("--trials", type=_positive(int, "--trials", zero=True), default=150,
                    help="trials per search (0: judge --gait only)")
    ap.add_argument("--startup", type=_positive(int, "--startup"), default=20, help="TPE's random start-up trials")
    ap.add_argument("--duration", type=_positive(float, "--duration"), default=20.0, help="a search walk (s)")
    ap.add_argument("--walks", type=_positive(int, "--walks"), default=1, help="walks per trial")
    ap.add_argument("--judge-seeds", type=_positive(int, "--judge-seeds", zero=True), default=10,
                    help="walks judging the best (0: no judge)")
    ap.add_argument("--judge-top", type=_positive(int, "--judge-top"), default=3,
                    help="judge each search's this many fastest feasible trials")
    ap.add_argument("--judge-duration", type=_positive(float, "--judge-duration"), default=60.0)
    ap.add_argument("--judge-seed", type=_positive(int, "--judge-seed", zero=True), default=1001,
                    help="the judge's walks: SeedSequence(this) by index (no search walk comes from it)")
    ap.add_argument("--judge-first", type=_positive(int, "--judge-first", zero=True), default=60,
                    help="the judge's first index into SeedSequence(--judge-seed) (60: the seeds of the 50 Hz walks "
                         "of a CPG set's judgement over 20:50:5)")
    ap.add_argument("--compare-walks", type=_positive(int, "--compare-walks", zero=True), default=10,
                    help="walks of --compare on the judge's seeds (0: none)")
    ap.add_argument("--jitter", type=_positive(float, "--jitter", zero=True), default=0.0,
                    help="per-cycle period change, a share of the period (standard deviation)")
    ap.add_argument("--ramp-cycles", type=_positive(float, "--ramp-cycles", zero=True), default=1.0)
    ap.add_argument("--gait", type=_gait, action="append", default=[],
                    help="also judge this gait, KEY=VALUE,... over the defaults (repeatable)")
    ap.add_argument("--fix", type=_fixed, default={},
                    help="hold these gait values, KEY=VALUE,... (not searched)")
    ap.add_argument("--processes", type=_positive(int, "--processes"), default=2, help="at most this many at once")
    ap.add_argument("--json", default=None, help="write every figure here")
    return ap


def machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.SubprocessError):
        pass
    import platform

    return platform.processor() or platform.machine() or "unknown CPU"


def shape_line(s: Mapping[str, Any]) -> str:
    f = lambda k, fmt=".0f": "-" if s.get(k) is None else format(s[k], fmt)  # noqa: E731
    return (f"cycle {f('cycle_hz', '.3f')} Hz, duty loaded {f('duty_loaded', '.3f')} / commanded "
            f"{f('duty_commanded', '.3f')}, six feet down {100 * s['share_6_down']:.1f} % of ticks, "
            f"lowering -> other's lift {f('lower_to_other_lift_ms')} ms, -> all down {f('lower_to_all_down_ms')} ms, "
            f"-> other's lift-off {f('lower_to_other_liftoff_ms')} ms (overlap {f('overlap_ms')} ms, least "
            f"{f('overlap_min_ms')}), coxa {f('coxa_commanded_rad', '.3f')} commanded / "
            f"{f('coxa_measured_rad', '.3f')} "
            f"measured rad (on a loaded foot per cycle: {f('coxa_back_loaded_rad', '.3f')} back, "
            f"{f('coxa_forward_loaded_rad', '.3f')} forward), lift {f('tibia_commanded_rad', '.3f')} / "
            f"{f('tibia_measured_rad', '.3f')} rad, cycle CV {f('cycle_cv', '.3f')}")


def judged_line(name: str, j: Mapping[str, Any], ticks: int) -> str:
    return (f"{name}: {100 * j['mean_speed_m_s']:.2f} cm/s ({100 * j['min_speed_m_s']:.2f}-"
            f"{100 * j['max_speed_m_s']:.2f}), ticks on < 3 loaded feet {j['ticks_fewer_than_3_feet']} of {ticks}, "
            f"falls {j['falls']}, least loaded support foot {j['min_support_margin_N']:.3f} N")


def main(argv: list[str] | None = None) -> dict[str, Any]:
    a = parser().parse_args(argv)
    if a.trials == 0 and not a.gait:
        parser().error("--trials 0 judges only the --gait given: give one")
    if a.freq == "auto" and a.compare_walks == 0:
        parser().error("--freq auto measures the cycle on the --compare walks: give --compare-walks >= 1")
    if a.startup > a.trials > 0:
        a.startup = a.trials
    import mujoco

    print(f"CPU: {machine()} ({os.cpu_count()} cores seen; load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}); MuJoCo {mujoco.__version__}; "
          f"processes {a.processes}")
    judge_seeds = [trial_seed(a.judge_seed, a.judge_first + i) for i in range(max(a.judge_seeds, a.compare_walks))]
    out: dict[str, Any] = {"argv": sys.argv[1:] if argv is None else argv, "mujoco": mujoco.__version__,
                           "cpu": machine(), "space": SPACE, "judge_seeds": judge_seeds[:a.judge_seeds]}
    jticks = int(round(a.judge_duration / TICK_S))
    with ProcessPoolExecutor(max_workers=a.processes) as pool:
        if a.compare_walks > 0:
            seeds = judge_seeds[:a.compare_walks]
            rows = list(pool.map(cpg_one, [(a.compare, s, a.judge_duration) for s in seeds]))
            j = summarise(rows)
            j["ticks"] = jticks * len(seeds)
            out["compare"] = {"params": a.compare, "walks": rows, **j}
            print(f"{a.compare} at {RATE_HZ:g} Hz on the judge's first {len(seeds)} seeds x {a.judge_duration:g} s "
                  f"(SeedSequence({a.judge_seed}) indices {a.judge_first}-{a.judge_first + len(seeds) - 1})")
            print(judged_line(a.compare, j, j["ticks"]))
            print("  " + shape_line(j["shape"]))
        if a.freq == "auto":
            freq = float(np.mean([w["shape"]["cycle_hz"] for w in out["compare"]["walks"]]))
            print(f"cycle: {freq:.4f} Hz, {a.compare}'s at {RATE_HZ:g} Hz (the mean over its walks above)")
        else:
            freq = float(a.freq)
            print(f"cycle: {freq:.4f} Hz (given)")
        out["freq_hz"] = freq
        searches: list[dict[str, Any]] = []
        if a.trials > 0:
            print(f"search: TPE seeds {', '.join(map(str, a.search_seeds))}, {a.trials} trials each ({a.startup} "
                  f"random first, trial 0 the default gait), {a.walks} walk(s) of {a.duration:g} s per trial (walk "
                  f"seeds SeedSequence(search seed, spawn_key=(trial, walk))), jitter {a.jitter:g}, start-up ramp "
                  f"{a.ramp_cycles:g} cycles; constraints {', '.join(CONSTRAINTS)} (the tune's counts) on each trial "
                  f"(Trial.set_constraint, which TPE reads)")
            if a.fix:
                print("held, not searched: " + ", ".join(f"{k} {v:g}" for k, v in a.fix.items()))
            futs = [pool.submit(search, s, a.trials, freq, a.duration, a.walks, a.jitter, a.ramp_cycles, a.startup,
                                a.fix) for s in a.search_seeds]
            searches = [f.result() for f in futs]
        judged: list[tuple[str, Gait]] = []
        for s in searches:
            fa = s["fastest_any"]
            print(f"search seed {s['search_seed']}: {s['feasible']} of {len(s['trials'])} trials feasible, "
                  f"{s['wall_s']:.0f} s; fastest of any {100 * fa['speed_m_s']:.2f} cm/s (trial {fa['number']}, "
                  f"{fa['three_feet']} ticks on < 3 feet, {fa['no_fall']} falls)")
            top = sorted((r for r in s["trials"] if r["no_fall"] <= 0 and r["three_feet"] <= 0),
                         key=lambda r: -r["speed_m_s"])
            if not top:
                print("  no feasible trial")
            for b in top[:a.judge_top]:
                edges = [k for k, (lo, hi) in SPACE.items() if k not in a.fix
                         and min(b["gait"][k] - lo, hi - b["gait"][k]) <= 0.02 * (hi - lo)]
                b["at_edges"] = edges
                print(f"  feasible trial {b['number']}: {100 * b['speed_m_s']:.2f} cm/s, support margin "
                      f"{b['support_margin_N']:.3f} N; " + ", ".join(f"{k} {v:.3f}" for k, v in b["gait"].items())
                      + f"; at the space's edge: {', '.join(edges) or 'none'}")
                judged.append((f"search {s['search_seed']} trial {b['number']}", Gait(**b["gait"])))
        out["searches"] = searches
        judged += [(f"given gait {i}", g) for i, g in enumerate(a.gait)]
        out["judged"] = []
        if a.judge_seeds > 0 and judged:
            seeds = judge_seeds[:a.judge_seeds]
            print(f"judge: {len(seeds)} seeds x {a.judge_duration:g} s (SeedSequence({a.judge_seed}) indices "
                  f"{a.judge_first}-{a.judge_first + len(seeds) - 1}: "
                  f"{', '.join(str(x) for x in seeds)}), jitter {a.jitter:g}")
            for name, g in judged:
                rows = list(pool.map(judge_one, [(g, freq, x, a.judge_duration, a.jitter, a.ramp_cycles)
                                                 for x in seeds]))
                j = summarise(rows)
                j["ticks"] = jticks * len(seeds)
                out["judged"].append({"name": name, "gait": asdict(g), "walks": rows, **j})
                print(judged_line(name, j, j["ticks"]))
                print("  " + shape_line(j["shape"]))
            ok = [x for x in out["judged"] if x["ticks_fewer_than_3_feet"] == 0 and x["falls"] == 0]
            best = max(ok, key=lambda x: x["mean_speed_m_s"]) if ok else None
            out["bound"] = best
            print("bound: " + ("no judged gait kept three loaded feet at every tick" if best is None else
                               f"{100 * best['mean_speed_m_s']:.2f} cm/s ({best['name']}), the fastest judged gait "
                               f"with three loaded feet at every tick and no fall"))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1, default=float)
    return out


if __name__ == "__main__":
    main()
