"""The Python API checks its arguments like the CLI: a wrong type or value for any public
function's argument raises AstrocpgError naming that argument, before any work is done."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import astrocpg
from astrocpg import AstrocpgError

EXAMPLE = Path(__file__).resolve().parents[1] / "src" / "astrocpg" / "loihi" / "networks" / "gated_integrator.toml"


class Odd:
    """A value no public function accepts for any argument."""

    def __repr__(self) -> str:
        return "Odd()"


ODD = Odd()

#: function -> (short valid keywords, the arguments to probe).
CASES = {
    "walk": (dict(schedule="0:30", duration_s=0.05, progress=False),
             ["schedule", "duration_s", "seed", "params", "video", "bag", "progress", "terrain", "faults",
              "commands"]),
    "approach": (dict(targets=["0.5,0"], duration_s=0.05),
                 ["targets", "radius_m", "duration_s", "terrain", "seed", "params", "gait", "video", "progress"]),
    "gait": (dict(rate_hz=30, duration_s=0.05), ["rate_hz", "duration_s", "seed", "params"]),
    "burst": (dict(duration_s=0.05), ["seed", "params", "duration_s"]),
    "emulate": (dict(network=str(EXAMPLE), steps=5), ["network", "steps", "probe", "plot"]),
    "load_params": (dict(), ["source"]),
    "load_network": (dict(path=str(EXAMPLE)), ["path"]),
    "CpgController": (dict(), ["params", "seed", "probes"]),
    "run_walk": (dict(schedule=astrocpg.RateSchedule.constant(30), duration_s=0.05),
                 ["schedule", "duration_s", "seed", "params", "terrain"]),
    "Hexapod": (dict(), ["terrain", "terrain_seed"]),
    "build_cpg": (dict(), ["params", "rate_hz", "seed"]),
}


#: Arguments whose errors carry the name the command line knows them by (its flag's name).
ALIAS = {"targets": "target", "source": "params"}


@pytest.mark.parametrize("fn,arg", [(f, a) for f, (_, args) in CASES.items() for a in args])
def test_a_value_of_no_accepted_type_is_refused_by_name(fn, arg):
    valid, _ = CASES[fn]
    with pytest.raises(AstrocpgError) as e:
        getattr(astrocpg, fn)(**{**valid, arg: ODD})
    assert e.value.param == ALIAS.get(arg, arg), str(e.value)


@pytest.mark.parametrize("call,param", [
    (lambda: astrocpg.walk(params={"motor.coxa_delay": 10}, duration_s=0.05, progress=False), "params"),
    (lambda: astrocpg.load_params({"version": "x"}), "params"),
    (lambda: astrocpg.run_walk("0:30", 1), "schedule"),
    (lambda: astrocpg.CpgController(seed="x"), "seed"),
    (lambda: astrocpg.walk(faults=5, duration_s=10, progress=False), "faults"),
    (lambda: astrocpg.walk(faults="5:stuck:LM_coxx", duration_s=10, progress=False), "fault"),
    (lambda: astrocpg.walk("0:30", commands="0:rate=35", duration_s=1, progress=False), "commands"),
    (lambda: astrocpg.approach([], duration_s=1), "target"),  # (a lone "1,0" is one target: test_approach.py)
    (lambda: astrocpg.walk(duration_s=math.nan, progress=False), "duration_s"),
    (lambda: astrocpg.walk(seed=-1, duration_s=1, progress=False), "seed"),
    (lambda: astrocpg.gait(True, duration_s=1), "rate_hz"),
    (lambda: astrocpg.walk(video="no", duration_s=1, progress=False), "video"),
])
def test_the_issues_cases(call, param):
    with pytest.raises(AstrocpgError) as e:
        call()
    assert e.value.param == param, str(e.value)


def test_a_lone_fault_spec_is_one_fault() -> None:
    """As a lone obstacle or target is one, a lone fault spec is a list of one (not of characters)."""
    from astrocpg.faults import as_fault_schedule

    one = as_fault_schedule("5:stuck:LM_coxa")
    assert one.faults == as_fault_schedule(["5:stuck:LM_coxa"]).faults and len(one.faults) == 1
    assert as_fault_schedule(one.faults[0]).faults == one.faults
