"""The real-time figure (the paper's Fig. 7), measured over either ROS version.

`astrocpg ros rtf` (`astrocpg.ros.rtf`) and `astrocpg ros2 rtf` (`astrocpg.ros2.rtf`) hand
`measure_rtf` their launch function and config: a paced launch and the CPG node's
per-iteration timing, then, unless disabled, a short lockstep launch to measure how much
faster than real time the two nodes can go. Writes DIR/rtf.png, DIR/iterations.csv and
DIR/summary.json. Nothing here imports rospy or rclpy.

Definitions (docs/ros.md):

* iteration time t_exec: the CPG node's work in one tick, from its wake-up to the joint
  command bundle published (the controller's tick of T_epoch = 10 emulator steps with
  the SNIP counts read once, the decoding, the bundle); the tick's other 14 messages
  follow it in the same slot: all_published_p50/p99/max_ms, from the wake-up to the last
  of the 15, and all_published_late, ticks whose last message left after their slot;
* deadline miss: an iteration that ends after its 10 ms slot;
* real_time_factor: simulated time over wall time of the run (1.0 when paced and on
  time; above 1 in lockstep means faster than real time);
* cpu_steal_s: CPU time the hypervisor took from the machine's CPUs during the paced
  launch (a virtual machine's /proc/stat; None elsewhere): a tick whose CPU is taken
  waits, whatever its priority;
* paper_rtf_texec_over_twc: the paper's RTF = t_exec / t_wc with t_wc = 10 ms, averaged
  over the iterations; its inverse, headroom_twc_over_texec, is how many times faster
  than its 10 ms budget an iteration runs.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, TypeVar

from ..errors import AstrocpgError
from ..lazy import lazy_module
from .config import LaunchConfig
from .processes import LaunchInterrupted, LaunchResult, StopFlag
from .timing import PERIOD_S

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: checking the runs' options needs none
    np = lazy_module("numpy")

C = TypeVar("C", bound=LaunchConfig)


def rtf_configs(config: C, out_dir: str, lockstep_duration_s: float) -> tuple[C, C | None]:
    """The paced run's config and the lockstep run's (None: ``lockstep_duration_s`` 0), both
    checked, their logs under ``out_dir/runs``."""
    runs = Path(out_dir) / "runs"
    paced = config.but(mode="paced", max_speed=None, quiet=True, out_dir=str(runs / "paced"))
    if not lockstep_duration_s:
        return paced, None
    try:
        lockstep = config.but(mode="lockstep", duration_s=lockstep_duration_s, realtime=False, quiet=True,
                              out_dir=str(runs / "lockstep"))
    except AstrocpgError as e:
        if e.param != "duration_s":
            raise
        raise AstrocpgError(param="lockstep_duration_s", value=lockstep_duration_s,
                            reason="must be 0 (no lockstep run) or a positive, finite number of seconds") from None
    return paced, lockstep


def measure_rtf(launch: Callable[[C, StopFlag], LaunchResult], paced: C, lockstep: C | None, out_dir: str,
                stop: StopFlag, middleware: str | None = None) -> dict[str, Any]:
    """Run `paced` (then `lockstep`) with `launch`; write and return the summary.
    ``middleware``: the summary's ``middleware`` entry (the CPG node's own word first)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    steal0 = cpu_steal_s()
    res = launch(paced, stop)
    steal1 = cpu_steal_s()
    if not res.ok or not res.cpg:
        raise RuntimeError(f"the paced run failed (exit codes {res.exit_codes}); logs in {paced.out_dir}")
    arr = np.load(Path(str(paced.out_dir)) / "cpg_stats.npz")
    exec_s, start_s = arr["exec_s"], arr["start_s"]
    c = res.cpg
    summary: dict[str, Any] = {
        "iterations": int(c["iterations"]),
        **{k: c[k] for k in ("p50_ms", "p90_ms", "p99_ms", "max_ms", "mean_ms")},
        "deadline_misses": int(c["deadline_misses"]),
        "real_time_factor": c["real_time_factor"],
        "paper_rtf_texec_over_twc": c["paper_rtf_texec_over_twc"],
        **{k: c[k] for k in ("all_published_p50_ms", "all_published_p99_ms", "all_published_max_ms",
                             "all_published_late") if k in c},
        "headroom_twc_over_texec": (PERIOD_S * 1e3) / c["mean_ms"] if c["mean_ms"] else None,
        "t_wc_ms": PERIOD_S * 1e3,
        "mode": "paced",
        "duration_s": paced.duration_s,
        "seed": paced.seed,
        "schedule": paced.schedule,
        "realtime": paced.realtime,
    }
    if middleware is not None:
        summary["middleware"] = c.get("middleware", middleware)
    summary["sim_distance_m"] = res.sim.get("final_position", [None])[0] if res.sim else None
    summary["cpu_steal_s"] = steal1 - steal0 if steal0 is not None and steal1 is not None else None
    stop.check()
    if lockstep is not None:
        ls = launch(lockstep, stop)
        if ls.ok and ls.cpg:
            summary["lockstep_real_time_factor"] = ls.cpg["real_time_factor"]
            summary["lockstep_duration_s"] = lockstep.duration_s
    stop.check()
    plot_rtf(exec_s, start_s, summary, out / "rtf.png")
    np.savetxt(out / "iterations.csv", np.column_stack([start_s, exec_s * 1e3]), delimiter=",",
               header="wall_time_s,t_exec_ms", comments="", fmt="%.6f")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def cpu_steal_s() -> float | None:
    """CPU time the hypervisor took from this virtual machine's CPUs so far, all CPUs
    summed (/proc/stat's steal), in s; None where there is no such count. A tick cannot
    run while its CPU is taken, whatever its priority: the paced run's steal is in its
    summary (``cpu_steal_s``)."""
    import os

    try:
        with open("/proc/stat") as f:
            fields = f.readline().split()
        return int(fields[8]) / os.sysconf("SC_CLK_TCK") if fields[0] == "cpu" and len(fields) > 8 else None
    except (OSError, ValueError, IndexError):
        return None


