"""The closed loop at 100 Hz, in-process: inputs -> controller tick -> physics 10 ms -> measurement.

`ClosedLoop` (loop/core.py) is the package's only closed loop: each tick its inputs
(loop/inputs.py: a rate schedule, a command schedule, the target sensor, a fault
schedule, or your own) see the body's last measurement and set the rates of the
chip's named spike inputs; the controller runs T_epoch = 10 emulator steps of 1 ms,
reads the motor neurons' spike counts once (the SNIP) and decodes them into 12 joint
targets; the MuJoCo hexapod advances 10 ms. `run_walk` builds the usual run of it
(the paper's CPG or the multi-gait CPG on a new hexapod) and returns every tick's
measurements as a `WalkLog`.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from ..checks import check_duration, check_seed
from ..cpg.commands import CommandSchedule
from ..cpg.controller import CpgController
from ..cpg.gaits import GaitController, gaits_params
from ..cpg.params import TICK_S, CpgParams, as_params, default_params
from ..cpg.schedule import RateSchedule
from ..errors import AstrocpgError
from ..faults import FaultSchedule
from ..loihi.energy import energy_estimate
from ..robot import Hexapod
from ..robot.terrain import Terrain
from .core import UNMEASURED, Body, ClosedLoop, Controller, HeldTargets, Input, InputBase, Recorder, run_loop
from .inputs import CommandInput, FaultInput, RateInput, TargetInput
from .record import WalkLog, WalkRecorder
from .senses import SenseInput
from ..cpg.senses import SensesConfig
from ..robot.obstacles import Obstacle, parse_obstacles

__all__ = [
    "TICK_S", "Body", "ClosedLoop", "CommandInput", "Controller", "FaultInput", "HeldTargets", "Input",
    "InputBase", "RateInput", "Recorder", "SenseInput", "TargetInput", "WalkLog", "WalkRecorder", "run_loop", "run_walk",
    "segment_speeds", "walk_log", "UNMEASURED",
]


def run_walk(
    schedule: RateSchedule | None,
    duration_s: float,
    *,
    seed: int = 1,
    params: CpgParams | None = None,
    on_tick: Callable[[int, Hexapod], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
    faults: FaultSchedule | None = None,
    terrain: Terrain | str | None = None,
    commands: CommandSchedule | None = None,
    controller: Controller | None = None,
    inputs: Sequence[Input] = (),
    senses: "SensesConfig | str | None" = None,
    obstacles: "Sequence[str | Obstacle | Sequence[float]] | None" = None,
) -> WalkLog:
    """Walk the robot under ``schedule`` for ``duration_s`` seconds.

    ``faults`` (`astrocpg.faults.FaultSchedule`) are checked against the run and the
    network before the first tick, then applied at their times (docs/reliability.md).
    ``terrain``: the ground, ``"flat"`` (default), ``"rough:H_MM"`` (bumps placed by
    ``seed``), ``"slope:DEG"`` or ``"steps:H_MM"`` (robot.terrain).
    ``commands`` (`cpg.commands.CommandSchedule`): run the multi-gait CPG (`cpg.gaits`)
    under gait, turn, direction and rate commands instead; the rates then come from the
    commands and ``schedule`` may be None.
    ``controller``: your own (`astrocpg.loop.Controller`) instead of the CPG; ``inputs``:
    more inputs, after the schedule's (and before the faults').
    ``senses``: ``"on"``, ``"off"`` (default) or a list of reflexes (``"elevator,heading"``):
    the CPG built with its sense inputs and reflex circuits, and a `SenseInput` that feeds
    them each tick (docs/senses.md); off is the network without them, spike for spike.
    ``obstacles``: cylinders ``"X,Y,R"`` standing in the world (`robot.Obstacle`).
    """
    sense_cfg = SensesConfig.parse(senses)
    ground = Terrain.parse(terrain)
    obs = parse_obstacles(obstacles, ground)  # before the CPG is built: one line, at once
    duration_s = check_duration(duration_s, min_s=TICK_S, who="walk")
    seed = check_seed(seed)
    if schedule is not None and not isinstance(schedule, RateSchedule):
        raise AstrocpgError(param="schedule", value=schedule, who="run_walk",
                            reason="must be a RateSchedule (RateSchedule.parse('0:30') or .constant(30)) or None")
    params = as_params(params)
    n = int(round(duration_s / TICK_S))
    ctl: Controller
    first: list[Input] = []
    cmd_input: CommandInput | None = None
    if controller is not None:
        ctl = controller
    elif commands is not None:
        ctl = GaitController(params, seed=seed, senses=sense_cfg)
    elif schedule is None:
        raise AstrocpgError(param="schedule", value=None, reason="is needed without commands", who="walk")
    else:
        ctl = CpgController(params, seed=seed, senses=sense_cfg)
    if commands is not None:
        cmd_input = CommandInput(commands, gaits_params(getattr(ctl, "params", None) or default_params()))
        first.append(cmd_input)
    elif schedule is not None:
        first.append(RateInput(schedule))
    hx = Hexapod(terrain=ground, terrain_seed=seed, obstacles=obs)
    hx.reset()
    recorder = WalkRecorder(hx, n, len(ctl.motor_names))
    sense_input = SenseInput() if sense_cfg.on and controller is None else None
    if sense_input is not None:
        first.append(sense_input)
    extra = [FaultInput(faults, duration_s)] if faults is not None else []
    loop = ClosedLoop(ctl, hx, [*first, *inputs, *extra], recorder=recorder)
    cb = None if on_tick is None else (lambda k: on_tick(k, hx))
    loop.run(n, on_tick=cb, progress=progress)
    cmd_idx = cmd_input.index[:n] if cmd_input is not None else np.zeros(n, np.int32)
    w = walk_log(loop, recorder, terrain=str(ground), terrain_seed=seed, commands=commands,
                 command_index=cmd_idx)
    w.senses = str(sense_cfg)
    w.obstacles = hx.obstacles
    if sense_input is not None:
        w.reflex_lift_rad, w.reflex_posture_rad = sense_input.lift_rad, sense_input.posture_rad
    return w


def walk_log(loop: ClosedLoop, recorder: WalkRecorder, *, terrain: str, terrain_seed: int,
             commands: CommandSchedule | None = None, command_index: np.ndarray | None = None) -> WalkLog:
    """The `WalkLog` of a finished run: the recorder's arrays, the chip's energy estimate
    (for a controller on the emulator), wall time and where it went."""
    import mujoco

    n = recorder.n
    body = recorder.body
    w = WalkLog(**recorder.arrays, terrain=terrain, terrain_seed=terrain_seed, commands=commands,
                command_index=(np.zeros(n, np.int32) if command_index is None else command_index.astype(np.int32)))
    emulator = getattr(loop.controller, "emulator", None)
    w.energy = energy_estimate(emulator) if emulator is not None else {}
    w.wall_s = loop.wall_s
    w.cpu_s = loop.cpu_s
    w.timing_s = dict(loop.timing_s)
    w.weight_N = float(mujoco.mj_getTotalmass(body.model) * np.linalg.norm(body.model.opt.gravity))
    return w


def segment_speeds(log: WalkLog, schedule: RateSchedule) -> list[dict[str, float]]:
    """Mean world-x speed in each schedule segment (`astrocpg.measures.segment_x_speeds`)."""
    from ..measures import segment_x_speeds

    return segment_x_speeds(log.time_s, log.position, schedule)
