"""Benchmark: one study in local processes and on a 2-worker Dask cluster on loopback, side
by side in one run (trials per second, target: Dask >= 0.9 of local), and the time of
`astrocpg reproduce --quick`.

    python benchmarks/study.py [--trials 6] [--duration 20] [--workers 2] [--no-reproduce]

The study: 4 rates x TRIALS walks of DURATION s (the Fig. 6 trial). Each executor runs the
same trials from a cold start; two rates are printed: end to end (process or cluster
start-up and shut-down included, as a user sees it) and steady state (trials finished per
second between the first and the last one to finish). The two results.csv are checked to be
equal (timing columns aside). The order of the two runs alternates over ROUNDS rounds so
that neither always runs on a warmer machine.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

from astrocpg.experiments.study import TIMING_COLUMNS, Axis, StudySpec, make_executor, run_study


def strip_timing(path: Path) -> str:
    lines = path.read_text().splitlines()
    n = len(lines[0].split(",")) - len(TIMING_COLUMNS)
    return "\n".join(",".join(x.split(",")[:n]) for x in lines)


def run(spec: StudySpec, kind: str, workers: int, out: Path) -> tuple[float, float]:
    """End-to-end wall time, and the steady-state rate (trials/s between first and last)."""
    ex = make_executor(processes=workers) if kind == "local" else make_executor(workers=workers)
    done: list[float] = []
    t0 = time.perf_counter()
    run_study(spec, out, ex, progress=False, on_row=lambda _: done.append(time.perf_counter()))
    wall = time.perf_counter() - t0
    steady = (len(done) - 1) / (done[-1] - done[0]) if len(done) > 1 and done[-1] > done[0] else float("nan")
    return wall, steady


def main() -> None:
    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    from astrocpg.checks import MAX_TRIALS, MAX_WORKERS
    from astrocpg.commandline import Parser, count, duration, parse_script

    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=count("trials", MAX_TRIALS // 4), default=6, help="trials per rate (4 rates)")
    ap.add_argument("--duration", type=duration(), default=20.0, help="seconds per walk")
    ap.add_argument("--workers", type=count("workers", MAX_WORKERS), default=2)
    ap.add_argument("--rounds", type=count("rounds", 1000), default=2)
    ap.add_argument("--no-reproduce", action="store_true")
    a = parse_script(ap)
    spec = StudySpec(axes=(Axis("rate_hz", (20.0, 30.0, 40.0, 50.0)),), trials=a.trials, duration_s=a.duration,
                     seed=1)
    n = spec.n_trials
    times: dict[str, list[float]] = {"local": [], "dask": []}
    steady: dict[str, list[float]] = {"local": [], "dask": []}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        run(StudySpec(axes=spec.axes, trials=1, duration_s=1.0, seed=9), "local", 1, root / "warm")  # JIT cache
        for k in range(a.rounds):
            order = ("local", "dask") if k % 2 == 0 else ("dask", "local")
            for kind in order:
                wall, rate_ss = run(spec, kind, a.workers, root / f"{kind}{k}")
                times[kind].append(wall)
                steady[kind].append(rate_ss)
        same = strip_timing(root / "local0" / "results.csv") == strip_timing(root / "dask0" / "results.csv")
        rq = None
        if not a.no_reproduce:
            from astrocpg.cli import main as cli

            t0 = time.perf_counter()
            cli(["reproduce", "--quick", "--out", str(root / "reproduce")])
            rq = time.perf_counter() - t0
            statuses = {p["name"]: p["status"] for p in json.loads((root / "reproduce" / "summary.json")
                                                                  .read_text())["parts"]}
    best = {k: min(v) for k, v in times.items()}
    rate = {k: n / v for k, v in best.items()}
    ss = {k: max(v) for k, v in steady.items()}
    print(f"study: {n} trials ({len(spec.axes[0].values)} rates x {a.trials}) of {a.duration:g} s walks, "
          f"{a.workers} workers, best of {a.rounds} rounds")
    print(f"{'executor':<30}{'wall s':>9}{'trials/s end to end':>21}{'trials/s steady':>17}")
    print(f"{'local processes (spawned)':<30}{best['local']:>9.2f}{rate['local']:>21.2f}{ss['local']:>17.2f}")
    print(f"{'Dask LocalCluster, loopback':<30}{best['dask']:>9.2f}{rate['dask']:>21.2f}{ss['dask']:>17.2f}")
    print(f"Dask / local: end to end {rate['dask'] / rate['local']:.2f}, steady state {ss['dask'] / ss['local']:.2f} "
          f"(target >= 0.9); results.csv equal: {same}")
    print("all rounds, wall s:", {k: [round(x, 2) for x in v] for k, v in times.items()})
    print("all rounds, steady trials/s:", {k: [round(x, 2) for x in v] for k, v in steady.items()})
    if rq is not None:
        print(f"reproduce --quick: {rq:.1f} s (parts: {statuses})")


if __name__ == "__main__":
    main()
