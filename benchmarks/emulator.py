"""Emulator benchmark: astrocpg beside its peers, timed so that a noisy machine shows.

Networks (64 compartments each):

- LIF-64 (`network_spec`): 64 LIF compartments with one set of decays and threshold,
  per-compartment biases, 68 random recurrent synapses (seeded, even weight mantissas,
  no duplicate pairs) and one 40 Hz Poisson input onto 8 compartments. Every peer runs
  this one; each gets the identical input spike train (drawn by astrocpg's Poisson
  generator, which astrocpg itself runs in the kernel);
- CPG-64: the paper's hexapod CPG (`astrocpg.cpg.hexapod.build_cpg`: 8 bursting
  neurons of 5 compartments with PASS/OR joins, 24 motor neurons, axonal delays) under
  a 40 Hz sensory input. Only astrocpg runs it; its ratios are to the peers' LIF-64
  run (a network of the same size with less work: no trees, no delays).

Timing: every figure is the median of 9 repeats (at least 5), each at least 1 s of work
(steps per repeat calibrated first), with the min-max beside it. The fast rows
(astrocpg LIF-64 and CPG-64, the two hand-written numba LIFs, the Brian2 cpp_standalone
binary) run interleaved, one repeat of each per round, and each ratio is the median of
the per-round ratios. The slow peers run their repeats in their own process (one
virtual environment each, scripts/setup_oracles.sh; scripts in benchmarks/peers/),
after that, paired with the astrocpg LIF-64 rounds by index. Run times exclude set-up
and compilation (own column). Wall-clock time (time.perf_counter); Brian2's figure is
its binary's own main-loop time.

The bit-accurate peers (nengo-loihi's emulator, Lava fixed_pt) must produce the same
spike counts as astrocpg over the steps they ran: the table says so. Brian2 is a float
LIF of the same shape (not bit-accurate), the numba LIFs not bit-accurate either (no
wrap-around, no limits, no refractory period, no trees): speed references only. Of
those two, the plain int64 loop is the row first called the machine limit;
the vectorised int32 loop does the same work (same spike counts, checked) written for
the vector unit, and is the limit the targets use, since astrocpg's own kernel is
vectorised and passes the plain loop.

Usage: python benchmarks/emulator.py [--quick] [--repeats 9] [--skip nengo lava brian2]
       [--out benchmarks/results/emulator.md]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PEERS = Path(__file__).resolve().parent / "peers"
VENVS = REPO / ".venv-oracles"
sys.path.insert(0, str(PEERS))

N = 64
N_SYN = 68
RATE_HZ = 40.0
INPUT_SEED = 3
CPG_RATE_HZ = 40.0
CPG_SEED = 3
REGISTERS = dict(decay_u=410, decay_v=205, vth_mant=400, bias_exp=0, refractory=1)

#: The emulator's speed targets (docs/performance.md).
TARGET_VS_BRIAN2 = 3.0  # single network: astrocpg steps/s >= 3 x Brian2 cpp_standalone
TARGET_VS_LIMIT = 1 / 3  # single network: >= a third of the hand-written (vectorised) numba LIF
TARGET_BATCH = 3e8  # compartment updates/s, batch of 1,024, two cores


def network_spec(seed: int = 1, max_steps: int = 60_000) -> dict:
    """The LIF-64 network as plain data (what the peer scripts read)."""
    from astrocpg.loihi.kernel import poisson_train_reference

    rng = np.random.default_rng(seed)
    pairs: set[tuple[int, int]] = set()
    while len(pairs) < N_SYN:
        a, b = (int(x) for x in rng.integers(0, N, 2))
        if a != b:
            pairs.add((a, b))
    synapses = [[a, b, 2 * int(rng.integers(-20, 31)), 0] for a, b in sorted(pairs)]
    targets = [int(x) for x in rng.choice(N, 8, replace=False)]
    train = poisson_train_reference(INPUT_SEED, RATE_HZ, np.arange(1, max_steps + 1))
    return dict(
        n=N, **REGISTERS,
        bias_mant=[int(x) for x in rng.integers(0, 1401, N)],
        synapses=synapses,
        input_targets=[[t, 254, 0] for t in targets],
        input_spikes=[int(t) for t in np.nonzero(train)[0] + 1],
    )


def lif_network(spec: dict, poisson: bool = True):
    """LIF-64 as an astrocpg Network (Poisson input, or the explicit train the peers get)."""
    from astrocpg.loihi import Network

    net = Network()
    for i in range(spec["n"]):
        net.add_compartment(
            f"n{i}", decay_u=spec["decay_u"], decay_v=spec["decay_v"], vth_mant=spec["vth_mant"],
            bias_mant=spec["bias_mant"][i], bias_exp=spec["bias_exp"], refractory=spec["refractory"],
        )
    if poisson:
        net.add_input("drive", rate_hz=RATE_HZ, seed=INPUT_SEED)
    else:
        net.add_input("drive", spikes=spec["input_spikes"])
    net.add_synapse("drive", [f"n{p}" for p, _, _ in spec["input_targets"]],
                    [w for _, w, _ in spec["input_targets"]], exp=spec["input_targets"][0][2])
    for pre, post, w, e in spec["synapses"]:
        net.add_synapse(f"n{pre}", f"n{post}", w, exp=e)
    return net


def cpg_network():
    from astrocpg.cpg.hexapod import build_cpg

    net, _ = build_cpg(rate_hz=CPG_RATE_HZ, seed=CPG_SEED)
    return net


def astrocpg_counts(spec: dict, steps: int) -> list[int]:
    """LIF-64 spike counts per compartment (n0..n63 order) over ``steps`` steps, explicit train."""
    from astrocpg.loihi import Emulator

    emu = Emulator(lif_network(spec, poisson=False))
    emu.run(steps)
    order = [emu.index(f"n{i}") for i in range(spec["n"])]
    return [int(x) for x in emu.total_counts[0, order]]


def poisson_counts(spec: dict, steps: int) -> list[int]:
    """The same with the Poisson input drawn in the kernel (what the timed rows run)."""
    from astrocpg.loihi import Emulator

    emu = Emulator(lif_network(spec))
    emu.run(steps)
    return [int(x) for x in emu.total_counts[0, [emu.index(f"n{i}") for i in range(spec["n"])]]]


def input_train(steps: int) -> np.ndarray:
    """LIF-64's input train as one bool a step (step t at index t - 1), drawn in chunks."""
    from astrocpg.loihi.kernel import poisson_train_reference

    out = np.zeros(steps, np.bool_)
    for s0 in range(0, steps, 1_000_000):
        s1 = min(steps, s0 + 1_000_000)
        out[s0:s1] = poisson_train_reference(INPUT_SEED, RATE_HZ, np.arange(s0 + 1, s1 + 1))
    return out


