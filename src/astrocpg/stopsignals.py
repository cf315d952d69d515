"""SIGTERM and SIGHUP as a `KeyboardInterrupt` that names the signal: a command, a study's run
and its workers' shutdown end on them as on Ctrl-C, with one line and exit status 128 + the
signal, instead of the process vanishing without a word."""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from types import FrameType
from typing import Iterator

STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP (``signum``) while a command ran."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


@contextmanager
def stop_signals_raise(exc: type[Stopped] = Stopped, *, yields: bool = False) -> Iterator[None]:
    """While inside, SIGTERM and SIGHUP raise ``exc(signum)`` in the main thread, once (a second
    one is ignored while the first one's cleanup runs). A signal that has a handler of its own
    (a caller's, or SIG_IGN under nohup) keeps it, unless that handler was installed here with
    ``yields`` (the command line's, which a study's own replaces while it runs); outside the
    main thread nothing is installed."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, _frame: FrameType | None) -> None:
        for s in old:
            signal.signal(s, signal.SIG_IGN)
        raise exc(signum)

    stop.yields = yields  # type: ignore[attr-defined]
    old = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    old = {s: h for s, h in old.items() if h == signal.SIG_DFL or getattr(h, "yields", False)}
    for s in old:
        signal.signal(s, stop)
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
