"""A URDF of the hexapod, generated from the MuJoCo model (the one source of geometry).

The generator reads the *compiled* MJCF (``mujoco.MjModel``), so every number in the
URDF is the one the simulator uses: body offsets and orientations, hinge axes, joint
ranges, damping and friction, actuator torque limits, masses and inertias, and the
geoms as visual and collision shapes.

Frames and names:

* ``base_link`` is the torso body's frame (the free joint's body); ``odom -> base_link``
  is the torso pose, published by the simulator node. It has no inertia (KDL ignores a
  root link's); the torso's mass and box are the link ``torso``, fixed at its origin.
* per leg ``<leg>_coxa_link`` and ``<leg>_tibia_link`` (MuJoCo bodies ``<leg>_coxa``,
  ``<leg>_tibia``), joined by the revolute joints ``<leg>_coxa`` and ``<leg>_tibia``
  (the names of ``/joint_states``), each axis as in the MJCF: coxa positive swings the
  foot forward, tibia positive lifts it (docs/robot.md);
* ``<leg>_foot``: a fixed child of the tibia at the foot sphere's centre (the MJCF site
  ``<leg>_foot_site``).

The package ships the generated file (``astrocpg/robot/hexapod.urdf``,
:data:`URDF_PATH`); ``astrocpg ros urdf --out FILE`` writes it afresh, and a test
checks that the shipped file is what the generator makes from the current MJCF.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from astrocpg.robot.physics import JOINT_NAMES, LEG_NAMES, MJCF_PATH

URDF_PATH: Path = Path(__file__).with_name("hexapod.urdf")
ROBOT_NAME = "astrocpg_hexapod"
BASE_LINK = "base_link"
#: The link with the torso's mass and shape, fixed to base_link at its origin.
TORSO_LINK = "torso"


def link_name(body: str, torso: str = "torso") -> str:
    """URDF link name of a MuJoCo body."""
    return BASE_LINK if body == torso else f"{body}_link"


def foot_link(leg: str) -> str:
    return f"{leg}_foot"


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    w, x, y, z = (float(v) for v in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_rpy(r: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw (fixed axes X, Y, Z: R = Rz(yaw) Ry(pitch) Rx(roll))."""
    sp = -float(r[2, 0])
    if abs(sp) < 1.0 - 1e-12:
        pitch = math.asin(sp)
        roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
        yaw = math.atan2(float(r[1, 0]), float(r[0, 0]))
    else:  # gimbal lock: put everything in yaw
        pitch = math.copysign(math.pi / 2, sp)
        roll = 0.0
        yaw = math.atan2(-float(r[0, 1]), float(r[1, 1]))
    return roll, pitch, yaw


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _fmt(v: float) -> str:
    s = f"{float(v):.9g}"
    return "0" if s in ("-0", "0") else s


def _vec(v) -> str:
    return " ".join(_fmt(x) for x in v)


def _origin(parent: ET.Element, pos, quat=None, rot: np.ndarray | None = None) -> None:
    if rot is None:
        rot = np.eye(3) if quat is None else _quat_to_matrix(np.asarray(quat))
    ET.SubElement(parent, "origin", xyz=_vec(pos), rpy=_vec(matrix_to_rpy(rot)))


def _rgba(model, g: int) -> str:
    mat = int(model.geom_matid[g])
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[g]
    return " ".join(f"{float(v):.4g}" for v in rgba)  # float32 in MuJoCo


def _geometry(model, g: int) -> ET.Element | None:
    import mujoco

    t = int(model.geom_type[g])
    size = model.geom_size[g]
    geom = ET.Element("geometry")
    if t == mujoco.mjtGeom.mjGEOM_BOX:
        ET.SubElement(geom, "box", size=_vec(2 * size))
    elif t == mujoco.mjtGeom.mjGEOM_SPHERE:
        ET.SubElement(geom, "sphere", radius=_fmt(size[0]))
    elif t in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
        # URDF (urdfdom 1.0, RViz 1.14) has no capsule: the cylinder between the two cap
        # centres, the rounded ends left out (the foot sphere covers the lower one).
        ET.SubElement(geom, "cylinder", radius=_fmt(size[0]), length=_fmt(2 * size[1]))
    else:
        return None
    return geom


