"""The controller: sensory rate in, one SNIP read per tick, joint targets out.

One `tick` = T_epoch emulator steps (10 x 1 ms = one 100 Hz control period), the
per-motor-neuron spike counts read once, decoded into 12 joint targets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..loihi import Emulator
from ..checks import check_names, check_rate, check_seed
from .decoder import JointDecoder, step_decode
from ..anatomy import JOINTS, MOTOR_NEURONS
from .hexapod import SENSORY, build_cpg
from .params import CpgParams, as_params, default_params
from .reflexes import SenseLink, add_danger, add_reflexes
from .senses import BodyReading, SensesConfig, senses_params
from .handover import add_handover
from .stroke import SG, StrokeDecoder, add_stroke


@dataclass(frozen=True)
class TickOutput:
    targets: np.ndarray  # (12,) rad, JOINTS order
    counts: np.ndarray  # (24,) spikes this tick, MOTOR_NEURONS order


class ChipInputs:
    """The loop's side of a controller on the emulator (`astrocpg.loop.Controller`):
    ``set_rates`` passes each named Poisson input's rate to the chip when it changes."""

    emulator: Emulator
    input_names: tuple[str, ...]
    _rates: dict[str, float]

    def set_rates(self, rates: Mapping[str, float]) -> None:
        """The rates (Hz) of named spike inputs, from the next step on; checked when they change."""
        current = self._rates
        for name, r in rates.items():
            if current.get(name) != r:
                if name not in self.input_names:
                    from ..errors import AstrocpgError

                    raise AstrocpgError(param="input", value=name,
                                        reason=f"is not an input of the network ({', '.join(self.input_names)})")
                r = check_rate(r, name, "controller")
                self.emulator.set_rate(name, r)
                current[name] = r


    decoder: JointDecoder
    t_epoch: int
    ticks: int
    link: SenseLink | None
    _motor_idx: np.ndarray
    _no_out = np.zeros(0)

    def step(self) -> np.ndarray:
        """The chip side of a tick (the controller's own)."""
        raise NotImplementedError

    def decode(self, counts: np.ndarray) -> np.ndarray:
        """The host side of a tick (the controller's own)."""
        raise NotImplementedError

    def step_decode(self, outs: Sequence[np.ndarray] = ()) -> tuple[np.ndarray, np.ndarray]:
        """``step`` then ``decode`` in one compiled call (the closed loop's fast path):
        (counts, targets), the same numbers, the targets also written into each array of
        ``outs`` (12 floats: e.g. the body's `direct_ctrl`). The targets returned are the
        decoder's own array: read them before the next tick, copy to keep them. With the
        senses on (the reflex channels), or where the chip takes its general path, it is
        ``step`` and ``decode``."""
        emu = self.emulator
        packs = emu.epoch_packs() if getattr(self, "link", None) is None and getattr(self, "_sg", None) is None \
            else None
        n = self.t_epoch
        if packs is None or type(n) is not int or n < 0 or len(outs) > 2:
            counts = self.step()
            q = self.decode(counts)
            for o in outs:
                o[:] = q
            return counts, q
        self.ticks += 1
        i32, i64, u64, bools, lay = packs
        d = self.decoder
        no = self._no_out
        counts = step_decode(n, emu.t, i32, i64, u64, bools, lay, self._motor_idx, d.theta, d._fe, d._dlh,
                             outs[0] if outs else no, outs[1] if len(outs) > 1 else no)
        emu.t += n
        return counts, d.theta


