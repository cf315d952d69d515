"""Benchmark: the closed loop against MuJoCo alone, side by side; real-time factor and where the time goes.

    python benchmarks/walk.py [--duration 60] [--rate 40] [--repeats 5] [--parts]

Each repeat runs, in this process and one after the other (the order rotates between
repeats): (1) the closed loop (`astrocpg.loop.run_walk`: the CPG on the emulator, the
decoder, the MuJoCo hexapod and the recorder that keeps every column of ticks.csv), on
its fast path (no input reads the body: no `Measurement` between ticks, chip and decoder
in one compiled call, the recorder reading MuJoCo's arrays); (2) the same run on the
loop's generic per-tick path (``ClosedLoop.tick``: what a loop whose inputs read the body
takes, and the loop as it was before the fast path); (3) the peer: MuJoCo alone, driven
with the targets the closed loop recorded (``set_targets``, advance 10 ms, ``measure``),
i.e. the cost of the body without the controller; (4) MuJoCo's step alone: the same
targets written straight into ``data.ctrl`` and ``mj_step``, nothing measured (the
floor no loop can go under). Printed: per repeat and as median [min, max], the time per
tick of each, the ratios (physics alone / closed loop: 1.0 would be a controller that
costs nothing), in wall-clock and in CPU time (``time.process_time``: on a machine shared
with other processes it moves less). The CPU model is named; compare figures within one
run. A loop older than the fast path (another checkout on PYTHONPATH) is timed on its
only path.
"""

from __future__ import annotations

import time

import numpy as np

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import TICK_S, WalkLog, run_walk
from astrocpg.robot import Hexapod

from machine import cpu_model  # benchmarks/machine.py


def physics_alone(targets: np.ndarray) -> tuple[float, float]:
    """Wall and CPU seconds of MuJoCo alone replaying ``targets`` (one row per tick)."""
    hx = Hexapod()
    hx.reset()
    t0, c0 = time.perf_counter(), time.process_time()
    for q in targets:
        hx.set_targets(q)
        hx.advance(TICK_S)
        hx.measure()
    return time.perf_counter() - t0, time.process_time() - c0


def mujoco_step_alone(targets: np.ndarray) -> tuple[float, float]:
    """Wall and CPU seconds of MuJoCo's step alone: each row of ``targets`` written into
    ``data.ctrl``, 10 ms of ``mj_step``, nothing measured or checked."""
    import mujoco

    hx = Hexapod()
    hx.reset()
    m, d, n = hx.model, hx.data, hx.steps_for(TICK_S)
    ctrl, step = d.ctrl, mujoco.mj_step
    t0, c0 = time.perf_counter(), time.process_time()
    for q in targets:
        ctrl[:] = q
        step(m, d, nstep=n)
    return time.perf_counter() - t0, time.process_time() - c0


def closed_loop(sched: RateSchedule, duration_s: float, seed: int, generic: bool = False) -> tuple[WalkLog, float]:
    """The closed loop's log and the CPU seconds of its ticks (not of building the CPG and
    body); ``generic``: on the loop's per-tick path (``ClosedLoop.unmeasured_path`` off).
    A loop older than `WalkLog.cpu_s` (to compare commits) is timed from the end of its
    first tick to the end of its last, per tick, scaled to all ticks."""
    from astrocpg.loop import ClosedLoop

    if hasattr(WalkLog, "cpu_s"):
        had = getattr(ClosedLoop, "unmeasured_path", None)
        if generic and had is not None:
            ClosedLoop.unmeasured_path = False
        try:
            log = run_walk(sched, duration_s, seed=seed)
        finally:
            if had is not None:
                ClosedLoop.unmeasured_path = had
        return log, log.cpu_s
    marks: dict[int, float] = {}

    def on_tick(k: int, _body: object) -> None:
        marks.setdefault(0, time.process_time())
        marks[1], marks[2] = time.process_time(), k

    log = run_walk(sched, duration_s, seed=seed, on_tick=on_tick)
    return log, (marks[1] - marks[0]) / max(marks[2], 1) * len(log.time_s)