def _add_geoms(link: ET.Element, model, body: int, materials: dict[str, str]) -> None:
    import mujoco

    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) != body:
            continue
        if _geometry(model, g) is None:
            continue
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        mat = int(model.geom_matid[g])
        mat_name = (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_MATERIAL, mat) if mat >= 0 else None) or name
        materials.setdefault(mat_name, _rgba(model, g))
        for kind in ("visual", "collision"):
            el = ET.SubElement(link, kind, name=f"{name}_{kind}")
            _origin(el, model.geom_pos[g], model.geom_quat[g])
            el.append(_geometry(model, g))  # type: ignore[arg-type]
            if kind == "visual":
                ET.SubElement(el, "material", name=mat_name)


def _add_inertial(link: ET.Element, model, body: int) -> None:
    mass = float(model.body_mass[body])
    if mass <= 0:
        return
    inertial = ET.SubElement(link, "inertial")
    # MuJoCo keeps the principal moments in the frame body_iquat at body_ipos; express
    # the full tensor in the link frame (URDF's inertial origin then needs no rotation).
    r = _quat_to_matrix(model.body_iquat[body])
    tensor = r @ np.diag(model.body_inertia[body]) @ r.T
    _origin(inertial, model.body_ipos[body])
    ET.SubElement(inertial, "mass", value=_fmt(mass))
    ET.SubElement(inertial, "inertia", ixx=_fmt(tensor[0, 0]), ixy=_fmt(tensor[0, 1]), ixz=_fmt(tensor[0, 2]),
                  iyy=_fmt(tensor[1, 1]), iyz=_fmt(tensor[1, 2]), izz=_fmt(tensor[2, 2]))


