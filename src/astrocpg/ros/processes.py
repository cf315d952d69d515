"""A launch's child processes, for either ROS version: started in process groups of their
own, waited for while stop signals are watched, and stopped together, the recorder last.

`astrocpg.ros.launch` (ROS 1) and `astrocpg.ros2.launch` (ROS 2) both run their nodes
with these; nothing here imports rospy or rclpy.

Shutdown: SIGTERM, SIGINT or SIGHUP to the launcher set a `StopFlag` (nothing else
happens inside the handler); the launcher acts on it at its waiting points by raising
`LaunchInterrupted`, then `stop_children` stops every child (SIGINT to each child's
process group, then SIGTERM, then SIGKILL), the recorder last so the bag is closed, and
`report` prints one line saying why and returns 128 + the signal's number.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Iterator

from .master import die_with_parent, stop_process_group

#: Signals that stop a launch cleanly.
STOP_SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
#: A recorder's exit statuses after the SIGINT that closes its bag.
CLEAN_STOP = (0, -signal.SIGINT, 128 + signal.SIGINT)


class LaunchInterrupted(Exception):
    """The launcher received a stop signal; its children have been (or are being) stopped.
    ``result`` (once raised by a launch): the `LaunchResult` of what ran."""

    result: LaunchResult | None = None

    def __init__(self, signum: int):
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


@dataclass
class LaunchResult:
    """What a launch did: the children's exit codes, the nodes' summaries, the bag."""

    mode: str
    duration_s: float
    out_dir: Path
    exit_codes: dict = field(default_factory=dict)
    cpg: dict = field(default_factory=dict)
    sim: dict = field(default_factory=dict)
    bag: str | None = None
    bag_format: str | None = None
    wall_s: float = 0.0
    master_uri: str = ""
    master_owned: bool = False
    problems: list[str] = field(default_factory=list)
    signal: int | None = None
    #: Where the run's logs are once it is over: ``out_dir`` when it was given, or the
    #: temporary folder kept because the run failed; None when that folder was removed.
    logs_dir: Path | None = None

    @property
    def ok(self) -> bool:
        return not self.problems and self.signal is None and all(c == 0 for c in self.exit_codes.values())


class StopFlag:
    """The first stop signal received (its number), and an event set by it.

    The signal handler only records; the launcher acts on it at its own waiting points
    (`check`, `sleep`), never in the middle of starting or waiting for a process (an
    exception raised from a handler inside `subprocess` can leave its locks held)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.event = threading.Event()

    def set(self, signum: int) -> None:
        if self.signum is None:
            self.signum = signum
        self.event.set()

    def check(self) -> None:
        """Raise LaunchInterrupted if a stop signal has arrived."""
        if self.signum is not None:
            raise LaunchInterrupted(self.signum)

    def interruption(self, seen: LaunchInterrupted | None = None) -> LaunchInterrupted | None:
        """The interruption already `seen`, else one for a signal that arrived unseen (None: none)."""
        if seen is None and self.signum is not None:
            return LaunchInterrupted(self.signum)
        return seen

    def sleep(self, seconds: float) -> None:
        """Sleep up to `seconds`; LaunchInterrupted at once on a stop signal."""
        self.event.wait(seconds)
        self.check()


@contextmanager
def stop_signals(flag: StopFlag | None = None) -> Iterator[StopFlag]:
    """While inside, SIGTERM/SIGINT/SIGHUP set the flag (in the main thread; elsewhere
    nothing is installed) instead of their default action."""
    flag = flag if flag is not None else StopFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag
        return
    old = {s: signal.signal(s, lambda signum, _frame: flag.set(signum)) for s in STOP_SIGNALS}
    try:
        yield flag
    finally:
        for s, h in old.items():
            signal.signal(s, h)


Procs = dict[str, subprocess.Popen]


