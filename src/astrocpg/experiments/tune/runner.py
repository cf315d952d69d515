"""`astrocpg.tune()`: an Optuna study over dotted parameters, its trials on local processes or Dask.

The loop is Optuna's ask-and-tell, in batches: ``batch`` trials are asked, run in parallel
on the executor, and told in trial-number order once all are back. The sampler is made
afresh for each trial with a seed drawn from the study's seed and the trial's number, and
every walk's seed comes from the study's SeedSequence by trial and walk number; so a
tune's trials depend only on its definition, not on the executor, the order in which
trials finish, or an interruption.

Every trial is kept in an Optuna RDB storage (``sqlite:///OUT/tune.db`` by default; any
SQLAlchemy URL, ``postgresql://`` included). The study's user attributes hold its
definition, a digest of it (a resume must be of the same tune), the search space and the
code fingerprint of every run. A killed tune resumes: its trials left running are run
again with the parameters they were asked with, then the tune goes on.
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence

from ...errors import AstrocpgError
from ...lazy import lazy_module
from ..results import counted
from .objectives import CONSTRAINTS, OBJECTIVES, objective_info, split_objective
from .space import check_space, current_value, params_from_dict, parse_dim
from .spec import NSGA2_POPULATION, SAMPLERS, STORE_FILE, TPE_STARTUP, TuneSpec

__all__ = ["NSGA2_POPULATION", "SAMPLERS", "STORE_FILE", "TPE_STARTUP", "TuneResult", "TuneSpec", "make_spec", "tune"]


if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: checking a tune's words needs none (the CLI's argument errors)
    np = lazy_module("numpy")


def require(module: str, what: str) -> None:
    """A module of the tune extra, or one line naming it and the pip command."""
    from ...extras import require_extra

    require_extra(module, "tune", what)


def _names(text: str | Sequence[str], known: Sequence[str], param: str) -> tuple[str, ...]:
    """Distinct names of ``known``, written as the docs write them (the one case rule:
    `astrocpg.checks.case_hint`); ``none`` for no constraint."""
    from ...checks import case_hint

    items = [t.strip() for t in text.split(",")] if isinstance(text, str) else [str(t).strip() for t in text]
    if isinstance(text, str) and text.strip() == "none" and param == "constraint":
        return ()
    bad = [t for t in items if t not in known]
    if not items or bad or len(set(items)) != len(items):
        extra = ", or none" if param == "constraint" else ""
        hint = case_hint(bad[0], [*known, "none"] if extra else known) if bad else ""
        raise AstrocpgError(param=param, value=text, reason=f"must name distinct ones of {', '.join(known)}{extra}"
                                                            f"{hint}")
    return tuple(items)


def make_spec(*, param: Sequence[str], objective: str | Sequence[str] = "speed",
              constraint: str | Sequence[str] = ",".join(CONSTRAINTS), rates: Any = "50",
              terrain: str | Sequence[str] | None = None, gait: str | Sequence[str] | None = None, seeds: int = 2,
              duration_s: float = 20.0, heading_deg: float = 0.0, sampler: str | None = None, batch: int = 2,
              population: int = NSGA2_POPULATION, seed: int = 1, params: Any = None) -> TuneSpec:
    """A checked TuneSpec from the user's words (every check before anything runs)."""
    from ...checks import (MAX_BATCH, MAX_POPULATION, MAX_TUNE_SEEDS, MIN_POPULATION, case_hint, check_count,
                           check_duration, check_seed)
    from ...cpg.params import TICK_S
    from ..results import resolve_params
    from ..grid import parse_gaits, parse_rates, parse_terrains

    require("optuna", "Optuna")
    if isinstance(param, str):
        raise AstrocpgError(param="param", value=param, reason="must be a list of KEY=LO:HI strings, not one string")
    base = resolve_params(params)
    from ..grid import check_read

    # (before the keys are looked up in the set: a set without [senses] would name that instead)
    check_read([(t, t.partition("=")[0].strip()) for t in param if isinstance(t, str)], senses=False,
               gaits=bool(parse_gaits(gait)), gaits_hint="add --gait tripod, or another gait",
               senses_hint="a tune has no senses; sweep --senses off,on --param, or benchmarks/senses.py "
                           "--senses-set, measures them")
    dims = [parse_dim(t, base) for t in param]
    check_space(dims)
    tokens = [t.strip() for t in objective.split(",")] if isinstance(objective, str) else \
        [str(t).strip() for t in objective]
    rate_list = tuple(float(r) for r in parse_rates(rates))
    for t in tokens:
        try:
            name, at = split_objective(t)
        except ValueError:
            name, at = "", None
        if name in OBJECTIVES and at is not None and at not in rate_list:
            raise AstrocpgError(param="objective", value=objective,
                                reason=f"names {t}, but {at:g} Hz is not one of the trial's rates "
                                       f"({', '.join(f'{r:g}' for r in rate_list)} Hz): add {at:g} to --rates")
        if name not in OBJECTIVES:
            # names as the docs write them (the one case rule): SPEED is refused, naming speed
            raise AstrocpgError(param="objective", value=objective,
                                reason=f"must name distinct ones of {', '.join(OBJECTIVES)}, each optionally "
                                       f"@RATE with RATE one of the trial's rates "
                                       f"({', '.join(f'{r:g}' for r in rate_list)} Hz){case_hint(name, OBJECTIVES)}")
    if not tokens or len(set(tokens)) != len(tokens):
        twice = [t for i, t in enumerate(tokens) if t in tokens[:i]]
        raise AstrocpgError(param="objective", value=objective,
                            reason=f"names {twice[0]} twice" if twice else "must name distinct objectives")
    objectives = tuple(f"{split_objective(t)[0]}@{split_objective(t)[1]:g}" if "@" in t else t for t in tokens)
    constraints = _names(constraint, list(CONSTRAINTS), "constraint")
    kind = sampler if sampler is not None else ("nsga2" if len(objectives) > 1 else "tpe")
    if kind not in SAMPLERS:
        raise AstrocpgError(param="sampler", value=sampler,
                            reason=f"must be one of {', '.join(SAMPLERS)}{case_hint(kind, SAMPLERS)}")
    if kind == "cmaes":
        require("cmaes", "the cmaes package (Optuna's CMA-ES)")
    if kind == "cmaes" and len(objectives) > 1:
        raise AstrocpgError(param="sampler", value=kind, reason="optimises one objective; "
                                                               "several objectives take nsga2 or tpe")
    heading = float(heading_deg)
    if not math.isfinite(heading):
        raise AstrocpgError(param="heading", value=heading_deg, reason="must be a finite angle in degrees")
    return TuneSpec(
        space=tuple(dims), objectives=objectives, constraints=constraints,
        rates_hz=rate_list,
        terrains=parse_terrains(terrain) or ("flat",), gaits=parse_gaits(gait),
        seeds=check_count(seeds, "seeds", 1, MAX_TUNE_SEEDS),
        duration_s=check_duration(duration_s, min_s=TICK_S, who="tune"),
        heading_deg=heading, sampler=kind, batch=check_count(batch, "batch", 1, MAX_BATCH),
        population=check_count(population, "population", MIN_POPULATION, MAX_POPULATION), seed=check_seed(seed),
        base_params=None if params is None else base.to_dict(),
    )