def parts_in_place(duration_s: float, rate: float, seed: int, targets: np.ndarray) -> dict[str, float]:
    """CPU microseconds a tick of each part of the loop's fast path, measured in place (a
    thread clock around each part of a hand-driven loop of the same pieces, the clock's
    own cost taken off), beside the same of MuJoCo alone: what each part costs among the
    others, caches shared."""
    from astrocpg.cpg.controller import CpgController
    from astrocpg.loop import UNMEASURED, ClosedLoop, RateInput, WalkRecorder

    n = int(round(duration_s / TICK_S))
    clk = time.thread_time_ns
    c0 = clk()
    for _ in range(n):
        clk()
    own = (clk() - c0) / n
    hx = Hexapod()
    hx.reset()
    ctl = CpgController(seed=seed)
    rec = WalkRecorder(hx, n, len(ctl.motor_names))
    inp = RateInput(RateSchedule.constant(rate))
    ClosedLoop(ctl, hx, [inp], recorder=rec).start(n)
    acc = np.zeros(4)
    rates: dict[str, float] = {}
    for k in range(n):
        a = clk()
        inp.update(k, UNMEASURED, rates)
        ctl.set_rates(rates)
        b = clk()
        counts, q = ctl.step_decode(hx.direct_ctrl() or ())
        c = clk()
        hx.advance(TICK_S)
        d = clk()
        rec.record_body(k, rates.get("sensory", np.nan), q, counts)
        e = clk()
        acc += (b - a, c - b, d - c, e - d)
    hx = Hexapod()
    hx.reset()
    alone = np.zeros(3)
    for q in targets[:n]:
        c = clk()
        hx.set_targets(q)
        d = clk()
        hx.advance(TICK_S)
        e = clk()
        hx.measure()
        f = clk()
        alone += (d - c, e - d, f - e)
    names = ("inputs", "chip+decoder", "physics", "recorder")
    out = {k: (v / n - own) / 1e3 for k, v in zip(names, acc)}
    for k, v in zip(("set_targets alone", "physics alone", "measure alone"), (alone / n - own) / 1e3):
        out[k] = float(v)
    return out


def spread(x: list[float]) -> str:
    return f"{np.median(x):8.2f} [{min(x):.2f}, {max(x):.2f}]"


def main() -> None:
    # the commands' argument types: a bad value is one line naming the flag, exit status 2, before any walk
    from astrocpg.commandline import Parser, count, duration, parse_script, rate, seed

    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=duration(), default=60.0, help="simulated seconds per run")
    ap.add_argument("--rate", type=rate, default=40.0)
    ap.add_argument("--seed", type=seed, default=1)
    ap.add_argument("--repeats", type=count("repeats", 1000), default=5)
    ap.add_argument("--parts", action="store_true", help="also each part's CPU time in place, three rounds")
    a = parse_script(ap)
    sched = RateSchedule.constant(a.rate)
    run_walk(sched, 1.0, seed=a.seed)  # JIT warm-up, both paths
    closed_loop(sched, 1.0, a.seed, generic=True)
    runs = ("loop", "generic loop", "MuJoCo alone", "mj_step alone")
    wall: dict[str, list[float]] = {r: [] for r in runs}
    cpu: dict[str, list[float]] = {r: [] for r in runs}
    parts: dict[str, list[float]] = {}
    log, _ = closed_loop(sched, a.duration, a.seed)
    targets = log.targets
    n = len(log.time_s)
    for r in range(a.repeats):
        for name in runs[r % 4:] + runs[:r % 4]:
            if name == "loop":
                log, c = closed_loop(sched, a.duration, a.seed)
                w = log.wall_s
                for k, v in log.timing_s.items():
                    parts.setdefault(k[:-2], []).append(v / n * 1e6)
            elif name == "generic loop":
                glog, c = closed_loop(sched, a.duration, a.seed, generic=True)
                w = glog.wall_s
            elif name == "MuJoCo alone":
                w, c = physics_alone(targets)
            else:
                w, c = mujoco_step_alone(targets)
            wall[name].append(w / n * 1e6)
            cpu[name].append(c / n * 1e6)
        print(f"repeat {r + 1}: " + ", ".join(f"{k} {cpu[k][-1]:.1f}" for k in runs) + " CPU us/tick", flush=True)
    print()
    print(f"CPU: {cpu_model()}; closed loop, {a.duration:g} s at {a.rate:g} Hz, {n} ticks of "
          f"{TICK_S * 1e3:g} ms, {a.repeats} repeats: median [min, max]")
    print(f"{'part of the closed loop (wall)':<32}{'us/tick':>26}")
    for k, v in parts.items():
        print(f"{k:<32}{spread(v):>26}")
    print()
    print(f"{'system':<36}{'wall us/tick':>26}{'CPU us/tick':>26}{'real-time factor':>18}")
    for k in runs:
        print(f"{k:<36}{spread(wall[k]):>26}{spread(cpu[k]):>26}{TICK_S * 1e6 / np.median(wall[k]):>18.1f}")
    print()
    for peer in ("MuJoCo alone", "mj_step alone"):
        for loop in ("loop", "generic loop"):
            rw = [p / c for p, c in zip(wall[peer], wall[loop])]
            rc = [p / c for p, c in zip(cpu[peer], cpu[loop])]
            print(f"ratio {loop} / {peer} ({peer} s / {loop} s): CPU median {np.median(rc):.3f} "
                  f"[{min(rc):.3f}, {max(rc):.3f}], wall median {np.median(rw):.3f} [{min(rw):.3f}, {max(rw):.3f}]")
    if a.parts:
        rounds = [parts_in_place(min(a.duration, 20.0), a.rate, a.seed, targets) for _ in range(3)]
        print("CPU us a tick of each part in place, median of 3 rounds [min, max]:")
        for k in rounds[0]:
            print(f"  {k:<16}{spread([r[k] for r in rounds]):>26}")
    print(f"distance walked: {log.position[-1, 0] - log.position[0, 0]:.2f} m, fell: {bool(np.any(log.fallen))}")


if __name__ == "__main__":
    main()