# --------------------------------------------------------------------------- timed rows
class Row:
    """One benchmark row: ``run()`` does one repeat of ``steps`` steps and returns its seconds."""

    name: str
    wall: float = 0.0
    steps: int = 0
    work: float = 1.0  # units of work per step (steps, or compartment updates for a batch)
    setup_s: float = 0.0

    def run(self) -> float:
        """One repeat; returns the timed seconds (CPU time, or wall for a batch) and keeps
        the wall-clock seconds in ``self.wall``."""
        raise NotImplementedError

    def calibrate(self, min_s: float, margin: float = 2.0, max_steps: int | None = None) -> None:
        """Pick steps so that one repeat is at least ``min_s`` seconds of work."""
        self.steps = max(self.steps, 1)
        while True:
            dt = self.run()
            if dt >= 0.15 or (max_steps and self.steps >= max_steps):
                break
            self.steps *= 4
        self.steps = int(self.steps * margin * min_s / dt) + 1
        if max_steps:
            self.steps = min(self.steps, max_steps)


class EmulatorRow(Row):
    def __init__(self, name: str, net: Any, batch: int = 1, parallel: bool | None = None) -> None:
        from astrocpg.loihi import Emulator, compile_network

        self.name, self.batch, self.parallel = name, batch, parallel
        t0 = time.perf_counter()
        self.net = compile_network(net)
        Emulator(self.net, batch=batch, parallel=parallel).run(10)  # numba compile / cache load
        self.setup_s = time.perf_counter() - t0
        self.steps = 1000
        self.work = batch * self.net.n
        self.spikes = 0

    def run(self) -> float:
        from astrocpg.loihi import Emulator

        emu = Emulator(self.net, batch=self.batch, parallel=self.parallel)
        c0, t0 = time.thread_time(), time.perf_counter()
        emu.run(self.steps)
        c1, t1 = time.thread_time(), time.perf_counter()
        self.wall = t1 - t0
        self.spikes = int(emu.total_counts.sum())
        # one network runs in this thread: its CPU time; a batch runs on every core: wall time
        return self.wall if self.batch > 1 else c1 - c0