def spawn(procs: Procs, name: str, cmd: list[str], env: dict, log_path: Path | None = None) -> subprocess.Popen:
    """Start `cmd` in its own process group and register it under `name` at once."""
    out = open(log_path, "w") if log_path else None
    try:
        proc = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL, stdout=out,
                                stderr=subprocess.STDOUT if out else None, start_new_session=True,
                                preexec_fn=die_with_parent)
        procs[name] = proc
        return proc
    finally:
        if out:
            out.close()


def wait_proc(proc: subprocess.Popen, timeout: float | None, stop: StopFlag) -> None:
    """Wait for `proc` to end (at most `timeout` s, None: no limit); LaunchInterrupted on a signal."""
    deadline = None if timeout is None else time.monotonic() + timeout
    while proc.poll() is None and (deadline is None or time.monotonic() < deadline):
        stop.sleep(0.05)


def wait_ready(proc: subprocess.Popen, ready: Path, timeout: float, stop: StopFlag, what: str, log: Path) -> None:
    """Wait until `proc` writes the file `ready`; RuntimeError if it ends or `timeout` s pass first."""
    deadline = time.monotonic() + timeout
    while not ready.exists():
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"{what} did not start; see {log}")
        stop.sleep(0.05)


def stop_all(procs: Procs, names: Iterable[str], timeout: float) -> dict[str, int | None]:
    """Stop these children at the same time (each: SIGINT to its group, then SIGTERM, SIGKILL)."""
    codes: dict[str, int | None] = {}
    todo = [(n, procs.pop(n)) for n in list(names) if n in procs]

    def stop(n: str, p: subprocess.Popen) -> None:
        codes[n] = stop_process_group(p, timeout=timeout)

    threads = [threading.Thread(target=stop, args=item, daemon=True) for item in todo]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return codes


def ended(res: LaunchResult, interrupted: LaunchInterrupted | None) -> LaunchResult:
    """`res`, or, after a stop signal, `interrupted` raised with `res` attached."""
    if interrupted is not None:
        res.signal = interrupted.signum
        interrupted.result = res
        raise interrupted
    return res


def run_to_end(procs: Procs, res: LaunchResult, first: Iterable[str], stop: StopFlag, who: str) -> None:
    """The run's normal end: the CPG node finishes its ticks (or is stopped after 5 times
    the run's length), then the nodes in `first` (the CPG node, a drive) are stopped; in
    lockstep the simulator finishes its last tick before it is stopped too."""
    cpg = procs["cpg"]
    wait_proc(cpg, max(120.0, 5 * res.duration_s), stop)
    if cpg.poll() is None:
        print(f"[{who}] the CPG node did not finish in time; stopping it", file=sys.stderr)
    res.exit_codes.update(stop_all(procs, first, 10.0))
    if res.mode == "lockstep" and "sim" in procs:
        wait_proc(procs["sim"], 30.0, stop)
    res.exit_codes.update(stop_all(procs, ["sim"], 10.0))


def stop_children(procs: Procs, res: LaunchResult, reported: Iterable[str], recorder: str, log: Path) -> None:
    """Every child at once, the recorder (``record``) last, so that it sees the last
    messages and closes the bag; the exit codes of `reported` and the recorder's kept
    (a recorder stopped by SIGINT counts as clean)."""
    reported = set(reported)
    for name, rc in stop_all(procs, [n for n in procs if n != "record"], 5.0).items():
        if name in reported:
            res.exit_codes[name] = rc
        if rc is None or rc == -signal.SIGKILL:  # no clean exit: a ROS 2 node leaves its /dev/shm segments
            res.problems.append(f"the {name} process did not stop on SIGINT or SIGTERM and was killed")
    if "record" in procs:
        rc = stop_all(procs, ["record"], 10.0)["record"]
        clean = rc in CLEAN_STOP
        res.exit_codes["record"] = 0 if clean else rc
        if not clean:
            res.problems.append(f"{recorder} exited with status {rc}; see {log}")