def urdf_from_model(model) -> str:
    """The URDF (a string) of a compiled MuJoCo hexapod model."""
    import mujoco

    def name(obj, i: int) -> str:
        return mujoco.mj_id2name(model, obj, i) or ""

    torso = model.joint("root").bodyid[0]
    torso_name = name(mujoco.mjtObj.mjOBJ_BODY, int(torso))
    robot = ET.Element("robot", name=ROBOT_NAME)
    materials: dict[str, str] = {}
    links: list[ET.Element] = []
    joints: list[ET.Element] = []

    def add_link(body: int) -> None:
        ln = link_name(name(mujoco.mjtObj.mjOBJ_BODY, body), torso_name)
        link = ET.Element("link", name=ln)
        _add_inertial(link, model, body)
        _add_geoms(link, model, body, materials)
        links.append(link)

    # base_link carries no inertia (KDL, hence robot_state_publisher, ignores a root link's
    # inertia and warns); the torso's mass and shape are a link fixed to it, "torso".
    links.append(ET.Element("link", name=BASE_LINK))
    torso_link = ET.Element("link", name=TORSO_LINK)
    _add_inertial(torso_link, model, int(torso))
    _add_geoms(torso_link, model, int(torso), materials)
    links.append(torso_link)
    tj = ET.Element("joint", name=f"{TORSO_LINK}_fixed", type="fixed")
    ET.SubElement(tj, "parent", link=BASE_LINK)
    ET.SubElement(tj, "child", link=TORSO_LINK)
    _origin(tj, (0.0, 0.0, 0.0))
    joints.append(tj)
    joint_set = set(JOINT_NAMES)
    for body in range(model.nbody):
        parent = int(model.body_parentid[body])
        if body == torso or parent == 0:  # the world, the torso, anything not on the robot
            continue
        bname = name(mujoco.mjtObj.mjOBJ_BODY, body)
        if int(model.body_jntnum[body]) != 1:
            raise ValueError(f"body {bname!r}: expected one hinge joint, found {int(model.body_jntnum[body])}")
        j = int(model.body_jntadr[body])
        jname = name(mujoco.mjtObj.mjOBJ_JOINT, j)
        if int(model.jnt_type[j]) != mujoco.mjtJoint.mjJNT_HINGE or jname not in joint_set:
            raise ValueError(f"joint {jname!r} of body {bname!r} is not one of the hexapod's hinges")
        if np.any(np.abs(model.jnt_pos[j]) > 1e-12):
            raise ValueError(f"joint {jname!r}: a hinge off its body's origin is not supported")
        add_link(body)
        joint = ET.Element("joint", name=jname, type="revolute")
        ET.SubElement(joint, "parent", link=link_name(name(mujoco.mjtObj.mjOBJ_BODY, parent), torso_name))
        ET.SubElement(joint, "child", link=link_name(bname, torso_name))
        _origin(joint, model.body_pos[body], model.body_quat[body])
        ET.SubElement(joint, "axis", xyz=_vec(model.jnt_axis[j]))
        act = model.actuator(jname)
        effort = float(max(abs(act.forcerange[0]), abs(act.forcerange[1])))
        damping = float(model.dof_damping[model.jnt_dofadr[j]])
        lo, hi = (float(v) for v in model.jnt_range[j])
        # No-load speed of the servo model: torque limit over joint damping.
        velocity = effort / damping if damping > 0 else 10.0
        ET.SubElement(joint, "limit", lower=_fmt(lo), upper=_fmt(hi), effort=_fmt(effort), velocity=_fmt(velocity))
        ET.SubElement(joint, "dynamics", damping=_fmt(damping),
                      friction=_fmt(model.dof_frictionloss[model.jnt_dofadr[j]]))
        joints.append(joint)

    for leg in LEG_NAMES:
        site = model.site(f"{leg}_foot_site")
        body = int(site.bodyid[0])
        fl = ET.Element("link", name=foot_link(leg))
        links.append(fl)
        joint = ET.Element("joint", name=f"{leg}_foot_fixed", type="fixed")
        ET.SubElement(joint, "parent", link=link_name(name(mujoco.mjtObj.mjOBJ_BODY, body), torso_name))
        ET.SubElement(joint, "child", link=foot_link(leg))
        _origin(joint, site.pos, site.quat)
        joints.append(joint)

    for mname, rgba in materials.items():
        m = ET.SubElement(robot, "material", name=mname)
        ET.SubElement(m, "color", rgba=rgba)
    robot.extend(links)
    robot.extend(joints)
    ET.indent(robot, space="  ")
    header = ("<?xml version=\"1.0\"?>\n"
              "<!-- Generated from the MJCF model astrocpg/robot/hexapod.xml by astrocpg.robot.urdf\n"
              "     (the command: astrocpg ros urdf, option out). Do not edit: regenerate. -->\n")
    return header + ET.tostring(robot, encoding="unicode") + "\n"


def generate_urdf(mjcf_path: str | Path = MJCF_PATH) -> str:
    """The URDF (a string) generated from the MJCF file ``mjcf_path``."""
    import mujoco

    return urdf_from_model(mujoco.MjModel.from_xml_path(str(mjcf_path)))


