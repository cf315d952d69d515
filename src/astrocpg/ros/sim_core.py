"""What a simulator node does with the joint commands, whatever middleware carries them.

`JointTargets` keeps the targets the command topics set: a per-joint command
(``<ns>/<joint>_position_controller/command``) or the stamped bundle
(``<ns>/joint_command``, any subset of the joints by name) sets them at once when paced;
in lockstep only the bundle counts, kept per tick for the step it belongs to. A
non-finite or unknown entry is refused and the joint holds its last target; with no
command for ``hold_s`` the simulator holds them all (said once, and once when commands
resume). `SimLog` is the simulator's per-tick log (``--log``). `SimBody` is what the two
simulator nodes share: the body in the package's closed loop, the tick, the hold rule's
news, the summary. Nothing here imports a ROS client library; a rejected message returns
(key, text) warnings for the node to log once.
"""

from __future__ import annotations

import json
import math
import threading
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .cpg_core import Liveness
from .timing import PERIOD_S, PacedClock, TickMailbox

Warning_ = tuple[str, str]
Parsed = tuple[np.ndarray, np.ndarray]  # (joint indices, targets)


class JointTargets:
    """The latest valid joint targets and the lockstep mailbox of stamped bundles."""

    def __init__(self, joint_names: tuple[str, ...], lockstep: bool, hold_s: float, bundle_topic: str):
        self.joint_names = tuple(joint_names)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        self.lockstep = lockstep
        self.bundle_topic = bundle_topic
        self._lock = threading.Lock()
        self.targets = np.zeros(len(self.joint_names))
        self.box = TickMailbox()  # lockstep: tick -> Parsed
        self.commands = Liveness(hold_s)

    # -- messages (the middleware's threads) ----------------------------------------------
    def on_joint(self, i: int, q: float) -> list[Warning_]:
        """A per-joint command for joint i (applied when paced; lockstep takes the bundle only)."""
        if not math.isfinite(q):
            return [(f"cmd:{i}", f"rejected non-finite command {q!r} for {self.joint_names[i]}; "
                                 f"holding {self.targets[i]:.4f} rad")]
        if not self.lockstep:
            with self._lock:
                self.targets[i] = q
                self.commands.seen()
        return []

    def parse_bundle(self, names, positions) -> tuple[Parsed | None, list[Warning_]]:
        """The known, finite entries of a bundle as (indices, targets), and what was refused."""
        names, pos = list(names), list(positions)
        if len(names) != len(pos):
            return None, [("bundle:len", f"rejected {self.bundle_topic}: {len(names)} names but {len(pos)} positions")]
        idx, vals, warns = [], [], []
        for n, q in zip(names, pos):
            i = self._index.get(n)
            if i is None:
                warns.append((f"unknown:{n}", f"ignored a command for unknown joint {n!r} "
                                              f"(known: {', '.join(self.joint_names)})"))
            elif not math.isfinite(q):
                warns.append((f"bundle:nan:{n}", f"rejected a non-finite command for {n}; holding its last target"))
            else:
                idx.append(i)
                vals.append(q)
        return (np.asarray(idx, dtype=np.intp), np.asarray(vals, dtype=np.float64)), warns

    def on_bundle(self, tick: int, names, positions) -> list[Warning_]:
        """A stamped bundle of tick `tick`: kept for that tick (lockstep) or applied (paced)."""
        parsed, warns = self.parse_bundle(names, positions)
        if parsed is None:
            return warns
        if self.lockstep:
            if not self.box.put(tick, parsed):
                warns.append(("bundle:stale", f"ignored a stale {self.bundle_topic}"))
            return warns
        with self._lock:
            self.targets[parsed[0]] = parsed[1]
            self.commands.seen()
        return warns

    # -- the step (the ticking thread) -------------------------------------------------------
    def latest(self) -> np.ndarray:
        """Paced: a copy of the targets as the topics last set them."""
        with self._lock:
            return self.targets.copy()

    def apply(self, parsed: Parsed) -> np.ndarray:
        """Lockstep: the tick's bundle applied over the held targets; a copy of the result."""
        with self._lock:
            self.targets[parsed[0]] = parsed[1]
            return self.targets.copy()

    def hold_change(self) -> str | None:
        """"stale" once when no command came for ``hold_s`` (the targets are held), "resumed" once after."""
        return self.commands.check()


