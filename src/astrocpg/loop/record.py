"""The per-tick log of a walk: `WalkLog` (arrays) and the recorder that fills it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numba
import numpy as np

from ..anatomy import FEET, JOINTS, LEGS
from ..checks import MAX_DURATION_S, check_count
from ..cpg.commands import CommandSchedule
from ..cpg.hexapod import SENSORY
from ..cpg.params import TICK_S
from ..robot import Hexapod
from ..robot.physics import CONTACT_FORCE_N, FALL_HEIGHT_M, FALL_TILT_RAD, Measurement

#: The most ticks one recorder holds: the longest run any command accepts (a day).
MAX_TICKS = int(round(MAX_DURATION_S / TICK_S))


@dataclass
class WalkLog:
    """Per-tick arrays of one run (tick k ends at time (k + 1) * 10 ms)."""

    time_s: np.ndarray
    rate_hz: np.ndarray  # the sensory input's rate during the tick (NaN: the controller has none)
    position: np.ndarray  # (n, 3)
    heading_rad: np.ndarray
    body_height_m: np.ndarray
    forward_velocity_m_s: np.ndarray
    lateral_velocity_m_s: np.ndarray
    foot_contacts: np.ndarray  # (n, 6) bool, LEGS order
    foot_forces: np.ndarray  # (n, 6) N, normal force of each foot's floor contact, LEGS order
    fallen: np.ndarray  # (n,) bool
    targets: np.ndarray  # (n, 12) rad
    joint_positions: np.ndarray  # (n, 12) rad
    counts: np.ndarray  # (n, motors) spikes per tick, the controller's motor_names order
    qpos: np.ndarray  # (n, nq) MuJoCo generalized positions at the end of each tick (for replay and video)
    joint_velocities: np.ndarray  # (n, 12) rad/s, JOINTS order
    #: (n, 12) N m: each servo's actuator force (MuJoCo ``actuator_force``) at the end of the tick
    actuator_forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 12)))

    @property
    def orientation_wxyz(self) -> np.ndarray:
        """(n, 4) torso orientation quaternions (w, x, y, z), from the logged free joint."""
        return self.qpos[:, 3:7]
    timing_s: dict[str, float] = field(default_factory=dict)
    wall_s: float = 0.0
    cpu_s: float = 0.0  # process CPU time of the loop's ticks
    energy: dict[str, float | int | str] = field(default_factory=dict)
    terrain: str = "flat"  # the ground's spec (robot.terrain); rough bumps come from terrain_seed
    terrain_seed: int = 1
    # Centre of mass and feet seen from above (static stability), and the commands.
    com_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # (n, 2) m, whole robot
    feet_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 2)))  # (n, 6, 2) m, LEGS order
    commands: CommandSchedule | None = None  # the command schedule of a --commands run
    command_index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))  # (n,) into commands
    weight_N: float = 0.0  # the robot's weight (total mass x g), for the cost of transport
    # The senses (docs/senses.md): which reflexes ran, and per tick the reflex channels'
    # tibia offsets (rad, LEGS order; empty with senses off).
    senses: str = "off"
    obstacles: tuple[Any, ...] = ()  # the cylinders standing in the world (robot.Obstacle)
    reflex_lift_rad: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))
    reflex_posture_rad: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))

    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1]) if len(self.time_s) else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.duration_s / self.wall_s if self.wall_s > 0 else float("inf")

    @property
    def fell(self) -> bool:
        return bool(self.fallen.any())


class WalkRecorder:
    """Fills the arrays of a `WalkLog` for ``n`` ticks of a MuJoCo `Hexapod`.

    Per tick, one compiled call copies the measurement's scalars and contacts, the
    targets and counts, and what MuJoCo holds (``qpos``, ``qvel``, the actuator forces,
    the feet's forces, the centre of mass and the feet) into one row of a float table
    (and a row of contacts and of counts); ``arrays`` cuts the `WalkLog` columns out of
    the table once, at the end: the same numbers, one call per tick."""

    def __init__(self, body: Hexapod, n: int, n_motors: int) -> None:
        n = check_count(n, "n", hi=MAX_TICKS, who="WalkRecorder")
        n_motors = check_count(n_motors, "n_motors", lo=0, who="WalkRecorder")
        self.body = body
        self.n = n
        m, d = body.model, body.data
        self._qadr = body._qadr
        self._vadr = body._vadr
        self._root_q = body._root_qadr
        self._root_v = body._root_vadr
        self._torso = m.body("torso").id
        self._feet = np.array([m.geom(f).id for f in FEET], dtype=np.int64)
        self._forces = body.foot_forces
        # MuJoCo's buffers, as views held once (their memory does not move)
        self._src = (d.qpos, d.qvel, d.actuator_force, d.subtree_com, d.geom_xpos)
        # a foot's force: one sensor value on the plane (read in the copy), a sum over the
        # contact slots on a height field (summed by Hexapod.foot_forces, then copied)
        self._plane = body._foot_slots == 1
        self._sensordata = d.sensordata
        self._force_adr = (body._foot_fn_adr if self._plane else np.arange(len(LEGS))).astype(np.int64)
        widths = {"scalars": 5, "forces": len(LEGS), "targets": len(JOINTS), "qpos": m.nq, "qvel": m.nv,
                  "act": len(JOINTS), "com": 2, "feet": 2 * len(LEGS)}
        self._cols: dict[str, slice] = {}
        o = 0
        for name, w in widths.items():
            self._cols[name] = slice(o, o + w)
            o += w
        self._lay = np.array([self._cols[k].start for k in widths], dtype=np.int64)
        self._rows = np.empty((n, o))
        self._contacts = np.empty((n, len(LEGS)), bool)
        self._counts = np.empty((n, n_motors), np.int32)
        # `record_body`: the measurement's own rules in the copy (on the plane only: a
        # height field's ground height and summed slots stay with Hexapod.measure)
        self.measures_body = self._plane and body.heightfield is None
        self._ix = np.array([*self._lay, self._torso, self._root_q, body._torso_adr, *self._force_adr,
                             *self._feet], dtype=np.int64)
        self._data = d

    def record(self, k: int, m: Measurement, rates: Mapping[str, float], targets: np.ndarray,
               counts: np.ndarray) -> None:
        qpos, qvel, act, com, xpos = self._src
        _record_tick(k, self._rows, self._lay, m.time_s, rates.get(SENSORY, np.nan), m.heading_rad,
                     m.body_height_m, m.fallen, self._contacts, m.foot_contacts, self._counts, counts,
                     self._sensordata if self._plane else self._forces(), self._force_adr, targets, qpos, qvel,
                     act, com, self._torso, xpos, self._feet)

    def record_body(self, k: int, rate_hz: float, targets: np.ndarray, counts: np.ndarray) -> None:
        """`record` of the measurement ``body.measure()`` would return now, read from
        MuJoCo's arrays in the same compiled call (time, heading, height, contacts and
        fallen by `Hexapod.measure`'s rules, bit for bit): no `Measurement` is made.
        Only when ``measures_body`` (flat ground)."""
        qpos, qvel, act, com, xpos = self._src
        _record_measured(k, self._rows, self._ix, self._data.time, rate_hz, self._contacts, self._counts, counts,
                         self._sensordata, targets, qpos, qvel, act, com, xpos)

    @property
    def arrays(self) -> dict[str, Any]:
        """The `WalkLog` columns of the ticks recorded."""
        r, c = self._rows, self._cols

        def col(name: str) -> np.ndarray:
            return np.ascontiguousarray(r[:, c[name]])

        s, q, v = col("scalars"), col("qpos"), col("qvel")
        rq, rv = self._root_q, self._root_v
        return {
            "time_s": s[:, 0].copy(), "rate_hz": s[:, 1].copy(), "position": q[:, rq : rq + 3].copy(),
            "heading_rad": s[:, 2].copy(), "body_height_m": s[:, 3].copy(),
            "forward_velocity_m_s": v[:, rv].copy(), "lateral_velocity_m_s": v[:, rv + 1].copy(),
            "foot_contacts": self._contacts, "foot_forces": col("forces"), "fallen": s[:, 4] != 0.0,
            "targets": col("targets"), "joint_positions": q[:, self._qadr], "counts": self._counts,
            "qpos": q, "joint_velocities": v[:, self._vadr], "actuator_forces": col("act"),
            "com_xy": col("com"), "feet_xy": col("feet").reshape(-1, len(LEGS), 2),
        }


@numba.njit(cache=True, nogil=True)
def _record_state(k, row, c_targets, c_act, c_qpos, c_qvel, c_com, counts_out, counts, targets, qpos, qvel, act,
                  com, torso):  # pragma: no cover
    """The part of a tick's row both recorders write alike: targets, actuator forces, the
    counts, qpos, qvel and the torso's centre of mass (``c_*``: the columns' starts)."""
    for i in range(targets.shape[0]):
        row[c_targets + i] = targets[i]
        row[c_act + i] = act[i]
    for i in range(counts_out.shape[1]):
        counts_out[k, i] = counts[i]
    for i in range(qpos.shape[0]):
        row[c_qpos + i] = qpos[i]
    for i in range(qvel.shape[0]):
        row[c_qvel + i] = qvel[i]
    row[c_com] = com[torso, 0]
    row[c_com + 1] = com[torso, 1]


@numba.njit(cache=True, nogil=True)
def _record_tick(k, rows, lay, t, rate, heading, height, fallen, contacts_out, contacts, counts_out, counts,
                 forces, force_adr, targets, qpos, qvel, act, com, torso, xpos, feet):  # pragma: no cover
    """One tick's row of the table (columns from ``lay``: scalars, forces, targets, qpos,
    qvel, actuator forces, centre of mass, feet), of the contacts and of the counts."""
    row = rows[k]
    row[lay[0]] = t
    row[lay[0] + 1] = rate
    row[lay[0] + 2] = heading
    row[lay[0] + 3] = height
    row[lay[0] + 4] = 1.0 if fallen else 0.0
    for i in range(contacts_out.shape[1]):
        contacts_out[k, i] = contacts[i]
        row[lay[1] + i] = forces[force_adr[i]]
    _record_state(k, row, lay[2], lay[5], lay[3], lay[4], lay[6], counts_out, counts, targets, qpos, qvel, act,
                  com, torso)
    for f in range(feet.shape[0]):
        row[lay[7] + 2 * f] = xpos[feet[f], 0]
        row[lay[7] + 2 * f + 1] = xpos[feet[f], 1]


@numba.njit(cache=True, nogil=True)
def _record_measured(k, rows, ix, t, rate, contacts_out, counts_out, counts, sd, targets, qpos, qvel, act, com,
                     xpos):  # pragma: no cover
    """`_record_tick` with the measurement's scalars computed here from MuJoCo's arrays by
    `Hexapod.measure`'s rules (flat ground: the height is the torso's z). ``ix``: the
    table's 8 column starts, the torso body, the root's qpos address, the torso sensor's
    address, the 6 feet's force addresses, the 6 feet's geoms."""
    row = rows[k]
    q = ix[9]
    z, w, x, y, zz = qpos[q + 2], qpos[q + 3], qpos[q + 4], qpos[q + 5], qpos[q + 6]
    roll = math.atan2(2.0 * (w * x + y * zz), 1.0 - 2.0 * (x * x + y * y))
    sinp = max(-1.0, min(1.0, 2.0 * (w * y - zz * x)))
    pitch = math.asin(sinp)
    yaw = math.atan2(2.0 * (w * zz + x * y), 1.0 - 2.0 * (y * y + zz * zz))
    torso = sd[ix[10]] > 0.0
    fallen = z < FALL_HEIGHT_M or abs(roll) > FALL_TILT_RAD or abs(pitch) > FALL_TILT_RAD or torso
    s0 = ix[0]
    row[s0] = t
    row[s0 + 1] = rate
    row[s0 + 2] = yaw
    row[s0 + 3] = z
    row[s0 + 4] = 1.0 if fallen else 0.0
    nf = contacts_out.shape[1]
    for i in range(nf):
        f = sd[ix[11 + i]]
        contacts_out[k, i] = f > CONTACT_FORCE_N
        row[ix[1] + i] = f
    _record_state(k, row, ix[2], ix[5], ix[3], ix[4], ix[6], counts_out, counts, targets, qpos, qvel, act,
                  com, ix[8])
    for f in range(nf):
        g = ix[11 + nf + f]
        row[ix[7] + 2 * f] = xpos[g, 0]
        row[ix[7] + 2 * f + 1] = xpos[g, 1]
