"""The live view: a run served over the Foxglove WebSocket protocol (`foxglove-sdk`).

Channels carry ROS 2 messages (schema encoding ``ros2msg``, message encoding ``cdr``),
so Foxglove's panels treat them as they treat a ROS 2 robot's (its 3D panel draws the
URDF from ``/robot_description`` with the ``/tf`` tree):

| channel | ROS 2 type | per |
|---|---|---|
| ``/robot_description`` | ``std_msgs/msg/String`` | again to each new subscriber |
| ``/tf_static`` | ``tf2_msgs/msg/TFMessage`` | again to each new subscriber |
| ``/tf`` | ``tf2_msgs/msg/TFMessage`` | tick: ``odom -> base_link`` and every leg joint |
| ``/joint_states`` | ``sensor_msgs/msg/JointState`` | tick |
| ``/odom`` | ``nav_msgs/msg/Odometry`` | tick |
| ``<ns>/joint_command`` | ``sensor_msgs/msg/JointState`` | tick: the 12 targets |
| ``<ns>/applied_input_rate`` | ``std_msgs/msg/Float64`` | tick |
| ``<ns>/motor_spike_counts`` | ``std_msgs/msg/Int32MultiArray`` | tick: the 24 motor neurons |
| ``<ns>/spike_raster`` | ``sensor_msgs/msg/Image`` | tick: mono8, a row per motor neuron, the last 2 s |

Two sources. `LiveView` is fed in-process (``astrocpg walk --live``: each tick after
the physics step, paced to real time); the bridge (``astrocpg ros2 launch --live``,
``python -m astrocpg.ros2.live --bridge``) subscribes to the ROS 2 topics and forwards
their serialised messages as they are. The server binds to 127.0.0.1 unless told
otherwise. Messages are serialised with `rosbags` (no ROS needed in process).
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..ros.protocol import DEFAULT_NS, Topics
# the live view's address and extra are checked with the launch's options (light: before this module loads)
from .config import check_live_address, require_foxglove

RASTER_TICKS = 200  # 2 s of ticks in the raster image
DEFAULT_PORT = 8765
LATCHED = ("/robot_description", "/tf_static")


def channel_types(ns: str = DEFAULT_NS) -> dict[str, str]:
    t = Topics(ns)
    return {
        "/robot_description": "std_msgs/msg/String",
        "/tf_static": "tf2_msgs/msg/TFMessage",
        "/tf": "tf2_msgs/msg/TFMessage",
        t.joint_states: "sensor_msgs/msg/JointState",
        t.odom: "nav_msgs/msg/Odometry",
        t.joint_command: "sensor_msgs/msg/JointState",
        t.applied_rate: "std_msgs/msg/Float64",
        t.motor_counts: "std_msgs/msg/Int32MultiArray",
        f"{t.ns}/spike_raster": "sensor_msgs/msg/Image",
    }


class _Listener:
    """Marks a latched channel for sending again when a client subscribes to it."""

    def __init__(self, server: "LiveServer"):
        self.server = server

    def on_subscribe(self, client: Any, channel: Any) -> None:
        self.server.resend(channel.topic)

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        pass


class LiveServer:
    """A Foxglove WebSocket server with one channel per topic of `channel_types`."""

    def __init__(self, ns: str = DEFAULT_NS, host: str = "127.0.0.1", port: int = DEFAULT_PORT, name: str = "astrocpg"):
        require_foxglove()
        import foxglove
        from rosbags.typesys import Stores, get_typestore

        self.ts = get_typestore(Stores.ROS2_JAZZY)
        self.types = channel_types(ns)
        self._lock = threading.Lock()
        self._latched: dict[str, bytes] = {}
        self._resend: set[str] = set()
        self.ctx = ctx = foxglove.Context()  # the channels live as long as their context
        self.channels = {}
        for topic, typ in self.types.items():
            text, _ = self.ts.generate_msgdef(typ, ros_version=2)
            schema = foxglove.Schema(name=typ, encoding="ros2msg", data=text.encode())
            self.channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=ctx)
        try:
            self.server = foxglove.start_server(name=name, host=host, port=port, context=ctx,
                                                server_listener=_Listener(self))  # type: ignore[arg-type]
        except RuntimeError as e:  # an address not of this machine, a port in use: the one-line error
            from ..errors import AstrocpgError

            why = str(e).removeprefix("FoxgloveError: ")
            if "in use" in why:  # the port is taken (EADDRINUSE): the port is what to change
                raise AstrocpgError(param="live_port", value=port,
                                    reason=f"is in use on {host}: {why} (another live view? choose another "
                                           "port, or 0 for a free one)") from None
            raise AstrocpgError(param="live_host", value=host,
                                reason=f"cannot serve the live view on port {port}: {why}") from None
        self.port = int(self.server.port)

    def resend(self, topic: str) -> None:
        with self._lock:
            if topic in LATCHED:
                self._resend.add(topic)

    def log(self, topic: str, data: bytes, t_ns: int | None = None) -> None:
        if topic in LATCHED:
            with self._lock:
                self._latched[topic] = data
        self.channels[topic].log(data, log_time=t_ns if t_ns is not None else time.time_ns())

    def flush_latched(self) -> None:
        """Send the latched messages again to whoever subscribed since they were sent."""
        with self._lock:
            todo, self._resend = self._resend, set()
            msgs = {t: self._latched[t] for t in todo if t in self._latched}
        for t, data in msgs.items():
            self.channels[t].log(data, log_time=time.time_ns())

    def stop(self) -> None:
        self.server.stop()


class Raster:
    """The last RASTER_TICKS ticks of the motor neurons' spike counts as a mono8 image
    (row = motor neuron, newest tick at the right, 255 = the most spikes seen)."""

    def __init__(self, n_neurons: int):
        self.img = np.zeros((n_neurons, RASTER_TICKS), dtype=np.uint8)
        self.peak = 1

    def push(self, counts: np.ndarray) -> np.ndarray:
        c = np.asarray(counts, dtype=np.int64)
        self.peak = max(self.peak, int(c.max(initial=0)))
        self.img = np.roll(self.img, -1, axis=1)
        self.img[:, -1] = np.clip(c * 255 // self.peak, 0, 255).astype(np.uint8)
        return self.img


class LiveView:
    """In-process feed of a `LiveServer`: call `on_tick` after each physics tick; it
    sleeps until the tick's time on the wall clock (real time), then publishes."""

    def __init__(self, ns: str = DEFAULT_NS, host: str = "127.0.0.1", port: int = DEFAULT_PORT,
                 realtime: bool = True, wait_client_s: float = 0.0):
        from ..anatomy import MOTOR_NEURONS
        from ..robot import JOINT_NAMES
        from ..robot.urdf import BASE_LINK, robot_description, urdf_joints

        self.srv = LiveServer(ns, host, port)
        self.topics = Topics(ns)
        self.ts, T = self.srv.ts, self.srv.ts.types
        self.T = T
        self.names = list(JOINT_NAMES)
        self.motor_names = list(MOTOR_NEURONS)
        self.raster = Raster(len(self.motor_names))
        self.base_link = BASE_LINK
        urdf = robot_description()
        _root, joints = urdf_joints(urdf)
        idx = {n: i for i, n in enumerate(self.names)}
        self.moving = [(j, idx[j.name]) for j in joints if j.type != "fixed"]
        self.realtime = realtime
        self.t0: float | None = None
        self.srv.log("/robot_description", self._ser(T["std_msgs/msg/String"](data=urdf), "std_msgs/msg/String"))
        st = self._stamp(0)
        self.srv.log("/tf_static", self._ser(T["tf2_msgs/msg/TFMessage"](
            transforms=[self._tf(st, j.parent, j.child, j.origin) for j in joints if j.type == "fixed"]),
            "tf2_msgs/msg/TFMessage"))
        if wait_client_s > 0:
            time.sleep(wait_client_s)

    @property
    def port(self) -> int:
        return self.srv.port

    def _ser(self, msg: Any, typ: str) -> bytes:
        return bytes(self.ts.serialize_cdr(msg, typ))

    def _stamp(self, ns: int) -> Any:
        sec, nsec = divmod(int(ns), 1_000_000_000)
        return self.T["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)

    def _tf(self, st: Any, parent: str, child: str, m: np.ndarray) -> Any:
        from ..robot.urdf import matrix_to_quat

        T = self.T
        w, x, y, z = (float(v) for v in matrix_to_quat(m[:3, :3]))
        return T["geometry_msgs/msg/TransformStamped"](
            header=T["std_msgs/msg/Header"](stamp=st, frame_id=parent), child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3])),
                rotation=T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)))

    def publish(self, k: int, qpos: np.ndarray, qvel: np.ndarray, position: np.ndarray, quat_wxyz: np.ndarray,
                lin_body: np.ndarray, ang_body: np.ndarray, targets: np.ndarray, counts: np.ndarray | None,
                rate: float | None) -> None:
        """Publish tick k (state after the tick, stamped (k + 1) x 10 ms) at its wall time."""
        from ..ros.timing import PERIOD_NS

        t_ns = (k + 1) * PERIOD_NS
        if self.t0 is None:
            self.t0 = time.perf_counter() - t_ns / 1e9
        if self.realtime:
            ahead = self.t0 + t_ns / 1e9 - time.perf_counter()
            if ahead > 0:
                time.sleep(ahead)
        self.srv.flush_latched()
        T, st = self.T, self._stamp(t_ns)
        hdr = T["std_msgs/msg/Header"](stamp=st, frame_id="")
        empty = np.zeros(0)
        log = self.srv.log
        log(self.topics.joint_states, self._ser(T["sensor_msgs/msg/JointState"](
            header=hdr, name=self.names, position=np.asarray(qpos, float), velocity=np.asarray(qvel, float),
            effort=empty), "sensor_msgs/msg/JointState"))
        w, x, y, z = (float(v) for v in quat_wxyz)
        V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
        cov = np.zeros(36)
        odom = T["nav_msgs/msg/Odometry"](
            header=T["std_msgs/msg/Header"](stamp=st, frame_id="odom"), child_frame_id=self.base_link,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=float(position[0]), y=float(position[1]), z=float(position[2])),
                orientation=Q(x=x, y=y, z=z, w=w)), covariance=cov),
            twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=T["geometry_msgs/msg/Twist"](
                linear=V3(x=float(lin_body[0]), y=float(lin_body[1]), z=float(lin_body[2])),
                angular=V3(x=float(ang_body[0]), y=float(ang_body[1]), z=float(ang_body[2]))), covariance=cov))
        log(self.topics.odom, self._ser(odom, "nav_msgs/msg/Odometry"))
        from ..ros.bag2 import _quat_matrix

        base = np.eye(4)
        base[:3, :3] = _quat_matrix(w, x, y, z)
        base[:3, 3] = position
        tfs = [self._tf(st, "odom", self.base_link, base)]
        tfs += [self._tf(st, j.parent, j.child, j.transform(float(qpos[i]))) for j, i in self.moving]
        log("/tf", self._ser(T["tf2_msgs/msg/TFMessage"](transforms=tfs), "tf2_msgs/msg/TFMessage"))
        log(self.topics.joint_command, self._ser(T["sensor_msgs/msg/JointState"](
            header=hdr, name=self.names, position=np.asarray(targets, float), velocity=empty, effort=empty),
            "sensor_msgs/msg/JointState"))
        if rate is not None:
            log(self.topics.applied_rate, self._ser(T["std_msgs/msg/Float64"](data=float(rate)),
                                                    "std_msgs/msg/Float64"))
        if counts is not None:
            self.publish_counts(np.asarray(counts), st)

    def publish_counts(self, counts: np.ndarray, st: Any) -> None:
        T = self.T
        dim = T["std_msgs/msg/MultiArrayDimension"](label="motor_neuron", size=len(counts), stride=len(counts))
        self.srv.log(self.topics.motor_counts, self._ser(T["std_msgs/msg/Int32MultiArray"](
            layout=T["std_msgs/msg/MultiArrayLayout"](dim=[dim], data_offset=0),
            data=np.asarray(counts, dtype=np.int32)), "std_msgs/msg/Int32MultiArray"))
        img = self.raster.push(counts)
        self.srv.log(f"{self.topics.ns}/spike_raster", self._ser(T["sensor_msgs/msg/Image"](
            header=T["std_msgs/msg/Header"](stamp=st, frame_id=""), height=img.shape[0], width=img.shape[1],
            encoding="mono8", is_bigendian=0, step=img.shape[1], data=img.reshape(-1).copy()),
            "sensor_msgs/msg/Image"))

    def on_tick_hexapod(self, k: int, hx: Any, targets: np.ndarray, counts: np.ndarray | None, rate: float | None):
        """Publish tick k from the hexapod's state (the in-process loop's view)."""
        from ..ros.bag2 import rotate_into

        d = hx.data
        root = hx.model.joint("root")
        qa, va = int(root.qposadr[0]), int(root.dofadr[0])
        quat = np.array(d.qpos[qa + 3: qa + 7])
        lin = rotate_into(quat, np.array(d.qvel[va: va + 3]))
        self.publish(k, hx.joint_positions(), hx.joint_velocities(), np.array(d.qpos[qa: qa + 3]), quat, lin,
                     np.array(d.qvel[va + 3: va + 6]), targets, counts, rate)

    def close(self) -> None:
        self.srv.stop()