class NumbaLifRow(Row):
    def __init__(self, spec: dict, max_steps: int, vectorised: bool = False) -> None:
        from numba_lif import NumbaLif

        self.name = ("hand-written numba LIF, vectorised int32 (machine limit)" if vectorised
                     else "hand-written numba LIF, plain int64 loop")
        t0 = time.perf_counter()
        self.lif = NumbaLif(spec, input_train(max_steps), vectorised=vectorised)
        self.lif.run(10)
        self.setup_s = time.perf_counter() - t0
        self.steps = 1000
        self.spikes = 0

    def lif_counts(self, steps: int) -> list[int]:
        """Spike counts over the first ``steps`` steps (to compare the two loops)."""
        self.lif.reset()
        self.lif.run(steps)
        return [int(x) for x in self.lif.counts]

    def run(self) -> float:
        self.lif.reset()
        c0, t0 = time.thread_time(), time.perf_counter()
        self.lif.run(self.steps)
        c1, t1 = time.thread_time(), time.perf_counter()
        self.wall = t1 - t0
        self.spikes = int(self.lif.counts.sum())
        return c1 - c0


class Brian2CppRow(Row):
    """Brian2 cpp_standalone: built once (in its venv) for ``steps`` steps; each repeat
    runs the binary and reads its own main-loop time."""

    def __init__(self, spec: dict, steps: int) -> None:
        self.name = "Brian2 cpp_standalone"
        r = run_peer("brian2", "brian2_bench.py", dict(spec, steps=steps), "cpp_build")
        if "error" in r:
            raise RuntimeError(r["error"])
        self.setup_s = r["setup_s"]
        self.steps = steps
        self.dir = Path(r["directory"])
        self.spikes = 0

    def run(self) -> float:
        t0 = time.perf_counter()
        subprocess.run(["./main"], cwd=self.dir, check=True, capture_output=True, timeout=600)
        self.wall = time.perf_counter() - t0  # the whole process: start-up and result files too
        run_s, frac = (self.dir / "results" / "last_run_info.txt").read_text().split()[:2]
        if float(frac) != 1.0:
            raise RuntimeError(f"Brian2 binary stopped at {frac} of its run")
        return float(run_s)


