"""`astrocpg tune`: runs a tune from the parsed command line (the parser: experiments/commands.py)."""

from __future__ import annotations

import argparse
import shlex
import sys


def _main(a: argparse.Namespace) -> int:
    from ..results import counted
    from .runner import tune

    r = tune(param=a.param, trials=a.trials, out=a.out, storage=a.storage, study_name=a.study_name,
             processes=a.processes, workers=a.workers, scheduler=a.scheduler, progress=not a.no_progress,
             objective=a.objective, constraint=a.constraint, rates=a.rates, terrain=a.terrain, gait=a.gait,
             seeds=a.seeds, duration_s=a.duration, heading_deg=a.heading, sampler=a.sampler, batch=a.batch,
             population=a.population, seed=a.seed, params=a.params)
    command = "astrocpg " + " ".join(shlex.quote(w) for w in sys.argv[1:]) if sys.argv[1:2] == ["tune"] else None
    files = r.save(a.out, command=command)
    s = r.summary
    print(f"{counted(s['trials_run'], 'trial')} run, {s['trials_reused']} reused, on {s['executor']}; "
          f"{s['trials_feasible']} of {counted(s['trials_complete'], 'complete trial')} "
          f"{'meets' if s['trials_feasible'] == 1 else 'meet'} every constraint")
    for b in s["best"]:
        vals = ", ".join(f"{k} = {v:.4g}" for k, v in b["values"].items())
        print(f"trial {b['trial']}: {vals}; " + ", ".join(f"{k} = {v:.4g}" for k, v in b["params"].items()))
    if not s["best"]:
        print("no trial meets every constraint: no parameter set written")
    print(f"sets: {', '.join(files['sets']) or 'none'}; report: {files['report']}; store: {r.storage}; "
          f"in {a.out}")
    return 0

