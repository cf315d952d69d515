"""`astrocpg sweep` / `astrocpg.sweep()`: the paper's Fig. 6, mean walking speed per input rate,
and studies over any parameter of the set.

A sweep is a study (the experiments.study package): the rates, crossed with every ``--param
KEY=LO:HI:STEP`` and ``--terrain`` given, times ``trials``. Trial ``i`` draws its seed from
``numpy.random.SeedSequence(seed).spawn(n)[i]``, so the result does not depend on how many
workers ran it, on which executor, or in which order they finished. Trials run in local
processes (``processes``, the default: one per core), on a local Dask cluster
(``workers=N``) or on an existing one (``scheduler="tcp://HOST:PORT"``).

Given ``out``, trials stream to ``out/results.csv`` as they finish and an interrupted sweep
resumes there; without it they go to a temporary folder and `save(dir)` writes them.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..checks import MAX_TRIALS, check_count, check_duration, check_seed
from ..defaults import SWEEP_RATES
from ..loop import TICK_S
# the sweep's parsers and its size check (light: the CLI's too)
from .grid import check_planned, parse_gaits, parse_rates, parse_senses, parse_terrains
from .outdir import pyplot, save_figure
from .results import ExperimentResult, counted
from .study import Axis, StudyResult, StudySpec, check_spec, make_executor, parse_param, plot_study, run_study
from .study.plots import combination_label
from .walk import BODY_LENGTH_M

DEFAULT_RATES = SWEEP_RATES


@dataclass(kw_only=True)
class SweepResult(ExperimentResult):
    """Fig. 6 per combination of the swept inputs: ``summary["combinations"]``, one entry for
    each combination of every swept input but the rate (one entry when only rates are swept),
    each with its trials' speeds and support at every rate."""

    study: StudyResult
    results_csv: str = ""
    #: The study's record (study.json): with it beside results.csv, a later sweep of the same
    #: study into the folder resumes from it (a Python run's save wrote results.csv alone)
    study_json: str = ""
    files = ("speeds.csv", "sweep.png", "results.csv", "study.json")
    study_files: dict[str, str] = field(default_factory=dict)

    @property
    def combinations(self) -> list[dict[str, Any]]:
        return list(self.summary["combinations"])

    def write_files(self, outdir: Path) -> None:
        for name, text in (("results.csv", self.results_csv), ("study.json", self.study_json)):
            target = outdir / name
            if text and (not target.exists() or target.read_text() != text):
                target.write_text(text)
        spec = self.study.spec
        extra = [a.name for a in spec.axes if a.name != "rate_hz"]
        with (outdir / "speeds.csv").open("w") as f:
            f.write(",".join(["rate_hz", *extra, "trial", "seed", "mean_speed_m_s",
                              "ticks_with_fewer_than_3_feet_down"]) + "\n")
            for r in sorted(self.study.rows, key=lambda r: (r["rate_hz"], r["trial"])):
                f.write(",".join([f"{r['rate_hz']:g}", *(str(r[x]) for x in extra), str(r["rep"]), str(r["seed"]),
                                  f"{r['speed_m_s']:.6f}", str(r["ticks_fewer_than_3_feet"])]) + "\n")
        _plot(outdir / "sweep.png", self.summary)
        self.study_files = plot_study(self.study, outdir)

    def lines(self) -> list[str]:
        """What the command prints: each combination's speed at each rate, with its trials' range."""
        out: list[str] = []
        many = len(self.combinations) > 1
        for c in self.combinations:
            if many:
                out.append(f"{c['label']}:")
            for rate, m, lo, hi in zip(c["rates_hz"], c["mean_speed_m_s"], c["min_speed_m_s"], c["max_speed_m_s"]):
                spread = f" (range {round(100 * lo, 2) + 0.0:.2f}-{round(100 * hi, 2) + 0.0:.2f} over {c['trials']} trials)" \
                    if c["trials"] > 1 else ""
                # + 0.0 after rounding: a standing robot's -0.001 cm/s is shown as 0.00, not -0.00
                out.append(f"{'  ' if many else ''}{rate:5g} Hz: {round(100 * m, 2) + 0.0:6.2f} cm/s{spread}")
        return out


