"""The one closed loop: inputs -> controller -> body, every 10 ms.

A tick k runs in this order (the only order; docs/architecture.md draws it):

1. every *input*, in the order given, sees the body's ``Measurement`` taken at the
   end of tick k - 1 (for k = 0: the measurement after ``reset``) and sets, in one
   shared dict, the rates (Hz) of the named spike inputs the chip receives during
   tick k: ``rates["sensory"] = 35.0``, ``rates["turn_left"] = 400.0``. A rate holds
   until an input sets it again; an input listed later sees (and may change) what
   the earlier ones set (a fault's dropout silences the schedule's sensory rate).
   An input may also act on the chip or the body directly (a fault silences a
   neuron, blocks a servo) through the loop it is given in ``start``;
2. the *controller* receives the rates (``set_rates``), runs one tick on the chip
   (``step``: T_epoch = 10 steps of 1 ms, one read of the motor neurons' spike
   counts, the SNIP) and decodes the counts into 12 joint targets (``decode``);
3. the *body* holds the targets for 10 ms (``set_targets``, ``advance``) and is
   measured (``measure``);
4. the recorder, if any, logs the tick; each input's ``after_tick`` sees the new
   measurement.

How a sensed quantity reaches the chip, in an input's ``update``::

    class FootLoad:                      # rate-codes the left front foot's load
        def start(self, loop, n_ticks): self.body = loop.body
        def update(self, k, m, rates):
            rates["load_LF"] = min(1000.0, 20.0 * self.body.foot_forces()[0])
        def after_tick(self, k, m): pass

``load_LF`` must be a Poisson input of the controller's network
(``controller.input_names``); the emulator draws its spikes, seeded, during the
next tick. Nothing here is specific to the CPG: a hand-written controller
(examples/sine_tripod.py) plugs into the same loop.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Mapping, Protocol, Sequence, runtime_checkable

import numpy as np

from ..cpg.hexapod import SENSORY
from ..cpg.params import TICK_S
from ..errors import AstrocpgError
from ..robot.physics import Measurement


@runtime_checkable
class Controller(Protocol):
    """What the loop steps: rates of named spike inputs in, joint targets out.

    ``input_names``: the inputs ``set_rates`` accepts; ``motor_names``: what the counts
    returned by ``step`` index (the recorder logs them; may be empty).
    """

    input_names: tuple[str, ...]
    motor_names: tuple[str, ...]

    def set_rates(self, rates: Mapping[str, float]) -> None:
        """The rates (Hz) of the named inputs from the next step on."""

    def step(self) -> np.ndarray:
        """One control tick on the chip: the motor neurons' spike counts."""

    def decode(self, counts: np.ndarray) -> np.ndarray:
        """The counts of one tick -> 12 joint targets (rad, `anatomy.JOINTS` order)."""


@runtime_checkable
class Body(Protocol):
    """What the loop drives: the MuJoCo `Hexapod`, or a real robot with the same surface."""

    def set_targets(self, q: np.ndarray) -> None: ...

    def advance(self, dt: float) -> None: ...

    def measure(self) -> Measurement: ...


@runtime_checkable
class Input(Protocol):
    """Sees each tick's measurement and sets what the chip receives on the next tick."""

    def start(self, loop: "ClosedLoop", n_ticks: int | None) -> None:
        """Before the first tick: check against the controller and body, size any logs
        (``n_ticks`` is None for an open-ended run, e.g. a ROS node)."""

    def update(self, k: int, m: Measurement, rates: dict[str, float]) -> None:
        """Set (or change) ``rates`` for tick ``k`` from ``m``, the body at its start."""

    def after_tick(self, k: int, m: Measurement) -> None:
        """After tick ``k``: ``m`` is the body at its end."""


#: What an input that does not read the body (``reads_measurement = False``) is handed
#: on the loop's fast path instead of a measurement: every number NaN, nothing touching.
UNMEASURED = Measurement(time_s=math.nan, position=(math.nan, math.nan, math.nan), heading_rad=math.nan,
                         roll_rad=math.nan, pitch_rad=math.nan, body_height_m=math.nan,
                         forward_velocity_m_s=math.nan, lateral_velocity_m_s=math.nan,
                         foot_contacts=(False,) * 6, torso_contact=False, fallen=False,
                         yaw_rate_rad_s=math.nan)