# -- the sampler, the store -------------------------------------------------------------------

#: A tune's fields (`TuneSpec.to_dict`) -> the parameter of `tune` that sets each.
SPEC_PARAMS = {"space": "param", "objectives": "objective", "constraints": "constraint", "rates_hz": "rates",
               "terrains": "terrain", "gaits": "gait", "seeds": "seeds", "duration_s": "duration_s",
               "heading_deg": "heading", "sampler": "sampler", "batch": "batch", "population": "population",
               "seed": "seed", "base_params": "params"}


def _shown(key: str, value: Any) -> str:
    """A tune's field as the options write it (``motor.coxa_delay=2:6``, ``flat,rough:15``)."""
    if key == "space":
        from .space import Dim

        return ",".join(str(Dim.from_dict(d)) if isinstance(d, dict) else str(d) for d in value or [])
    if key == "base_params":
        return "the package's parameter set" if value is None else "another parameter set"
    if value is None:
        return "none"
    if isinstance(value, (list, tuple)):
        return ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) or "none"
    return f"{value:g}" if isinstance(value, float) else str(value)


def different_tune(stored: Any, spec: TuneSpec, study_name: str, url: str) -> AstrocpgError:
    """The error for a store whose study of this name tunes something else: it names the first
    option that differs, its value now and in the store, and the others that differ (the
    study's name is named only when nothing the options set differs)."""
    mine = spec.to_dict()
    differ = [k for k in SPEC_PARAMS if isinstance(stored, dict) and k in stored and stored[k] != mine[k]]
    if not differ:
        return AstrocpgError(param="study_name", value=study_name,
                             reason=f"is a different tune in {url} (made by another version of the tune); "
                                    "use a new study name or output folder")
    first, now = differ[0], mine[differ[0]]
    named = [SPEC_PARAMS[k].removesuffix("_s") for k in differ[1:]]  # as the options are named
    also = f"; {', '.join(named)} {'differs' if len(named) == 1 else 'differ'} too" if named else ""
    then = _shown(first, stored[first])
    tail = f"{also}: resume it with its own values, or give a new study name or output folder"
    if first == "base_params":  # (the set's values, not its name, are in the store)
        return AstrocpgError(param="params", reason=f"differs from study {study_name!r} in {url}, which tunes "
                                                    f"{then}{tail}")
    return AstrocpgError(param=SPEC_PARAMS[first], value=now if isinstance(now, (int, float)) else _shown(first, now),
                         reason=f"differs from study {study_name!r} in {url}, which has {then}{tail}")

