"""`astrocpg reproduce`: the paper's claims checked in one command, and a report.

Three roles, three modules: ``reproduce_parts.py`` measures (each part calls the
experiments' own functions), ``claims.py`` holds the paper's words and the rules that
judge the measurements, ``report.py`` renders report.html, report.md and claims.json.
This module runs the parts, caches them and judges the claims.

Each part keeps its files in ``DIR/parts/NAME/`` with ``part.json``, keyed by a hash of its
inputs, the parameter set and the code version: a second run with the same arguments
reuses the finished parts and reruns only what changed or is missing (Fig. 6 also resumes
inside its sweep, trial by trial). ``--quick`` runs fewer seeds and trials; the default
uses the paper's trial counts (Fig. 6: 7 rates x 10 trials x 60 s).

The command exits 1 when any claim fails (or a part fails), after writing the report.
Unlike the other experiments, this one writes as it goes (that is how it resumes);
`reproduce()` returns a result whose ``save(dir)`` writes the report files.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence

from ..errors import AstrocpgError
from .results import ExperimentResult

if TYPE_CHECKING:
    from .reproduce_parts import Context, Part

PAPER = "Polykretis, Tang and Michmizos, An astrocyte-modulated neuromorphic central pattern generator " \
        "for hexapod robot locomotion on Intel's Loihi (ICONS 2020)"
#: Exit status when a claim fails (the report is still written).
EXIT_CLAIM_FAILS = 1


def part_key(part: "Part", inputs: dict[str, Any], params: Any) -> str:
    import hashlib
    import json

    from .study import code_fingerprint

    blob = json.dumps({"part": part.name, "inputs": inputs, "params": params.to_dict(), "code": code_fingerprint()},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def not_run(part: "Part", reason: str, log: Callable[[str], None]) -> dict[str, Any]:
    """The report's entry of a part left out on purpose (its claims: "not run", with the reason)."""
    log(f"{part.figure}: not run ({reason})")
    return {"name": part.name, "figure": part.figure, "title": part.title, "dir": f"parts/{part.name}",
            "measurements": {}, "images": [], "seeds": [], "status": "not run", "reason": reason, "run_s": 0.0}


def run_part(part: "Part", root: Path, ctx: "Context", log: Callable[[str], None]) -> dict[str, Any]:
    """Run one part, or reuse its cached result; returns the report's entry for it."""
    import json
    import shutil
    import time

    from .claims import BY_PART, judge

    d = root / "parts" / part.name
    entry: dict[str, Any] = {"name": part.name, "figure": part.figure, "title": part.title,
                             "dir": f"parts/{part.name}", "measurements": {}, "images": [], "seeds": []}
    reason = part.unavailable()
    if reason:
        return not_run(part, reason, log)
    inputs = {**part.inputs(ctx.quick), **{k: getattr(ctx, k) for k in part.uses}}
    key = part_key(part, inputs, ctx.params)
    cache = d / "part.json"
    if cache.is_file():
        try:
            old = json.loads(cache.read_text())
        except ValueError:
            old = {}
        if old.get("key") == key and all((d / im["file"]).is_file() for im in old["result"].get("images", [])):
            log(f"{part.figure}: reused ({old['run_s']:.1f} s when it ran)")
            return {**entry, **old["result"], "status": "reused", "run_s": old["run_s"], "inputs": _brief(inputs)}
    # A part started with other inputs or code is started afresh (a part interrupted with the same
    # key keeps what it had: Fig. 6's sweep resumes trial by trial).
    started = d / "key"
    if d.exists() and (not started.is_file() or started.read_text().strip() != key):
        shutil.rmtree(d)
    d.mkdir(parents=True, exist_ok=True)
    started.write_text(key + "\n")
    log(f"{part.figure}: running {part.title} ...")
    t0 = time.perf_counter()
    try:
        result = part.measure(inputs, d, ctx)
    except Exception as e:  # a part that fails is reported (its claims fail), the others still run
        run_s = time.perf_counter() - t0
        reason = f"{type(e).__name__}: " + " ".join(str(e).split())  # one line in the report and the log
        log(f"{part.figure}: failed after {run_s:.1f} s: {reason}")
        return {**entry, "status": "failed", "reason": reason, "run_s": run_s, "inputs": _brief(inputs)}
    run_s = time.perf_counter() - t0
    cache.write_text(json.dumps({"key": key, "inputs": inputs, "run_s": run_s, "result": result}, indent=2,
                                allow_nan=False) + "\n")
    done = {**entry, **result, "status": "ran", "run_s": run_s, "inputs": _brief(inputs)}
    rows = [judge(c, done) for c in BY_PART.get(part.name, ())]
    held = sum(1 for r in rows if r["holds"])
    log(f"{part.figure}: done in {run_s:.1f} s, {held} of {sum(1 for r in rows if r['kind'] == 'claim')} "
        "claims hold")
    return done


