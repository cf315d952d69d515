"""Where a study's trials run: spawned local processes, a local Dask cluster, or an existing one.

On Dask a worker that dies mid-trial costs a rerun of that trial only (the scheduler
reassigns it); in the local pool a dead process breaks the pool, which is restarted for
the trials still missing.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import sys
from contextlib import contextmanager
from pathlib import Path
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Iterator, Sequence

from ...errors import AstrocpgError
from .trial import execute_trial

#: Times a broken local pool is rebuilt before the study gives up.
MAX_POOL_RESTARTS = 3
#: Dask: times a task that raised is retried (a dead worker's task is reassigned anyway).
DASK_RETRIES = 2


@contextmanager
def _main_without_a_missing_file() -> Iterator[None]:
    """A spawned process re-runs the parent's ``__main__`` from its file; a script read from a pipe
    (``python - < study.py``) has the file name ``<stdin>``, which names no file, and every spawn
    would die. The trials need nothing of the user's script (they run astrocpg's own function),
    so while processes start that name is hidden, as for an interactive session."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if main is None or path is None or os.path.exists(path):
        yield
        return
    del main.__file__
    try:
        yield
    finally:
        main.__file__ = path


class LocalExecutor:
    """Spawned local processes (not forked: a fork of a process that runs threads can hang).

    ``keep_pool``: one pool for every `run` until the executor is closed (a tune runs many
    small batches; a pool per batch would pay the processes' start-up each time). Otherwise
    each `run` gets its own pool, sized to its trials.
    """

    def __init__(self, processes: int, keep_pool: bool = False) -> None:
        self.processes = processes
        self.keep_pool = keep_pool
        self.description = f"local processes ({processes})"
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> "LocalExecutor":
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def run(self, payloads: Sequence[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        pending = {p["index"]: p for p in payloads}
        restarts = 0
        ctx = multiprocessing.get_context("spawn")
        while pending:
            if self._pool is not None:
                ex = self._pool
            else:
                size = self.processes if self.keep_pool else max(1, min(self.processes, len(pending)))
                ex = ProcessPoolExecutor(max_workers=size, mp_context=ctx)
                if self.keep_pool:
                    self._pool = ex
            with _main_without_a_missing_file():  # the processes start as trials are submitted
                futs: dict[Future[dict[str, Any]], int] = {ex.submit(execute_trial, p): i for i, p in pending.items()}
            broken = False
            try:
                todo = set(futs)
                while todo:
                    done, todo = wait(todo, return_when=FIRST_COMPLETED)
                    for f in done:
                        try:
                            r = f.result()
                        except BrokenProcessPool:
                            broken = True
                            continue
                        pending.pop(futs[f], None)
                        yield r
                    if broken:
                        break
            finally:
                if broken or not self.keep_pool:
                    ex.shutdown(wait=not broken, cancel_futures=True)
                    self._pool = None
            if broken:
                restarts += 1
                if restarts > MAX_POOL_RESTARTS:
                    raise RuntimeError(f"the local process pool broke {restarts} times; "
                                       f"{len(pending)} trials not run (rerun the study to resume)")


#: Dask settings for the workers of a local cluster (docs/cluster.md: the same for a SLURM one).
WORKER_CONFIG = {"distributed.worker.profile.enabled": False}


class DaskExecutor:
    """A local Dask cluster of ``workers`` processes on loopback, or an existing one at ``scheduler``."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None) -> None:
        self.workers = workers
        self.scheduler = scheduler
        self.client: Any = None
        self.cluster: Any = None
        self.description = (f"Dask cluster at {scheduler}" if scheduler
                            else f"local Dask cluster ({workers} workers)")

    def __enter__(self) -> "DaskExecutor":
        import logging

        from distributed import Client, LocalCluster

        if self.scheduler:
            self.client = Client(self.scheduler, timeout="30s")
        else:
            import dask

            # The workers' statistical profiler takes the GIL every 10 ms from the thread that
            # runs the trial: on a loaded machine that costs trials up to half their speed.
            with dask.config.set(WORKER_CONFIG), _main_without_a_missing_file():
                self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                            host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                            silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc: object) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def run(self, payloads: Sequence[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        from distributed import as_completed

        tag = hashlib.sha256(json.dumps([p["seed"] for p in payloads]).encode()).hexdigest()[:10]
        futs = [self.client.submit(execute_trial, p, key=f"astrocpg-trial-{tag}-{p['index']}", pure=False,
                                   retries=DASK_RETRIES) for p in payloads]
        for f in as_completed(futs):
            r = f.result()
            f.release()
            yield r


def require_distributed(param: str, value: Any) -> None:
    """Dask runs need ``distributed`` (the cluster extra): one line before anything starts."""
    from ...extras import require_extra

    require_extra("distributed", "cluster", "running trials on Dask", param=param)


def _under_main_guard(tree: Any, line: int) -> bool:
    """Whether ``line`` lies inside an ``if __name__ == "__main__":`` block of the module ``tree``."""
    import ast

    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Compare) and len(node.test.ops) == 1 \
                and isinstance(node.test.ops[0], ast.Eq):
            sides = [node.test.left, *node.test.comparators]
            names = {n.id for n in sides if isinstance(n, ast.Name)}
            consts = {n.value for n in sides if isinstance(n, ast.Constant)}
            if names == {"__name__"} and consts == {"__main__"}:
                end = max(getattr(b, "end_lineno", b.lineno) or b.lineno for b in node.body)
                if node.body[0].lineno <= line <= end:
                    return True
    return False


def check_main_guard(who: str) -> None:
    """Refuse, before any process starts, a local run called from a script's top level outside
    ``if __name__ == "__main__":``.

    Local worker processes are spawned: each re-imports the calling script, which would start
    the study again in every worker (and end in RuntimeError tracebacks).
    """
    import ast

    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    if not path or not str(path).endswith(".py"):
        return  # python -c, an interactive session or a notebook: nothing is re-imported
    name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    if name == "__main__" or name.endswith(".__main__"):
        return  # python -m PACKAGE: multiprocessing never re-imports a package's __main__
    frame = sys._getframe(1)
    top = None
    while frame is not None:
        if frame.f_code.co_name == "<module>" and os.path.abspath(frame.f_code.co_filename) == os.path.abspath(path):
            top = frame
        frame = frame.f_back  # type: ignore[assignment]
    if top is None:
        return
    try:
        tree = ast.parse(Path(path).read_text())
    except (OSError, SyntaxError, ValueError):
        return
    if not _under_main_guard(tree, top.f_lineno):
        raise AstrocpgError(f"{who} runs its trials in new processes, which re-import {Path(path).name}: "
                            f"call it under `if __name__ == \"__main__\":` (line {top.f_lineno} is not)")


def make_executor(processes: int | None = None, workers: int | None = None,
                  scheduler: str | None = None, who: str = "a study") -> LocalExecutor | DaskExecutor:
    """At most one of: ``processes`` (local pool, the default), ``workers`` (local Dask), ``scheduler``."""
    from ..grid import check_placement

    check_placement(processes, workers, scheduler)
    if workers is not None or scheduler is not None:
        require_distributed("scheduler" if scheduler is not None else "workers",
                            scheduler if scheduler is not None else workers)
    if scheduler is not None:
        return DaskExecutor(scheduler=scheduler)
    check_main_guard(who)
    if workers is not None:
        return DaskExecutor(workers=workers)
    return LocalExecutor(processes or os.cpu_count() or 1)

