"""A study's definition: the grid of inputs, the trials' seeds, the checks, the code's fingerprint.

A study is a grid: every swept input (a dotted key of the parameter set, ``rate_hz``,
``gait``, ``terrain``, ``senses``) crossed with the others, times ``trials`` replicates. Trials are
numbered in row-major order of that grid (replicates innermost); trial ``i`` draws its
seed from ``numpy.random.SeedSequence(study_seed).spawn(n)[i]``, so a trial's result
depends only on the study and its index, never on which worker ran it or when.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ...version import __version__
from ...errors import AstrocpgError
from ..grid import (Axis, _number_or_name, check_axis_name, check_distinct_axes, check_swept_values, parse_param,
                    parse_values)

__all__ = ["TIMING_COLUMNS", "WALK_COLUMNS", "WALK_TRIAL", "Axis", "StudySpec", "_number_or_name", "check_spec",
           "code_fingerprint", "params_for", "parse_param", "parse_values", "trial_seed"]

#: Columns that differ from run to run (who ran a trial, how long it took): last in each row.
TIMING_COLUMNS = ("wall_s", "worker")
#: The default trial: a walk under a constant rate, the figures of docs/study.md.
WALK_TRIAL = "astrocpg.experiments.study:walk_trial"
WALK_COLUMNS = (
    "speed_m_s", "distance_m", "lateral_drift_m", "fell", "ticks_fewer_than_3_feet",
    "support_margin_N", "cycle_period_s", "motor_spikes",
    "energy_davies2018_uJ_per_s", "energy_davies2018_uJ_per_m",
    "energy_sanafe2025_uJ_per_s", "energy_sanafe2025_uJ_per_m",
)


# -- the grid ----------------------------------------------------------------------------

def trial_seed(study_seed: int, index: int) -> int:
    """Trial ``index``'s seed: ``SeedSequence(study_seed).spawn(n)[index]``, as a 63-bit integer."""
    child = np.random.SeedSequence(study_seed, spawn_key=(index,))
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


@dataclass(frozen=True)
class StudySpec:
    """Everything that defines a study's results (and nothing about how it is spread)."""

    axes: tuple[Axis, ...]
    trials: int
    duration_s: float
    seed: int
    trial_fn: str = WALK_TRIAL
    columns: tuple[str, ...] = WALK_COLUMNS
    base_params: dict[str, Any] | None = None  # a parameter set's tables; None = the package default

    @property
    def input_columns(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes) + ("rep",)

    @property
    def header(self) -> tuple[str, ...]:
        return ("trial", "seed", *self.input_columns, *self.columns, *TIMING_COLUMNS)

    @property
    def n_trials(self) -> int:
        return int(np.prod([len(a.values) for a in self.axes], dtype=np.int64)) * self.trials

    def cells(self) -> Iterator[tuple[Any, ...]]:
        return itertools.product(*(a.values for a in self.axes))

    def trial(self, index: int) -> dict[str, Any]:
        """Trial ``index``'s inputs (by axis name, plus ``rep``) and seed."""
        if not 0 <= index < self.n_trials:
            raise IndexError(index)
        cell, rep = divmod(index, self.trials)
        inputs: dict[str, Any] = {}
        for a in reversed(self.axes):
            cell, k = divmod(cell, len(a.values))
            inputs[a.name] = a.values[k]
        inputs = {a.name: inputs[a.name] for a in self.axes}
        inputs["rep"] = rep
        return {"index": index, "seed": trial_seed(self.seed, index), "inputs": inputs}

    def to_dict(self) -> dict[str, Any]:
        return {
            "axes": [{"name": a.name, "values": list(a.values)} for a in self.axes],
            "trials": self.trials, "duration_s": self.duration_s, "seed": self.seed,
            "trial_fn": self.trial_fn, "columns": list(self.columns), "base_params": self.base_params,
        }

    def digest(self) -> str:
        """A hash of the study's definition (a resume must be of the same study)."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def payload(self, index: int) -> dict[str, Any]:
        """What a worker needs to run trial ``index`` (plain data: it crosses to any cluster)."""
        t = self.trial(index)
        return {**t, "fn": self.trial_fn, "duration_s": self.duration_s, "base_params": self.base_params}


_FINGERPRINT: str | None = None


def code_fingerprint() -> str:
    """The package version and a hash of its source files (what "the code version" means here)."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        root = Path(__file__).resolve().parents[2]
        h = hashlib.sha256(__version__.encode())
        for p in sorted(root.rglob("*")):
            if p.suffix in (".py", ".toml", ".xml", ".urdf") and "__pycache__" not in p.parts:
                h.update(str(p.relative_to(root)).encode())
                h.update(p.read_bytes())
        _FINGERPRINT = f"{__version__}+{h.hexdigest()[:16]}"
    return _FINGERPRINT