def _brief(inputs: dict[str, Any]) -> dict[str, Any]:
    """The inputs worth a line in the report (long seed lists are shown as a count)."""
    out: dict[str, Any] = {}
    for k, v in inputs.items():
        if k in ("seeds", "noise_seeds") and isinstance(v, list) and len(v) > 6:
            out[k] = f"{len(v)} seeds ({v[0]}-{v[-1]})"
        else:
            out[k] = v
    return out


def versions() -> dict[str, str]:
    import importlib
    import platform

    from ..version import __version__
    from .study import code_fingerprint

    out = {"astrocpg": __version__, "code": code_fingerprint(), "python": platform.python_version()}
    for mod in ("numpy", "numba", "mujoco", "matplotlib", "dask", "distributed", "tqdm"):
        try:
            out[mod] = str(importlib.import_module(mod).__version__)
        except Exception:  # not installed: say so
            out[mod] = "not installed"
    rev = source_revision(Path(__file__).resolve().parents[1])
    if rev is not None:
        out["git"] = rev
    return out


def source_revision(package: Path) -> str | None:
    """The git commit of the source tree that ``package`` (the astrocpg folder) runs from:
    only a checkout's ``src/astrocpg`` has one. An installed package (site-packages) has none,
    even when its environment lies inside some other git repository (a project's .venv):
    that repository's commit is not this code's."""
    import subprocess

    root = package.parents[1]
    if package.parent.name != "src" or not (root / "pyproject.toml").is_file():
        return None
    try:
        top = subprocess.run(["git", "-C", str(root), "rev-parse", "--show-toplevel", "--short", "HEAD"],
                             capture_output=True, text=True, timeout=10)
        lines = top.stdout.split()
        if top.returncode != 0 or len(lines) != 2 or Path(lines[0]).resolve() != root.resolve():
            return None
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return lines[1] + (" (with local changes)" if dirty else "")


def machine() -> dict[str, str]:
    import os
    import platform

    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = ""
    try:
        kb = int(next(x for x in Path("/proc/meminfo").read_text().splitlines() if x.startswith("MemTotal")).split()[1])
        mem = f"{kb / 2**20:.1f} GiB"
    except (OSError, StopIteration, ValueError):
        pass
    return {"platform": platform.platform(), "cpu": cpu, "cores": str(os.cpu_count()), "memory": mem,
            "hostname": platform.node()}


@dataclass(kw_only=True)
class ReproduceResult(ExperimentResult):
    """The report (``summary``); ``save(dir)`` writes report.html, report.md and claims.json."""

    root: Path
    files = ("report.html", "report.md", "claims.json")

    def write_files(self, outdir: Path) -> None:
        import shutil

        from .report import write_report

        if outdir.resolve() != self.root.resolve():
            dst = outdir / "parts"
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(self.root / "parts", dst)
        write_report(self.summary, outdir)

    @property
    def claims(self) -> list[dict[str, Any]]:
        """Every row, judged (claims.json's ``claims``)."""
        return list(self.summary["claims"])

    @property
    def failed(self) -> list[dict[str, Any]]:
        """The rows whose rule does not hold (or whose part failed)."""
        return [c for c in self.summary["claims"] if c["status"] == "fails"]

    @property
    def exit_status(self) -> int:
        """0 when no claim fails, EXIT_CLAIM_FAILS otherwise."""
        return EXIT_CLAIM_FAILS if self.failed else 0


def part_names() -> tuple[str, ...]:
    from .reproduce_parts import PARTS

    return tuple(p.name for p in PARTS)


def check_parts(parts: Any, shown: Any = None) -> None:
    """``parts``: a list of distinct part names; an error shows ``shown`` (the command line's
    text as typed, ``nope,fig3``) or else the list as given."""
    value = parts if shown is None else shown
    if isinstance(parts, str) or not isinstance(parts, (list, tuple)) or not all(isinstance(x, str) for x in parts):
        raise AstrocpgError(param="parts", value=value, who="reproduce",
                            reason=f"must be a list of part names ({', '.join(part_names())})")
    unknown = [x for x in parts if x not in part_names()]
    if unknown or not parts:
        raise AstrocpgError(param="parts", value=value, who="reproduce",
                            reason=(f"names no part {unknown[0]!r}" if unknown else "names no part")
                            + f" (the parts: {', '.join(part_names())})")
    twice = [x for i, x in enumerate(parts) if x in parts[:i]]
    if twice:
        raise AstrocpgError(param="parts", value=value, who="reproduce", reason=f"names {twice[0]} twice")


