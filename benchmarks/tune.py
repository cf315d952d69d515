"""Benchmark: `astrocpg tune` trial throughput on local processes and on a 2-worker Dask cluster on
loopback, side by side in one run (target: Dask >= 0.9 of local processes).

    python benchmarks/tune.py [--trials 12] [--rates 35,50] [--duration 20] [--workers 2] [--rounds 3]

Each round runs the same tune (TPE over the coxa stroke and the lift, one walk of DURATION s
per rate per trial, the four constraints, batches of WORKERS) from a cold start on each
executor, in alternating order, and times it end to end (pool or cluster start-up and
shut-down included, as a user sees it) and in steady state (trials told per second between
the first and the last batch). The two stores are checked to hold the same trials. Median
and range over the rounds, and the median of each round's own Dask / local ratio (the two
executors of a round run minutes apart, under the same load). Where the time goes: each
trial's wall time in its worker, and each batch's overhead (from asking its trials to
telling them, less its slowest trial's wall time: the executor's round trip and the sampler).
The default trial (two 20 s walks, ~2 s) is the size of a real tune's (docs/tune.md: six
20 s walks); ``--rates 50 --duration 10`` gives the 0.3 s trials of earlier runs, whose
fixed per-batch cost weighs five times as much.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


#: ``--compare-settings``: the event-loop monitor's tick (20 ms), the memory monitor (100 ms) and
#: the system monitor (500 ms) of each worker slowed, beside the package's settings (profiler off).
QUIET = {"distributed.admin.tick.interval": "1s", "distributed.worker.memory.monitor-interval": "1s",
         "distributed.admin.system-monitor.interval": "2s"}


def run(kind: str, out: Path, a: argparse.Namespace) -> tuple[float, float, list[Any], list[float], list[float]]:
    from astrocpg.experiments.tune import tune

    from astrocpg.experiments.study import executors

    where = {"processes": a.workers} if kind == "local" else {"workers": a.workers}
    # "dask-quiet": the workers' event-loop callbacks slowed too (each takes the GIL from the trial)
    saved = dict(executors.WORKER_CONFIG)
    if kind == "dask-quiet":
        executors.WORKER_CONFIG.update(QUIET)
    t0 = time.perf_counter()
    r = tune(param=["decoder.coxa_range[1]=0.2:0.45", "decoder.tibia_range[1]=0.3:0.6"], trials=a.trials,
             rates=a.rates, seeds=1, duration_s=a.duration, batch=a.workers, seed=3, out=out, progress=False,
             log=lambda m: None, **where)  # type: ignore[arg-type]
    wall = time.perf_counter() - t0
    executors.WORKER_CONFIG.clear()
    executors.WORKER_CONFIG.update(saved)
    told = sorted(t.datetime_complete.timestamp() for t in r.study.trials if t.datetime_complete)
    per_batch = a.workers
    steady = (len(told) - per_batch) / (told[-1] - told[per_batch - 1]) if len(told) > per_batch else float("nan")
    trials = sorted(r.study.trials, key=lambda t: t.number)
    walls = [float(t.user_attrs["wall_s"]) for t in trials]
    overheads = []
    for b in range(0, len(trials), per_batch):
        batch = trials[b:b + per_batch]
        span = max(t.datetime_complete for t in batch) - min(t.datetime_start for t in batch)
        overheads.append(span.total_seconds() - max(float(t.user_attrs["wall_s"]) for t in batch))
    return wall, steady, [(t.number, t.values, sorted(t.params.items())) for t in trials], walls, overheads


def main() -> None:
    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS
    from astrocpg.commandline import Parser, checked, count, duration, parse_script
    from astrocpg.experiments.grid import parse_rates

    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=count("trials", MAX_TRIALS), default=12)
    ap.add_argument("--duration", type=duration(), default=20.0, help="seconds per walk")
    ap.add_argument("--rates", type=checked(str, lambda v: parse_rates(v) and v), default="35,50",
                    help="a walk at each of these rates per trial")
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    ap.add_argument("--rounds", type=count("rounds", 1000), default=3)
    ap.add_argument("--compare-settings", action="store_true",
                    help="also a Dask cluster whose workers' event-loop callbacks are slowed (QUIET)")
    a = parse_script(ap)
    kinds = ("local", "dask", "dask-quiet") if a.compare_settings else ("local", "dask")
    walls: dict[str, list[float]] = {k: [] for k in kinds}
    steady: dict[str, list[float]] = {k: [] for k in kinds}
    trial_s: dict[str, list[float]] = {k: [] for k in kinds}
    batch_s: dict[str, list[float]] = {k: [] for k in kinds}
    paired: dict[str, list[float]] = {"end": [], "steady": []}
    same = True
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        run("local", root / "warm", argparse.Namespace(trials=1, duration=1.0, workers=1, rates="50"))  # numba caches
        for k in range(a.rounds):
            order = kinds if k % 2 == 0 else kinds[::-1]
            trials = {}
            for kind in order:
                w, s, t, tw, bo = run(kind, root / f"{kind}{k}", a)
                walls[kind].append(w)
                steady[kind].append(s)
                trials[kind] = t
                trial_s[kind] += tw
                batch_s[kind] += bo
            same = same and all(trials[kind] == trials["local"] for kind in kinds)
            paired["end"].append(walls["local"][-1] / walls["dask"][-1])
            paired["steady"].append(steady["dask"][-1] / steady["local"][-1])
    print(f"CPU: {cpu_model()}; load average {' '.join(f'{x:.1f}' for x in os.getloadavg())}; tune of {a.trials} "
          f"trials (a {a.duration:g} s walk at each of {a.rates} Hz and the constraints, batches of {a.workers}), "
          f"{a.workers} workers, {a.rounds} rounds")
    print(f"{'executor':<30}{'trials/s end to end':>22}{'range':>16}{'trials/s steady':>18}{'range':>16}")
    rate = {k: [a.trials / w for w in v] for k, v in walls.items()}
    labels = {"local": "local processes (spawned)", "dask": "Dask LocalCluster, loopback",
              "dask-quiet": "Dask, callbacks slowed"}
    for kind in kinds:
        label = labels[kind]
        e, s = rate[kind], steady[kind]
        print(f"{label:<30}{statistics.median(e):>22.3f}{f'{min(e):.3f}-{max(e):.3f}':>16}"
              f"{statistics.median(s):>18.3f}{f'{min(s):.3f}-{max(s):.3f}':>16}")
    print(f"Dask / local (medians): end to end {statistics.median(rate['dask']) / statistics.median(rate['local']):.2f}, "
          f"steady {statistics.median(steady['dask']) / statistics.median(steady['local']):.2f} (target >= 0.9); "
          f"same trials on both: {same}")
    print("Dask / local, each round's own (median, range): end to end "
          f"{statistics.median(paired['end']):.2f} ({min(paired['end']):.2f}-{max(paired['end']):.2f}), steady "
          f"{statistics.median(paired['steady']):.2f} ({min(paired['steady']):.2f}-{max(paired['steady']):.2f})")
    if a.compare_settings:
        print(f"Dask with the callbacks slowed / local (medians): steady "
              f"{statistics.median(steady['dask-quiet']) / statistics.median(steady['local']):.2f}")
    for kind in kinds:
        label = labels[kind]
        t, b = trial_s[kind], batch_s[kind]
        print(f"{label}: a trial {statistics.median(t):.3f} s in its worker ({min(t):.3f}-{max(t):.3f}), "
              f"a batch's overhead {statistics.median(b):.3f} s ({min(b):.3f}-{max(b):.3f})")


if __name__ == "__main__":
    main()
