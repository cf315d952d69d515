"""ROS 2 bags (rosbag2, MCAP storage) of a walk, written offline: no ROS, no rospy.

ROS 2 cannot be installed on these machines, but its bag format can be written with the
`rosbags` library. :func:`write_bag2` turns a run's per-tick log (``astrocpg.loop.WalkLog``
from an in-process walk, or the logs of a ROS 1 launch) into a rosbag2 directory that
`ros2 bag play`, Foxglove and PlotJuggler open. Every message is stamped in simulated
time: tick k at ``time_s[k]`` (header stamp and bag receive time alike).

Topics (ROS 2 type names, ``<ns>`` = ``/hexapod`` by default):

| topic | type | per | what |
|---|---|---|---|
| ``/robot_description`` | ``std_msgs/msg/String`` | once, t = 0, transient local | the URDF |
| ``/tf_static`` | ``tf2_msgs/msg/TFMessage`` | once, t = 0, transient local | the fixed feet |
| ``/tf`` | ``tf2_msgs/msg/TFMessage`` | tick | ``odom -> base_link`` and every leg joint |
| ``/joint_states`` | ``sensor_msgs/msg/JointState`` | tick | measured joint angles (and velocities if logged) |
| ``/odom`` | ``nav_msgs/msg/Odometry`` | tick | torso pose in ``odom``, twist in ``base_link`` |
| ``<ns>/joint_command`` | ``sensor_msgs/msg/JointState`` | tick | the 12 targets in one message |
| ``<ns>/<joint>_position_controller/command`` | ``std_msgs/msg/Float64`` | tick | one target per joint |
| ``<ns>/applied_input_rate`` | ``std_msgs/msg/Float64`` | tick | the input rate the tick ran with (Hz) |

This module imports neither rospy nor astrocpg's ROS 1 nodes.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any, Protocol, Sequence

import numpy as np

from astrocpg.robot.physics import JOINT_NAMES
from astrocpg.robot.urdf import BASE_LINK, matrix_to_quat, robot_description, urdf_joints

from astrocpg.errors import AstrocpgError

DEFAULT_NS = "/hexapod"
ODOM_FRAME = "odom"
TYPES = {
    "string": "std_msgs/msg/String",
    "float64": "std_msgs/msg/Float64",
    "joint_state": "sensor_msgs/msg/JointState",
    "odometry": "nav_msgs/msg/Odometry",
    "tf": "tf2_msgs/msg/TFMessage",
}


class TickLog(Protocol):
    """What a run's log must carry (``astrocpg.loop.WalkLog`` does): per tick k,
    ``time_s[k]`` (s, simulated), ``position[k]`` (torso x, y, z in m),
    ``heading_rad[k]``, ``joint_positions[k]`` and ``targets[k]`` (12 rad, JOINT_NAMES
    order), ``rate_hz[k]``. Optional: ``orientation_wxyz`` (n, 4) (else the pose is
    level at the heading), ``joint_velocities`` (n, 12), ``forward_velocity_m_s`` and
    ``lateral_velocity_m_s`` (world x and y)."""

    time_s: np.ndarray
    position: np.ndarray
    heading_rad: np.ndarray
    joint_positions: np.ndarray
    targets: np.ndarray
    rate_hz: np.ndarray


def bag2_dir(path: str | Path) -> Path:
    """The rosbag2 directory for ``path`` (``NAME.mcap`` or ``NAME`` -> directory ``NAME``)."""
    p = Path(path)
    return p.with_suffix("") if p.suffix == ".mcap" else p


def check_bag2_path(path: str | Path, overwrite: bool = False, param: str = "bag") -> Path:
    """Check, before a run, that a rosbag2 directory can be written at ``path``.

    Raises ``AstrocpgError`` (one line naming ``param`` and the value) if ``path`` exists
    (unless ``overwrite`` and it is a rosbag2 directory) or its parent is not a folder.
    Returns the directory the bag will be written to.
    """
    from ..checks import nearest_existing, writable_folder

    d = bag2_dir(path)
    if str(path).strip() == "":
        raise AstrocpgError(param=param, value=str(path), reason="is empty")
    nearest_existing(d / f"{d.name}.mcap", param, "bag name", shown=str(path))  # the folder's and its file's names
    if d.exists():
        if not (overwrite and d.is_dir() and (d / "metadata.yaml").exists()):
            raise AstrocpgError(param=param, value=str(path),
                                reason=f"would be the directory {str(d)!r}, which exists already "
                                       "(a rosbag2 bag is a new directory)")
    probe = d.absolute().parent
    while not probe.exists():
        probe = probe.parent
    if not writable_folder(probe):
        raise AstrocpgError(param=param, value=str(path), reason=f"cannot be written ({str(probe)!r} is not a "
                                                                  "writable folder)")
    return d


def _stamp(typestore: Any, ns: int) -> Any:
    Time = typestore.types["builtin_interfaces/msg/Time"]
    return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))


def _yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)


def rotate_into(q_wxyz: Sequence[float] | np.ndarray, v: np.ndarray) -> np.ndarray:
    """World vector v in the frame of the unit quaternion q (w, x, y, z)."""
    w, x, y, z = q_wxyz
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
    return r.T @ v


def write_bag2(log: TickLog, path: str | Path, *, urdf: str | None = None, ns: str = DEFAULT_NS,
               joint_names: Sequence[str] = JOINT_NAMES, overwrite: bool = False) -> Path:
    """Write ``log`` as a rosbag2 directory with MCAP storage at ``path``; return it.

    ``path``: the bag directory (a ``.mcap`` suffix is dropped: ``run.mcap`` -> ``run/``
    holding ``run_0.mcap`` and ``metadata.yaml``). ``urdf``: the robot description
    (default: generated from the MJCF in use). ``ns``: the namespace of the command
    topics. ``overwrite``: replace an existing rosbag2 directory.
    """
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    d = check_bag2_path(path, overwrite=overwrite)
    t = np.asarray(log.time_s, dtype=float)
    n = len(t)
    names = list(joint_names)
    qpos = np.asarray(log.joint_positions, dtype=float).reshape(n, len(names))
    targets = np.asarray(log.targets, dtype=float).reshape(n, len(names))
    pos = np.asarray(log.position, dtype=float).reshape(n, 3)
    heading = np.asarray(log.heading_rad, dtype=float).reshape(n)
    rate = np.asarray(log.rate_hz, dtype=float).reshape(n)
    orient = getattr(log, "orientation_wxyz", None)
    orient = None if orient is None else np.asarray(orient, dtype=float).reshape(n, 4)
    qvel = getattr(log, "joint_velocities", None)
    qvel = None if qvel is None else np.asarray(qvel, dtype=float).reshape(n, len(names))
    vx, vy = getattr(log, "forward_velocity_m_s", None), getattr(log, "lateral_velocity_m_s", None)
    if n and not np.all(np.diff(t) > 0):
        raise AstrocpgError("time_s must increase from tick to tick")
    if n and (not np.isfinite(t).all() or t[0] < 0):
        raise AstrocpgError(f"time_s[0] = {t[0]!r} must be a finite, non-negative simulated time")
    stamps = np.rint(t * 1e9).astype(np.int64)

    urdf_text = robot_description() if urdf is None else urdf
    _root, ujoints = urdf_joints(urdf_text)
    moving = [j for j in ujoints if j.type != "fixed"]
    fixed = [j for j in ujoints if j.type == "fixed"]
    index = {nm: i for i, nm in enumerate(names)}
    missing = [j.name for j in moving if j.name not in index]
    if missing:
        raise AstrocpgError(f"the URDF's joints {missing} are not in the log's joint names")

    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    Header, String, Float64 = T["std_msgs/msg/Header"], T["std_msgs/msg/String"], T["std_msgs/msg/Float64"]
    JointState, Odometry, TFMessage = (T["sensor_msgs/msg/JointState"], T["nav_msgs/msg/Odometry"],
                                       T["tf2_msgs/msg/TFMessage"])
    TransformStamped, Transform = T["geometry_msgs/msg/TransformStamped"], T["geometry_msgs/msg/Transform"]
    Vector3, Quaternion, Point = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"], T["geometry_msgs/msg/Point"]
    Pose, PoseWC = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/PoseWithCovariance"]
    Twist, TwistWC = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/TwistWithCovariance"]
    zero_cov = np.zeros(36, dtype=np.float64)
    empty = np.zeros(0, dtype=np.float64)

    def tf(stamp, parent: str, child: str, m: np.ndarray):
        w, x, y, z = matrix_to_quat(m[:3, :3])
        return TransformStamped(header=Header(stamp=stamp, frame_id=parent), child_frame_id=child,
                                transform=Transform(translation=Vector3(x=float(m[0, 3]), y=float(m[1, 3]),
                                                                        z=float(m[2, 3])),
                                                    rotation=Quaternion(x=x, y=y, z=z, w=w)))

    latched = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
                  QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
    nsp = "/" + ns.strip("/") if ns.strip("/") else ""
    if d.exists() and overwrite:
        shutil.rmtree(d)
    d.parent.mkdir(parents=True, exist_ok=True)
    with Writer(d, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        c_desc = w.add_connection("/robot_description", TYPES["string"], typestore=ts, offered_qos_profiles=[latched])
        c_static = w.add_connection("/tf_static", TYPES["tf"], typestore=ts, offered_qos_profiles=[latched])
        c_tf = w.add_connection("/tf", TYPES["tf"], typestore=ts)
        c_js = w.add_connection("/joint_states", TYPES["joint_state"], typestore=ts)
        c_odom = w.add_connection("/odom", TYPES["odometry"], typestore=ts)
        c_bundle = w.add_connection(f"{nsp}/joint_command", TYPES["joint_state"], typestore=ts)
        c_cmd = [w.add_connection(f"{nsp}/{j}_position_controller/command", TYPES["float64"], typestore=ts)
                 for j in names]
        c_rate = w.add_connection(f"{nsp}/applied_input_rate", TYPES["float64"], typestore=ts)

        def put(conn, stamp_ns: int, msg, msgtype: str) -> None:
            w.write(conn, int(stamp_ns), ts.serialize_cdr(msg, msgtype))

        s0 = _stamp(ts, 0)
        put(c_desc, 0, String(data=urdf_text), TYPES["string"])
        put(c_static, 0, TFMessage(transforms=[tf(s0, j.parent, j.child, j.origin) for j in fixed]), TYPES["tf"])
        for k in range(n):
            sn = int(stamps[k])
            st = _stamp(ts, sn)
            q = qpos[k]
            quat = tuple(orient[k]) if orient is not None else _yaw_quat(float(heading[k]))
            w0, x0, y0, z0 = (float(v) for v in quat)
            base = np.eye(4)
            base[:3, :3] = _quat_matrix(w0, x0, y0, z0)
            base[:3, 3] = pos[k]
            transforms = [tf(st, ODOM_FRAME, BASE_LINK, base)]
            transforms += [tf(st, j.parent, j.child, j.transform(float(q[index[j.name]]))) for j in moving]
            put(c_tf, sn, TFMessage(transforms=transforms), TYPES["tf"])
            put(c_js, sn, JointState(header=Header(stamp=st, frame_id=""), name=names,
                                     position=q.copy(), velocity=qvel[k].copy() if qvel is not None else empty,
                                     effort=empty), TYPES["joint_state"])
            lin = np.zeros(3)
            if vx is not None and vy is not None:
                lin = rotate_into((w0, x0, y0, z0), np.array([float(vx[k]), float(vy[k]), 0.0]))
            odom = Odometry(
                header=Header(stamp=st, frame_id=ODOM_FRAME), child_frame_id=BASE_LINK,
                pose=PoseWC(pose=Pose(position=Point(x=float(pos[k, 0]), y=float(pos[k, 1]), z=float(pos[k, 2])),
                                      orientation=Quaternion(x=x0, y=y0, z=z0, w=w0)), covariance=zero_cov),
                twist=TwistWC(twist=Twist(linear=Vector3(x=float(lin[0]), y=float(lin[1]), z=float(lin[2])),
                                          angular=Vector3(x=0.0, y=0.0, z=0.0)), covariance=zero_cov))
            put(c_odom, sn, odom, TYPES["odometry"])
            put(c_bundle, sn, JointState(header=Header(stamp=st, frame_id=""), name=names,
                                         position=targets[k].copy(), velocity=empty, effort=empty),
                TYPES["joint_state"])
            for i, c in enumerate(c_cmd):
                put(c, sn, Float64(data=float(targets[k, i])), TYPES["float64"])
            put(c_rate, sn, Float64(data=float(rate[k])), TYPES["float64"])
    return d


def _quat_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    n = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def mcap_file(bag_dir: str | Path) -> Path:
    """The MCAP file inside a rosbag2 directory written by :func:`write_bag2`."""
    files = sorted(Path(bag_dir).glob("*.mcap"))
    if len(files) != 1:
        raise FileNotFoundError(f"expected one .mcap file in {bag_dir}, found {[f.name for f in files]}")
    return files[0]
