"""Running one trial in a worker: the trial function by name, and the default walk trial."""

from __future__ import annotations

import importlib
import os
import socket
import time
from typing import Any, Callable

from ...errors import AstrocpgError
from .spec import params_for


def resolve(fn: str) -> Callable[..., dict[str, Any]]:
    """``"package.module:function"`` -> the function."""
    mod, _, name = fn.partition(":")
    f = getattr(importlib.import_module(mod), name, None)
    if not callable(f):
        raise AstrocpgError(f"trial function {fn!r} not found")
    return f


def execute_trial(payload: dict[str, Any]) -> dict[str, Any]:
    """Run one trial in this process; returns its index, measured figures, wall time and worker."""
    t0 = time.perf_counter()
    measured = resolve(payload["fn"])(payload["inputs"], payload["seed"], payload["duration_s"],
                                      payload.get("base_params"))
    return {"index": payload["index"], "measured": measured, "wall_s": time.perf_counter() - t0,
            "worker": f"{socket.gethostname()}:{os.getpid()}"}



def walk_trial(inputs: dict[str, Any], seed: int, duration_s: float,
               base_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """One walk under a constant rate (``inputs["rate_hz"]``) with the trial's parameters (and
    its ``gait``, ``terrain`` and ``senses`` if the study sweeps them)."""
    from ...cpg.schedule import RateSchedule
    from ...loihi.energy import walk_energy
    from ...loop import TICK_S, run_walk

    params = params_for(inputs, base_params)
    rate = float(inputs["rate_hz"])
    terrain = inputs.get("terrain")
    senses = str(inputs.get("senses", "off")).replace("+", ",")  # the grid's "elevator+heading"
    if "gait" in inputs:  # the multi-gait CPG under one constant command
        from ...cpg.commands import CommandSchedule

        commands = CommandSchedule.parse(f"0:rate={rate:g},gait={inputs['gait']}")
        log = run_walk(None, duration_s, seed=seed, params=params, terrain=terrain, commands=commands, senses=senses)
    else:
        log = run_walk(RateSchedule.constant(rate), duration_s, seed=seed, params=params, terrain=terrain,
                       senses=senses)
    return walk_figures(log, TICK_S, walk_energy)


def walk_figures(log: Any, tick_s: float, walk_energy: Callable[..., dict[str, dict[str, Any]]]) -> dict[str, Any]:
    """The measured figures of one walk (the WALK_COLUMNS), by the measures module's rules."""
    from ...measures import walk_figures as figures

    return figures(log, walk_energy)
