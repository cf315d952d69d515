"""Record the live ROS 2 graph of a run into a rosbag2 directory with MCAP storage.

No wheel ships rosbag2, so this is a small recorder node: one subscription per topic of
the run, taking the serialised (CDR) message as it arrived (``raw=True``, nothing
decoded), written with `rosbags` in the rosbag2 layout (``metadata.yaml`` and one
``.mcap``) that ``ros2 bag info``, ``ros2 bag play`` and Foxglove read. Receive times are
the wall clock's (as rosbag2 records without ``use_sim_time``). It subscribes as each
publisher offers: best effort for the sensor-data topics, transient local for
``/tf_static`` and ``/robot_description``, reliable for the rest. On SIGINT or SIGTERM it
closes the bag and exits 0.

    python -m astrocpg.ros2.record --out run.mcap [--ns /hexapod] [--ready FILE]
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from pathlib import Path

from ..ros.protocol import DEFAULT_NS, Topics


def run_topics(ns: str = DEFAULT_NS) -> dict[str, tuple[str, str]]:
    """topic -> (ROS 2 type, QoS kind) of everything a run publishes or listens to."""
    from ..robot import JOINT_NAMES, LEG_NAMES

    t = Topics(ns)
    f64, js = "std_msgs/msg/Float64", "sensor_msgs/msg/JointState"
    out = {
        "/robot_description": ("std_msgs/msg/String", "latched"),
        "/tf_static": ("tf2_msgs/msg/TFMessage", "latched"),
        "/tf": ("tf2_msgs/msg/TFMessage", "reliable"),
        t.joint_states: (js, "sensor"),
        t.odom: ("nav_msgs/msg/Odometry", "sensor"),
        t.clock: ("rosgraph_msgs/msg/Clock", "reliable"),
        t.joint_command: (js, "reliable"),
        t.motor_counts: ("std_msgs/msg/Int32MultiArray", "reliable"),
        t.applied_rate: (f64, "reliable"),
        t.input_rate: (f64, "reliable"),
        f"{t.ns}/cmd_vel": ("geometry_msgs/msg/Twist", "reliable"),
        f"{t.ns}/gait": ("std_msgs/msg/String", "reliable"),
        f"{t.ns}/goal": ("geometry_msgs/msg/PointStamped", "reliable"),
    }
    for j in JOINT_NAMES:
        out[t.command(j)] = (f64, "reliable")
    out[t.imu] = ("sensor_msgs/msg/Imu", "sensor")
    for leg in LEG_NAMES:
        out[t.foot_wrench(leg)] = ("geometry_msgs/msg/WrenchStamped", "sensor")
    return out


def _msg_class(typename: str):
    import importlib

    pkg, _, name = typename.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def record(out: str | Path, ns: str = DEFAULT_NS, ready: str | None = None) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from ..ros.bag2 import check_bag2_path
    from . import qos

    d = check_bag2_path(out, param="record")
    d.parent.mkdir(parents=True, exist_ok=True)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda *_: stop.set())
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("astrocpg_record")
    ts = get_typestore(Stores.ROS2_JAZZY) if hasattr(Stores, "ROS2_JAZZY") else get_typestore(Stores.ROS2_HUMBLE)
    latched = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
                  QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
    counts: dict[str, int] = {}
    lock = threading.Lock()
    with Writer(d, version=8, storage_plugin=StoragePlugin.MCAP) as w:
        profiles = {"latched": qos.latched(), "sensor": qos.sensor_data(), "reliable": qos.reliable(100)}
        for topic, (typename, kind) in run_topics(ns).items():
            conn = w.add_connection(topic, typename, typestore=ts,
                                    offered_qos_profiles=[latched] if kind == "latched" else [])
            counts[topic] = 0

            def on_msg(data: bytes, conn=conn, topic=topic) -> None:
                with lock:
                    if stop.is_set():
                        return
                    w.write(conn, time.time_ns(), bytes(data))
                    counts[topic] += 1

            node.create_subscription(_msg_class(typename), topic, on_msg, profiles[kind], raw=True)
        ex = SingleThreadedExecutor()
        ex.add_node(node)
        if ready:
            Path(ready).write_text(str(d))
        while not stop.is_set():
            ex.spin_once(timeout_sec=0.05)
        with lock:
            node.destroy_node()
            rclpy.shutdown()
    n = sum(counts.values())
    print(f"[record] {n} messages on {sum(1 for c in counts.values() if c)} topics in {d}", flush=True)
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m astrocpg.ros2.record", allow_abbrev=False)
    p.add_argument("--out", required=True, help="the rosbag2 directory to write (MCAP storage)")
    p.add_argument("--ns", default=DEFAULT_NS, help="topic namespace")
    p.add_argument("--ready", default=None, help="a file written once every subscription exists")
    a = p.parse_args(argv)
    return record(a.out, a.ns, a.ready)


if __name__ == "__main__":
    sys.exit(main())