def params_for(inputs: dict[str, Any], base_params: dict[str, Any] | None, base_only: bool = False) -> Any:
    """The parameter set of a trial: the base set with every dotted-key input replaced (a key
    such as ``decoder.coxa_range[1]`` replaces one element of its list). A [senses] key on a set
    without that section changes the values the senses walk with (SENSES_VERSION's, as
    ``--senses on`` takes them). ``base_only``: the set the inputs would be applied to."""
    from ...cpg.params import default_params, params_from_dict
    from ..tune.space import apply

    base = default_params() if base_params is None else params_from_dict(base_params)
    updates = {k: v for k, v in inputs.items() if "." in k}
    if base.senses is None and any(k.split(".", 1)[0] == "senses" for k in updates):
        from ...cpg.senses import with_senses

        base = with_senses(base)  # the [senses] a set without them walks with (SENSES_VERSION's)
    if base_only:
        return base
    return apply(base, updates) if updates else base



_NUMERIC = set(WALK_COLUMNS)


def format_value(v: Any) -> str:
    """Deterministic text: repr of floats (exact round trip), integers, names; None -> empty."""
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        return repr(x) if math.isfinite(x) else ""
    return str(v)


def _numeric_axis(a: Axis) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in a.values)


def check_spec(spec: StudySpec) -> None:
    """Reject a bad study before any process starts: every parameter key and value is checked."""
    from ...checks import check_count, check_duration, check_rate, check_seed

    check_count(spec.trials, "trials")
    check_duration(spec.duration_s, min_s=0.01 if spec.trial_fn == WALK_TRIAL else 0.0)  # a walk: >= one tick
    check_seed(spec.seed)
    check_distinct_axes(spec.axes)
    for a in spec.axes:
        if not a.values:
            raise AstrocpgError(param="param", value=a.name, reason="has no values")
        check_axis_name(a.name)
        if a.name == "rate_hz":
            for v in a.values:
                check_rate(v, param="rates")
        if a.name == "gait":
            from ...cpg.commands import check_gait

            for v in a.values:
                check_gait(v)
        if a.name == "terrain":
            from ...robot.terrain import Terrain

            for v in a.values:
                Terrain.parse(v)
        if a.name == "senses":
            from ..grid import parse_senses

            parse_senses(list(a.values))
    if spec.trial_fn == WALK_TRIAL:
        if "rate_hz" not in [a.name for a in spec.axes]:
            raise AstrocpgError(param="rates", reason="are needed by a walk study")
        from ..grid import check_read

        by = {a.name: a for a in spec.axes}
        check_read([(a.text or a.name, a.name) for a in spec.axes if "." in a.name],
                   senses=any(str(v) != "off" for v in (by["senses"].values if "senses" in by else ())),
                   gaits="gait" in by, senses_hint="add walks with them: --senses on, or off,on",
                   gaits_hint="add a gait axis: --gait tripod, or tripod,wave")
        check_swept_values(spec.axes, params_for({a.name: a.values[0] for a in spec.axes if "." in a.name},
                                                 spec.base_params, base_only=True))