def reproduce(out: str | Path, *, quick: bool = False, params: Any = None, parts: Sequence[str] | None = None,
              processes: int | None = None, workers: int | None = None, scheduler: str | None = None,
              log: Callable[[str], None] | None = None, command: str = "", senses: str = "on") -> ReproduceResult:
    """Run (or reuse) every part into ``out/parts`` and judge every claim; returns the report
    (``save(out)`` writes it). ``processes`` / ``workers`` / ``scheduler``: where Fig. 6's
    trials run (as for `astrocpg.sweep`). ``senses``: the reflexes the senses row compares
    with senses off (``on``, ``all`` or a list; ``off``: the row is not run); the paper's
    rows always run the paper's network, senses off."""
    import time
    from datetime import datetime, timezone

    from .outdir import prepare_outdir
    from .reproduce_parts import PARTS, Context
    from .results import resolve_params

    if not isinstance(quick, bool):
        raise AstrocpgError(param="quick", value=quick, reason="must be True or False", who="reproduce")
    if log is not None and not callable(log):
        raise AstrocpgError(param="log", value=log, reason="must be a function of one string, or None", who="reproduce")
    if not isinstance(command, str):
        raise AstrocpgError(param="command", value=command, reason="must be a string", who="reproduce")
    if parts is not None:
        check_parts(parts)
    from ..cpg.senses import SensesConfig

    sense_cfg = str(SensesConfig.parse(senses))
    from .claims import BEYOND, PAPER as PAPER_TABLE, counts, judge_all  # heavy: after the light checks
    from .study import make_executor

    p = resolve_params(params)
    executor = make_executor(processes, workers, scheduler)  # checks the three before anything runs
    chosen = PARTS if parts is None else tuple(x for x in PARTS if x.name in parts)
    root = prepare_outdir(out)
    ctx = Context(params=p, quick=quick, processes=processes, workers=workers, scheduler=scheduler,
                  senses=sense_cfg)
    say = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    entries = [not_run(part, "--senses off: nothing to compare with senses off", say)
               if part.name == "senses" and sense_cfg == "off" else run_part(part, root, ctx, say) for part in chosen]
    rows = judge_all(entries)
    report = {
        "title": "astrocpg reproduces the paper",
        "subtitle": PAPER,
        "created_utc": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "command": command or f"astrocpg reproduce --out {out}" + (" --quick" if quick else ""),
        "quick": quick,
        "total_s": time.perf_counter() - t0,
        "parts": entries,
        "claims": rows,
        "counts": {PAPER_TABLE: counts(rows, PAPER_TABLE), BEYOND: counts(rows, BEYOND)},
        "params": {"version": p.version, "values": {k: v for k, v in p.items()}},
        "versions": versions(),
        "machine": machine(),
        "executor": executor.description,
    }
    return ReproduceResult(summary=report, root=root)


# -- command line ------------------------------------------------------------------------------------

def _cmd(a: argparse.Namespace) -> int:
    """`astrocpg reproduce` (its parser is in experiments/commands.py): run, save the report, print the
    counts; the exit status is 1 when a claim fails."""
    parts = [x.strip() for x in a.parts.split(",")] if a.parts is not None else None  # "" names no part: refused
    if parts is not None:
        check_parts(parts, shown=a.parts)
    command = " ".join(["astrocpg reproduce", "--out", str(a.out)] + (["--quick"] if a.quick else [])
                       + ([f"--workers {a.workers}"] if a.workers is not None else [])
                       + ([f"--scheduler {a.scheduler}"] if a.scheduler else [])
                       + ([f"--params {a.params}"] if a.params else []) + ([f"--parts {a.parts}"] if a.parts else [])
                       + ([f"--senses {a.senses}"] if a.senses != "on" else []))
    res = reproduce(a.out, quick=a.quick, params=a.params, parts=parts, workers=a.workers, scheduler=a.scheduler,
                    command=command, senses=a.senses)
    res.save(a.out)
    from .claims import BEYOND, PAPER as PAPER_TABLE

    c = res.summary["counts"]
    for table, name in ((PAPER_TABLE, "the paper's claims"), (BEYOND, "beyond the paper")):
        n = c[table]
        if n["claims"] or n["estimates"]:
            print(f"{name}: {n['hold']} of {n['claims']} hold" + (f", {n['fail']} fail" if n["fail"] else "")
                  + (f", {n['not_run']} not run" if n["not_run"] else "")
                  + (f" ({n['estimates']} estimate, not a claim)" if n["estimates"] else ""))
    for r in res.failed:
        print(f"  fails: {r['figure']} ({r['id']}): {r['rule']}; measured: {r['measured']}")
    print(f"report in {Path(a.out) / 'report.html'}")
    if parts is not None:  # a report of a few parts, in a folder that holds more of them
        held = sorted(d.name for d in (Path(a.out) / "parts").glob("*/") if d.name not in parts)
        if held:
            print(f"note: the report covers {', '.join(parts)}; {str(Path(a.out) / 'parts')!r} also holds "
                  f"{', '.join(held)}: without --parts the report covers every part (reusing those run "
                  "with the same settings)", file=sys.stderr)
    return res.exit_status