def _constraints_of(trial: Any) -> list[float]:
    """The trial's constraints, each <= 0 when met (recorded on the trial, in the tune's order, before it is told)."""
    return [float(c) for c in trial.user_attrs.get("constraint_values", [])]


def make_sampler(spec: TuneSpec, number: int, base: Any) -> Any:
    """The sampler that asks trial ``number`` (seeded from the study's seed and that number)."""
    import optuna

    s = int(np.random.SeedSequence(spec.seed, spawn_key=(2**31 - 1, number)).generate_state(1)[0])
    if spec.sampler == "tpe":
        return optuna.samplers.TPESampler(seed=s, n_startup_trials=TPE_STARTUP, multivariate=True)
    if spec.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(seed=s, population_size=spec.population)
    x0 = {d.key: d.clip(current_value(base, d.key)) for d in spec.space}
    with warnings.catch_warnings():  # x0 is deprecated for Optuna 6, which the tune extra excludes
        warnings.filterwarnings("ignore", message=".*`x0`", category=FutureWarning)
        return optuna.samplers.CmaEsSampler(seed=s, x0=x0, n_startup_trials=0, warn_independent_sampling=False)


def default_storage(out: Path) -> str:
    """``sqlite:///OUT/tune.db``, OUT as given (relative to the current folder if it was). The URL's
    own characters are escaped (SQLAlchemy reads ``%xx``, ``?`` and ``#`` as the URL's, not the
    file name's): the store is OUT's ``tune.db`` whatever OUT is called (``tune%20x``, ``a?b``)."""
    path = (out / STORE_FILE).as_posix()
    return "sqlite:///" + path.replace("%", "%25").replace("?", "%3F").replace("#", "%23")


def check_storage_url(url: Any) -> None:
    if not isinstance(url, str) or "://" not in url:
        raise AstrocpgError(param="storage", value=url, reason="must be a database URL, e.g. sqlite:///tune.db "
                                                               "or postgresql://user@host/db")


