"""What a tune optimises and what every trial must meet, and the trial that measures both.

Objectives (each a mean over the trial's walks unless said; ``NAME@RATE``, e.g. ``cot@35``,
takes the walks at that input rate only):

- ``speed`` (maximise, m/s): displacement along world x over the walk's duration, the
  figure of Fig. 6 and the sweep (the walk starts facing +x);
- ``progress`` (maximise, m/s): displacement along the heading ``heading_deg`` (0 = +x)
  over the duration;
- ``cot`` (minimise, dimensionless): mechanical cost of transport as `astrocpg.measures`
  defines it for every walk: the servos' positive mechanical work (actuator force times
  joint velocity, positive part, summed over the twelve joints, sampled at every 10 ms
  tick) over weight times the torso's path length;
- ``support`` (maximise, N): the support margin, the smallest third-largest foot force
  over every tick of every walk (0 when a tick stands on fewer than three feet).

Constraints (Optuna constraints: a value <= 0 is met; each is a count, not a penalty):

- ``no_fall``: walks that fell;
- ``three_feet``: ticks, over all walks, with fewer than three loaded feet;
- ``silence_5hz``: of ``CHIP_SEEDS`` seeds, those whose whole network under 5 Hz sensory
  noise for ``SILENCE_S`` s flags an astrocyte or fires a burst or motor neuron;
- ``let_go``: of ``CHIP_SEEDS`` seeds, those whose bursting neuron under Fig. 3's protocol
  (5 Hz, 40 Hz from 0.5 to 3.5 s, 5 Hz after; run to 8 s) still bursts after 5.0 s.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable

from ...lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: the names of objectives and constraints need none
    np = lazy_module("numpy")

#: name -> (direction, unit, what it is)
OBJECTIVES: dict[str, tuple[str, str, str]] = {
    "speed": ("maximize", "m/s", "mean speed along world x (Fig. 6's figure)"),
    "progress": ("maximize", "m/s", "mean progress along the heading"),
    "cot": ("minimize", "", "mechanical cost of transport: servo work / (weight x path length)"),
    "support": ("maximize", "N", "support margin: the smallest third-largest foot force of any tick"),
}


def split_objective(token: str) -> tuple[str, float | None]:
    """``"speed@50"`` -> ("speed", 50.0): the objective over the trial's walks at that rate only."""
    name, _, rate = token.partition("@")
    return name, (float(rate) if rate else None)


def objective_info(token: str) -> tuple[str, str, str]:
    """Direction, unit and description of an objective, ``@RATE`` included."""
    name, rate = split_objective(token)
    direction, unit, what = OBJECTIVES[name]
    return direction, unit, what + (f", over the walks at {rate:g} Hz" if rate is not None else "")


CONSTRAINTS: dict[str, str] = {
    "no_fall": "walks that fell",
    "three_feet": "ticks with fewer than three loaded feet",
    "silence_5hz": "seeds whose network moves at 5 Hz noise",
    "let_go": "seeds whose bursting neuron still bursts 1.5 s after Fig. 3's input drops to 5 Hz",
}
#: Seeds of the chip-only constraints (one batched emulator run each), and their lengths.
CHIP_SEEDS = 8
SILENCE_S = 20.0
LET_GO_END_MS = 5000.0
#: The trial function the executors call (by name: it crosses to any Dask worker).
TUNE_TRIAL = "astrocpg.experiments.tune.objectives:tune_trial"


def walk_seed(study_seed: int, trial: int, walk: int) -> int:
    """Walk ``walk`` of trial ``trial``: ``SeedSequence(study_seed).spawn(..)[trial].spawn(..)[walk]``."""
    child = np.random.SeedSequence(study_seed, spawn_key=(trial, walk))
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


def conditions(spec: dict[str, Any]) -> list[dict[str, Any]]:
    """The walks of one trial: every rate x terrain x gait, times ``seeds`` replicates (innermost)."""
    out = []
    for rate in spec["rates_hz"]:
        for terrain in spec["terrains"]:
            for gait in spec["gaits"] or [None]:
                for rep in range(int(spec["seeds"])):
                    out.append({"rate_hz": float(rate), "terrain": terrain, "gait": gait, "rep": rep})
    return out


# -- measuring one walk ----------------------------------------------------------------------

def cost_of_transport(log: Any) -> float | None:
    """The walk's mechanical cost of transport (`astrocpg.measures.cost_of_transport`); None when it stood."""
    from ...measures import cost_of_transport as cot

    return cot(log)["cost_of_transport"]


def measure_walk(params: Any, condition: dict[str, Any], seed: int, duration_s: float,
                 heading_deg: float, controller: Any = None) -> dict[str, Any]:
    """One walk of a trial and its figures. ``controller``: your own (`astrocpg.loop.Controller`)
    walked instead of the CPG under the condition's rate (``params`` is then not read), measured
    and counted alike (benchmarks/open_loop_bound.py)."""
    from ...cpg.schedule import RateSchedule
    from ...loop import run_walk

    rate, gait, terrain = condition["rate_hz"], condition["gait"], condition["terrain"]
    if gait is not None:
        from ...cpg.commands import CommandSchedule

        commands = CommandSchedule.parse(f"0:rate={rate:g},gait={gait}")
        log = run_walk(None, duration_s, seed=seed, params=params, terrain=terrain, commands=commands)
    else:
        log = run_walk(RateSchedule.constant(rate), duration_s, seed=seed, params=params, terrain=terrain,
                       controller=controller)
    return walk_measures(log, condition, seed, heading_deg)


