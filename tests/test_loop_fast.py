"""The closed loop's fast path (no `Measurement` between ticks, chip and decoder in one
compiled call, the recorder reading MuJoCo's arrays) logs what its per-tick path logs,
bit for bit; an input that reads the body keeps the per-tick path."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from astrocpg.cpg.commands import CommandSchedule
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.faults import FaultSchedule
from astrocpg.loop import UNMEASURED, ClosedLoop, InputBase, WalkLog, run_walk
from astrocpg.robot.physics import Measurement


def _walk(fast: bool, **kw: Any) -> tuple[WalkLog, list[str]]:
    """The log of a run on the chosen path, and which path(s) `ClosedLoop.run` took."""
    taken: list[str] = []
    orig_fast, orig_tick = ClosedLoop._run_unmeasured, ClosedLoop.tick

    def fast_spy(self: ClosedLoop, *a: Any) -> Measurement:
        taken.append("fast")
        return orig_fast(self, *a)

    def tick_spy(self: ClosedLoop) -> Measurement:
        if not taken or taken[-1] != "tick":
            taken.append("tick")
        return orig_tick(self)

    mp = pytest.MonkeyPatch()
    mp.setattr(ClosedLoop, "_run_unmeasured", fast_spy)
    mp.setattr(ClosedLoop, "tick", tick_spy)
    mp.setattr(ClosedLoop, "unmeasured_path", fast)
    try:
        log = run_walk(kw.pop("schedule", None), kw.pop("duration_s", 2.0), **kw)
    finally:
        mp.undo()
    return log, taken


COLUMNS = ("time_s", "rate_hz", "position", "heading_rad", "body_height_m", "forward_velocity_m_s",
           "lateral_velocity_m_s", "foot_contacts", "foot_forces", "fallen", "targets", "joint_positions",
           "counts", "qpos", "joint_velocities", "actuator_forces", "com_xy", "feet_xy", "command_index")


def _same(a: WalkLog, b: WalkLog) -> None:
    for c in COLUMNS:
        x, y = getattr(a, c), getattr(b, c)
        assert x.dtype == y.dtype and x.shape == y.shape, c
        assert np.array_equal(x, y, equal_nan=True), c
    assert a.energy == b.energy


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_fast_path_logs_what_the_tick_path_logs(seed: int) -> None:
    sched = RateSchedule.parse("0:40,1.4:20")
    fast, took = _walk(True, schedule=sched, seed=seed)
    slow, took_slow = _walk(False, schedule=sched, seed=seed)
    assert took == ["fast"] and took_slow == ["tick"]
    _same(fast, slow)
    # it walked (every foot lifted and set down, the torso moved on): the comparison is of a gait
    assert fast.foot_contacts.any(axis=0).all() and (~fast.foot_contacts).any(axis=0).all()
    assert fast.position[-1, 0] - fast.position[0, 0] > 0.02


def test_fast_path_under_commands_and_a_stuck_servo() -> None:
    """The multi-gait CPG, and servo faults (a stuck servo: the body's checked ``set_targets``)."""
    cmds = CommandSchedule.parse("0:rate=35,gait=tripod;1:gait=tetrapod,turn=0.5")
    fast, took = _walk(True, commands=cmds, seed=2)
    slow, _ = _walk(False, commands=cmds, seed=2)
    assert took == ["fast"]
    _same(fast, slow)
    faults = FaultSchedule(["0.6:stuck:RM_coxa", "1.0:limp:LF_tibia", "0.8:dropout:sensory:0.4", "1.2:noise:sensory:10"])
    fast, took = _walk(True, schedule=RateSchedule.constant(35), faults=faults, seed=3)
    slow, _ = _walk(False, schedule=RateSchedule.constant(35), faults=faults, seed=3)
    assert took == ["fast"]
    _same(fast, slow)


class _Reads(InputBase):
    """An input that reads the body (no ``reads_measurement = False``)."""

    def __init__(self) -> None:
        self.seen: list[float] = []

    def update(self, k: int, m: Measurement, rates: dict[str, float]) -> None:
        self.seen.append(m.time_s)


def test_an_input_that_reads_the_body_gets_each_measurement() -> None:
    reads = _Reads()
    log, took = _walk(True, schedule=RateSchedule.constant(30), inputs=[reads], duration_s=0.5)
    assert took == ["tick"]
    # tick k sees the body at its start: the settled pose at 0, then the end of tick k - 1
    assert reads.seen[0] == 0.0 and np.allclose(reads.seen[1:], log.time_s[:-1])
    assert all(np.isnan([UNMEASURED.time_s, UNMEASURED.heading_rad, *UNMEASURED.position]))


def test_rough_ground_keeps_the_tick_path() -> None:
    """A height field's ground height stays with `Hexapod.measure` (the per-tick path)."""
    _, took = _walk(True, schedule=RateSchedule.constant(30), terrain="rough:10", duration_s=0.3)
    assert took == ["tick"]


def test_fast_path_ends_on_the_body_the_tick_path_ends_on() -> None:
    """The last measurement (the commanded targets behind its tracking errors included)."""
    from astrocpg.cpg.controller import CpgController
    from astrocpg.loop import RateInput, WalkRecorder
    from astrocpg.robot import Hexapod

    ends = []
    for fast in (True, False):
        ctl, body = CpgController(seed=2), Hexapod()
        body.reset()
        loop = ClosedLoop(ctl, body, [RateInput(RateSchedule.constant(35.0))], recorder=WalkRecorder(body, 150, 24))
        loop.unmeasured_path = fast
        ends.append(loop.run(150))
    assert ends[0] == ends[1]
    assert any(abs(e) > 1e-4 for e in ends[0].tracking_error_rad)


def test_step_decode_with_the_senses_on_is_step_and_decode() -> None:
    """The reflex channels' controller takes its own ``step`` and ``decode`` in ``step_decode``."""
    from astrocpg.cpg.controller import CpgController

    a, b = CpgController(seed=1, senses="on"), CpgController(seed=1, senses="on")
    out = np.zeros(12)
    for ctl in (a, b):
        ctl.set_rates({"sensory": 35.0})
    for _ in range(60):
        ca, qa = a.step_decode((out,))
        cb = b.step()
        qb = b.decode(cb)
        assert np.array_equal(ca, cb) and np.array_equal(qa, qb) and np.array_equal(out, qb)


@pytest.mark.parametrize("n", [-1, 0, 2.5, True])
def test_a_recorder_refuses_a_tick_count_that_is_not_a_run(n: Any) -> None:
    """WalkRecorder(body, n, ...) holds n ticks: a count below one is refused naming n, not
    numpy's "negative dimensions" from inside the table it allocates."""
    from astrocpg.errors import AstrocpgError
    from astrocpg.loop import WalkRecorder
    from astrocpg.robot import Hexapod

    with pytest.raises(AstrocpgError, match=r"^WalkRecorder: n = .* must be an integer 1\.\."):
        WalkRecorder(Hexapod(), n, 24)
    with pytest.raises(AstrocpgError, match=r"^WalkRecorder: n_motors = -1 must be an integer >= 0"):
        WalkRecorder(Hexapod(), 10, -1)