def run_peer(venv: str, script: str, spec: dict, *args: str) -> dict:
    py = VENVS / venv / "bin" / "python"
    if not py.exists():
        return {"error": f"not installed (run scripts/setup_oracles.sh; {venv} venv missing)"}
    try:
        p = subprocess.run([str(py), str(PEERS / script), *args], input=json.dumps(spec),
                           capture_output=True, text=True, timeout=3600)
    except subprocess.TimeoutExpired:
        return {"error": "timed out"}
    if p.returncode != 0:
        return {"error": f"failed: {p.stderr.strip().splitlines()[-1] if p.stderr.strip() else p.returncode}"}
    return json.loads(p.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------- formatting
def fmt(x: float) -> str:
    if x >= 1e6:
        return f"{x / 1e6:.2f} M"
    if x >= 100:
        return f"{x:,.0f}"
    if x >= 1:
        return f"{x:.1f}"
    return f"{x:.3g}"


def spread(xs: list[float], f: Callable[[float], str] = fmt) -> str:
    return f"{f(statistics.median(xs))} ({f(min(xs))}-{f(max(xs))})"


def ratio_fmt(x: float) -> str:
    return f"{x:.3g}"


def machine() -> str:
    from machine import cpu_model  # benchmarks/machine.py

    import numba

    return f"{cpu_model()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, numba {numba.__version__}"


def main(argv: list[str] | None = None) -> int:
    from astrocpg.commandline import Parser  # one-line refusals, exit status 2

    ap = Parser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=9, help="repeats of every figure (>= 5; 9 by default, for a steadier median)")
    ap.add_argument("--min-s", type=float, default=1.0, help="seconds of work per repeat (>= 1)")
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--brian2-steps", type=int, default=4_000_000,
                    help="steps the Brian2 binary is built for (about 2 s of work)")
    ap.add_argument("--skip", nargs="*", default=[], help="any of: nengo lava brian2 numpy-brian2 cpg-batch")
    ap.add_argument("--quick", action="store_true", help="3 repeats of 0.3 s: a smoke test, not a measurement")
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results" / "emulator.md")
    a = ap.parse_args(argv)
    # checked before the first measurement (the table is written after all of them): one line, exit status 2
    skips = ("nengo", "lava", "brian2", "numpy-brian2", "cpg-batch")
    wrong = [k for k in a.skip if k not in skips]
    if wrong:
        ap.error(f"--skip {wrong[0]!r}: not one of {', '.join(skips)}")
    if a.batch < 1 or a.brian2_steps < 1:
        ap.error(f"--batch = {a.batch} / --brian2-steps = {a.brian2_steps}: each must be at least 1")
    if a.out is not None:
        from astrocpg.checks import check_file_to_write
        from astrocpg.errors import AstrocpgError

        try:
            check_file_to_write(str(a.out), "--out", "emulator.md")
        except AstrocpgError as e:
            ap.error(e.render("--out", who=False))
    if a.quick:
        a.repeats, a.min_s, a.brian2_steps = 3, 0.3, 600_000
    elif a.repeats < 5 or a.min_s < 1.0:
        print(f"--repeats = {a.repeats} / --min-s = {a.min_s}: a measurement needs >= 5 repeats of >= 1 s "
              "(use --quick for a smoke test)", file=sys.stderr)
        return 2

    started = datetime.datetime.now(datetime.timezone.utc)
    load0 = os.getloadavg()
    max_single = 30_000_000  # the hand-written LIF's input train (one byte a step)
    spec = network_spec(max_steps=max(a.brian2_steps, 250_000))
    print(f"LIF-64: {spec['n']} compartments, {len(spec['synapses'])} synapses, Poisson {RATE_HZ:g} Hz onto "
          f"{len(spec['input_targets'])}; CPG-64: build_cpg at {CPG_RATE_HZ:g} Hz; "
          f"{a.repeats} repeats of >= {a.min_s:g} s", flush=True)

    # ---- fast rows, interleaved rounds
    print("set-up and calibration ...", flush=True)
    lif = EmulatorRow("astrocpg LIF-64 (numba kernel, one core)", lif_network(spec))
    cpg = EmulatorRow("astrocpg CPG-64 (numba kernel, one core)", cpg_network())
    hand = NumbaLifRow(spec, max_single, vectorised=True)
    plain = NumbaLifRow(spec, max_single)
    fast: list[Row] = [lif, cpg, hand, plain]
    notes: list[str] = []
    brian: Brian2CppRow | None = None
    if "brian2" not in a.skip:
        print(f"Brian2 cpp_standalone: code generation and compilation for {a.brian2_steps:,} steps ...",
              flush=True)
        try:
            brian = Brian2CppRow(spec, a.brian2_steps)
            fast.append(brian)
        except RuntimeError as e:
            notes.append(f"Brian2 cpp_standalone: {e}")
    for r in (lif, cpg, hand, plain):
        r.calibrate(a.min_s, max_steps=max_single if r in (hand, plain) else None)
    times: dict[str, list[float]] = {r.name: [] for r in fast}
    walls: dict[str, list[float]] = {r.name: [] for r in fast}
    for i in range(a.repeats):
        print(f"round {i + 1}/{a.repeats} ...", flush=True)
        for r in fast:
            times[r.name].append(r.run())
            walls[r.name].append(r.wall)
    # The Poisson input equals the explicit train the peers get (over the first 200,000 steps).
    same_train = poisson_counts(spec, 200_000) == astrocpg_counts(spec, 200_000)

    def rates(r: Row) -> list[float]:
        return [r.steps / t for t in times[r.name]]

    # ---- slow peers, each in its own process
    slow = [
        ("numpy-brian2", "brian2", "Brian2 numpy", "brian2_bench.py", ("numpy",), 20_000, 900_000, False),
        ("nengo", "nengo", "nengo-loihi 1.1 emulator", "nengo_bench.py", (), 8_000, 400_000, True),
        ("lava", "lava", "Lava 0.10 fixed_pt (Loihi1SimCfg)", "lava_bench.py", (), 1_500, 50_000, True),
    ]
    slow_rows: list[dict] = []
    for key, venv, name, script, args, guess, max_steps, exact in slow:
        if key in a.skip or (key == "numpy-brian2" and "brian2" in a.skip):
            continue
        print(f"{name} ({a.repeats} repeats of >= {a.min_s:g} s) ...", flush=True)
        pspec = dict(network_spec(max_steps=max_steps), steps=guess, repeats=a.repeats, min_s=a.min_s,
                     max_steps=max_steps)
        r = run_peer(venv, script, pspec, *args)
        row: dict = dict(name=name, **r)
        if "error" not in r:
            if exact:
                same = r["spike_counts"] == astrocpg_counts(pspec, r["total_steps"])
                row["exact"] = f"{'yes' if same else 'NO'} (counts over {r['total_steps']:,} steps)"
            else:
                row["exact"] = "n/a (float model)"
        slow_rows.append(row)

    # ---- batch
    batch_rows: list[EmulatorRow] = []
    print(f"batch of {a.batch} (parallel kernel, {os.cpu_count()} cores) ...", flush=True)
    batch_rows.append(EmulatorRow(f"astrocpg LIF-64 x {a.batch:,}", lif_network(spec), batch=a.batch))
    if "cpg-batch" not in a.skip:
        batch_rows.append(EmulatorRow(f"astrocpg CPG-64 x {a.batch:,}", cpg_network(), batch=a.batch))
    cpu: dict[str, list[float]] = {}
    for r in batch_rows:
        r.steps = 100
        r.calibrate(a.min_s)
        times[r.name] = []
        cpu[r.name] = []
    for i in range(a.repeats):
        for r in batch_rows:
            c0 = time.process_time()
            times[r.name].append(r.run())
            cpu[r.name].append(time.process_time() - c0)
    load1 = os.getloadavg()

    # ---- table
    lif_r, cpg_r = rates(lif), rates(cpg)
    hand_r, plain_r = rates(hand), rates(plain)
    hand_same = hand.lif_counts(200_000) == plain.lif_counts(200_000)
    lines = [
        "# Emulator benchmark",
        "",
        f"{started:%Y-%m-%d %H:%M} UTC; {machine()}; load average {load0[0]:.1f} at the start, "
        f"{load1[0]:.1f} at the end.",
        "",
        f"LIF-64: {N} LIF compartments, {len(spec['synapses'])} random synapses, one Poisson input at "
        f"{RATE_HZ:g} Hz. CPG-64: the paper's CPG (build_cpg), sensory input {CPG_RATE_HZ:g} Hz. 1 step = 1 ms. "
        f"Each figure: median (min-max) of {a.repeats} repeats of >= {a.min_s:g} s of work; ratios: median of "
        "the per-round ratios (rows marked * interleaved round by round with astrocpg; the others run "
        "after, paired by repeat).",
        "",
        "Clocks: the rows marked * are timed in CPU time of the stepping thread (`time.thread_time`; "
        "Brian2's binary reports its loop's `std::clock()`, also CPU time), so that other processes on a "
        "shared machine slow them alike; their wall-clock rate is in its own column (Brian2's: the whole "
        "binary, start-up and result files included). The slow peers are timed in wall-clock time inside "
        "their own scripts (Lava runs several processes).",
        "",
        "| simulator | network | steps / repeat | steps/s | wall-clock steps/s | astrocpg LIF-64 / this "
        "| astrocpg CPG-64 / this | set-up s | spikes / repeat | bit-exact vs astrocpg |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---|",
    ]

    def ratio_cols(rs: list[float]) -> tuple[list[float], list[float]]:
        k = min(len(rs), len(lif_r))
        return ([lif_r[i] / rs[i] for i in range(k)], [cpg_r[i] / rs[i] for i in range(k)])

    def add(name: str, net: str, steps: int, rs: list[float], setup: float, spikes: Any, exact: str,
            wall: list[float] | None = None) -> None:
        rl, rc = ratio_cols(rs)
        w = spread([steps / t for t in wall]) if wall else "(same)"
        lines.append(f"| {name} | {net} | {steps:,} | {spread(rs)} | {w} | {spread(rl, ratio_fmt)} | "
                     f"{spread(rc, ratio_fmt)} | {setup:.1f} | {spikes if isinstance(spikes, str) else f'{spikes:,}'} | {exact} |")

    add("astrocpg (numba kernel, one core) *", "LIF-64", lif.steps, lif_r, lif.setup_s, lif.spikes,
        "yes (Poisson = explicit train)" if same_train else "NO: Poisson train differs", walls[lif.name])
    add("astrocpg (numba kernel, one core) *", "CPG-64", cpg.steps, cpg_r, cpg.setup_s, cpg.spikes, "(itself)",
        walls[cpg.name])
    add("hand-written numba LIF, vectorised int32: **machine limit, not bit-accurate, no trees** *", "LIF-64",
        hand.steps, hand_r, hand.setup_s, hand.spikes,
        "no (integer, but no wrap/limits/refractory); counts = the plain loop's: "
        + ("yes" if hand_same else "NO"), walls[hand.name])
    add("hand-written numba LIF, plain int64 loop (the first machine-limit row; not bit-accurate) *", "LIF-64",
        plain.steps, plain_r, plain.setup_s, plain.spikes, "no (as above)", walls[plain.name])
    brian_r: list[float] = []
    if brian is not None:
        brian_r = rates(brian)
        add("Brian2 cpp_standalone (binary's loop time) *", "LIF-64", brian.steps, brian_r, brian.setup_s,
            "-", "n/a (float model)", walls[brian.name])
    for row in slow_rows:
        if "error" in row:
            lines.append(f"| {row['name']} | LIF-64 | - | - | - | - | - | - | - | {row['error']} |")
            continue
        rs = [row["steps"] / t for t in row["run_s"]]
        add(row["name"], "LIF-64", row["steps"], rs, row["setup_s"], sum(row["spike_counts"]), row["exact"])
    lines += ["", f"Batches: wall-clock time on the machine's {os.cpu_count()} cores as the other processes "
              "leave them; the last column divides by the CPU time the process got instead (all threads), "
              f"times {os.cpu_count()}: what {os.cpu_count()} free cores would give.", "",
              "| batch (parallel kernel) | steps / repeat | compartment updates/s (wall) "
              f"| per CPU-second x {os.cpu_count()} | set-up s |",
              "|---|---:|---:|---:|---:|"]
    batch_ups: dict[str, list[float]] = {}
    g3 = lambda x: f"{x:.3g}"  # noqa: E731
    for r in batch_rows:
        ups = [r.steps * r.work / t for t in times[r.name]]
        ucpu = [r.steps * r.work / t * (os.cpu_count() or 1) for t in cpu[r.name]]
        batch_ups[r.name] = ups
        lines.append(f"| {r.name} copies | {r.steps:,} | {spread(ups, g3)} | {spread(ucpu, g3)} | "
                     f"{r.setup_s:.1f} |")

    # ---- targets
    def verdict(ok: bool) -> str:
        return "**met**" if ok else "**NOT met**"

    lines += ["", "Targets (the emulator's speed targets):", ""]
    for label, rs in (("LIF-64", lif_r), ("CPG-64", cpg_r)):
        if brian_r:
            k = min(len(rs), len(brian_r))
            m = statistics.median([rs[i] / brian_r[i] for i in range(k)])
            lines.append(f"- {label} single network >= {TARGET_VS_BRIAN2:g} x Brian2 cpp_standalone (median "
                         f"per-round ratio): {m:.2f} x: {verdict(m >= TARGET_VS_BRIAN2)}")
        else:
            lines.append(f"- {label} single network >= {TARGET_VS_BRIAN2:g} x Brian2 cpp_standalone: not measured "
                         "(Brian2 skipped or missing)")
        m = statistics.median([rs[i] / hand_r[i] for i in range(len(rs))])
        mp = statistics.median([rs[i] / plain_r[i] for i in range(len(rs))])
        lines.append(f"- {label} single network >= 1/3 of the hand-written numba LIF, vectorised (median "
                     f"per-round ratio): {m:.3f}: {verdict(m >= TARGET_VS_LIMIT)} (of the plain loop: {mp:.3f})")
    for name, ups in batch_ups.items():
        m = statistics.median(ups)
        lines.append(f"- {name} copies >= {TARGET_BATCH:.0e} compartment updates/s on {os.cpu_count()} cores "
                     f"(median): {m:.3g}: {verdict(m >= TARGET_BATCH)}")
    short = [f"{r.name} ({min(times[r.name]):.2f} s)" for r in fast + batch_rows if min(times[r.name]) < a.min_s]
    short += [f"{row['name']} ({min(row['run_s']):.2f} s)" for row in slow_rows
              if "error" not in row and min(row["run_s"]) < a.min_s]
    if short:
        lines.append(f"- repeats shorter than {a.min_s:g} s: {', '.join(short)}")
    lines += [f"- {n}" for n in notes]
    text = "\n".join(lines) + "\n"
    print()
    print(text)
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(text)
        print(f"written to {a.out.relative_to(REPO) if a.out.is_relative_to(REPO) else a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
