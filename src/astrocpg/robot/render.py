"""Offscreen MP4 video of the hexapod, paced by simulation time.

The closed loop calls ``capture()`` every control tick (100 Hz); the recorder
keeps only the frames due at ``fps`` so videos play in real time regardless of
the tick rate.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless machines: must precede mujoco import

from pathlib import Path
from typing import TYPE_CHECKING

import imageio.v2 as imageio
import mujoco
import numpy as np

if TYPE_CHECKING:
    from astrocpg.robot.physics import Hexapod


class VideoRecorder:
    """Render frames of a ``Hexapod`` from its tracking camera into an MP4 file."""

    def __init__(
        self,
        hexapod: "Hexapod",
        path: str | Path,
        fps: int = 30,
        width: int = 640,
        height: int = 480,
        camera: str = "track",
        speed: float = 1.0,
    ) -> None:
        if fps <= 0:
            raise ValueError(f"fps must be positive, got fps={fps!r}")
        if not speed > 0:
            raise ValueError(f"speed must be positive, got speed={speed!r}")
        if width <= 0 or height <= 0:
            raise ValueError(f"width and height must be positive, got {width}x{height}")
        self._hx = hexapod
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.fps = int(fps)
        self.speed = float(speed)  # simulated seconds per played second (2: twice as fast)
        self._camera = camera
        self._renderer = mujoco.Renderer(hexapod.model, height=height, width=width)
        self._writer = imageio.get_writer(
            str(self.path), fps=self.fps, codec="libx264", quality=7,
            macro_block_size=1, ffmpeg_log_level="error",
        )
        self._next_t = float(hexapod.data.time)
        self.frames = 0
        self._closed = False

    def capture(self) -> bool:
        """Write a frame if one is due at the current sim time; True if written."""
        if self._closed:
            raise RuntimeError(f"VideoRecorder for {self.path} is closed")
        t = float(self._hx.data.time)
        if t + 1e-9 < self._next_t:
            return False
        self._renderer.update_scene(self._hx.data, camera=self._camera)
        self._writer.append_data(self._renderer.render())
        self.frames += 1
        period = self.speed / self.fps
        # Skip ahead rather than bunch frames if ticks are coarser than frames.
        while self._next_t <= t + 1e-9:
            self._next_t += period
        return True

    def close(self) -> None:
        """Finish the MP4 and free the GL context (idempotent)."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.close()
        finally:
            self._renderer.close()

    def __enter__(self) -> "VideoRecorder":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def replay_video(qpos: "np.ndarray", time_s: "np.ndarray", path: str | Path, *, terrain: str = "flat",
                 terrain_seed: int = 1, fps: int = 30, obstacles: "tuple[object, ...]" = (),
                 width: int = 640, height: int = 480, speed: float = 1.0, progress: bool = False) -> None:
    """Render logged poses (one MuJoCo ``qpos`` per control tick) on the same ground into an MP4.

    The closed loop logs every tick's pose, so a video is made after the run, from the
    log, and costs the walk nothing. ``speed``: simulated seconds per played second (a
    smaller, faster file to share: fewer frames). ``progress``: a bar of the frames on
    stderr (offscreen rendering without a GPU draws a few frames a second: a 100 s walk's
    3,000 frames take minutes after the walk itself).
    """
    from astrocpg.robot.physics import Hexapod

    hx = Hexapod(terrain=terrain, terrain_seed=terrain_seed, obstacles=obstacles)  # type: ignore[arg-type]
    hx.data.qpos[:] = qpos[0]
    hx.data.time = float(time_s[0])
    mujoco.mj_forward(hx.model, hx.data)
    bar = None
    if progress:
        from tqdm import tqdm

        frames = int(np.floor((float(time_s[-1]) - float(time_s[0])) * fps / speed + 1e-9)) + 1 if len(time_s) else 0
        bar = tqdm(total=frames, unit="frame", desc="video.mp4", leave=False)
    try:
        with VideoRecorder(hx, path, fps=fps, width=width, height=height, speed=speed) as rec:
            for k in range(len(time_s)):
                hx.data.qpos[:] = qpos[k]
                hx.data.time = float(time_s[k])
                mujoco.mj_forward(hx.model, hx.data)
                if rec.capture() and bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
