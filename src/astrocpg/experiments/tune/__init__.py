"""Tuning: Optuna studies over dotted parameters of a set, trials on local processes or Dask.

- `space`: the search space (``KEY=LO:HI[:log]``, list elements as ``KEY[i]``);
- `objectives`: what a tune optimises (speed, progress, cost of transport, support), the
  constraints every trial must meet, and the trial function the workers run;
- `spec`: `TuneSpec`, what defines a tune's trials (plain data);
- `runner`: `tune()`, Optuna's ask-and-tell in batches over a real RDB store (resumable);
- `report`: the chosen parameter sets with their provenance, and the HTML report;
- `command`: `astrocpg tune`.

Names are imported on first use, so that `astrocpg tune` checks its words before numpy,
Optuna or the studies package are imported.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Public name -> the module (of this package) that defines it.
_HOME = {"CONSTRAINTS": "objectives", "OBJECTIVES": "objectives", "SAMPLERS": "spec", "TuneResult": "runner",
         "TuneSpec": "spec", "make_spec": "runner", "tune": "runner"}


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOME))

if TYPE_CHECKING:
    from .objectives import CONSTRAINTS, OBJECTIVES
    from .runner import TuneResult, make_spec, tune
    from .spec import SAMPLERS, TuneSpec


def __getattr__(name: str) -> Any:
    if name not in _HOME:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
