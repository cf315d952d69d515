"""Whether the paced ROS 2 CPG node's late ticks come with the hypervisor's CPU steal.

A benchmark, not a test. Runs `astrocpg ros2 rtf`'s paced launch (``--duration`` s,
SCHED_FIFO with ``--realtime``, no lockstep run) ``--repeats`` times while a thread of
this process reads /proc/stat's steal count every millisecond. Then, for every tick, it
takes the steal between the tick's scheduled start and its actual start. Per run it
prints the misses, the ticks that woke over 1 ms late, the steal in those ticks' wake-up
windows against the other ticks', and the whole run's steal. The CPU model and the load
average are printed beside them.

    .venv/bin/python benchmarks/ros2_steal.py --repeats 3 --out results/ros2-steal

A steal of zero in a late tick's window would clear the hypervisor; steal in every late
window, and in almost no other, points at it. The counter moves in clock ticks (10 ms
here), so a window shorter than that sees steal only when a tick of the count falls in it.
"""

from __future__ import annotations

import argparse
import json
import os
import threading
import time
from pathlib import Path

import numpy as np

from machine import cpu_model  # benchmarks/machine.py

from astrocpg.ros.rtf_figure import cpu_steal_s


class StealSampler(threading.Thread):
    """The hypervisor's steal (`astrocpg.ros.rtf_figure.cpu_steal_s`: s, all CPUs) every
    millisecond, with the monotonic time."""

    def __init__(self) -> None:
        super().__init__(daemon=True)
        self.t: list[float] = []
        self.steal: list[float] = []
        self.done = threading.Event()

    def run(self) -> None:
        while not self.done.is_set():
            self.t.append(time.perf_counter())
            self.steal.append(cpu_steal_s() or 0.0)
            time.sleep(0.001)

    def between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Steal (s) counted between times a and b, from the last sample before a to
        the first after b (so a count that lands in the window is never missed)."""
        t, s = np.asarray(self.t), np.asarray(self.steal)
        i = np.clip(np.searchsorted(t, a, side="right") - 1, 0, len(t) - 1)
        j = np.clip(np.searchsorted(t, b, side="left"), 0, len(t) - 1)
        return s[j] - s[i]


def one_run(out: Path, duration_s: float, realtime: bool) -> dict:
    from astrocpg.ros2.config import Ros2Launch
    from astrocpg.ros2.rtf import run_rtf2

    sampler = StealSampler()
    sampler.start()
    load0 = os.getloadavg()[0]
    summary = run_rtf2(str(out), Ros2Launch(duration_s=duration_s, realtime=realtime), lockstep_duration_s=0)
    sampler.done.set()
    sampler.join()
    a = np.load(out / "runs" / "paced" / "cpg_stats.npz")
    start = float(a["t0_s"]) + a["start_s"]  # each tick's wake-up
    lateness = a["lateness_s"]
    scheduled = start - lateness
    steal = sampler.between(scheduled, start)
    miss = np.zeros(len(start), bool)
    miss[json.loads((out / "runs" / "paced" / "cpg_stats.json").read_text())["miss_iterations"]] = True
    late = lateness > 1e-3
    hz = os.sysconf("SC_CLK_TCK")
    return {
        "load_average": [round(load0, 2), round(os.getloadavg()[0], 2)],
        "iterations": int(len(start)), "deadline_misses": int(summary["deadline_misses"]),
        "p99_ms": summary["p99_ms"], "max_ms": summary["max_ms"],
        "late_over_1ms": int(late.sum()),
        "late_with_steal": int((late & (steal > 0)).sum()),
        "misses_with_steal": int((miss & (steal > 0)).sum()),
        "on_time_with_steal": int((~late & (steal > 0)).sum()),
        "worst_lateness_ms": float(lateness.max() * 1e3),
        "run_steal_s": summary.get("cpu_steal_s"),
        "steal_clock_tick_ms": 1e3 / hz,
    }


def main() -> int:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=60.0, help="seconds per paced run (default 60)")
    ap.add_argument("--no-realtime", action="store_true", help="without SCHED_FIFO")
    ap.add_argument("--out", default="results/ros2-steal")
    args = ap.parse_args()
    if args.repeats < 1 or not args.duration > 0:
        ap.error("--repeats must be >= 1 and --duration > 0")
    out = Path(args.out)
    print(f"CPU: {cpu_model()}, {os.cpu_count()} CPUs; {args.repeats} paced runs of {args.duration:g} s, "
          f"{'normal priority' if args.no_realtime else 'SCHED_FIFO'}", flush=True)
    runs = []
    for r in range(args.repeats):
        d = one_run(out / f"run-{r + 1}", args.duration, not args.no_realtime)
        runs.append(d)
        print(f"run {r + 1} (load {d['load_average'][0]}-{d['load_average'][1]}): {d['deadline_misses']} misses "
              f"({d['misses_with_steal']} with steal in their wake-up window); {d['late_over_1ms']} ticks woke "
              f"over 1 ms late ({d['late_with_steal']} with steal), {d['on_time_with_steal']} of the others had "
              f"steal in theirs; worst {d['worst_lateness_ms']:.1f} ms late; steal in the run "
              f"{d['run_steal_s']:.2f} s; p99 {d['p99_ms']:.3f} ms", flush=True)
    out.mkdir(parents=True, exist_ok=True)
    (out / "steal.json").write_text(json.dumps({"cpu": cpu_model(), "runs": runs}, indent=2))
    print(f"wrote {out / 'steal.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