def read_summaries(res: LaunchResult, out: Path) -> None:
    """The nodes' own summaries (cpg_stats.json, sim.json) into `res`, where they were written."""
    for name, fn in (("cpg", out / "cpg_stats.json"), ("sim", out / "sim.json")):
        if fn.exists():
            setattr(res, name, json.loads(fn.read_text()))


def run_folder(out_dir: str | None, prefix: str) -> tuple[Path, str | None]:
    """The run's folder: `out_dir` (created), or a temporary one (its path second, to remove)."""
    if out_dir is None:
        tmp = tempfile.mkdtemp(prefix=prefix)
        return Path(tmp), tmp
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return out, None


def close_run_folder(res: LaunchResult, tmp: str | None, failed: bool) -> None:
    """The run is over: a temporary folder (`run_folder`) is removed, unless the run failed
    (an error, or `res` not ok without a stop signal): then its logs, which the error
    messages point to, are kept. ``res.logs_dir`` says where the logs are, if anywhere."""
    if tmp is None or failed or (not res.ok and res.signal is None):
        res.logs_dir = res.out_dir
        return
    import shutil

    shutil.rmtree(tmp, ignore_errors=True)
    res.logs_dir = None


def ros_log_note(out: Path, tmp: str | None) -> str:
    """Where the launch line says ROS logs go: the folder if it is kept, else how to keep them."""
    return f"ROS logs in {out / 'ros_log'}" if tmp is None else "ROS logs are kept with --out DIR"


def node_logs(out: Path, quiet: bool) -> Callable[[str], Path | None]:
    """Where a node's output goes: ``out/<name>.log`` when quiet, else the launcher's own."""
    return (lambda name: out / f"{name}.log") if quiet else (lambda name: None)


def print_result(res: LaunchResult) -> None:
    """The run's few lines: the CPG node's timing, where the robot got to, the bag, the logs
    (where they are kept: --out, or a failed run's temporary folder)."""
    cpg, sim = res.cpg, res.sim
    if cpg:
        print(f"[launch] CPG node: {cpg.get('ticks')} ticks, iteration p50 {cpg.get('p50_ms', float('nan')):.3f} ms, "
              f"p99 {cpg.get('p99_ms', float('nan')):.3f} ms, deadline misses {cpg.get('deadline_misses')}, "
              f"real-time factor {cpg.get('real_time_factor', float('nan')):.2f}")
    if sim:
        x, y = (round(v, 3) + 0.0 for v in sim.get("final_position", (float("nan"),) * 3)[:2])  # no -0.000
        print(f"[launch] robot at x={x:.3f} m, y={y:.3f} m after {sim.get('ticks')} ticks"
              f"{' (fallen)' if sim.get('fallen') else ''}")
    if res.bag:
        print(f"[launch] bag ({'ROS 2, MCAP' if res.bag_format == 'ros2' else 'ROS 1'}): {res.bag}")
    if res.logs_dir is not None:
        print(f"[launch] logs in {res.logs_dir}")


def report(run: Callable[[], LaunchResult], who: str) -> int:
    """Run a launch for the command line `who`: its summary and exit status 0, one line and
    1 if it failed, one line and 128 + the signal's number if a signal stopped it. (A
    RuntimeError, a process that did not start, is the command's one-line error: its
    message names the log, which `close_run_folder` kept.)"""
    try:
        res = run()
    except LaunchInterrupted as e:
        r = e.result
        left = "" if r is None or not r.problems else f"; {'; '.join(r.problems)}"
        print(f"{who}: {e}: stopped every process it started"
              f"{' (bag closed: ' + r.bag + ')' if r is not None and r.bag else ''}{left}", file=sys.stderr)
        return 128 + e.signum
    print_result(res)
    if not res.ok:
        why = "; ".join(res.problems) if res.problems else f"exit codes {res.exit_codes}"
        print(f"{who}: the run failed: {why}", file=sys.stderr)
        return 1
    return 0
