"""ROS 2 bags (rosbag2, MCAP) of an in-process walk, written with `rosbags` and read back
with the other library (`mcap` + `mcap-ros2-support`): every tick, stamped in simulated
time, with the values of the walk log. No ROS and no rospy involved."""

from __future__ import annotations

import subprocess
import sys
from collections import defaultdict

import numpy as np
import pytest

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.loop import run_walk
from astrocpg.robot import JOINT_NAMES
from astrocpg.robot.urdf import URDF_PATH
from astrocpg.ros.bag2 import check_bag2_path, mcap_file, write_bag2

NS = "/hexapod"
PER_TICK = ["/tf", "/joint_states", "/odom", f"{NS}/joint_command", f"{NS}/applied_input_rate",
            *[f"{NS}/{j}_position_controller/command" for j in JOINT_NAMES]]


def read_back(bag_dir):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = defaultdict(list)
    with open(mcap_file(bag_dir), "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages():
            out[channel.topic].append((message.log_time, schema.name, msg))
    return out


@pytest.fixture(scope="module", params=[1, 4])
def walk_bag(request, tmp_path_factory):
    seed = request.param
    log = run_walk(RateSchedule((0.0, 1.0), (20.0, 30.0)), 3.0, seed=seed)
    d = write_bag2(log, tmp_path_factory.mktemp(f"bag{seed}") / "walk.mcap")
    return log, d, read_back(d)


def test_the_bag_is_a_rosbag2_directory_in_mcap_storage(walk_bag):
    log, d, _ = walk_bag
    assert d.is_dir() and d.name == "walk"
    from ruamel.yaml import YAML  # rosbags' own YAML library

    meta = YAML(typ="safe").load((d / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["storage_identifier"] == "mcap"
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    n = len(log.time_s)
    assert all(counts[t] == n for t in PER_TICK)
    assert counts["/robot_description"] == 1 and counts["/tf_static"] == 1
    assert meta["duration"]["nanoseconds"] == round(log.time_s[-1] * 1e9)


def test_every_tick_reads_back_with_the_other_library(walk_bag):
    log, _, msgs = walk_bag
    n = len(log.time_s)
    stamps = np.rint(log.time_s * 1e9).astype(np.int64)
    for topic in PER_TICK:
        got = msgs[topic]
        assert len(got) == n, topic
        np.testing.assert_array_equal([t for t, _, _ in got], stamps, err_msg=topic)
    js = msgs["/joint_states"]
    assert {s for _, s, _ in js} == {"sensor_msgs/msg/JointState"}
    for k, (_, _, m) in enumerate(js):
        assert m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec == stamps[k]
        assert list(m.name) == list(JOINT_NAMES)
    np.testing.assert_array_equal(np.array([m.position for _, _, m in js]), log.joint_positions)
    np.testing.assert_array_equal(np.array([m.position for _, _, m in msgs[f"{NS}/joint_command"]]), log.targets)
    for i, j in enumerate(JOINT_NAMES):
        cmd = msgs[f"{NS}/{j}_position_controller/command"]
        assert cmd[0][1] == "std_msgs/msg/Float64"
        np.testing.assert_array_equal([m.data for _, _, m in cmd], log.targets[:, i])
    np.testing.assert_array_equal([m.data for _, _, m in msgs[f"{NS}/applied_input_rate"]], log.rate_hz)
    odom = msgs["/odom"]
    assert odom[0][1] == "nav_msgs/msg/Odometry"
    p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for _, _, m in odom])
    np.testing.assert_array_equal(p, log.position)
    q = np.array([[m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                   m.pose.pose.orientation.z] for _, _, m in odom])
    np.testing.assert_array_equal(q, log.orientation_wxyz)


def test_tf_reaches_every_foot_and_the_urdf_is_on_robot_description(walk_bag):
    log, _, msgs = walk_bag
    (_, schema, desc), = msgs["/robot_description"]
    assert schema == "std_msgs/msg/String"
    assert desc.data == URDF_PATH.read_text()
    (_, schema, static), = msgs["/tf_static"]
    assert schema == "tf2_msgs/msg/TFMessage"
    children = {t.child_frame_id: t.header.frame_id for t in static.transforms}
    for _, schema, m in msgs["/tf"]:
        assert schema == "tf2_msgs/msg/TFMessage"
        for t in m.transforms:
            children[t.child_frame_id] = t.header.frame_id
    for leg in ("LF", "LM", "LH", "RF", "RM", "RH"):
        frame, chain = f"{leg}_foot", []
        while frame in children:
            chain.append(frame)
            frame = children[frame]
        assert frame == "odom", (leg, chain)
        assert chain[-1] == "base_link" and len(chain) == 4
    first = msgs["/tf"][0][2].transforms[0]
    assert (first.header.frame_id, first.child_frame_id) == ("odom", "base_link")
    assert first.transform.translation.x == log.position[0, 0]


def test_an_existing_bag_is_refused_in_one_line(walk_bag):
    _, d, _ = walk_bag
    with pytest.raises(ValueError, match=r"^bag = .* exists already"):
        check_bag2_path(d)
    with pytest.raises(ValueError, match="exists already"):
        write_bag2(walk_bag[0], d)


def test_bag2_needs_no_rospy():
    code = ("import sys, astrocpg.ros.bag2, rosbags.rosbag2; "
            "bad = [m for m in sys.modules if m.split('.')[0] in ('rospy', 'rosgraph', 'roslib', 'genpy')]; "
            "assert not bad, bad")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
