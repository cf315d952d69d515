"""The ROS 1 desktop tools around a run: robot_state_publisher, RViz, a virtual display
(Xvfb) and screenshots of it. Nothing here imports rospy.

Debian's packages (``bash scripts/setup_ros.sh .venv`` installs them): ``rviz``,
``xvfb``, ``ros-robot-state-publisher`` (the binary lives in
``/usr/lib/robot_state_publisher/``, Debian has no ``rosrun``), ``liburdfdom-tools``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from .master import ROS1_TOOL_PACKAGES

#: The RViz configuration shipped with the package: the robot model (measured), a ghost
#: of the commanded pose (joint targets), the TF frames of the torso and feet, the
#: odometry trail, fixed frame ``odom``.
RVIZ_CONFIG: Path = Path(__file__).with_name("hexapod.rviz")
#: TF prefix of the commanded pose (a second robot_state_publisher on the joint commands).
COMMAND_PREFIX = "command"
#: robot_state_publisher's publish_frequency: above the 100 Hz tick, so every joint state
#: becomes a TF message (its default, 50 Hz, drops every other tick).
STATE_PUBLISHER_HZ = 1000.0

_RSP_CANDIDATES = ("/usr/lib/robot_state_publisher/robot_state_publisher",
                   "/opt/ros/noetic/lib/robot_state_publisher/robot_state_publisher")
SETUP = (f"install Debian's ROS tools, as root: `apt-get install -y {' '.join(ROS1_TOOL_PACKAGES)}` "
         "(in the source repository, `make ros` does it)")


def find_state_publisher() -> str:
    exe = shutil.which("robot_state_publisher")
    if exe:
        return exe
    for c in _RSP_CANDIDATES:
        if os.access(c, os.X_OK):
            return c
    raise RuntimeError(f"robot_state_publisher not found; {SETUP}")


def state_publisher_cmd(name: str = "astrocpg_state_publisher", joint_states: str | None = None,
                        tf_prefix: str | None = None) -> list[str]:
    """robot_state_publisher reading ``/robot_description`` and ``/joint_states`` (or
    ``joint_states``), publishing every link on ``/tf`` and the fixed feet on ``/tf_static``."""
    cmd = [find_state_publisher(), f"__name:={name}", f"_publish_frequency:={STATE_PUBLISHER_HZ:g}"]
    if joint_states:
        cmd.append(f"joint_states:={joint_states}")
    if tf_prefix:
        cmd.append(f"_tf_prefix:={tf_prefix}")
    return cmd


def rviz_cmd(config: str | Path = RVIZ_CONFIG, name: str = "astrocpg_rviz") -> list[str]:
    exe = shutil.which("rviz")
    if exe is None:
        raise RuntimeError(f"rviz not found; {SETUP}")
    return [exe, "-d", str(config), f"__name:={name}"]


def ffmpeg_exe() -> str:
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def screenshot(display: str, out: str | Path, size: tuple[int, int] = (1024, 768), timeout: float = 30.0) -> Path:
    """Grab one frame of the X display ``display`` (e.g. ``":99"``) into the PNG ``out``
    with the ffmpeg that imageio-ffmpeg ships (x11grab)."""
    p = Path(out)
    cmd = [ffmpeg_exe(), "-loglevel", "error", "-y", "-f", "x11grab", "-draw_mouse", "0", "-video_size", f"{size[0]}x{size[1]}",
           "-i", display, "-frames:v", "1", str(p)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    if r.returncode != 0 or not p.exists():
        raise RuntimeError(f"ffmpeg could not grab display {display}: {r.stderr.strip()[-300:]}")
    return p


def read_png(path: str | Path) -> np.ndarray:
    import imageio.v3 as iio

    return np.asarray(iio.imread(path))[..., :3]


class Xvfb:
    """A virtual X display (Xvfb) on a free display number, for RViz without a screen.

    >>> with Xvfb() as x:   # doctest: +SKIP
    ...     env = dict(os.environ, DISPLAY=x.display)
    """

    def __init__(self, size: tuple[int, int] = (1024, 768), first: int = 90, startup_timeout: float = 20.0):
        self.size = size
        self.first = first
        self.startup_timeout = startup_timeout
        self.proc: subprocess.Popen | None = None
        self.display = ""

    def start(self) -> "Xvfb":
        exe = shutil.which("Xvfb")
        if exe is None:
            raise RuntimeError(f"Xvfb not found; {SETUP}")
        for n in range(self.first, self.first + 50):
            if os.path.exists(f"/tmp/.X{n}-lock") or os.path.exists(f"/tmp/.X11-unix/X{n}"):
                continue
            proc = subprocess.Popen([exe, f":{n}", "-screen", "0", f"{self.size[0]}x{self.size[1]}x24", "-nolisten",
                                     "tcp"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL, start_new_session=True)
            deadline = time.monotonic() + self.startup_timeout
            while time.monotonic() < deadline and proc.poll() is None:
                if os.path.exists(f"/tmp/.X11-unix/X{n}"):
                    self.proc, self.display = proc, f":{n}"
                    return self
                time.sleep(0.05)
            if proc.poll() is None:
                proc.kill()
            proc.wait()
        raise RuntimeError("Xvfb did not start on any display :%d..:%d" % (self.first, self.first + 49))

    def stop(self) -> None:
        proc, self.proc = self.proc, None
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(5.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def __enter__(self) -> "Xvfb":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