def sweep(*, rates: str | list[float] = DEFAULT_RATES, trials: int = 10, duration_s: float = 60.0, seed: int = 1,
          params: Any = None, param: Sequence[str | Axis] = (), terrain: str | Sequence[str] | None = None,
          gait: str | Sequence[str] | None = None, senses: str | Sequence[str] | None = None,
          processes: int | None = None, workers: int | None = None, scheduler: str | None = None,
          out: str | Path | None = None, progress: bool = True) -> SweepResult:
    """Walk ``trials`` times for ``duration_s`` at every rate (and every swept parameter value).

    ``param``: ``"KEY=LO:HI:STEP"`` strings (or Axis objects) over dotted keys of the set;
    ``terrain``: ``"flat,rough:15"``; ``gait``: ``"tripod,tetrapod,wave"`` (the multi-gait CPG of
    cpg/gaits.py under a constant command; without it, the paper's network); ``senses``: ``"off,on"``
    (or a list; a reflex list joined by ``+``: ``elevator+heading``) crossed with the grid, the
    body's senses and reflexes of docs/senses.md (without it: off, no senses column);
    ``processes`` / ``workers`` / ``scheduler``: where the
    trials run (at most one). Every input is checked before anything runs.
    """
    from .results import resolve_params

    rate_list = parse_rates(rates)
    trials = check_count(trials, "trials", 1, MAX_TRIALS)
    duration_s = check_duration(duration_s, min_s=TICK_S, who="sweep()")
    seed = check_seed(seed)
    axes = [p if isinstance(p, Axis) else parse_param(p) for p in param]
    gaits = parse_gaits(gait)
    if gaits is not None:
        axes.append(Axis("gait", gaits))
    terrains = parse_terrains(terrain)
    if terrains is not None:
        axes.append(Axis("terrain", terrains))
    senses_axis = parse_senses(senses)
    if senses_axis is not None:
        axes.append(Axis("senses", senses_axis))
    axes.append(Axis("rate_hz", tuple(float(r) for r in rate_list)))
    check_planned(math.prod(len(a.values) for a in axes), trials)
    base = None if params is None else resolve_params(params).to_dict()
    spec = StudySpec(axes=tuple(axes), trials=trials, duration_s=duration_s, seed=seed, base_params=base)
    executor = make_executor(processes, workers, scheduler, who="sweep()")
    check_spec(spec)
    if out is None:
        with tempfile.TemporaryDirectory(prefix="astrocpg-sweep-") as tmp:
            res = run_study(spec, tmp, executor, progress=progress)
            texts = ((Path(tmp) / "results.csv").read_text(), (Path(tmp) / "study.json").read_text())
    else:
        res = run_study(spec, out, executor, progress=progress)
        texts = ((Path(out) / "results.csv").read_text(), (Path(out) / "study.json").read_text())
    return _result(res, rate_list, texts, terrains, gaits, senses_axis)


#: Per-rate figures of one combination (and, with only rates swept, of the whole sweep).
PER_RATE_KEYS = ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s", "mean_speed_body_lengths_s", "trial_speeds_m_s",
                 "ticks_with_fewer_than_3_feet_down", "energy_uJ_per_s", "energy_uJ_per_m")


def _combination(res: StudyResult, fixed: dict[str, Any], rates: list[float]) -> dict[str, Any]:
    """One combination's figures at every rate; min and max are over that combination's trials only."""
    rows = [r for r in res.rows if all(r[k] == v for k, v in fixed.items())]
    at = [[r for r in rows if r["rate_hz"] == float(rt)] for rt in rates]
    speeds = [[float(r["speed_m_s"]) for r in g] for g in at]

    def mean(column: str) -> list[float | None]:
        out: list[float | None] = []
        for g in at:
            x = [float(r[column]) for r in g if r[column] is not None]
            out.append(float(np.mean(x)) if x else None)
        return out

    return {
        "inputs": fixed,
        "label": combination_label(fixed) or "all trials",
        "rates_hz": rates,
        "trials": res.spec.trials,
        "mean_speed_m_s": [float(np.mean(s)) for s in speeds],
        "min_speed_m_s": [float(np.min(s)) for s in speeds],
        "max_speed_m_s": [float(np.max(s)) for s in speeds],
        "mean_speed_body_lengths_s": [float(np.mean(s)) / BODY_LENGTH_M for s in speeds],
        "trial_speeds_m_s": speeds,
        "falls": int(sum(int(r["fell"]) for r in rows)),
        # Support: ticks (of all this combination's trials at a rate) with fewer than three loaded feet.
        "ticks_with_fewer_than_3_feet_down": [int(sum(int(r["ticks_fewer_than_3_feet"]) for r in g)) for g in at],
        "energy_uJ_per_s": {"davies2018": mean("energy_davies2018_uJ_per_s"),
                            "sanafe2025": mean("energy_sanafe2025_uJ_per_s")},
        "energy_uJ_per_m": {"davies2018": mean("energy_davies2018_uJ_per_m"),
                            "sanafe2025": mean("energy_sanafe2025_uJ_per_m")},
    }