class SimLog:
    """The simulator's per-tick log: its keys, and the .npz (with a summary .json beside it).

    Each foot's centre is logged in the world (``odom``) frame, to check the TF tree
    against. After mj_step, MuJoCo's positions (xpos, site_xpos) are those of the state
    before the last integration step; the feet come from the current qpos, computed on a
    scratch copy so the simulation itself is untouched."""

    KEYS = ("time_s", "qpos", "qvel", "targets", "position", "heading", "fallen", "quat", "feet", "stamp_ns")

    def __init__(self, hx, joint_names: tuple[str, ...]):
        import mujoco

        from ..robot import LEG_NAMES

        self.hx = hx
        self.joint_names = tuple(joint_names)
        self.rows: dict[str, list] = {k: [] for k in self.KEYS}
        self._foot_sites = [hx.model.site(f"{leg}_foot_site").id for leg in LEG_NAMES]
        self._mj_kinematics = mujoco.mj_kinematics
        self._kin = mujoco.MjData(hx.model)

    def targets(self, targets: np.ndarray) -> None:
        self.rows["targets"].append(targets.copy())

    def state(self, m, qpos: np.ndarray, qvel: np.ndarray, quat: np.ndarray, stamp_ns: int) -> None:
        """The state published at stamp `stamp_ns`: `m` the body's measurement."""
        L, kin = self.rows, self._kin
        L["time_s"].append(m.time_s)
        L["qpos"].append(qpos)
        L["qvel"].append(qvel)
        L["position"].append(np.asarray(m.position))
        L["heading"].append(m.heading_rad)
        L["fallen"].append(m.fallen)
        L["quat"].append(quat)
        kin.qpos[:] = self.hx.data.qpos
        self._mj_kinematics(self.hx.model, kin)
        L["feet"].append(np.array(kin.site_xpos[self._foot_sites]))
        L["stamp_ns"].append(int(stamp_ns))

    def save(self, path: str, summary: dict) -> None:
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        L, n = self.rows, len(self.joint_names)
        np.savez(p, time_s=np.asarray(L["time_s"]), qpos=np.asarray(L["qpos"]).reshape(-1, n),
                 qvel=np.asarray(L["qvel"]).reshape(-1, n), targets=np.asarray(L["targets"]).reshape(-1, n),
                 position=np.asarray(L["position"]).reshape(-1, 3), heading=np.asarray(L["heading"]),
                 fallen=np.asarray(L["fallen"]), quat=np.asarray(L["quat"]).reshape(-1, 4),
                 feet=np.asarray(L["feet"]).reshape(-1, 6, 3), stamp_ns=np.asarray(L["stamp_ns"], dtype=np.int64),
                 joint_names=np.asarray(self.joint_names))
        p.with_suffix(".json").write_text(json.dumps(summary, indent=2))


