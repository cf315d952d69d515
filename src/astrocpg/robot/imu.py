"""The IMU's rule: roll, pitch and the yaw rate from an orientation and a gyro (pure math, no
MuJoCo), shared by the simulated body and by a CPG node reading sensor_msgs/Imu."""

from __future__ import annotations

import math


def quat_to_rpy(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """(w, x, y, z) unit quaternion to roll, pitch, yaw (ZYX convention)."""
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sinp = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    pitch = math.asin(sinp)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def imu_signals(qw: float, qx: float, qy: float, qz: float, wx: float, wy: float, wz: float
                ) -> tuple[float, float, float]:
    """(roll, pitch, yaw rate) from an IMU's orientation (unit quaternion, w first) and its
    angular velocity in its own frame: the yaw rate is that velocity turned into the
    world's vertical (rad/s, + = counter-clockwise). The one rule for the body's IMU and
    for an IMU message over ROS."""
    roll, pitch, _ = quat_to_rpy(qw, qx, qy, qz)
    # third row of the body-to-world rotation matrix times the body-frame rate
    r20 = 2.0 * (qx * qz - qw * qy)
    r21 = 2.0 * (qy * qz + qw * qx)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    return roll, pitch, r20 * wx + r21 * wy + r22 * wz
