"""A study's pictures: one per swept numeric input, a heat map for two."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .spec import StudySpec, _numeric_axis, format_value


class PlottableStudy(Protocol):
    """What the plots read of a study (the store's `StudyResult` is one): the store saves its plots, so
    the plots name only this and never import the store."""

    spec: StudySpec
    rows: list[dict[str, Any]]

    def combinations(self, *, without: str | None = None) -> list[dict[str, Any]]: ...

    def by_axis(self, axis: str, column: str = ..., fixed: dict[str, Any] | None = None) -> dict[str, list[Any]]: ...


def combination_label(fixed: dict[str, Any]) -> str:
    """``motor.coxa_delay=10, terrain=flat`` (empty when nothing else is swept)."""
    return ", ".join(f"{k}={format_value(v)}" for k, v in fixed.items())


def plot_study(result: PlottableStudy, out: Path, column: str = "speed_m_s") -> dict[str, str]:
    """One plot per swept numeric input, a line per combination of the other swept inputs (its band:
    the range over that combination's trials); a heat map for two, a panel per combination of the rest."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..outdir import save_figure

    if column not in result.spec.columns:
        return {}
    swept = [a for a in result.spec.axes if len(a.values) > 1 and _numeric_axis(a)]
    files: dict[str, str] = {}
    scale, unit = (100.0, "cm/s") if column == "speed_m_s" else (1.0, "")
    label = f"mean speed ({unit})" if column == "speed_m_s" else column
    for a in swept:
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        combos = result.combinations(without=a.name)
        for k, fixed in enumerate(combos):
            s = result.by_axis(a.name, column, fixed)
            x = np.array(s[a.name], dtype=float)
            m, lo, hi = (np.array([np.nan if v is None else scale * v for v in s[q]]) for q in ("mean", "min", "max"))
            colour = f"C{k % 10}"
            ax.fill_between(x, lo, hi, color=colour, alpha=0.15)
            ax.plot(x, m, "o-", color=colour, label=combination_label(fixed) or "mean")
        ax.set_xlabel(a.name)
        ax.set_ylabel(label)
        ax.legend(fontsize=7)
        ax.set_title(f"{result.spec.trials} trials of {result.spec.duration_s:g} s per point "
                     "(band: range over those trials)", fontsize=9)
        name = f"study_{re.sub(r'[^A-Za-z0-9_]+', '_', a.name).strip('_')}.png"  # decoder.coxa_range[1]: no brackets
        save_figure(fig, out / name)
        files[a.name] = name
    if len(swept) == 2:
        a, b = swept
        rest = [{k: v for k, v in fx.items() if k != b.name} for fx in result.combinations(without=a.name)]
        panels = [dict(t) for t in dict.fromkeys(tuple(fx.items()) for fx in rest)]
        fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels) + 1, 4.5), squeeze=False)
        for ax, fixed in zip(axes[0], panels):
            grid = np.full((len(b.values), len(a.values)), np.nan)
            for j, vb in enumerate(b.values):
                for i, va in enumerate(a.values):
                    cell = [r[column] for r in result.rows
                            if r[a.name] == va and r[b.name] == vb and r[column] is not None
                            and all(r[k] == v for k, v in fixed.items())]
                    if cell:
                        grid[j, i] = scale * float(np.mean(cell))
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(len(a.values)), [format_value(v) for v in a.values])
            ax.set_yticks(range(len(b.values)), [format_value(v) for v in b.values])
            ax.set_xlabel(a.name)
            ax.set_ylabel(b.name)
            fig.colorbar(im, ax=ax, label=label)
            ax.set_title(f"{combination_label(fixed) + ': ' if fixed else ''}mean of {result.spec.trials} trials",
                         fontsize=9)
        save_figure(fig, out / "study_heatmap.png")
        files["heatmap"] = "study_heatmap.png"
    return files
