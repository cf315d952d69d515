"""Running (or resuming) a study into a folder: study.json, results.csv, one executor."""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable

from ...errors import AstrocpgError
from .executors import DaskExecutor, LocalExecutor
from .spec import TIMING_COLUMNS, StudySpec, check_spec, code_fingerprint
from .store import ResultsFile, StudyResult, _parse_cell

#: The axes of a study (`StudySpec.axes`) -> the parameter of `astrocpg.sweep` (and its flag)
#: that sets each; any other axis is a ``param`` (``--param KEY=...``).
AXIS_PARAMS = {"rate_hz": "rates", "gait": "gait", "terrain": "terrain", "senses": "senses"}
#: A study's other fields -> the parameter that sets each, in the sweep's order.
FIELD_PARAMS = {"trials": "trials", "duration_s": "duration_s", "seed": "seed", "base_params": "params"}


#: What a study without the axis walks (the option not given): said instead of a value.
ABSENT_AXES = {"terrain": "flat ground", "gait": "the paper's network", "senses": "senses off"}


def _absent(name: str) -> str:
    """What a study without axis ``name`` walks: ``flat ground, no terrain column``."""
    if name in ABSENT_AXES:
        return f"{ABSENT_AXES[name]}, no {name} column"
    return f"no {name} column" if name in AXIS_PARAMS else "no swept parameter"


def _shown_axis(name: str, values: Any) -> str | None:
    """An axis as its option writes it (``20,30``; ``motor.coxa_delay=2,4``); None when absent."""
    if values is None:
        return None
    text = ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)
    return text if name in AXIS_PARAMS else f"{name}={text}"


def different_study(stored: Any, spec: StudySpec, folder: Path) -> AstrocpgError:
    """The refusal to resume ``folder``'s study with another one: as a tune's, it names the first
    parameter that differs, its value now and in the folder, and the others that differ."""
    tail = "resume it with its own values, or use a new folder (or delete its results.csv to start over)"
    mine = spec.to_dict()
    if not isinstance(stored, dict):
        return AstrocpgError(param="out", value=str(folder), reason=f"holds results of another study; {tail}")

    def axes(d: dict[str, Any]) -> dict[str, Any]:
        rows = d.get("axes")
        if not isinstance(rows, list):
            return {}
        return {a["name"]: a.get("values") for a in rows if isinstance(a, dict) and isinstance(a.get("name"), str)}

    old_axes, new_axes = axes(stored), axes(mine)
    differ: list[tuple[str, Any, str]] = []  # (parameter, value now (None: not shown), value in the folder)
    absent_now: dict[str, str] = {}  # parameter -> what this study walks without it (its value not given)
    for name in [*AXIS_PARAMS, *sorted((set(old_axes) | set(new_axes)) - set(AXIS_PARAMS))]:
        if old_axes.get(name) != new_axes.get(name):
            param, now = AXIS_PARAMS.get(name, "param"), _shown_axis(name, new_axes.get(name))
            if now is None:
                absent_now.setdefault(param, _absent(name))
            differ.append((param, now, _shown_axis(name, old_axes.get(name)) or f"none ({_absent(name)})"))
    for key, param in FIELD_PARAMS.items():
        if stored.get(key) != mine[key]:
            then = stored.get(key)
            if key == "base_params":  # (the set's values, not its name, are in the folder)
                differ.append((param, None, "the package's parameter set" if then is None else "another parameter set"))
            else:
                differ.append((param, mine[key], f"{then:g}" if isinstance(then, float) else str(then)))
    if not differ:  # the trial function or its columns: made by another kind (or version) of study
        return AstrocpgError(param="out", value=str(folder),
                             reason=f"holds results of another kind of study (its trials measure other columns); {tail}")
    (param, now, then), rest = differ[0], [p.removesuffix("_s") for p, _, _ in differ[1:]]
    rest = list(dict.fromkeys(r for r in rest if r != param))  # (two swept parameters: one --param)
    also = f"; {', '.join(rest)} {'differs' if len(rest) == 1 else 'differ'} too" if rest else ""
    reason = f"differs from the study in {str(folder)!r}, which has {then}{also}: {tail}"
    if now is None:  # (not given: what the study walks without it, in words; a parameter set: unnamed)
        return AstrocpgError(param=param,
                             reason=f"(not given: {absent_now[param]}) {reason}" if param in absent_now else reason)
    return AstrocpgError(param=param, value=now, reason=reason)


def run_study(spec: StudySpec, out: str | Path, executor: LocalExecutor | DaskExecutor | None = None,
              progress: bool = True, on_row: Callable[[list[str]], None] | None = None) -> StudyResult:
    """Run (or resume) ``spec`` into ``out/results.csv``; returns the finished study."""
    from ..outdir import prepare_outdir, write_json

    check_spec(spec)
    d = prepare_outdir(out)
    executor = executor or LocalExecutor(os.cpu_count() or 1)
    meta: dict[str, Any] = {"study": spec.to_dict(), "digest": spec.digest(), "code": code_fingerprint(),
            "header": list(spec.header), "timing_columns": list(TIMING_COLUMNS)}
    meta_path = d / "study.json"
    results = ResultsFile(d / "results.csv", spec)
    if meta_path.exists() and (d / "results.csv").exists():
        old = json.loads(meta_path.read_text())
        if old.get("digest") != meta["digest"]:
            raise different_study(old.get("study"), spec, d)
        codes = list(old.get("codes", []))
        if codes and codes[-1] != meta["code"]:
            print(f"study: warning: resuming {d / 'results.csv'} made by code {codes[-1]}, now {meta['code']}; "
                  "study.json lists both", file=sys.stderr)
        meta["codes"] = codes if codes and codes[-1] == meta["code"] else [*codes, meta["code"]]
        results.load()
    else:
        meta["codes"] = [meta["code"]]
    write_json(meta_path, meta)
    results.write_all()  # drops a row cut short by an interruption
    reused = len(results.rows)
    todo = [spec.payload(i) for i in range(spec.n_trials) if i not in results.rows]
    t0 = time.perf_counter()
    from tqdm import tqdm

    bar = tqdm(total=spec.n_trials, initial=reused, unit="trial", desc="study", disable=not progress)
    try:
        if todo:
            with executor:
                for r in executor.run(todo):
                    cells = results.append(r)
                    bar.update(1)
                    if on_row is not None:
                        on_row(cells)
    finally:
        bar.close()
    results.write_all()
    rows = [{c: _parse_cell(c, x) for c, x in zip(spec.header, results.rows[i])} for i in sorted(results.rows)]
    return StudyResult(spec=spec, rows=rows, executor=executor.description, wall_s=time.perf_counter() - t0,
                       trials_run=len(todo), trials_reused=reused)

