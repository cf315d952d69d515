"""Benchmark: how long `astrocpg --help`, a command's --help and an argument error take, beside
`python -c pass` (the interpreter's own start) and the imports the parser no longer needs.

    python benchmarks/startup.py [--repeats 11] [--min-batch-s 1.0]

Each case is a whole process, started as a user starts it (the `astrocpg` script next to
this Python, else `python -m astrocpg`), its output discarded. A figure is the wall time of
a batch of back-to-back starts lasting at least --min-batch-s (>= 1 s of work), divided by
the batch's count; every case is measured --repeats times, the cases interleaved round by
round (so all of them see the same machine), and the median is printed with the spread
(min-max over repeats) and the ratio to `python -c pass` of the same round (median of the
per-round ratios). The target: under 0.3 s for --help, any command's --help and any
argument error.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import cpu_model  # benchmarks/machine.py

TARGET_S = 0.3


def astrocpg_cmd() -> list[str]:
    script = Path(sys.executable).with_name("astrocpg")
    if script.exists():
        return [str(script)]
    found = shutil.which("astrocpg")
    return [found] if found else [sys.executable, "-m", "astrocpg"]


def cases(out: str) -> dict[str, tuple[list[str], bool]]:
    """name -> (argv, counted against the target)."""
    a = astrocpg_cmd()
    py = sys.executable
    return {
        "python -c pass": ([py, "-c", "pass"], False),
        "python -c 'import numpy'": ([py, "-c", "import numpy"], False),
        "astrocpg --help": ([*a, "--help"], True),
        "astrocpg --version": ([*a, "--version"], True),
        "astrocpg walk --help": ([*a, "walk", "--help"], True),
        "astrocpg sweep --help": ([*a, "sweep", "--help"], True),
        "astrocpg ros launch --help": ([*a, "ros", "launch", "--help"], True),
        "error: gait --rate -5": ([*a, "gait", "--rate", "-5", "--out", out], True),
        "error: approach (no --target)": ([*a, "approach", "--out", out], True),
        "error: walk --durration 3": ([*a, "walk", "--durration", "3"], True),
        "error: walk --terrain ROUGH:10": ([*a, "walk", "--terrain", "ROUGH:10", "--out", out], True),
        "error: ros cpg --seed -3": ([*a, "ros", "cpg", "--seed", "-3"], True),
        "error: gait --params no-such-set": ([*a, "gait", "--rate", "30", "--params", "no-such-set", "--out", out],
                                             True),
        # the studies', tune's, reproduce's and ros rtf's checks: made while parsing, or first
        "error: sweep --rates 5:1:1": ([*a, "sweep", "--rates", "5:1:1", "--out", out], True),
        "error: sweep --param foo=1:2:1": ([*a, "sweep", "--param", "foo=1:2:1", "--out", out], True),
        "error: sweep --gait WAVE": ([*a, "sweep", "--gait", "WAVE", "--out", out], True),
        "error: sweep --terrain bogus": ([*a, "sweep", "--terrain", "bogus", "--out", out], True),
        "error: sweep --workers 2 --processes 2": ([*a, "sweep", "--workers", "2", "--processes", "2", "--out", out],
                                                   True),
        "error: tune --param x": ([*a, "tune", "--param", "x", "--out", out], True),
        "error: tune --objective bogus": ([*a, "tune", "--param", "motor.coxa_delay=2:6", "--objective", "bogus",
                                           "--out", out], True),
        "error: tune --storage nourl": ([*a, "tune", "--param", "motor.coxa_delay=2:6", "--storage", "nourl",
                                         "--out", out], True),
        "error: reproduce --parts nope": ([*a, "reproduce", "--parts", "nope", "--out", out], True),
        "error: ros rtf --master bad": ([*a, "ros", "rtf", "--master", "bad", "--out", out], True),
        # what building the parser cost before the parsers moved out of the experiments
        "python -c 'import astrocpg.experiments.walk'": ([py, "-c", "import astrocpg.experiments.walk"], False),
    }


def one_batch(argv: list[str], min_s: float, env: dict[str, str]) -> tuple[float, int]:
    """Seconds per start over a batch of starts lasting >= min_s."""
    n = 0
    t0 = time.perf_counter()
    while True:
        subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, check=False)
        n += 1
        el = time.perf_counter() - t0
        if el >= min_s:
            return el / n, n


def main() -> None:
    from astrocpg.commandline import Parser, count, parse_script  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.splitlines()[0])
    # at least 10 measurements per case for a median and spread (the benchmarks' rule), at least 1 s each
    ap.add_argument("--repeats", type=count("repeats", 1000, lo=10), default=11, help="measurements per case (>= 10)")
    ap.add_argument("--min-batch-s", type=float, default=1.0, help="seconds of starts per measurement (>= 1)")
    a = parse_script(ap)
    if not (a.min_batch_s >= 1.0 and a.min_batch_s <= 600):
        ap.error(f"--min-batch-s = {a.min_batch_s}: must be 1 to 600 s")
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    with tempfile.TemporaryDirectory() as tmp:
        cs = cases(str(Path(tmp) / "never-written"))
        for argv, _ in cs.values():  # warm: byte-code and numba caches, the page cache
            subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, check=False)
        per: dict[str, list[float]] = {k: [] for k in cs}
        starts: dict[str, int] = {k: 0 for k in cs}
        for r in range(a.repeats):
            names = list(cs) if r % 2 == 0 else list(reversed(cs))  # alternate the order
            for name in names:
                s, n = one_batch(cs[name][0], a.min_batch_s, env)
                per[name].append(s)
                starts[name] += n
        assert not any(Path(tmp).iterdir()), "an argument error wrote something"
    base = per["python -c pass"]
    print(f"start-up, {a.repeats} repeats of >= {a.min_batch_s:g} s batches; {cpu_model()}, "
          f"{os.cpu_count()} CPUs; Python {platform.python_version()}; {time.strftime('%Y-%m-%d')}")
    print(f"{'case':46s} {'median ms':>9s} {'min-max ms':>15s} {'x pass':>7s} {'starts':>6s}  target")
    worst = 0.0
    for name, (_, counted) in cs.items():
        xs = per[name]
        med = statistics.median(xs)
        ratio = statistics.median(x / b for x, b in zip(xs, base))
        verdict = ("ok" if med < TARGET_S else "OVER") if counted else "-"
        if counted:
            worst = max(worst, med)
        print(f"{name:46s} {1000 * med:9.1f} {1000 * min(xs):7.1f}-{1000 * max(xs):<7.1f} {ratio:7.2f} "
              f"{starts[name]:6d}  {verdict}")
    print(f"slowest counted case: {1000 * worst:.1f} ms (target < {1000 * TARGET_S:.0f} ms): "
          f"{'met' if worst < TARGET_S else 'NOT met'}")


if __name__ == "__main__":
    main()
