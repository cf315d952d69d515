"""Thin MuJoCo wrapper around the hexapod body (dm_control style).

The controller only ever sees this surface: 12 position targets in, a
``Measurement`` out. Everything MuJoCo-specific (names, indices, contacts)
is resolved once at construction so the 100 Hz loop stays cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from ..anatomy import JOINTS, LEGS

MJCF_PATH: Path = Path(__file__).with_name("hexapod.xml")

# Body names have one home, shared with the controller: `astrocpg.anatomy`. The robot's
# historical names are the same objects.
LEG_NAMES: tuple[str, ...] = LEGS
JOINT_NAMES: tuple[str, ...] = JOINTS

#: Torso centre below this height (m) counts as fallen (standing height is ~0.087 m).
FALL_HEIGHT_M: float = 0.045
#: Roll or pitch beyond this (rad) counts as fallen.
FALL_TILT_RAD: float = math.radians(60.0)
#: A foot counts as down when its floor contact carries more than this normal force (N),
#: about 1 % of the robot's weight: a touching but unloaded foot is not standing on anything.
CONTACT_FORCE_N: float = 0.1
#: How long ``reset`` lets the body settle on its feet under zero targets (s).
SETTLE_S: float = 1.5


@dataclass(frozen=True)
class Measurement:
    """What the body reports each control tick (SI units, world frame unless stated).

    ``forward_velocity_m_s`` and ``lateral_velocity_m_s`` are the torso's world-frame
    linear velocity projected on the heading at ``reset`` (world +x) and on its left
    normal (world +y), so a robot that turns is not credited for sideways motion.
    """

    time_s: float
    position: tuple[float, float, float]
    heading_rad: float
    roll_rad: float
    pitch_rad: float
    body_height_m: float
    forward_velocity_m_s: float
    lateral_velocity_m_s: float
    foot_contacts: tuple[bool, bool, bool, bool, bool, bool]
    torso_contact: bool
    fallen: bool

    @property
    def lateral_velocity(self) -> float:
        """Alias kept for callers that use the short name."""
        return self.lateral_velocity_m_s

    @property
    def n_feet_down(self) -> int:
        """Number of feet touching the floor."""
        return sum(self.foot_contacts)


def _quat_to_rpy(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(w, x, y, z) unit quaternion to roll, pitch, yaw (ZYX convention)."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sinp = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(sinp)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


class Hexapod:
    """The 12-servo hexapod in MuJoCo: set targets, advance time, measure.

    Targets outside a joint's range are clipped by MuJoCo (``ctrllimited``
    actuators whose ``ctrlrange`` equals the joint range), exactly as a real servo
    saturates at its end stops; ``set_targets`` does not clip or warn.
    """

    def __init__(self, mjcf_path: str | Path = MJCF_PATH) -> None:
        self._model = mujoco.MjModel.from_xml_path(str(mjcf_path))
        self._data = mujoco.MjData(self._model)
        m = self._model
        self._timestep = float(m.opt.timestep)
        self._nstep_cache: dict[float, int] = {}

        self._qadr = np.array([m.joint(n).qposadr[0] for n in JOINT_NAMES], dtype=np.intp)
        self._vadr = np.array([m.joint(n).dofadr[0] for n in JOINT_NAMES], dtype=np.intp)
        act = [m.actuator(n).id for n in JOINT_NAMES]
        if act != list(range(12)):
            raise ValueError(f"actuators must be declared in JOINT_NAMES order, got ids {act}")
        self._root_qadr = int(m.joint("root").qposadr[0])
        self._root_vadr = int(m.joint("root").dofadr[0])
        # Contact sensors (MJCF <sensor>): per foot the normal force of its contact with
        # the floor, then whether the torso touches the floor. Read as one slice.
        names = [f"{leg}_foot_force" for leg in LEG_NAMES] + ["torso_touch"]
        adr = [int(m.sensor_adr[m.sensor(n).id]) for n in names]
        dims = [int(m.sensor_dim[m.sensor(n).id]) for n in names]
        if dims[:6] != [3] * 6 or dims[6] != 1:
            raise ValueError(f"unexpected contact sensor dimensions {dims}")
        self._foot_fn_adr = np.array(adr[:6], dtype=np.intp)  # normal force comes first
        self._torso_adr = adr[6]
        self._ctrl_lo = m.actuator_ctrlrange[:, 0].copy()
        self._ctrl_hi = m.actuator_ctrlrange[:, 1].copy()
        self.reset()

    # -- properties -------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (read it, do not resize it)."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        """The live MuJoCo state (for renderers and diagnostics)."""
        return self._data

    @property
    def timestep(self) -> float:
        """Physics step (s); ``advance`` only takes whole multiples of it."""
        return self._timestep

    @property
    def ctrl_range(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) target limits per joint, JOINT_NAMES order (rad)."""
        return self._ctrl_lo.copy(), self._ctrl_hi.copy()

    # -- control ----------------------------------------------------------------------
    def reset(self, settle_s: float = SETTLE_S) -> Measurement:
        """Standing pose (all joints zero) at the origin, settled; time restarts at 0."""
        m, d = self._model, self._data
        mujoco.mj_resetData(m, d)
        d.ctrl[:] = 0.0
        n = int(round(settle_s / self._timestep))
        if n > 0:
            mujoco.mj_step(m, d, nstep=n)
        d.time = 0.0
        mujoco.mj_forward(m, d)
        return self.measure()

    def set_targets(self, q: Sequence[float] | np.ndarray) -> None:
        """Set the 12 servo position targets (rad, JOINT_NAMES order)."""
        arr = np.asarray(q, dtype=np.float64)
        if arr.shape != (12,):
            raise ValueError(f"targets must have shape (12,), got shape {arr.shape}")
        if not np.isfinite(arr).all():
            bad = ~np.isfinite(arr)
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(f"targets[{i}] ({JOINT_NAMES[i]}) is not finite: {arr[i]!r}")
        self._data.ctrl[:] = arr

    def steps_for(self, dt: float) -> int:
        """Number of physics steps in ``dt``; ValueError unless a positive multiple."""
        if not isinstance(dt, (int, float, np.floating, np.integer)) or isinstance(dt, bool):
            raise ValueError(f"dt must be a number of seconds, got {dt!r}")
        dt = float(dt)
        if not math.isfinite(dt) or dt <= 0.0:
            raise ValueError(f"dt must be positive and finite, got dt={dt!r}")
        n = round(dt / self._timestep)
        if n < 1 or abs(n * self._timestep - dt) > 1e-9 * max(1.0, dt):
            raise ValueError(
                f"dt must be a multiple of the timestep {self._timestep!r} s, got dt={dt!r}"
            )
        return int(n)

    def advance(self, dt: float) -> None:
        """Run the physics for ``dt`` seconds with the current targets held."""
        n = self._nstep_cache.get(dt) if type(dt) is float else None
        if n is None:
            n = self.steps_for(dt)
            if len(self._nstep_cache) < 16:
                self._nstep_cache[dt] = n
        mujoco.mj_step(self._model, self._data, nstep=n)

    # -- sensing ----------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        """Measured joint angles (rad), JOINT_NAMES order (a copy)."""
        return self._data.qpos[self._qadr].copy()

    def joint_velocities(self) -> np.ndarray:
        """Measured joint velocities (rad/s), JOINT_NAMES order (a copy)."""
        return self._data.qvel[self._vadr].copy()

    def foot_forces(self) -> np.ndarray:
        """Normal force (N) of each foot's contact with the floor, LEG_NAMES order (a copy).

        Computed by MuJoCo's contact sensors during the last physics step (0 when the
        foot has no contact with the floor).
        """
        return self._data.sensordata[self._foot_fn_adr].copy()

    def contacts(self) -> tuple[tuple[bool, ...], bool]:
        """(foot contacts in LEG_NAMES order, torso touching the floor).

        A foot is down when its contact with the floor carries a normal force above
        ``CONTACT_FORCE_N``; a touching but unloaded foot (a grazing or separating
        contact) is not down.
        """
        sd = self._data.sensordata
        feet = sd[self._foot_fn_adr] > CONTACT_FORCE_N
        return tuple(feet.tolist()), bool(sd[self._torso_adr] > 0.0)

    def measure(self) -> Measurement:
        """Snapshot of the body's state for the controller and the experiments."""
        d = self._data
        qa, va = self._root_qadr, self._root_vadr
        x, y, z, qw, qx, qy, qz = d.qpos[qa : qa + 7].tolist()
        vx, vy = d.qvel[va : va + 2].tolist()
        roll, pitch, yaw = _quat_to_rpy(qw, qx, qy, qz)
        sd = d.sensordata
        feet = tuple((sd[self._foot_fn_adr] > CONTACT_FORCE_N).tolist())
        torso = sd[self._torso_adr] > 0.0
        fallen = (
            z < FALL_HEIGHT_M
            or abs(roll) > FALL_TILT_RAD
            or abs(pitch) > FALL_TILT_RAD
            or torso
        )
        return Measurement(
            time_s=d.time,
            position=(x, y, z),
            heading_rad=yaw,
            roll_rad=roll,
            pitch_rad=pitch,
            body_height_m=z,
            forward_velocity_m_s=vx,
            lateral_velocity_m_s=vy,
            foot_contacts=feet,  # type: ignore[arg-type]
            torso_contact=bool(torso),
            fallen=bool(fallen),
        )