#: Database drivers (SQLAlchemy's names) -> the module each imports and the pip command that installs it.
DRIVERS: dict[str, tuple[str, str]] = {
    "psycopg": ("psycopg", "pip install 'psycopg[binary]'"),
    "psycopg2": ("psycopg2", "pip install psycopg2-binary"),
    "pg8000": ("pg8000", "pip install pg8000"),
    "asyncpg": ("asyncpg", "pip install asyncpg"),
    "mysqldb": ("MySQLdb", "pip install mysqlclient"),
    "pymysql": ("pymysql", "pip install PyMySQL"),
    "mysqlconnector": ("mysql.connector", "pip install mysql-connector-python"),
    "oracledb": ("oracledb", "pip install oracledb"),
    "pyodbc": ("pyodbc", "pip install pyodbc"),
}


def check_driver(url: str) -> None:
    """The database driver ``url`` names (or its dialect's default: ``postgresql://`` is
    psycopg) is installed, or one line naming it and the pip command that installs it."""
    import importlib.util

    from sqlalchemy.engine import make_url

    try:
        driver = make_url(url).get_dialect().driver
    except Exception:  # an unknown dialect or a malformed URL: opening it says so
        return
    if driver not in DRIVERS:  # sqlite's is Python's own; another: opening it says what it lacks
        return
    module, command = DRIVERS[driver]
    try:
        found = importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise AstrocpgError(param="storage", value=url,
                            reason=f"needs the database driver {module!r}, which is not installed: {command}")


def _sqlite_folder(url: str) -> Path | None:
    """A SQLite URL's database file must be a file (an in-memory database would lose the tune,
    which resumes from its store): AstrocpgError naming ``storage`` otherwise. Its folder, made if
    missing, is returned if this made it (else None)."""
    from sqlalchemy.engine import make_url

    try:
        u = make_url(url)
    except Exception:  # a malformed URL: opening it says so
        return None
    if u.get_backend_name() != "sqlite":
        return None
    db = u.database or ""
    if db in ("", ":memory:") or (db.startswith("file:") and "mode=memory" in db) \
            or u.query.get("mode") == "memory":
        raise AstrocpgError(param="storage", value=url,
                            reason="names no database file (an in-memory store keeps nothing to resume "
                                   "from): give one, e.g. sqlite:///tune.db")
    if db.startswith("file:"):  # a URI filename (?uri=true): SQLite reads it, its folder is the user's
        return None
    folder = Path(db).parent
    if folder.is_dir():
        return None
    if folder.exists():
        raise AstrocpgError(param="storage", value=url, reason=f"needs {str(folder)!r} to be a folder, and it is a file")
    from ...checks import nearest_existing

    nearest_existing(Path(db), "storage", "database file", shown=url)
    missing = folder
    while not missing.parent.exists():
        missing = missing.parent
    try:
        folder.mkdir(parents=True)
    except OSError as e:
        raise AstrocpgError(param="storage", value=url,
                            reason=f"cannot make the folder {str(folder)!r}: {e.strerror or e}") from None
    return missing


def open_storage(url: str) -> Any:
    """An Optuna RDB storage; AstrocpgError naming ``storage`` if it cannot be opened (a
    missing database driver: the pip command that installs it). A SQLite file's missing
    folder is made (and removed again if the store cannot be opened)."""
    import optuna

    check_storage_url(url)
    check_driver(url)
    made = _sqlite_folder(url)
    try:
        return optuna.storages.RDBStorage(url, heartbeat_interval=None)
    except Exception as e:
        if made is not None:
            import shutil

            shutil.rmtree(made, ignore_errors=True)
        raise AstrocpgError(param="storage", value=url, reason=f"cannot be opened: {str(e).splitlines()[0]}") from None


# -- the result -----------------------------------------------------------------------------------