# -- the bridge: ROS 2 topics -> Foxglove ---------------------------------------------------
def bridge(ns: str = DEFAULT_NS, host: str = "127.0.0.1", port: int = DEFAULT_PORT, ready: str | None = None) -> int:
    """Forward the run's ROS 2 topics to a Foxglove server until SIGINT/SIGTERM."""
    import importlib
    import signal

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from . import qos

    stop = threading.Event()
    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, lambda *_: stop.set())
    view = LiveView(ns, host, port, realtime=False)
    srv, topics = view.srv, Topics(ns)
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("astrocpg_live")
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Int32MultiArray

    kinds = {"/robot_description": qos.latched(), "/tf_static": qos.latched(), topics.joint_states: qos.sensor_data(),
             topics.odom: qos.sensor_data()}
    for topic, typ in channel_types(ns).items():
        if topic.endswith("/spike_raster"):
            continue
        pkg, _, name = typ.split("/")
        cls = getattr(importlib.import_module(f"{pkg}.msg"), name)

        def fwd(data: bytes, topic=topic) -> None:
            srv.log(topic, bytes(data))
            if topic == topics.motor_counts:
                m = deserialize_message(bytes(data), Int32MultiArray)
                img = view.raster.push(np.asarray(m.data))
                T = view.T
                srv.log(f"{topics.ns}/spike_raster", view._ser(T["sensor_msgs/msg/Image"](
                    header=T["std_msgs/msg/Header"](stamp=view._stamp(time.time_ns()), frame_id=""),
                    height=img.shape[0], width=img.shape[1], encoding="mono8", is_bigendian=0, step=img.shape[1],
                    data=img.reshape(-1).copy()), "sensor_msgs/msg/Image"))

        node.create_subscription(cls, topic, fwd, kinds.get(topic, qos.reliable(100)), raw=True)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    if ready:
        Path(ready).write_text(str(view.port))
    try:
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.05)
            srv.flush_latched()
    finally:
        node.destroy_node()
        rclpy.shutdown()
        view.close()
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m astrocpg.ros2.live", allow_abbrev=False)
    p.add_argument("--bridge", action="store_true", help="forward the ROS 2 topics of a run")
    p.add_argument("--ns", default=DEFAULT_NS, help="topic namespace")
    p.add_argument("--host", default="127.0.0.1", help="the address the Foxglove WebSocket server binds to")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help="its port")
    p.add_argument("--ready", default=None, help="a file written with the port once the server listens")
    a = p.parse_args(argv)
    if not a.bridge:
        p.error("--bridge is the only mode of this entry point (the in-process view is `astrocpg walk --live`)")
    return bridge(a.ns, a.host, a.port, a.ready)


