"""Plots of a commanded walk: the gait diagram and the top-down path."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..anatomy import LEGS
from ..cpg.params import TICK_S

#: Row labels of the gait diagram: the locomotion literature's L1..R3 (front to hind).
LEG_LABELS = {"LF": "L1", "LM": "L2", "LH": "L3", "RF": "R1", "RM": "R2", "RH": "R3"}


def stance_intervals(time_s: np.ndarray, down: np.ndarray, tick_s: float) -> list[tuple[float, float]]:
    """(start, width) of each run of stance ticks (tick k covers time_s[k] - tick_s .. time_s[k])."""
    d = np.asarray(down, dtype=bool)
    if not d.size:
        return []
    edges = np.diff(np.concatenate([[0], d.astype(np.int8), [0]]))
    starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    t = np.asarray(time_s, dtype=float)
    return [(float(t[a] - tick_s), float(t[b - 1] - t[a] + tick_s)) for a, b in zip(starts, ends)]


def plot_gait_diagram(path: Path, time_s: np.ndarray, contacts: np.ndarray,
                      segments: Sequence[dict[str, Any]], tick_s: float = TICK_S,
                      window_s: float = 4.0) -> None:
    """One row per leg (L1 L2 L3 R1 R2 R3), a dark bar where the foot is in stance.

    Top: the whole run with the commanded segments; below: the last ``window_s`` of each
    segment, where a gait's pattern can be read."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .outdir import save_figure

    t = np.asarray(time_s, dtype=float)
    c = np.asarray(contacts, dtype=bool)
    order = ["LF", "LM", "LH", "RF", "RM", "RH"]
    n = max(1, len(segments))
    fig = plt.figure(figsize=(12, 2.2 + 1.7 * ((n + 2) // 3)))
    gs = fig.add_gridspec(1 + (n + 2) // 3, 3)
    ax0 = fig.add_subplot(gs[0, :])

    def draw(ax: Any, mask: np.ndarray) -> None:
        for row, leg in enumerate(order):
            bars = stance_intervals(t[mask], c[mask, LEGS.index(leg)], tick_s)
            ax.broken_barh(bars, (len(order) - 1 - row - 0.4, 0.8), facecolors="0.15")
        ax.set_yticks(range(len(order)))
        ax.set_yticklabels([LEG_LABELS[leg] for leg in reversed(order)])

    draw(ax0, np.ones(len(t), bool))
    for s in segments:
        ax0.axvline(s["t0_s"], color="r", lw=1)
        ax0.text(s["t0_s"], 6.0, f" {s['gait_run']}, turn {s['turn']:g}, {s['direction']}", fontsize=7, color="r",
                 va="bottom")
    ax0.set_xlim(0, t[-1] if len(t) else 1)
    ax0.set_ylim(-0.6, 6.6)
    ax0.set_title("gait diagram: stance (foot loaded) per leg")
    for k, s in enumerate(segments):
        ax = fig.add_subplot(gs[1 + k // 3, k % 3])
        t1 = s["t1_s"]
        m = (t > max(s["t0_s"], t1 - window_s)) & (t <= t1)
        draw(ax, m)
        ax.set_xlim(max(s["t0_s"], t1 - window_s), t1)
        ax.set_title(f"{s['t0_s']:g}-{t1:g} s: {s['gait_run']} (detected {s['gait_detected']})", fontsize=8)
        ax.set_xlabel("time (s)", fontsize=8)
    save_figure(fig, path)


def draw_obstacles(ax: Any, obstacles: Sequence[Any]) -> None:
    """The obstacles as grey discs of their radius, seen from above, one legend entry for all
    (`astrocpg.robot.obstacles.Obstacle`: x, y, r in m)."""
    from matplotlib.patches import Circle

    for i, o in enumerate(obstacles):
        ax.add_patch(Circle((o.x, o.y), o.r, facecolor="0.6", edgecolor="0.3", alpha=0.8, zorder=3,
                            label="obstacle" if i == 0 else None))


def plot_path(path: Path, position: np.ndarray, time_s: np.ndarray, segments: Sequence[dict[str, Any]],
              obstacles: Sequence[Any] = ()) -> None:
    """The torso's path seen from above (x-y), one colour per segment (commanded, or of the rate
    schedule), and the obstacles standing in the world (`astrocpg.robot.obstacles.Obstacle`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .outdir import save_figure

    p = np.asarray(position, dtype=float)
    t = np.asarray(time_s, dtype=float)
    fig, ax = plt.subplots(figsize=(7, 6))
    cmap = plt.get_cmap("tab10")
    for k, s in enumerate(segments):
        m = (t > s["t0_s"] - 0.01) & (t <= s["t1_s"])
        # a commanded segment names its gait, turn and direction; a schedule's, its rate
        what = (f"{s['gait_run']}, turn {s['turn']:g}, {s['direction']}" if "gait_run" in s
                else f"{s['rate_hz']:g} Hz")
        ax.plot(p[m, 0], p[m, 1], color=cmap(k % 10), lw=1.5, label=f"{s['t0_s']:g}-{s['t1_s']:g} s: {what}")
    if len(p):
        ax.plot(p[0, 0], p[0, 1], "ko", ms=5, label="start")
        ax.plot(p[-1, 0], p[-1, 1], "kx", ms=7, label="end")
    if obstacles:
        draw_obstacles(ax, obstacles)
        ax.update_datalim([(o.x + sx * o.r, o.y + sy * o.r) for o in obstacles for sx in (-1, 1) for sy in (-1, 1)])
        ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("top-down path of the torso")
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, lw=0.3)
    save_figure(fig, path)