class InputBase:
    """An input that does nothing at start and after a tick (subclass and write ``update``).

    ``reads_measurement``: False in an input whose ``update`` and ``after_tick`` never read
    their measurement (a schedule's), so that a loop of such inputs need not make one
    (`ClosedLoop.run`'s fast path hands them `UNMEASURED`); an input without the
    attribute counts as reading it."""

    reads_measurement: bool = True

    def start(self, loop: "ClosedLoop", n_ticks: int | None) -> None:
        pass

    def update(self, k: int, m: Measurement, rates: dict[str, float]) -> None:
        pass

    def after_tick(self, k: int, m: Measurement) -> None:
        pass


class Recorder(Protocol):
    """Logs each tick (`loop.record.WalkRecorder` keeps every column of ticks.csv)."""

    def record(self, k: int, m: Measurement, rates: Mapping[str, float], targets: np.ndarray,
               counts: np.ndarray) -> None: ...


class HeldTargets:
    """A controller that holds targets set from outside (the ROS simulator node's: its
    targets arrive on topics); it has no spike inputs and no motor counts."""

    input_names: tuple[str, ...] = ()
    motor_names: tuple[str, ...] = ()

    def __init__(self, n_joints: int = 12) -> None:
        self.targets = np.zeros(n_joints)
        self._none = np.zeros(0, dtype=np.int64)

    def hold(self, q: np.ndarray) -> None:
        """The targets of the next ticks."""
        self.targets[:] = q

    def set_rates(self, rates: Mapping[str, float]) -> None:
        if rates:
            raise AstrocpgError(param="input", value=next(iter(rates)), reason="held targets take no spike input")

    def step(self) -> np.ndarray:
        return self._none

    def decode(self, counts: np.ndarray) -> np.ndarray:
        return self.targets.copy()


