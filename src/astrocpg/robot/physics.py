"""Thin MuJoCo wrapper around the hexapod body (dm_control style).

The controller only ever sees this surface: 12 position targets in, a
``Measurement`` out. Everything MuJoCo-specific (names, indices, contacts)
is resolved once at construction so the 100 Hz loop stays cheap.

The ground is the MJCF's plane (``terrain="flat"``, the default, the model loaded
as written) or a height field built from a ``Terrain`` spec, which replaces the
plane geom under the same name, so the feet's contact sensors keep working.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from ..anatomy import JOINTS, LEGS
from ..checks import check_seed
from ..errors import AstrocpgError
from .imu import imu_signals, quat_to_rpy as _quat_to_rpy
from .obstacles import MAX_OBSTACLE_RADIUS_M, MAX_OBSTACLES, Obstacle, parse_obstacles  # noqa: F401  (their old home)
from .terrain import HeightField, Terrain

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
#: Contacts per foot that a foot's force sensor sums on a height field: a foot sphere
#: on the triangulated ground touches up to ~6 triangles at once (the plane: one).
HFIELD_CONTACT_SLOTS: int = 12
#: Servo faults that ``Hexapod.set_joint_fault`` can inject.
FAULT_KINDS: tuple[str, ...] = ("stuck", "limp")
#: Thickness of a height field's solid base below its lowest point (m).
HFIELD_BASE_M: float = 0.05
#: Height of an obstacle's cylinder (m): well above the torso, so it cannot be stepped over.
OBSTACLE_HEIGHT_M: float = 0.20


@dataclass(frozen=True)
class BodySignals:
    """What a real hexapod's own sensors report each tick: the senses' raw material.

    ``foot_forces_n``: contact normal force per foot (N, LEGS order); ``tracking_error_rad``:
    commanded servo target minus measured angle (rad, JOINTS order: a blocked or dragged
    leg shows as a large error); roll, pitch (rad) from the IMU's orientation and the yaw
    rate (rad/s, world z, + = counter-clockwise) from its gyro.
    """

    foot_forces_n: np.ndarray
    tracking_error_rad: np.ndarray
    roll_rad: float
    pitch_rad: float
    yaw_rate_rad_s: float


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
    body_height_m: float  # torso centre above the ground under it (on flat: position z)
    forward_velocity_m_s: float
    lateral_velocity_m_s: float
    foot_contacts: tuple[bool, bool, bool, bool, bool, bool]
    torso_contact: bool
    fallen: bool
    # The body's own signals (the senses, docs/senses.md): the IMU's yaw rate (world z,
    # rad/s, + = counter-clockwise), each foot's contact normal force (N, LEGS order) and
    # each servo's tracking error (commanded target minus measured angle, rad, JOINTS order).
    yaw_rate_rad_s: float = 0.0
    foot_forces_n: tuple[float, ...] = ()
    tracking_error_rad: tuple[float, ...] = ()

    @property
    def lateral_velocity(self) -> float:
        """Alias kept for callers that use the short name."""
        return self.lateral_velocity_m_s

    @property
    def n_feet_down(self) -> int:
        """Number of feet touching the floor."""
        return sum(self.foot_contacts)


class Hexapod:
    """The 12-servo hexapod in MuJoCo: set targets, advance time, measure.

    Targets outside a joint's range are clipped by MuJoCo (``ctrllimited``
    actuators whose ``ctrlrange`` equals the joint range), exactly as a real servo
    saturates at its end stops; ``set_targets`` does not clip or warn.
    """

    def __init__(
        self,
        mjcf_path: str | Path = MJCF_PATH,
        *,
        terrain: Terrain | str | None = None,
        terrain_seed: int = 1,
        obstacles: "Sequence[str | Obstacle | Sequence[float]] | None" = None,
    ) -> None:
        terrain_seed = check_seed(terrain_seed, param="terrain_seed")
        self._terrain = Terrain.parse(terrain)
        self._obstacles = parse_obstacles(obstacles, self._terrain)  # each on this ground
        self._field: HeightField | None = self._terrain.heightfield(terrain_seed)
        if self._field is None and not self._obstacles:
            self._model = mujoco.MjModel.from_xml_path(str(mjcf_path))
        else:
            self._model = _model_with(mjcf_path, self._field, self._obstacles)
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
        # the floor, then whether the torso touches the floor. Read as one slice. On a
        # height field each foot sensor has HFIELD_CONTACT_SLOTS contacts (3 values
        # each, normal force first, unused slots 0) whose normal forces are summed.
        slots = 1 if self._field is None else HFIELD_CONTACT_SLOTS
        names = [f"{leg}_foot_force" for leg in LEG_NAMES] + ["torso_touch"]
        adr = [int(m.sensor_adr[m.sensor(n).id]) for n in names]
        dims = [int(m.sensor_dim[m.sensor(n).id]) for n in names]
        if dims[:6] != [3 * slots] * 6 or dims[6] != 1:
            raise ValueError(f"unexpected contact sensor dimensions {dims}")
        self._foot_fn_adr = np.array(adr[:6], dtype=np.intp)  # normal force comes first
        self._foot_slots = slots
        self._foot_fn_idx = (np.array(adr[:6], dtype=np.intp)[:, None]
                             + 3 * np.arange(slots, dtype=np.intp)[None, :])
        self._torso_adr = adr[6]
        self._gyro_adr = int(m.sensor_adr[m.sensor("imu_gyro").id])
        self._quat_adr = int(m.sensor_adr[m.sensor("imu_quat").id])
        self._ctrl_lo = m.actuator_ctrlrange[:, 0].copy()
        self._ctrl_hi = m.actuator_ctrlrange[:, 1].copy()
        # Servo faults (set_joint_fault): the healthy gains and biases, the stuck joints' angles.
        self._commanded = np.zeros(12)  # the last targets given (a stuck servo ignores them)
        self._gain0 = m.actuator_gainprm[:, :3].copy()
        self._bias0 = m.actuator_biasprm[:, :3].copy()
        self._faults: dict[int, str] = {}
        self._stuck_idx = np.zeros(0, dtype=np.intp)
        self._stuck_q = np.zeros(0)
        self._start_lift = 0.0 if self._field is None else self._start_height()
        self.reset()

    def _start_height(self) -> float:
        """How far to raise the standing pose so that no foot starts inside the ground."""
        assert self._field is not None
        m = self._model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        lift = -math.inf
        for leg in LEG_NAMES:
            x, y, _ = d.site_xpos[m.site(f"{leg}_foot_site").id]
            r = float(m.geom_size[m.geom(f"{leg}_foot").id][0])
            lift = max(lift, self._field.max_height_near(float(x), float(y), r))
        return lift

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
    def terrain(self) -> Terrain:
        """The ground this body stands on (``flat``: the plane)."""
        return self._terrain

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        """The cylinders standing in this world."""
        return self._obstacles

    @property
    def heightfield(self) -> HeightField | None:
        """The ground's height field (None on the plane)."""
        return self._field

    def ground_height(self, x: float, y: float) -> float:
        """Height of the ground (m) at world (x, y): 0 on the plane."""
        return 0.0 if self._field is None else self._field.height_at(x, y)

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
        """Standing pose (all joints zero) at the origin, settled; time restarts at 0.

        On a height field the pose starts raised by the highest ground under its feet
        and drops onto the terrain while it settles.
        """
        m, d = self._model, self._data
        self._clear_faults()
        mujoco.mj_resetData(m, d)
        if self._start_lift != 0.0:
            d.qpos[self._root_qadr + 2] += self._start_lift
        d.ctrl[:] = 0.0
        self._commanded[:] = 0.0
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
        self._commanded[:] = arr
        if self._stuck_idx.size:
            self._data.ctrl[self._stuck_idx] = self._stuck_q

    def direct_ctrl(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The arrays `set_targets` writes the 12 targets into (MuJoCo's controls and the
        commanded targets the tracking errors read, JOINT_NAMES order), for a caller whose
        targets are finite by construction (the CPG's decoder) to write them into both in
        place: what `set_targets` does, without its checks. None while a servo is stuck
        (then `set_targets` holds it)."""
        return None if self._stuck_idx.size else (self._data.ctrl, self._commanded)

    # -- servo faults -----------------------------------------------------------------
    def set_joint_fault(self, joint: str, kind: str | None) -> None:
        """Break (or heal) one servo until ``reset``.

        ``"stuck"``: the servo holds the angle its joint has now and ignores later
        targets. ``"limp"``: no torque at all (the actuator's gain and bias are zeroed,
        so its force is 0; the joint's passive damping and friction remain). ``None``: healthy again (a stuck servo then
        follows the next ``set_targets``).
        """
        if joint not in JOINT_NAMES:
            raise AstrocpgError(param="joint", value=joint, reason=f"is not a joint: one of {', '.join(JOINT_NAMES)}")
        if kind not in (None,) + FAULT_KINDS:
            raise AstrocpgError(param="fault", value=kind, reason=f"is not a servo fault: {', '.join(FAULT_KINDS)} or None")
        i = JOINT_NAMES.index(joint)
        m, d = self._model, self._data
        limp = kind == "limp"
        m.actuator_gainprm[i, :3] = 0.0 if limp else self._gain0[i]
        m.actuator_biasprm[i, :3] = 0.0 if limp else self._bias0[i]
        if kind is None:
            self._faults.pop(i, None)
        else:
            self._faults[i] = kind
        if kind == "stuck":
            q = float(d.qpos[self._qadr[i]])
            d.ctrl[i] = q
            adr = int(m.actuator_actadr[i])
            if adr >= 0:  # the servo's command filter holds the same angle
                d.act[adr] = q
        stuck = sorted(j for j, k in self._faults.items() if k == "stuck")
        self._stuck_idx = np.array(stuck, dtype=np.intp)
        self._stuck_q = d.ctrl[self._stuck_idx].copy()

    def joint_faults(self) -> dict[str, str]:
        """The broken servos: joint name -> ``"stuck"`` or ``"limp"``."""
        return {JOINT_NAMES[i]: k for i, k in sorted(self._faults.items())}

    def _clear_faults(self) -> None:
        self._model.actuator_gainprm[:, :3] = self._gain0
        self._model.actuator_biasprm[:, :3] = self._bias0
        self._faults.clear()
        self._stuck_idx = np.zeros(0, dtype=np.intp)
        self._stuck_q = np.zeros(0)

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
        foot has no contact with the floor). On a height field, the sum over the foot's
        contacts with the ground's triangles.
        """
        if self._foot_slots == 1:
            return self._data.sensordata[self._foot_fn_adr].copy()
        return self._data.sensordata[self._foot_fn_idx].sum(axis=1)

    def tracking_errors(self) -> np.ndarray:
        """Commanded target minus measured angle per servo (rad, JOINT_NAMES order); the
        command is the last ``set_targets``, which a stuck servo ignores."""
        return self._commanded - self._data.qpos[self._qadr]

    def imu(self) -> tuple[float, float, float]:
        """(roll, pitch, yaw rate): the IMU site's orientation sensor (rad) and its gyro
        turned into the world frame (z component, rad/s, + = counter-clockwise)."""
        sd = self._data.sensordata
        qw, qx, qy, qz = sd[self._quat_adr:self._quat_adr + 4].tolist()
        wx, wy, wz = sd[self._gyro_adr:self._gyro_adr + 3].tolist()
        return imu_signals(qw, qx, qy, qz, wx, wy, wz)

    def imu_raw(self) -> tuple[np.ndarray, np.ndarray]:
        """The IMU site's orientation (w, x, y, z) and gyro (rad/s, its own frame) as its
        sensors give them, one instant (MuJoCo computes sensors at the start of the last
        physics step): what a simulator publishes as sensor_msgs/Imu (copies). ``imu`` and
        ``body_signals`` read the same; ``measure`` takes roll and pitch from the torso's
        pose at the end of the step."""
        sd = self._data.sensordata
        return sd[self._quat_adr:self._quat_adr + 4].copy(), sd[self._gyro_adr:self._gyro_adr + 3].copy()

    def body_signals(self) -> BodySignals:
        """This tick's foot loads, tracking errors and IMU readings."""
        roll, pitch, yaw_rate = self.imu()
        return BodySignals(self.foot_forces(), self.tracking_errors(), roll, pitch, yaw_rate)

    def contacts(self) -> tuple[tuple[bool, ...], bool]:
        """(foot contacts in LEG_NAMES order, torso touching the floor).

        A foot is down when its contact with the floor carries a normal force above
        ``CONTACT_FORCE_N``; a touching but unloaded foot (a grazing or separating
        contact) is not down.
        """
        sd = self._data.sensordata
        feet = self.foot_forces() > CONTACT_FORCE_N
        return tuple(feet.tolist()), bool(sd[self._torso_adr] > 0.0)

    def measure(self) -> Measurement:
        """Snapshot of the body's state for the controller and the experiments."""
        d = self._data
        qa, va = self._root_qadr, self._root_vadr
        x, y, z, qw, qx, qy, qz = d.qpos[qa : qa + 7].tolist()
        vx, vy = d.qvel[va : va + 2].tolist()
        roll, pitch, yaw = _quat_to_rpy(qw, qx, qy, qz)
        sd = d.sensordata
        forces = self.foot_forces()
        feet = tuple((forces > CONTACT_FORCE_N).tolist())
        torso = sd[self._torso_adr] > 0.0
        h = z if self._field is None else z - self._field.height_at(x, y)
        fallen = (
            h < FALL_HEIGHT_M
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
            body_height_m=h,
            forward_velocity_m_s=vx,
            lateral_velocity_m_s=vy,
            foot_contacts=feet,
            torso_contact=bool(torso),
            fallen=bool(fallen),
            yaw_rate_rad_s=self.imu()[2],
            foot_forces_n=tuple(forces.tolist()),
            tracking_error_rad=tuple(self.tracking_errors().tolist()),
        )


def _model_with(mjcf_path: str | Path, hf: HeightField | None, obstacles: tuple[Obstacle, ...]) -> mujoco.MjModel:
    """The MJCF with its plane ``floor`` replaced by a height field geom of ``hf`` (if
    any) and a cylinder per obstacle standing on the ground (feet and torso collide with
    them; the feet's load sensors count only the floor)."""
    spec = mujoco.MjSpec.from_file(str(mjcf_path))
    for k, ob in enumerate(obstacles):
        base = 0.0 if hf is None else hf.height_at(ob.x, ob.y) - 0.05
        g = spec.worldbody.add_geom()
        g.name = f"obstacle_{k}"
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.size = [ob.r, 0.5 * OBSTACLE_HEIGHT_M + 0.025, 0.0]
        g.pos = [ob.x, ob.y, base + 0.5 * OBSTACLE_HEIGHT_M - 0.025]
        g.contype = 1
        g.conaffinity = 0
        g.rgba = [0.75, 0.2, 0.15, 1.0]
    if hf is None:
        return spec.compile()
    lo, hi = float(hf.heights.min()), float(hf.heights.max())
    elevation = hi - lo
    if elevation > 0.0:
        data = ((hf.heights - lo) / elevation).astype(np.float32)
    else:  # a flat height field: MuJoCo needs a positive elevation scale
        elevation = 1e-3
        data = np.zeros(hf.heights.shape, dtype=np.float32)
    rx, ry = hf.half_size
    spec.add_hfield(name="terrain", size=[rx, ry, elevation, HFIELD_BASE_M],
                    nrow=hf.nrow, ncol=hf.ncol, userdata=data.ravel().tolist())
    floor = spec.geom("floor")
    floor.type = mujoco.mjtGeom.mjGEOM_HFIELD
    floor.hfieldname = "terrain"
    cx, cy = hf.centre
    floor.pos = [cx, cy, lo]
    for leg in LEG_NAMES:
        sensor = spec.sensor(f"{leg}_foot_force")
        prm = np.array(sensor.intprm, dtype=int)
        prm[2] = HFIELD_CONTACT_SLOTS  # (data spec, reduce, num): keep the first two
        sensor.intprm = prm.tolist()
    return spec.compile()
