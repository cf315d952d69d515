"""The one closed loop reproduces the runs of the loops it replaced, byte for byte.

The hashes in ``tests/data/loop_hashes.json`` were recorded with the code before the
loop was unified (one run loop, inputs that see each tick's measurement): walk under
a rate schedule and under gait commands, approach, a walk through every kind of fault,
a walk on rough ground and a short sweep, each on three seeds. Each case saves its files as the CLI does and
hashes them:

- ``ticks.csv`` (``results.csv`` and ``speeds.csv`` for the sweep): sha256 of the file's
  bytes; a sweep's ``results.csv`` without its timing columns (``wall_s``, ``worker``: how
  long a trial took and where, which no two runs share);
- ``summary.json``: sha256 of its canonical JSON (keys sorted) with the wall-clock keys
  (``VOLATILE``), the keys added since (``ADDED``: the cost of transport of
  docs/architecture.md's "Measures") and the keys whose rule became the one rule of
  `astrocpg.measures` (``CHANGED``) removed; every other value, float for float, is the
  recorded one.

One exception: the sweep's ``summary.json`` hashes were recorded again after the sweep's
summaries became per combination of every swept input (a change of the report, not of
the loop: its ``results.csv`` and ``speeds.csv`` hashes are still the old loop's).

``python tests/test_loop_hashes.py --record`` rewrites the file; it was run with the code
before the change on the import path (``PYTHONPATH=<that tree>/src``), so the hashes
are the old loops' behaviour, with the same keys left out.

Two things besides the code change the bytes. MuJoCo's version: 4.2 walks differently on
height fields, so the project stays on 4.1.0 (pyproject.toml), with which the old loops'
rough walks are reproduced byte for byte on both machines below. And the machine: those
hashes were made on an Intel Xeon with AVX-512; on AMD EPYC machines (2026-12-24 without
AVX-512, 2026-12-25 with it; same code, same MuJoCo) two command walks' summaries differ
while their ``ticks.csv`` is the same, so the difference is in the summary's arithmetic,
not in the loop. A CPU vendor with a record of its own in
``tests/data/loop_hashes_by_cpu.json`` (`cpu_class`) is checked against it for those cases.

The times a summary writes were later rounded to 6 decimals (`ROUNDED`, a change of the
report): the summary hashes were made again with the canonical form rounding them, from
the code just before the rounding, on the AMD EPYC machine with AVX-512 (2026-12-25), whose
unrounded summaries had matched the record (the Intel record for all but the two command
walks, the AMD record for those). The Intel summaries of those two walks could not be
made there: their entries are null and the check skips them on a CPU without a record.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import sys
from pathlib import Path
from typing import Any, Callable

import pytest

HASHES = Path(__file__).resolve().parent / "data" / "loop_hashes.json"
BY_CPU = HASHES.with_name("loop_hashes_by_cpu.json")
SEEDS = (1, 2, 3)
#: Wall-clock figures: they differ between any two runs of the same code.
VOLATILE = frozenset({"real_time_factor", "timing_s", "executor", "wall_s"})
#: Keys the unified loop adds to summary.json (docs/architecture.md, "Measures").
ADDED = frozenset({"cost_of_transport"})
#: Keys whose rule changed to the one rule of `astrocpg.measures`, by the list they sit in:
#: a fault segment's ``speed_m_s`` is the body-frame speed (each tick's displacement on the
#: mean of its two headings; it used the tick's end heading).
CHANGED = {"fault_segments": frozenset({"speed_m_s"})}
#: Times that summary.json writes rounded to 6 decimals (`astrocpg.measures.tick_time`: no
#: float noise such as 25.000000001); the canonical form rounds them the same way, so a run
#: of the code from before the rounding and one from after it hash alike.
ROUNDED = frozenset({"t0_s", "t1_s", "duration_s", "measured_from_s"})
#: results.csv columns that say how long a trial took and where it ran.
TIMING = ("wall_s", "worker")


def _strip(x: Any, drop: frozenset[str] = frozenset()) -> Any:
    if isinstance(x, dict):
        return {k: round(v, 6) + 0.0 if k in ROUNDED and isinstance(v, float) else
                _strip(v, CHANGED.get(k, frozenset())) for k, v in x.items()
                if k not in VOLATILE and k not in ADDED and k not in drop}
    if isinstance(x, list):
        return [_strip(v, drop) for v in x]
    return x


def summary_hash(path: Path) -> str:
    s = _strip(json.loads(path.read_text()))
    return hashlib.sha256(json.dumps(s, sort_keys=True).encode()).hexdigest()


def file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def results_hash(path: Path) -> str:
    rows = list(csv.reader(io.StringIO(path.read_text())))
    keep = [i for i, c in enumerate(rows[0]) if c not in TIMING]
    text = "\n".join(",".join(r[i] for i in keep) for r in rows)
    return hashlib.sha256(text.encode()).hexdigest()


def _walk_schedule(seed: int, out: Path) -> None:
    from astrocpg.experiments.walk import walk

    walk("0:5,1:30,2.5:45", duration_s=4.0, seed=seed, progress=False).save(out)


def _walk_commands(seed: int, out: Path) -> None:
    from astrocpg.experiments.walk import walk

    walk(commands="0:rate=35,gait=tripod;1.5:gait=tetrapod,turn=0.5;3:direction=backward,turn=0",
         duration_s=4.5, seed=seed, progress=False).save(out)


def _walk_rough(seed: int, out: Path) -> None:
    from astrocpg.experiments.walk import walk

    walk("0:35", duration_s=3.0, seed=seed, terrain="rough:15", progress=False).save(out)


def _approach(seed: int, out: Path) -> None:
    from astrocpg.experiments.approach import approach

    approach(["0.25,0.15", "0.3,-0.1"], duration_s=5.0, seed=seed).save(out)


def _faults(seed: int, out: Path) -> None:
    from astrocpg.experiments.walk import walk

    walk("0:35", duration_s=4.0, seed=seed, progress=False,
         faults=["1:stuck:RM_coxa", "1.5:silence:F_C_LF", "2:dropout:sensory:0.5", "3:noise:sensory:10",
                 "3.5:limp:LH_tibia"]).save(out)


def _sweep(seed: int, out: Path) -> None:
    from astrocpg.experiments.sweep import sweep

    sweep(rates=[30.0, 40.0], trials=1, duration_s=2.0, seed=seed, processes=1, out=out / "study",
          progress=False).save(out)


CASES: dict[str, tuple[Callable[[int, Path], None], dict[str, Callable[[Path], str]]]] = {
    "walk_schedule": (_walk_schedule, {"ticks.csv": file_hash, "summary.json": summary_hash}),
    "walk_commands": (_walk_commands, {"ticks.csv": file_hash, "summary.json": summary_hash}),
    "walk_rough": (_walk_rough, {"ticks.csv": file_hash, "summary.json": summary_hash}),
    "approach": (_approach, {"ticks.csv": file_hash, "summary.json": summary_hash}),
    "faults": (_faults, {"ticks.csv": file_hash, "summary.json": summary_hash}),
    "sweep": (_sweep, {"results.csv": results_hash, "speeds.csv": file_hash, "summary.json": summary_hash}),
}


def case_hashes(case: str, seed: int, tmp: Path) -> dict[str, str]:
    run, files = CASES[case]
    out = tmp / f"{case}-{seed}"
    run(seed, out)
    return {name: h(out / name) for name, h in files.items()}


def cpu_class() -> str:
    """The CPU's vendor (``/proc/cpuinfo``'s vendor_id): what the recorded bytes were seen to
    depend on (see the module's docstring)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("vendor_id"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def recorded_hashes(case: str, seed: int) -> dict[str, str | None]:
    """This CPU class's record where it has one, else the main record (made on an Intel Xeon)."""
    own = json.loads(BY_CPU.read_text()).get(cpu_class(), {}) if BY_CPU.exists() else {}
    return own.get(case, {}).get(str(seed)) or json.loads(HASHES.read_text())[case][str(seed)]


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("case", list(CASES))
def test_the_loop_reproduces_the_recorded_runs(case: str, seed: int, tmp_path: Path) -> None:
    recorded = recorded_hashes(case, seed)
    got = case_hashes(case, seed, tmp_path)
    known = {name for name, h in recorded.items() if h is not None}
    assert {n: got[n] for n in known} == {n: recorded[n] for n in known}, f"CPU class {cpu_class()}"
    if known != set(got):
        pytest.skip(f"{', '.join(sorted(set(got) - known))}: not recorded for CPU class {cpu_class()}")


def test_the_hashes_see_a_changed_tick(tmp_path: Path) -> None:
    """The check can fail: one changed digit in ticks.csv changes its hash."""
    recorded = recorded_hashes("walk_schedule", 1)
    _walk_schedule(1, tmp_path / "w")
    p = tmp_path / "w" / "ticks.csv"
    assert file_hash(p) == recorded["ticks.csv"]
    text = p.read_text()
    i = text.index("\n1.00,") + 1
    p.write_text(text[:i] + "1.01" + text[i + 4:])
    assert file_hash(p) != recorded["ticks.csv"]


def record() -> None:
    import tempfile

    out: dict[str, dict[str, dict[str, str]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            out[case] = {str(s): case_hashes(case, s, Path(tmp)) for s in SEEDS}
            print(case, out[case], flush=True)
    HASHES.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")


def record_cpu() -> None:
    """This CPU class's own record: the cases whose hashes differ here from the main record."""
    import tempfile

    main = json.loads(HASHES.read_text())
    by_cpu = json.loads(BY_CPU.read_text()) if BY_CPU.exists() else {}
    own: dict[str, dict[str, dict[str, str]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            for s in SEEDS:
                h = case_hashes(case, s, Path(tmp))
                if h != main[case][str(s)]:
                    own.setdefault(case, {})[str(s)] = h
            print(case, sorted(own.get(case, {})), flush=True)
    by_cpu[cpu_class()] = own
    BY_CPU.write_text(json.dumps(by_cpu, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    if sys.argv[1:] == ["--record"]:
        record()
    elif sys.argv[1:] == ["--record-cpu"]:
        record_cpu()
    else:
        sys.exit("usage: python tests/test_loop_hashes.py --record | --record-cpu")