if __name__ == "__main__":
    sys.exit(main())


class _Tee:
    """A loop recorder that passes each tick on to the loop's own and keeps the last."""

    def __init__(self, inner: Any):
        self.inner = inner
        self.last: tuple[Any, np.ndarray, np.ndarray] | None = None

    def record(self, k: int, m: Any, rates: Any, targets: np.ndarray, counts: np.ndarray) -> None:
        if self.inner is not None:
            self.inner.record(k, m, rates, targets, counts)
        self.last = (rates, targets, counts)


class WalkView:
    """``astrocpg walk --live``: an input of the in-process loop (`astrocpg.loop.Input`) that
    changes no rate; after each tick it publishes the body's state, the targets, the spike
    counts and the sensory rate of that tick (seen through the loop's recorder, which it
    tees) to a `LiveView`, paced to real time. The run is the same as without it."""

    def __init__(self, host: str = "127.0.0.1", port: int = DEFAULT_PORT, ns: str = DEFAULT_NS):
        self.view = LiveView(ns, host, port)
        self.body: Any = None
        self.tee = _Tee(None)
        print(f"[live] Foxglove WebSocket on ws://{host}:{self.view.port} (Foxglove: Open connection > "
              "Foxglove WebSocket; a layout: docs/foxglove_layout.json in the source repository)", flush=True)

    def start(self, loop: Any, n_ticks: int | None) -> None:
        self.body = loop.body
        self.tee = _Tee(loop.recorder)
        loop.recorder = self.tee

    def update(self, k: int, m: Any, rates: dict[str, float]) -> None:
        pass

    def after_tick(self, k: int, m: Any) -> None:
        from ..cpg.hexapod import SENSORY

        if self.tee.last is None:
            return
        rates, targets, counts = self.tee.last
        rate = rates.get(SENSORY)
        self.view.on_tick_hexapod(k, self.body, np.asarray(targets), np.asarray(counts),
                                  None if rate is None else float(rate))

    def close(self) -> None:
        self.view.close()


def start_walk_view(host: str = "127.0.0.1", port: int = DEFAULT_PORT) -> WalkView:
    """A `WalkView` serving on host:port (checked first: AstrocpgError names the flag)."""
    return WalkView(check_live_address(host, port), port)
