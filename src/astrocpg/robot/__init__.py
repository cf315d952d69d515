"""The body: a MuJoCo 12-servo hexapod, its thin physics wrapper and offscreen video.

Names are imported on first use: ``astrocpg.robot.terrain`` alone does not load MuJoCo.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from ..lazy import lazy_exports
from .offscreen import check_gl_backend

# Offscreen rendering needs its GL backend chosen before mujoco is first imported;
# EGL works on headless machines. A user's own MUJOCO_GL wins.
os.environ.setdefault("MUJOCO_GL", "egl")
# ... and one MuJoCo takes: a misspelt value is one line here, before any import of mujoco.
check_gl_backend()

#: Public name -> the module that defines it.
_HOME = {
    "Hexapod": ".physics",
    "JOINT_NAMES": ".physics",
    "LEG_NAMES": ".physics",
    "MJCF_PATH": ".physics",
    "Measurement": ".physics",
    "BodySignals": ".physics",
    "Obstacle": ".obstacles",
    "parse_obstacles": ".obstacles",
    "VideoRecorder": ".render",
}

__all__ = sorted(_HOME)

if TYPE_CHECKING:
    from .obstacles import Obstacle, parse_obstacles
    from .physics import JOINT_NAMES, LEG_NAMES, MJCF_PATH, BodySignals, Hexapod, Measurement
    from .render import VideoRecorder


__getattr__, __dir__ = lazy_exports(__name__, _HOME, globals())
