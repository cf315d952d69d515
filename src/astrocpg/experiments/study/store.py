"""The results store: results.csv (streamed as trials finish, sorted at the end) and the finished study.

Rows are appended and flushed as each trial finishes; a study that is interrupted resumes
where it stopped (the trials already in the file are skipped). At the end the file is
rewritten sorted by trial index, so it is byte-identical however the study was spread,
the timing columns (``TIMING_COLUMNS``) aside.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ...errors import AstrocpgError
from .spec import _NUMERIC, StudySpec, _number_or_name, _numeric_axis, code_fingerprint, format_value



def _row_text(cells: Iterable[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(list(cells))
    return buf.getvalue()


class ResultsFile:
    """results.csv: rows appended (and flushed to disk) as trials finish; sorted at the end."""

    def __init__(self, path: Path, spec: StudySpec) -> None:
        self.path = path
        self.spec = spec
        self.header = spec.header
        self.rows: dict[int, list[str]] = {}

    def load(self) -> None:
        """Read the complete rows of a previous run (a row cut short by a crash is dropped)."""
        if not self.path.exists():
            return
        text = self.path.read_text()
        lines = text.splitlines(keepends=True)
        if not lines:
            return
        if next(csv.reader([lines[0]])) != list(self.header):
            raise AstrocpgError(param="out", value=str(self.path.parent),
                                reason="holds another study's results.csv (other columns); use a new folder")
        for line in lines[1:]:
            if not line.endswith("\n"):
                break  # cut short mid-write
            cells = next(csv.reader([line]))
            if len(cells) != len(self.header):
                continue
            try:
                i = int(cells[0])
            except ValueError:
                continue
            if 0 <= i < self.spec.n_trials and cells[1] == str(self.spec.trial(i)["seed"]):
                self.rows[i] = cells

    def write_all(self) -> None:
        """The whole file, rows sorted by trial index (atomically replaced)."""
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w") as f:
            f.write(_row_text(self.header))
            for i in sorted(self.rows):
                f.write(_row_text(self.rows[i]))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)

    def append(self, result: dict[str, Any]) -> list[str]:
        i = int(result["index"])
        t = self.spec.trial(i)
        measured = result["measured"]
        missing = [c for c in self.spec.columns if c not in measured]
        if missing:
            raise RuntimeError(f"trial function {self.spec.trial_fn} returned no {missing}")
        cells = [str(i), str(t["seed"]), *(format_value(t["inputs"][c]) for c in self.spec.input_columns),
                 *(format_value(measured[c]) for c in self.spec.columns),
                 f"{float(result['wall_s']):.3f}", str(result["worker"])]
        self.rows[i] = cells
        with self.path.open("a") as f:
            f.write(_row_text(cells))
            f.flush()
            os.fsync(f.fileno())
        return cells


# -- the study ---------------------------------------------------------------------------

def _parse_cell(column: str, text: str) -> Any:
    if text == "":
        return None
    if column == "worker":
        return text
    return _number_or_name(text)


@dataclass
class StudyResult:
    """A finished study: its definition, one dict per trial (sorted by index), how it ran."""

    spec: StudySpec
    rows: list[dict[str, Any]]
    executor: str = ""
    wall_s: float = 0.0
    trials_run: int = 0
    trials_reused: int = 0
    files: dict[str, str] = field(default_factory=dict)

    def values(self, column: str) -> np.ndarray:
        return np.array([np.nan if r[column] is None else float(r[column]) for r in self.rows])

    def combinations(self, *, without: str | None = None) -> list[dict[str, Any]]:
        """Every combination of the swept inputs (those with more than one value), ``without`` one of them.

        Each is a dict input name -> value; one empty dict when nothing else is swept.
        """
        axes = [a for a in self.spec.axes if len(a.values) > 1 and a.name != without]
        return [dict(zip((a.name for a in axes), combo)) for combo in itertools.product(*(a.values for a in axes))]

    def by_axis(self, axis: str, column: str = "speed_m_s",
                fixed: dict[str, Any] | None = None) -> dict[str, list[Any]]:
        """Mean, min and max of ``column`` at each value of ``axis``, over the trials whose inputs match ``fixed``.

        Without ``fixed`` the figures pool every other input: say so wherever they are shown.
        """
        ax = next(a for a in self.spec.axes if a.name == axis)
        rows = [r for r in self.rows if all(r[k] == v for k, v in (fixed or {}).items())]
        out: dict[str, list[Any]] = {axis: list(ax.values), "mean": [], "min": [], "max": [], "n": []}
        for v in ax.values:
            x = np.array([np.nan if r[column] is None else float(r[column]) for r in rows if r[axis] == v])
            x = x[np.isfinite(x)]
            out["mean"].append(float(x.mean()) if x.size else None)
            out["min"].append(float(x.min()) if x.size else None)
            out["max"].append(float(x.max()) if x.size else None)
            out["n"].append(int(x.size))
        return out

    @property
    def summary(self) -> dict[str, Any]:
        measured = [c for c in self.spec.columns if c in _NUMERIC]
        s: dict[str, Any] = {
            "study": self.spec.to_dict(),
            "trials_total": self.spec.n_trials,
            "trials_run": self.trials_run,
            "trials_reused": self.trials_reused,
            "executor": self.executor,
            "wall_s": round(self.wall_s, 3),
            "code": code_fingerprint(),
            # Per swept numeric input: one entry per combination of the other swept inputs, the
            # spread (min, max) over the trials of that one combination.
            "per_axis": {a.name: {c: [{"fixed": fx, **self.by_axis(a.name, c, fx)}
                                      for fx in self.combinations(without=a.name)] for c in measured}
                         for a in self.spec.axes if _numeric_axis(a)},
        }
        if "fell" in self.spec.columns:
            s["falls"] = int(np.nansum(self.values("fell")))
        return s

    def save(self, out: str | Path) -> dict[str, str]:
        """summary.json and the plots (results.csv was written while the study ran)."""
        from ..outdir import write_json

        d = Path(out)
        from .plots import plot_study

        files = plot_study(self, d)
        write_json(d / "summary.json", {**self.summary, "files": files})
        self.files = files
        return files

