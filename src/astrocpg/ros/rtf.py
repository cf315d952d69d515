"""`astrocpg ros rtf`: the real-time figure (the paper's Fig. 7) over ROS 1.

A paced `astrocpg ros launch` (wall clock, 100 Hz) and the CPG node's per-iteration
timing, then, unless disabled, a short lockstep one for the fastest sim/wall ratio; the
measurement, its definitions and the figure are `astrocpg.ros.rtf_figure`'s, shared with
ROS 2. Writes DIR/rtf.png, DIR/iterations.csv and DIR/summary.json.
"""

from __future__ import annotations

from typing import Any

from .config import Ros1Launch
from .launch import run_launch
from .master import require_rospy
from .processes import stop_signals
from .rtf_figure import measure_rtf, report_rtf, rtf_configs

__all__ = ["main", "run_rtf"]


def run_rtf(out_dir: str, config: Ros1Launch | None = None, lockstep_duration_s: float = 10.0) -> dict[str, Any]:
    """The paced run of `config` (its mode aside; default: the command line's defaults),
    then a lockstep one of ``lockstep_duration_s`` seconds unless that is 0; the summary.
    ``config.realtime``: SCHED_FIFO for the CPG node's ticking thread in the paced run."""
    paced, lockstep = rtf_configs(config if config is not None else Ros1Launch(), out_dir, lockstep_duration_s)
    require_rospy()  # before the output folder exists: no ROS 1, nothing written
    with stop_signals() as stop:  # a signal between the two runs is not lost
        return measure_rtf(run_launch, paced, lockstep, out_dir, stop)


def main(out_dir: str, config: Ros1Launch, lockstep_duration_s: float) -> int:
    """`astrocpg ros rtf` (its options built by `astrocpg.ros.cli`)."""
    return report_rtf(lambda: run_rtf(out_dir, config, lockstep_duration_s), "astrocpg ros rtf", out_dir)