def _result(res: StudyResult, rates: list[float], texts: tuple[str, str], terrains: tuple[str, ...] | None,
            gaits: tuple[str, ...] | None, senses: tuple[str, ...] | None = None) -> SweepResult:
    spec = res.spec
    combos = [_combination(res, fx, rates) for fx in res.combinations(without="rate_hz")]
    summary: dict[str, Any] = {
        "rates_hz": rates,
        "trials": spec.trials,
        "duration_s": spec.duration_s,
        "seed": spec.seed,
        "seeds": "trial i: numpy.random.SeedSequence(seed).spawn(n)[i] (results.csv lists each)",
        "falls": int(np.nansum(res.values("fell"))),
        "ticks_per_rate": spec.trials * int(round(spec.duration_s / TICK_S)),
        "terrain": list(terrains) if terrains else "flat",
        "gait": list(gaits) if gaits else "the paper's network (tripod)",
        "swept": {a.name: list(a.values) for a in spec.axes},
        "trials_total": spec.n_trials,
        "trials_run": res.trials_run,
        "trials_reused": res.trials_reused,
        "executor": res.executor,
        # Every figure per combination of the swept inputs; min and max over one combination's trials.
        "combinations": combos,
        # (data, kept as the hashed records have it: a path in the source repository)
        "energy_label": "estimates from counted operations, not measurements (docs/energy.md)",
        "per_axis": res.summary["per_axis"],
    }
    if senses:  # (without a senses axis: the summary as it always was)
        summary["senses"] = list(senses)
    if len(combos) == 1:  # only rates swept: the per-rate figures at the top, as Fig. 6 has them
        summary.update({k: combos[0][k] for k in PER_RATE_KEYS})
    return SweepResult(summary=summary, study=res, results_csv=texts[0], study_json=texts[1])


def _plot(path: Path, s: dict[str, Any]) -> None:
    plt = pyplot()
    r = np.array(s["rates_hz"])
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    combos = s["combinations"]
    for k, c in enumerate(combos):
        m, lo, hi = (100 * np.array(c[q]) for q in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s"))
        shift = (k - (len(combos) - 1) / 2) * 0.15  # side by side, so that the bars do not hide each other
        ax.errorbar(r + shift, m, yerr=[m - lo, hi - m], fmt="o-", capsize=3,
                    label=c["label"] if len(combos) > 1 else None)
    ax.set_xlabel("input rate (Hz)")
    ax.set_ylabel("mean speed (cm/s)")
    if len(combos) > 1:
        ax.legend(fontsize=7)
    ax.set_title(f"{s['trials']} trials of {s['duration_s']:g} s per point (bars: min-max over those trials)",
                 fontsize=9)
    save_figure(fig, path)


def _main(a: argparse.Namespace) -> int:
    r = sweep(rates=a.rates, trials=a.trials, duration_s=a.duration, seed=a.seed, params=a.params, param=a.param,
              terrain=a.terrain, gait=a.gait, senses=a.senses, processes=a.processes, workers=a.workers, scheduler=a.scheduler, out=a.out,
              progress=not a.no_progress)
    out = r.save(a.out)
    for line in r.lines():
        print(line)
    print(f"{counted(r.summary['trials_run'], 'trial')} run, {r.summary['trials_reused']} reused, on {r.summary['executor']}; "
          f"results in {out}")
    return 0