def write_urdf(out: str | Path, mjcf_path: str | Path = MJCF_PATH) -> Path:
    """Write the generated URDF to ``out`` (creating its folders); returns the path.

    A regular file (new, or one already there: a link is followed) is written beside its
    place and moved in whole, so a failed write (a full disk) raises OSError with any
    earlier file untouched and nothing new left behind; a device or pipe is written directly.
    """
    import os
    import tempfile

    text = generate_urdf(mjcf_path)
    p = Path(out)
    target = Path(os.path.realpath(p))
    if target.exists() and not target.is_file():  # /dev/stdout, a named pipe
        with open(target, "w", encoding="utf-8") as f:
            f.write(text)
        return p
    made = [d for d in (target.parent, *target.parent.parents) if not d.exists()]
    tmp = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        if target.exists():
            os.chmod(tmp, target.stat().st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        for d in made:  # the folders this write created, innermost first
            try:
                d.rmdir()
            except OSError:
                break
        raise
    return p


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask


def robot_description() -> str:
    """The URDF for ``robot_description``: generated from the MJCF in use."""
    return generate_urdf()


# -- kinematics of a URDF (a small independent reader, for checks) -------------------------
def _transform(xyz, rpy) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rpy_to_matrix(*rpy)
    t[:3, 3] = xyz
    return t


def _axis_angle(axis: np.ndarray, q: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + math.sin(q) * k + (1 - math.cos(q)) * (k @ k)
    return t


@dataclass(frozen=True)
class UrdfJoint:
    """One joint of a URDF: ``parent -> child`` is ``origin @ motion(q)``."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # 4x4
    axis: np.ndarray  # unit vector, joint frame

    def transform(self, q: float = 0.0) -> np.ndarray:
        """Pose of the child link in the parent link's frame at joint position q."""
        if self.type in ("revolute", "continuous"):
            return self.origin @ _axis_angle(self.axis, q)
        if self.type == "prismatic":
            m = np.eye(4)
            m[:3, 3] = self.axis * q
            return self.origin @ m
        return self.origin


def _floats(el: ET.Element | None, attr: str, default: str) -> list[float]:
    return [float(v) for v in (el.get(attr, default) if el is not None else default).split()]


def urdf_joints(urdf: str) -> tuple[str, list[UrdfJoint]]:
    """(root link, joints in parent-before-child order), read from the URDF text alone."""
    root_el = ET.fromstring(urdf)
    by_parent: dict[str, list[UrdfJoint]] = {}
    child_links = set()
    for j in root_el.findall("joint"):
        parent_el, child_el = j.find("parent"), j.find("child")
        if parent_el is None or child_el is None:
            raise ValueError(f"joint {j.get('name')!r} lacks a parent or a child")
        o = j.find("origin")
        axis = np.array(_floats(j.find("axis"), "xyz", "1 0 0"))
        uj = UrdfJoint(name=j.get("name", ""), type=j.get("type", "fixed"), parent=parent_el.get("link", ""),
                       child=child_el.get("link", ""),
                       origin=_transform(_floats(o, "xyz", "0 0 0"), _floats(o, "rpy", "0 0 0")),
                       axis=axis / np.linalg.norm(axis))
        by_parent.setdefault(uj.parent, []).append(uj)
        child_links.add(uj.child)
    roots = [str(lk.get("name")) for lk in root_el.findall("link") if lk.get("name") not in child_links]
    if len(roots) != 1:
        raise ValueError(f"a URDF has one root link, found {roots}")
    ordered: list[UrdfJoint] = []
    stack = [roots[0]]
    while stack:
        for uj in by_parent.get(stack.pop(), []):
            ordered.append(uj)
            stack.append(uj.child)
    return roots[0], ordered


def urdf_forward_kinematics(urdf: str, joint_positions: dict[str, float]) -> dict[str, np.ndarray]:
    """4x4 pose of every link in the root link's frame, from the URDF text alone.

    Revolute/continuous joints rotate about their axis by the given angle (0 if not
    given); prismatic ones translate; fixed ones do not move.
    """
    root, joints = urdf_joints(urdf)
    poses: dict[str, np.ndarray] = {root: np.eye(4)}
    for j in joints:
        poses[j.child] = poses[j.parent] @ j.transform(float(joint_positions.get(j.name, 0.0)))
    return poses


def matrix_to_quat(r: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) unit quaternion of a rotation matrix."""
    m = np.asarray(r, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = 0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    return float(w), float(x), float(y), float(z)