@dataclass
class TuneResult:
    """A finished tune: its definition, the Optuna study, the chosen trials and the files written."""

    spec: TuneSpec
    study: Any
    name: str
    storage: str
    executor: str = ""
    wall_s: float = 0.0
    trials_run: int = 0
    trials_reused: int = 0
    files: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> list[Any]:
        import optuna

        return [t for t in self.study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
                if all(c <= 0 for c in _constraints_of(t))]

    @property
    def best(self) -> list[Any]:
        """The best feasible trial (one objective) or the feasible Pareto set (several), by trial number."""
        trials = self.feasible
        if not trials:
            return []
        if len(self.spec.objectives) == 1:
            sign = 1.0 if self.spec.directions[0] == "maximize" else -1.0
            return [max(trials, key=lambda t: (sign * t.values[0], -t.number))]
        signs = np.array([1.0 if d == "maximize" else -1.0 for d in self.spec.directions])
        vals = np.array([t.values for t in trials]) * signs
        front = []
        for i, t in enumerate(trials):
            dominated = np.any(np.all(vals >= vals[i], axis=1) & np.any(vals > vals[i], axis=1))
            if not dominated:
                front.append(t)
        return sorted(front, key=lambda t: t.number)

    @property
    def summary(self) -> dict[str, Any]:
        import optuna

        trials = self.study.get_trials(deepcopy=False)
        done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
        return {
            "study": self.name,
            "storage": self.storage,
            "tune": self.spec.to_dict(),
            "digest": self.spec.digest(),
            "search_space": [str(d) for d in self.spec.space],
            "objectives": {o: {"direction": objective_info(o)[0], "unit": objective_info(o)[1], "is": objective_info(o)[2]}
                           for o in self.spec.objectives},
            "constraints": {c: CONSTRAINTS[c] for c in self.spec.constraints},
            "seeds": "walk j of trial t: numpy.random.SeedSequence(seed, spawn_key=(t, j)) "
                     "(each trial's user attributes list them)",
            "trials_total": len(trials),
            "trials_complete": len(done),
            "trials_feasible": len(self.feasible),
            "trials_run": self.trials_run,
            "trials_reused": self.trials_reused,
            "walks_per_trial": self.spec.walks_per_trial(),
            "executor": self.executor,
            "wall_s": round(self.wall_s, 3),
            "codes": self.study.user_attrs.get("codes", []),
            "best": [{"trial": t.number, "values": dict(zip(self.spec.objectives, t.values)), "params": t.params,
                      "constraints": dict(zip(self.spec.constraints, _constraints_of(t)))} for t in self.best],
            "files": self.files,
        }

    def save(self, out: str | Path, command: str | None = None) -> dict[str, Any]:
        """The best set(s) as parameter files, the report and summary.json in ``out``."""
        from ..outdir import write_json
        from .report import write_report, write_sets

        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        self.files = {"sets": write_sets(self, d, command), **write_report(self, d)}
        write_json(d / "summary.json", self.summary)
        self.files["summary"] = "summary.json"
        return self.files


# -- running ------------------------------------------------------------------------------------------

def _record(study: Any, number: int, spec: TuneSpec, result: dict[str, Any], wall_s: float, worker: str) -> Any:
    """Store one finished trial's figures and constraints on it; returns its objective values or None."""
    import optuna

    trial_id = study._storage.get_trial_id_from_study_id_trial_number(study._study_id, number)
    measured = result["measured"]
    values = [measured["objectives"][o] for o in spec.objectives]
    cons = [float(measured["constraints"][c]) for c in spec.constraints]
    attrs = {"constraint_values": cons, "constraints": measured["constraints"], "walks": measured["walks"],
             "chip_seeds": measured["chip_seeds"], "wall_s": round(wall_s, 3), "worker": worker,
             "seeds": [w["seed"] for w in measured["walks"]]}
    for k, v in attrs.items():
        study._storage.set_trial_user_attr(trial_id, k, json.loads(json.dumps(v, default=float)))
    trial = optuna.trial.Trial(study, trial_id)
    already = study._storage.get_trial_system_attrs(trial_id)
    for name, c in zip(spec.constraints, cons):
        # Optuna's constraints: TPE and NSGA-II prefer trials that meet them. A trial run again after a
        # run was stopped while it recorded this one has some set already: Optuna keeps a set one (and
        # warns), so those are written over with this run's values.
        key = f"constraints:{name}"
        if key in already:
            study._storage.set_trial_system_attr(trial_id, key, c)
        else:
            trial.set_constraint(name, c)
    if any(v is None or not np.isfinite(v) for v in values):
        return None  # e.g. a cost of transport of a robot that stood: the trial fails, its figures kept
    return [float(v) for v in values]