class ClosedLoop:
    """One controller, one body, the inputs between them, ticked at 100 Hz.

    ``start()`` takes the body's first measurement (the body is not reset: a caller
    resets it, or a real robot stands where it stands); ``tick()`` runs one tick;
    ``run(n)`` runs n. ``timing_s`` sums where the wall-clock time went.
    ``unmeasured_path``: whether ``run`` may take its fast path (`_run_unmeasured`) when
    no input reads the body; off, every tick is ``tick()`` (the benchmark times both).
    """

    unmeasured_path: bool = True

    def __init__(self, controller: Controller, body: Body, inputs: Sequence[Input] = (), *,
                 recorder: Recorder | None = None, tick_s: float = TICK_S) -> None:
        self.controller = controller
        self.body = body
        self.inputs = tuple(inputs)
        self.recorder = recorder
        self.tick_s = tick_s
        self.k = 0
        self.rates: dict[str, float] = {}
        self.measurement: Measurement | None = None
        self.timing_s = {"emulator_s": 0.0, "decoder_s": 0.0, "physics_s": 0.0, "logging_s": 0.0}
        self.wall_s = 0.0
        self.cpu_s = 0.0  # process CPU time of the last `run` (robust to other processes' load)

    def start(self, n_ticks: int | None = None) -> Measurement:
        """Measure the body and start every input; tick 0 comes next."""
        self.k = 0
        self.rates = {}
        self.measurement = self.body.measure()
        for inp in self.inputs:
            inp.start(self, n_ticks)
        return self.measurement

    def tick(self) -> Measurement:
        """One tick (module docstring): inputs, chip, decoder, body, record."""
        if self.measurement is None:
            self.start()
        m = self.measurement
        assert m is not None
        k = self.k
        rates = self.rates
        ctl, body = self.controller, self.body
        clock = time.perf_counter
        w0 = clock()
        for inp in self.inputs:
            inp.update(k, m, rates)
        ctl.set_rates(rates)
        a = clock()
        counts = ctl.step()
        b = clock()
        targets = ctl.decode(counts)
        c = clock()
        body.set_targets(targets)
        body.advance(self.tick_s)
        m = body.measure()
        d = clock()
        if self.recorder is not None:
            self.recorder.record(k, m, rates, targets, counts)
        for inp in self.inputs:
            inp.after_tick(k, m)
        e = clock()
        t = self.timing_s
        t["emulator_s"] += b - a
        t["decoder_s"] += c - b
        t["physics_s"] += d - c
        t["logging_s"] += (a - w0) + (e - d)
        self.measurement = m
        self.k = k + 1
        return m

    def run(self, n_ticks: int, *, on_tick: Callable[[int], Any] | None = None,
            progress: Callable[[int, int], None] | None = None) -> Measurement:
        """``start`` and ``n_ticks`` ticks; ``on_tick(k)`` after each, ``progress(done, n)``
        once every input has started (``done`` 0), every 100 ticks and at the end. Returns
        the last measurement. On the fast path (`_run_unmeasured`) ``measurement`` is made
        at the end only: a callback reads the body itself."""
        m = self.start(n_ticks)
        if progress is not None:
            progress(0, n_ticks)
        cpu0 = time.process_time()
        wall0 = time.perf_counter()
        rec = self.recorder
        if (self.unmeasured_path and rec is not None and getattr(rec, "measures_body", False)
                and getattr(rec, "body", None) is self.body
                and not any(getattr(inp, "reads_measurement", True) for inp in self.inputs)):
            m = self._run_unmeasured(n_ticks, on_tick, progress)
        else:
            tick = self.tick
            for k in range(n_ticks):
                m = tick()
                if on_tick is not None:
                    on_tick(k)
                if progress is not None and (k % 100 == 99 or k == n_ticks - 1):
                    progress(k + 1, n_ticks)
        self.wall_s = time.perf_counter() - wall0
        self.cpu_s = time.process_time() - cpu0
        # whatever the parts did not take (callbacks, Python around them) counts as logging
        t = self.timing_s
        t["logging_s"] = self.wall_s - t["emulator_s"] - t["decoder_s"] - t["physics_s"]
        return m

    def _run_unmeasured(self, n_ticks: int, on_tick: Callable[[int], Any] | None,
                        progress: Callable[[int, int], None] | None) -> Measurement:
        """`run`'s ticks when no input reads the body and the recorder logs it straight
        from the body's arrays (``record_body``): the same ticks in the same order, with no
        `Measurement` made between them (the inputs see `UNMEASURED`), and the chip's
        epoch and the decoder in one call where the controller offers ``step_decode``
        (writing the targets into the body's ``direct_ctrl`` when it offers one).
        The last measurement is made once, at the end."""
        ctl, body, inputs = self.controller, self.body, self.inputs
        rec: Any = self.recorder
        record = rec.record_body
        rates = self.rates
        set_rates, set_targets, advance = ctl.set_rates, body.set_targets, body.advance
        step_decode = getattr(ctl, "step_decode", None)
        direct_ctrl = getattr(body, "direct_ctrl", None) if step_decode is not None else None
        step, decode = ctl.step, ctl.decode
        tick_s = self.tick_s
        clock = time.perf_counter
        nan = math.nan
        chip = phys = log = 0.0
        for k in range(n_ticks):
            w0 = clock()
            for inp in inputs:
                inp.update(k, UNMEASURED, rates)
            set_rates(rates)
            a = clock()
            ctrl = direct_ctrl() if direct_ctrl is not None else None
            if ctrl is not None and step_decode is not None:  # the targets into the body's controls, same call
                counts, targets = step_decode(ctrl)
            else:
                if step_decode is not None:
                    counts, targets = step_decode()
                else:
                    counts = step()
                    targets = decode(counts)
                set_targets(targets)
            b = clock()
            advance(tick_s)
            c = clock()
            record(k, rates.get(SENSORY, nan), targets, counts)
            for inp in inputs:
                inp.after_tick(k, UNMEASURED)
            e = clock()
            chip += b - a
            phys += c - b
            log += (a - w0) + (e - c)
            self.k = k + 1
            if on_tick is not None:
                on_tick(k)
            if progress is not None and (k % 100 == 99 or k == n_ticks - 1):
                progress(k + 1, n_ticks)
        t = self.timing_s
        t["emulator_s"] += chip  # the decoder's share (and the targets' write) in the same compiled call
        t["physics_s"] += phys
        t["logging_s"] += log
        self.measurement = body.measure()
        return self.measurement


def run_loop(controller: Controller, body: Body, n_ticks: int, inputs: Sequence[Input] = (), *,
             recorder: Recorder | None = None, on_tick: Callable[[int], Any] | None = None,
             progress: Callable[[int, int], None] | None = None) -> ClosedLoop:
    """Run ``n_ticks`` ticks of a new `ClosedLoop`; returns it (its recorder holds the log)."""
    loop = ClosedLoop(controller, body, inputs, recorder=recorder)
    loop.run(n_ticks, on_tick=on_tick, progress=progress)
    return loop
