"""Where a study's trials run: spawned local processes, a local Dask cluster, or an existing one.

On Dask a worker that dies mid-trial costs a rerun of that trial only (the scheduler
reassigns it); in the local pool a dead process breaks the pool, which is restarted for
the trials still missing.

Stopping: Ctrl-C reaches the whole process group, the workers included (a local worker ignores
it: the study stops its workers as it stops, as it does for the others). SIGTERM or SIGHUP
reach the study's own process only: while an executor is open they raise `StudyStopped`
(a `KeyboardInterrupt`, so every cleanup of Ctrl-C runs), and the executor stops its
worker processes before the exception leaves it; the trials already finished are kept
(a sweep's results.csv, a tune's store), and the command line exits with 128 + the signal.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import signal
import sys
import threading
from contextlib import ExitStack, contextmanager
from pathlib import Path
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, ContextManager, Iterator, Sequence

from ...errors import AstrocpgError
from ...stopsignals import Stopped, stop_signals_raise
from .trial import execute_trial

#: Times a broken local pool is rebuilt before the study gives up.
MAX_POOL_RESTARTS = 3
#: Dask: times a task that raised is retried (a dead worker's task is reassigned anyway).
DASK_RETRIES = 2
#: Seconds a local worker has to end after SIGTERM before it is killed.
WORKER_STOP_S = 5.0
#: Seconds `--scheduler ADDR` has to answer before the study is refused.
SCHEDULER_CONNECT_S = 30.0


class StudyStopped(Stopped):
    """SIGTERM or SIGHUP while a study's trials ran (``signum``); its workers are stopped."""


def _stop_signals_raise() -> ContextManager[None]:
    """While an executor is open, SIGTERM and SIGHUP raise `StudyStopped` in the main thread
    (`astrocpg.stopsignals.stop_signals_raise`, over the command line's own handler)."""
    return stop_signals_raise(StudyStopped)


