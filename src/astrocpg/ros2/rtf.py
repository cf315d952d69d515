"""`astrocpg ros2 rtf`: the real-time figure (the paper's Fig. 7) over ROS 2.

The same measurement and figure as `astrocpg ros rtf` (`astrocpg.ros.rtf_figure`: its
definitions, its plot): a paced launch of the two ROS 2 nodes, the CPG node's
per-iteration timing, then a short lockstep launch for the fastest sim/wall ratio.
Writes DIR/rtf.png, DIR/iterations.csv and DIR/summary.json (``middleware``: ROS 2).
"""

from __future__ import annotations

from typing import Any

from ..ros.processes import stop_signals
from ..ros.rtf_figure import measure_rtf, report_rtf, rtf_configs
from .config import Ros2Launch
from .env import require_installed
from .launch import run_launch2


def run_rtf2(out_dir: str, config: Ros2Launch | None = None, lockstep_duration_s: float = 10.0) -> dict[str, Any]:
    """As `astrocpg.ros.rtf.run_rtf`, with the ROS 2 nodes."""
    paced, lockstep = rtf_configs(config if config is not None else Ros2Launch(), out_dir, lockstep_duration_s)
    require_installed()  # before the output folder exists: no ROS 2, nothing written
    with stop_signals() as stop:
        return measure_rtf(run_launch2, paced, lockstep, out_dir, stop, middleware="ROS 2")


def main(out_dir: str, config: Ros2Launch, lockstep_duration_s: float) -> int:
    """`astrocpg ros2 rtf` (its options built by `astrocpg.ros2.cli`)."""
    return report_rtf(lambda: run_rtf2(out_dir, config, lockstep_duration_s), "astrocpg ros2 rtf", out_dir, "ROS 2: ")