class CpgController(ChipInputs):
    """The 64-compartment CPG on the emulator, with its decoder."""

    joint_names = JOINTS
    motor_names = MOTOR_NEURONS

    def __init__(self, params: CpgParams | None = None, seed: int = 1, probes: tuple[str, ...] = (),
                 senses: "SensesConfig | str | None" = None, danger: bool = False) -> None:
        self.params = as_params(params)
        self.seed = check_seed(seed)
        probes = check_names(probes, "probes", who="controller")
        net, self.connections = build_cpg(self.params, rate_hz=0.0, seed=self.seed)
        # the body's senses and the reflex circuits (docs/senses.md); off: the paper's network
        self.senses = SensesConfig.parse(senses)
        sp = senses_params(self.params)
        add_reflexes(net, sp, self.senses, self.seed, coxa_delay=self.params.motor.coxa_delay)
        if self.params.stroke is not None:  # a stroke that grows with the drive (cpg/stroke.py)
            add_stroke(net, self.params.stroke, SENSORY)
        if self.params.handover is not None:  # the swing feet lowered before the phase ends (cpg/handover.py)
            add_handover(net, self.params.handover, self.params)
        if danger:  # the obstacle loop's inputs (docs/senses.md)
            add_danger(net, sp, self.seed, coxa_delay=self.params.motor.coxa_delay)
        self.emulator = Emulator(net, probes=probes)
        self.link = SenseLink(self.emulator, sp, self.senses) if self.senses.on else None
        self._motor_idx = np.array([self.emulator.index(n) for n in MOTOR_NEURONS])
        self.decoder = JointDecoder(self.params)
        self._sg: int | None = None
        if self.params.stroke is not None:
            self._sg = self.emulator.index(SG)
            self._read_idx = np.append(self._motor_idx, self._sg)
            self.decoder = StrokeDecoder(self.params)
        self.t_epoch = self.params.t_epoch
        self.input_names = tuple(self.emulator.net.input_names)
        self._rates = {SENSORY: 0.0}
        self.ticks = 0

    def reset(self) -> None:
        self.emulator.reset()
        self.decoder.reset()
        self._rates = {SENSORY: 0.0}
        self.ticks = 0
        if self.link is not None:
            self.link.reset()

    def feel(self, reading: BodyReading) -> None:
        """The body's reading of this tick sets the sense inputs of the next (no-op with senses off)."""
        if self.link is not None:
            self.link.feel(reading)

    def feel_signals(self, foot_forces_n: np.ndarray, tracking_error_rad: np.ndarray, roll_rad: float,
                     pitch_rad: float, yaw_rate_rad_s: float) -> None:
        """As `feel`, from the body's signals given one by one (recorded or made up)."""
        if self.link is not None:
            self.link.feel_signals(foot_forces_n, tracking_error_rad, roll_rad, pitch_rad, yaw_rate_rad_s)

    def step(self) -> np.ndarray:
        """The chip side of a tick at the rates set: T_epoch steps, one read of the motor counts."""
        self.ticks += 1
        if self._sg is not None:  # the stroke-gain neuron's count goes to its decoder
            if self.link is None:
                c = self.emulator.epoch_counts(self.t_epoch, self._read_idx)
                self.decoder.sg_count = int(c[-1])  # type: ignore[attr-defined]
                return c[:-1]
            self.link.counts = self.emulator.run_epoch(self.t_epoch)[0]
            self.decoder.sg_count = int(self.link.counts[self._sg])  # type: ignore[attr-defined]
            return self.link.counts[self._motor_idx]
        if self.link is None:
            return self.emulator.epoch_counts(self.t_epoch, self._motor_idx)
        self.link.counts = self.emulator.run_epoch(self.t_epoch)[0]
        return self.link.counts[self._motor_idx]

    def step_counts(self, rate_hz: float) -> np.ndarray:
        """The chip side of a tick: T_epoch steps at sensory ``rate_hz``, one read of the motor counts."""
        if rate_hz != self._rates[SENSORY]:
            r = check_rate(rate_hz, "rate_hz", "controller")
            self.emulator.set_rate(SENSORY, r)
            self._rates[SENSORY] = r
        return self.step()

    def decode(self, counts: np.ndarray) -> np.ndarray:
        """The host side of a tick: spike counts to joint targets (a copy), plus the reflex channels."""
        if self.link is None:
            return self.decoder.targets(counts)
        return self.link.add_to(self.decoder.targets(self.link.decoded_motor(counts)))

    def tick(self, rate_hz: float) -> TickOutput:
        """Run one control period at the given sensory rate (Hz)."""
        counts = self.step_counts(rate_hz)
        return TickOutput(self.decode(counts), counts)