@contextmanager
def _children_ignore_ctrl_c() -> Iterator[None]:
    """While inside, SIGINT is ignored, and so are the processes started meanwhile (an ignored
    signal stays ignored in a new program, and Python then turns it into no KeyboardInterrupt).
    Ctrl-C reaches the whole process group: a local Dask cluster's worker processes would each
    print a KeyboardInterrupt traceback; ignoring it, they are stopped by the study as it closes
    the cluster. A Ctrl-C while they start (a few seconds) is lost."""
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield
        return
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _worker_ignores_ctrl_c() -> None:
    """A local worker's start: Ctrl-C reaches the whole process group, and the study stops its
    workers itself (`_stop_workers`); a worker waiting for its next trial would otherwise print
    a KeyboardInterrupt traceback (and a busy one lose its trial before the study stops it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End a local pool now: SIGTERM to its worker processes (SIGKILL if one lingers), then shut
    it down (its running trials are lost, the finished ones were yielded already)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(WORKER_STOP_S)
        if p.is_alive():
            p.kill()
            p.join()
    pool.shutdown(wait=True, cancel_futures=True)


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
        self._live: ProcessPoolExecutor | None = None  # the pool of the `run` under way
        self._signals: ExitStack | None = None

    def __enter__(self) -> "LocalExecutor":
        self._signals = ExitStack()
        self._signals.enter_context(_stop_signals_raise())
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        try:
            for pool in {id(p): p for p in (self._live, self._pool) if p is not None}.values():
                if exc_type is not None:  # an error, Ctrl-C or SIGTERM: the running trials are not waited for
                    _stop_workers(pool)
                else:
                    pool.shutdown(wait=True, cancel_futures=True)
            self._pool = self._live = None
        finally:
            if self._signals is not None:
                self._signals.close()
                self._signals = None

    def run(self, payloads: Sequence[dict[str, Any]]) -> Iterator[dict[str, Any]]:
        pending = {p["index"]: p for p in payloads}
        restarts = 0
        ctx = multiprocessing.get_context("spawn")
        while pending:
            if self._pool is not None:
                ex = self._pool
            else:
                size = self.processes if self.keep_pool else max(1, min(self.processes, len(pending)))
                ex = ProcessPoolExecutor(max_workers=size, mp_context=ctx, initializer=_worker_ignores_ctrl_c)
                if self.keep_pool:
                    self._pool = ex
            self._live = ex
            broken = stopped = False
            try:
                with _main_without_a_missing_file():  # the processes start as trials are submitted
                    futs: dict[Future[dict[str, Any]], int] = {ex.submit(execute_trial, p): i
                                                               for i, p in pending.items()}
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
            except BaseException as e:  # Ctrl-C, SIGTERM (StudyStopped), an error: not the caller closing the run
                stopped = not isinstance(e, GeneratorExit)
                raise
            finally:
                if stopped:
                    _stop_workers(ex)
                    self._pool = self._live = None
                elif broken or not self.keep_pool:
                    ex.shutdown(wait=not broken, cancel_futures=True)
                    self._pool = self._live = None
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
        self._signals = ExitStack()
        self.description = (f"Dask cluster at {scheduler}" if scheduler
                            else f"local Dask cluster ({workers} workers)")

    def __enter__(self) -> "DaskExecutor":
        self._signals = ExitStack()
        self._signals.enter_context(_stop_signals_raise())
        try:
            return self._open()
        except BaseException:
            self._signals.close()
            raise

    def _open(self) -> "DaskExecutor":
        import logging

        from distributed import Client, LocalCluster

        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=f"{SCHEDULER_CONNECT_S:g}s")
            except (OSError, ValueError) as e:  # refused, timed out, no such host, a port out of range
                raise AstrocpgError(param="scheduler", value=self.scheduler,
                                    reason=f"cannot be reached: no Dask scheduler answered there within "
                                           f"{SCHEDULER_CONNECT_S:g} s ({type(e).__name__})") from None
        else:
            import dask

            # The workers' statistical profiler takes the GIL every 10 ms from the thread that
            # runs the trial: on a loaded machine that costs trials up to half their speed.
            # Logs below CRITICAL stay quiet: a trial's error reaches the study through its future;
            # what else a worker logs at ERROR is the shutdown's race after Ctrl-C (a heartbeat to
            # the scheduler that closed first, with its traceback) beside the command's one line.
            with dask.config.set(WORKER_CONFIG), _main_without_a_missing_file(), _children_ignore_ctrl_c():
                self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                            host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                            silence_logs=logging.CRITICAL)
            self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            self._signals.close()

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


#: Dask's port where an address names none (``tcp://HOST``).
DASK_DEFAULT_PORT = 8786


def check_scheduler(address: str, timeout_s: float = SCHEDULER_CONNECT_S) -> None:
    """A ``--scheduler`` address that takes a connection (tcp://, tls://), asked before anything
    is written or started: a scheduler that is not running, a wrong host or port is one line
    naming it, not a traceback after the study's files are made."""
    import socket
    from urllib.parse import urlsplit

    u = urlsplit(address)
    if u.scheme not in ("tcp", "tls"):
        return  # another transport (inproc://, ucx://): Dask's own connection says
    try:
        host, port = u.hostname, u.port if u.port is not None else DASK_DEFAULT_PORT
    except ValueError:  # a port that is not a number in 0..65535
        raise AstrocpgError(param="scheduler", value=address, reason="has no port number in 0..65535 "
                                                                     "(an address like tcp://HOST:8786)") from None
    if not host:
        raise AstrocpgError(param="scheduler", value=address, reason="must be an address like tcp://HOST:PORT")
    try:
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as e:
        why = e.strerror or type(e).__name__
        raise AstrocpgError(param="scheduler", value=address,
                            reason=f"cannot be reached ({why}): is a Dask scheduler running there?") from None


def make_executor(processes: int | None = None, workers: int | None = None,
                  scheduler: str | None = None, who: str = "a study") -> LocalExecutor | DaskExecutor:
    """At most one of: ``processes`` (local pool, the default), ``workers`` (local Dask), ``scheduler``."""
    from ..grid import check_placement

    check_placement(processes, workers, scheduler)
    if workers is not None or scheduler is not None:
        require_distributed("scheduler" if scheduler is not None else "workers",
                            scheduler if scheduler is not None else workers)
    if scheduler is not None:
        check_scheduler(scheduler)
        return DaskExecutor(scheduler=scheduler)
    check_main_guard(who)
    if workers is not None:
        return DaskExecutor(workers=workers)
    return LocalExecutor(processes or os.cpu_count() or 1)