class SimBody:
    """The simulator node's body and tick, whatever middleware carries the commands.

    The ROS 1 and the ROS 2 simulator nodes mix this in, so the body, the closed loop
    that steps it, the hold rule and the summary are one piece of code; each node adds
    its topics and says what `say` does with a line for its log."""

    name: str
    _js: Any
    _odom: Any
    _tf_base: Any
    _imu: Any
    _wrenches: list
    base_summary: Callable[[int], dict]  # the node base's: ticks, wall time, pacing

    def init_body(self, terrain: str | None, terrain_seed: int, obstacles: tuple[str, ...]) -> None:
        """The MuJoCo hexapod, reset, in the package's one closed loop, with the targets
        that arrive on the topics as its controller."""
        from ..loop import ClosedLoop, HeldTargets
        from ..robot import JOINT_NAMES, Hexapod

        self.hx = Hexapod(terrain=terrain, terrain_seed=terrain_seed, obstacles=obstacles or None)
        self.terrain = terrain or "flat"
        self.hx.reset()
        self.joint_names = tuple(JOINT_NAMES)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        self.held = HeldTargets(len(self.joint_names))
        self.loop = ClosedLoop(self.held, self.hx)
        self.loop.start()

    def init_ticks(self, mode: str, duration_s: float, hold_s: float, log_path: str | None,
                   max_speed: float | None, bundle_topic: str) -> None:
        """The run's length, the command inbox with its hold rule, the log and the clock."""
        self.n_ticks = int(round(duration_s / PERIOD_S)) if duration_s and duration_s > 0 else None
        self.hold_s = hold_s
        self.log_path = log_path
        self.max_speed = max_speed if max_speed and max_speed > 0 else None
        self.inbox = JointTargets(self.joint_names, mode == "lockstep", hold_s, bundle_topic)
        self.tick_index = 0
        self.sim_log = SimLog(self.hx, self.joint_names)
        self._fell_logged = False
        self.clock = PacedClock()

    def say(self, level: str, text: str) -> None:
        """One line for the node's log at `level` ("info" or "warning")."""
        raise NotImplementedError

    def fill_state(self, stamp) -> tuple:
        """The body's state at `stamp` written into the node's messages, which carry the
        same fields in either middleware: ``_js`` (sensor_msgs/JointState: position,
        velocity, actuator effort), ``_odom`` (nav_msgs/Odometry, twist in the body frame),
        ``_tf_base`` (odom -> base_link), ``_imu`` (the IMU site's orientation and gyro, as
        its sensors give them) and ``_wrenches`` (each foot's normal force as z). Returns
        (measurement, qpos, qvel, quat) for the log."""
        from .bag2 import rotate_into

        hx, d = self.hx, self.hx.data
        qpos, qvel = hx.joint_positions(), hx.joint_velocities()
        js = self._js
        js.header.stamp = stamp
        js.position = qpos.tolist()
        js.velocity = qvel.tolist()
        js.effort = np.asarray(d.actuator_force[: len(self.joint_names)], dtype=float).tolist()
        m = self.loop.measurement or hx.measure()
        root = hx.model.joint("root")
        qa, va = int(root.qposadr[0]), int(root.dofadr[0])
        quat = np.array(d.qpos[qa + 3: qa + 7])
        o = self._odom
        o.header.stamp = stamp
        p = o.pose.pose
        p.position.x, p.position.y, p.position.z = (float(v) for v in m.position)
        p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z = (float(v) for v in quat)
        lin = rotate_into(quat, np.array(d.qvel[va: va + 3]))
        ang = np.array(d.qvel[va + 3: va + 6])  # MuJoCo: the free joint's angular velocity is in the body frame
        tw = o.twist.twist
        tw.linear.x, tw.linear.y, tw.linear.z = (float(v) for v in lin)
        tw.angular.x, tw.angular.y, tw.angular.z = (float(v) for v in ang)
        tb = self._tf_base
        tb.header.stamp = stamp
        tr, rot = tb.transform.translation, tb.transform.rotation
        tr.x, tr.y, tr.z = p.position.x, p.position.y, p.position.z
        rot.w, rot.x, rot.y, rot.z = p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z
        imu = self._imu
        imu.header.stamp = stamp
        quat_s, g = hx.imu_raw()
        io, w = imu.orientation, imu.angular_velocity
        io.w, io.x, io.y, io.z = (float(v) for v in quat_s)
        w.x, w.y, w.z = (float(v) for v in g)
        for msg, f in zip(self._wrenches, hx.foot_forces().tolist()):
            msg.header.stamp = stamp
            msg.wrench.force.z = float(f)
        return m, qpos, qvel, quat

    def step(self, targets: np.ndarray) -> None:
        """One tick: hold `targets` and step the closed loop (the body's 10 ms)."""
        self.held.hold(targets)
        self.loop.tick()
        if self.log_path:
            self.sim_log.targets(targets)
        self.tick_index += 1

    def _check_commands(self) -> None:
        change = self.inbox.hold_change()
        if change == "stale":
            self.say("warning", f"{self.name}: no joint command for {self.hold_s:g} s; holding the last targets")
        elif change == "resumed":
            self.say("info", f"{self.name}: joint commands resumed")

    def note_state(self, m, qpos: np.ndarray, qvel: np.ndarray, quat: np.ndarray, stamp_ns: int) -> None:
        """After publishing a state: say a fall once, and log the state (``--log``)."""
        if m.fallen and not self._fell_logged:
            self._fell_logged = True
            self.say("warning", f"{self.name}: the robot has fallen at t={m.time_s:.2f} s")
        if self.log_path:
            self.sim_log.state(m, qpos, qvel, quat, stamp_ns)

    def summary(self) -> dict:
        s = self.base_summary(self.tick_index)
        m = self.hx.measure()
        s.update(final_position=[float(v) for v in m.position], fallen=bool(m.fallen), terrain=self.terrain)
        return s

    def write_outputs(self) -> None:
        if self.log_path:
            self.sim_log.save(self.log_path, self.summary())