def tune(*, param: Sequence[str], trials: int = 40, out: str | Path = "results/tune", storage: str | None = None,
         study_name: str = "astrocpg-tune", processes: int | None = None, workers: int | None = None,
         scheduler: str | None = None, progress: bool = True, spec: TuneSpec | None = None,
         log: Callable[[str], None] | None = None, **spec_words: Any) -> TuneResult:
    """Run (or resume) a tune of ``trials`` trials in total; returns the finished tune (not yet saved).

    ``param``: ``"KEY=LO:HI[:log]"`` strings; the other words (``objective``, ``constraint``,
    ``rates``, ``terrain``, ``gait``, ``seeds``, ``duration_s``, ``heading_deg``, ``sampler``,
    ``batch``, ``population``, ``seed``, ``params``) define the trials (`make_spec`).
    ``processes`` / ``workers`` / ``scheduler``: where trials run (at most one).
    """
    import logging

    from ...checks import MAX_TRIALS, check_count
    from ..grid import check_placement, check_planned

    require("optuna", "Optuna")
    # every check of the user's words first, while nothing heavy is imported (the command
    # line's argument errors are answered at once)
    spec = spec or make_spec(param=param, **spec_words)
    trials = check_count(trials, "trials", 1, MAX_TRIALS)
    check_planned(spec.walks_per_trial(), trials, "walks per trial")
    if not isinstance(study_name, str) or not study_name.strip():
        raise AstrocpgError(param="study_name", value=study_name, reason="must be a non-empty name")
    check_placement(processes, workers, scheduler)
    if storage is not None:
        check_storage_url(storage)

    import optuna

    from ..outdir import prepare_outdir
    from ..study import code_fingerprint, make_executor
    from ..study.executors import LocalExecutor

    executor = make_executor(processes, workers, scheduler, who="tune()")
    if isinstance(executor, LocalExecutor):
        executor = LocalExecutor(executor.processes, keep_pool=True)
    say = log or (lambda m: print(m, file=sys.stderr, flush=True))
    created = not Path(out).exists()
    d = prepare_outdir(out)
    url = storage or default_storage(d)
    try:
        store = open_storage(url)
    except AstrocpgError:
        if created:  # a refused store leaves no output folder behind
            try:
                d.rmdir()
            except OSError:
                pass
        raise
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    logging.getLogger("optuna").setLevel(logging.WARNING)
    from ..results import resolve_params

    base = resolve_params(None if spec.base_params is None else params_from_dict(spec.base_params))
    code = code_fingerprint()
    study = optuna.create_study(storage=store, study_name=study_name, directions=spec.directions,
                                load_if_exists=True, sampler=make_sampler(spec, 0, base))
    attrs = study.user_attrs
    if "digest" in attrs:
        if attrs["digest"] != spec.digest():
            raise different_tune(attrs.get("tune"), spec, study_name, url)
        codes = list(attrs.get("codes", []))
        if codes and codes[-1] != code:
            say(f"tune: warning: resuming study {study_name!r} made by code {codes[-1]}, now {code}; "
                "the store lists both")
            study.set_user_attr("codes", [*codes, code])
    else:
        if not study.get_trials(deepcopy=False):
            # Trial 0: the base set itself (where inside the space), a baseline in the history.
            study.enqueue_trial({dm.key: dm.clip(current_value(base, dm.key)) for dm in spec.space})
        study.set_user_attr("tune", spec.to_dict())
        study.set_user_attr("search_space", [str(d) for d in spec.space])
        study.set_user_attr("codes", [code])
        study.set_user_attr("objectives", list(spec.objectives))
        study.set_user_attr("digest", spec.digest())  # last: a tune killed before this starts afresh
    dists = {dm.key: dm.distribution() for dm in spec.space}
    state = optuna.trial.TrialState
    existing = study.get_trials(deepcopy=False)
    reused = len([t for t in existing if t.state in (state.COMPLETE, state.FAIL, state.PRUNED)])
    stale = [t for t in existing if t.state == state.RUNNING]  # a killed run's: asked, never told
    if stale:
        say(f"tune: resuming: {counted(len(stale), 'trial')} left running by an "
            f"interrupted run {'is' if len(stale) == 1 else 'are'} run again")
    run = 0
    t0 = time.perf_counter()
    from tqdm import tqdm

    bar = tqdm(total=trials, initial=min(reused, trials), unit="trial", desc="tune", disable=not progress)
    try:
        with executor:
            while True:
                # The batch: trials [start, start + batch), start a multiple of batch, so that
                # batches are the same whether or not the tune was interrupted.
                every = [t for t in study.get_trials(deepcopy=False) if t.state != state.WAITING]
                running = [t for t in every if t.state == state.RUNNING]
                first = min(t.number for t in running) if running else len(every)
                start = first - first % spec.batch
                end = min(start + spec.batch, max(trials, first + (1 if running else 0)))
                if first >= trials and not running:
                    break
                todo = [(t.number, _params_of(study, spec, base, dists, t)) for t in running
                        if start <= t.number < end]
                for n in range(len(every), end):
                    study.sampler = make_sampler(spec, n, base)
                    t = study.ask(dists)
                    todo.append((t.number, dict(t.params)))
                results = {r["index"]: r for r in executor.run([spec.payload(n, v) for n, v in todo])}
                for n, _v in sorted(todo):
                    r = results[n]
                    values = _record(study, n, spec, r, float(r["wall_s"]), str(r["worker"]))
                    with warnings.catch_warnings():  # CMA-ES does not read constraints (docs/tune.md):
                        # Optuna says so on every trial told, a warning naming its own file
                        warnings.filterwarnings("ignore", message="Constraints have been set, but CmaEsSampler",
                                                category=UserWarning)
                        if values is None:
                            study.tell(n, state=state.FAIL)
                        else:
                            study.tell(n, values)
                    run += 1
                    bar.update(1)
    finally:
        bar.close()
    return TuneResult(spec=spec, study=study, name=study_name, storage=url, executor=executor.description,
                      wall_s=time.perf_counter() - t0, trials_run=run, trials_reused=reused)


def _params_of(study: Any, spec: TuneSpec, base: Any, dists: dict[str, Any], frozen: Any) -> dict[str, Any]:
    """A trial left running by an interrupted run: its parameters. A run killed while it asked
    the trial leaves only some of them stored (or none); they are all asked again, as they were
    then, of a copy of the study held in memory (the same sampler seed, the trials before it),
    since a sampler's draws depend on how many it has made for the trial so far, and the missing
    ones are stored on the trial."""
    import optuna

    if set(frozen.params) == set(dists):
        return dict(frozen.params)
    mirror = optuna.create_study(directions=spec.directions, sampler=make_sampler(spec, frozen.number, base))
    for t in study.get_trials(deepcopy=False):
        if t.number < frozen.number and t.state != optuna.trial.TrialState.WAITING:
            mirror.add_trial(t)
    params = dict(mirror.ask(dists).params)
    params.update(frozen.params)  # the same unless the store was written by another Optuna
    for key in dists.keys() - frozen.params.keys():  # into the store: the finished trial lists them all
        study._storage.set_trial_param(frozen._trial_id, key, dists[key].to_internal_repr(params[key]), dists[key])
    return params
