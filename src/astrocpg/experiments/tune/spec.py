"""What defines a tune's trials: the search space, objectives, constraints, conditions and sampler.

Plain data (it crosses to any cluster as a dict) and no Optuna: the runner builds the study from
it and the report reads it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from typing import Any

from .objectives import CONSTRAINTS, TUNE_TRIAL, conditions, objective_info, walk_seed
from .space import Dim

SAMPLERS = ("tpe", "cmaes", "nsga2")
#: TPE's random start-up trials; NSGA-II's default population (both part of the tune's definition).
TPE_STARTUP = 10
NSGA2_POPULATION = 16
STORE_FILE = "tune.db"


@dataclass(frozen=True)
class TuneSpec:
    """Everything that defines a tune's trials (not how many run at once, nor where)."""

    space: tuple[Dim, ...]
    objectives: tuple[str, ...] = ("speed",)
    constraints: tuple[str, ...] = tuple(CONSTRAINTS)
    rates_hz: tuple[float, ...] = (50.0,)
    terrains: tuple[str, ...] = ("flat",)
    gaits: tuple[str, ...] | None = None
    seeds: int = 2
    duration_s: float = 20.0
    heading_deg: float = 0.0
    sampler: str = "tpe"
    batch: int = 2
    population: int = NSGA2_POPULATION
    seed: int = 1
    base_params: dict[str, Any] | None = None

    @property
    def directions(self) -> list[Any]:
        return [objective_info(o)[0] for o in self.objectives]

    def to_dict(self) -> dict[str, Any]:
        return {
            "space": [d.to_dict() for d in self.space], "objectives": list(self.objectives),
            "constraints": list(self.constraints), "rates_hz": list(self.rates_hz), "terrains": list(self.terrains),
            "gaits": None if self.gaits is None else list(self.gaits), "seeds": self.seeds,
            "duration_s": self.duration_s, "heading_deg": self.heading_deg, "sampler": self.sampler,
            "batch": self.batch, "population": self.population, "seed": self.seed, "base_params": self.base_params,
        }

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def walks_per_trial(self) -> int:
        return len(conditions(self.trial_spec()))

    def trial_spec(self) -> dict[str, Any]:
        """What a worker needs besides the values (plain data: it crosses to any cluster)."""
        return {k: self.to_dict()[k] for k in ("objectives", "constraints", "rates_hz", "terrains", "gaits",
                                              "seeds", "heading_deg", "seed")}

    def payload(self, number: int, values: dict[str, Any]) -> dict[str, Any]:
        return {"index": number, "seed": walk_seed(self.seed, number, 0), "fn": TUNE_TRIAL,
                "inputs": {"values": values, "number": number, "spec": self.trial_spec()},
                "duration_s": self.duration_s, "base_params": self.base_params}