def walk_measures(log: Any, condition: dict[str, Any], seed: int, heading_deg: float) -> dict[str, Any]:
    """A trial's figures of one walk's `WalkLog` (what `measure_walk` returns for the walk it runs)."""
    p = log.position
    dx, dy = float(p[-1, 0] - p[0, 0]), float(p[-1, 1] - p[0, 1])
    h = np.deg2rad(heading_deg)
    feet = log.foot_contacts.sum(axis=1)
    third = np.sort(log.foot_forces, axis=1)[:, -3]
    return {
        **condition, "seed": seed,
        "speed_m_s": dx / log.duration_s,
        "progress_m_s": (dx * np.cos(h) + dy * np.sin(h)) / log.duration_s,
        "cot": cost_of_transport(log),
        "support_margin_N": float(third.min()),
        "fell": int(log.fell),
        "ticks_fewer_than_3_feet": int((feet < 3).sum()),
    }


# -- the chip-only constraints ---------------------------------------------------------------

def silence_5hz(params: Any, seeds: list[int], seconds: float = SILENCE_S) -> int:
    """Seeds (of ``seeds``) whose network flags an astrocyte or fires any burst or motor neuron at 5 Hz."""
    from ...cpg.hexapod import LEGS, MOTOR_NEURONS, SENSORY, build_cpg
    from ...loihi import Emulator

    net, _ = build_cpg(params, rate_hz=5.0)
    flags = [f"{c}.flag" for c in ("BN_L.AM", "BN_R.AM")]
    emu = Emulator(net, batch=len(seeds), probes=flags, seeds={SENSORY: list(seeds)})
    emu.run(int(round(seconds * 1000.0 / params.timing.step_ms)))
    d = emu.probe_data()
    moved = np.zeros(len(seeds), bool)
    for f in flags:
        moved |= np.asarray(d[f]).any(axis=1)
    watched = [emu.index(f"{bn}.S") for bn in ("BN_L", "BN_R", *(f"BN_T_{leg}" for leg in LEGS))]
    watched += [emu.index(m) for m in MOTOR_NEURONS]
    moved |= np.asarray(emu.total_counts)[:, watched].any(axis=1)  # a burst's S or a motor neuron fired
    return int(moved.sum())


def let_go(params: Any, seeds: list[int]) -> int:
    """Seeds whose bursting neuron (Fig. 3's protocol, run to 8 s) bursts after ``LET_GO_END_MS``."""
    from ...cpg.analysis import find_bursts
    from ...cpg.schedule import RateSchedule
    from ...loihi import Emulator
    from ..burst import FIG3_SCHEDULE, INPUT, run_schedule, single_bn_network

    net, bn = single_bn_network(params, 0)
    emu = Emulator(net, batch=len(seeds), probes=[f"{bn.S}.spikes"], seeds={INPUT: list(seeds)})
    run_schedule(emu, INPUT, RateSchedule.parse(FIG3_SCHEDULE + ",4:5"), 8.0, params.timing.step_ms)
    spikes = emu.probe_data()[f"{bn.S}.spikes"]
    return int(sum(any(b.end_ms > LET_GO_END_MS for b in find_bursts(spikes[k])) for k in range(len(seeds))))


# -- one trial -------------------------------------------------------------------------------

def aggregate(walks: list[dict[str, Any]], objectives: list[str]) -> dict[str, float | None]:
    """The objectives' values of a trial from its walks (None where a walk has no value)."""
    out: dict[str, float | None] = {}
    for token in objectives:
        name, rate = split_objective(token)
        mine = [w for w in walks if rate is None or w["rate_hz"] == rate]
        if not mine:
            out[token] = None
        elif name == "support":
            out[token] = float(min(w["support_margin_N"] for w in mine))
        else:
            col = {"speed": "speed_m_s", "progress": "progress_m_s", "cot": "cot"}[name]
            x = [w[col] for w in mine]
            out[token] = None if any(v is None for v in x) else float(np.mean(x))
    return out


CHECKS: dict[str, Callable[[Any, list[dict[str, Any]], list[int]], int]] = {
    "no_fall": lambda p, walks, seeds: sum(int(w["fell"]) for w in walks),
    "three_feet": lambda p, walks, seeds: sum(int(w["ticks_fewer_than_3_feet"]) for w in walks),
    "silence_5hz": lambda p, walks, seeds: silence_5hz(p, seeds),
    "let_go": lambda p, walks, seeds: let_go(p, seeds),
}


def tune_trial(inputs: dict[str, Any], seed: int, duration_s: float,
               base_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """One trial of a tune (run in a worker): its walks, objectives and constraints.

    ``inputs``: ``values`` (key -> value), ``number`` (the trial's number) and ``spec``
    (the tune's definition: rates, terrains, gaits, seeds, objectives, constraints, seed).
    """
    from ...cpg.params import default_params, params_from_dict
    from .space import apply

    spec = inputs["spec"]
    number = int(inputs["number"])
    base = default_params() if base_params is None else params_from_dict(base_params)
    params = apply(base, dict(inputs["values"]))
    conds = conditions(spec)
    walks = [measure_walk(params, c, walk_seed(spec["seed"], number, j), duration_s, spec["heading_deg"])
             for j, c in enumerate(conds)]
    chip_seeds = [walk_seed(spec["seed"], number, len(conds) + j) for j in range(CHIP_SEEDS)]
    constraints = {name: int(CHECKS[name](params, walks, chip_seeds)) for name in spec["constraints"]}
    return {"objectives": aggregate(walks, spec["objectives"]), "constraints": constraints, "walks": walks,
            "chip_seeds": chip_seeds}
