"""The body: a MuJoCo 12-servo hexapod, its thin physics wrapper and offscreen video."""

from astrocpg.robot.physics import (
    JOINT_NAMES,
    LEG_NAMES,
    MJCF_PATH,
    TRIPLETS,
    Hexapod,
    Measurement,
)
from astrocpg.robot.render import VideoRecorder

__all__ = [
    "Hexapod",
    "JOINT_NAMES",
    "LEG_NAMES",
    "MJCF_PATH",
    "Measurement",
    "TRIPLETS",
    "VideoRecorder",
]