def report_rtf(run: Callable[[], dict[str, Any]], who: str, out_dir: str, label: str = "") -> int:
    """Measure for the command line `who`: the summary's line and exit status 0, or one line
    and 128 + the signal's number if a signal stopped it (no figure then)."""
    try:
        s = run()
    except LaunchInterrupted as e:
        print(f"{who}: {e}: stopped every process it started; no figure written", file=sys.stderr)
        return 128 + e.signum
    print_rtf(s, out_dir, label)
    return 0


def print_rtf(s: dict[str, Any], out_dir: str, label: str = "") -> None:
    """The summary's line and where the files are."""
    print(f"[rtf] {label}{s['iterations']} iterations: p50 {s['p50_ms']:.3f} ms, p99 {s['p99_ms']:.3f} ms, "
          f"max {s['max_ms']:.3f} ms, {s['deadline_misses']} deadline misses; sim/wall "
          f"{s['real_time_factor']:.3f}; t_exec/t_wc {s['paper_rtf_texec_over_twc']:.4f}"
          + (f"; lockstep sim/wall {s['lockstep_real_time_factor']:.2f}" if "lockstep_real_time_factor" in s else "")
          + (f"; CPU steal {s['cpu_steal_s']:.2f} s" if s.get("cpu_steal_s") is not None else ""))
    print(f"[rtf] wrote {Path(out_dir) / 'summary.json'} and {Path(out_dir) / 'rtf.png'}")


def plot_rtf(exec_s: np.ndarray, start_s: np.ndarray, summary: dict, path: Path) -> None:
    """The figure: iteration times over the run, their distribution, the paper's per-iteration RTF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ms = exec_s * 1e3
    fig, ax = plt.subplots(3, 1, figsize=(8, 8.5), constrained_layout=True)
    ax[0].plot(start_s, ms, lw=0.5, color="C0")
    ax[0].axhline(PERIOD_S * 1e3, color="r", ls="--", lw=1, label="deadline (t_wc = 10 ms)")
    ax[0].set(xlabel="wall time (s)", ylabel="t_exec (ms)", yscale="log",
              title=f"CPG node iteration time, paced at 100 Hz: {summary['iterations']} iterations, "
                    f"{summary['deadline_misses']} deadline misses")
    ax[0].legend(loc="upper right")
    bins = np.logspace(np.log10(max(ms.min(), 1e-3)), np.log10(max(ms.max(), PERIOD_S * 1e3) * 1.05), 80)
    ax[1].hist(ms, bins=bins, color="C0")
    for q, c in (("p50_ms", "k"), ("p99_ms", "C1")):
        ax[1].axvline(summary[q], color=c, ls=":", label=f"{q[:3]} = {summary[q]:.3f} ms")
    ax[1].axvline(PERIOD_S * 1e3, color="r", ls="--", label="deadline")
    ax[1].set(xscale="log", yscale="log", xlabel="t_exec (ms)", ylabel="iterations", title="distribution")
    ax[1].legend()
    ratio = exec_s / PERIOD_S
    ax[2].plot(start_s, ratio, lw=0.5, color="C2")
    ax[2].axhline(ratio.mean(), color="k", ls="--", label=f"mean t_exec/t_wc = {ratio.mean():.3f}")
    ax[2].axhline(1.0, color="r", ls="--", lw=1, label="t_exec = t_wc")
    rtf = summary["real_time_factor"]
    ls_rtf = summary.get("lockstep_real_time_factor")
    extra = f"; lockstep sim/wall = {ls_rtf:.2f}" if ls_rtf else ""
    ax[2].set(xlabel="wall time (s)", ylabel="t_exec / t_wc", yscale="log",
              title=f"per-iteration RTF (paper's definition); paced sim/wall = {rtf:.3f}{extra}")
    ax[2].legend(loc="upper right")
    fig.savefig(path, dpi=120)
    plt.close(fig)
