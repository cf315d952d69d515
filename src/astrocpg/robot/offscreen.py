"""Can this machine render offscreen video? Asked before a run that would make one.

A video is rendered after the walk, from its log: a renderer that cannot be made
(``MUJOCO_GL=glx`` without a display, ``osmesa`` without its library, a misspelt
value) would fail only then, after the walk's other files. `check_offscreen` makes a
tiny MuJoCo renderer in a child process first (MuJoCo reads ``MUJOCO_GL`` when it is
imported, and a failed GL backend can leave the process's GL state broken), so a run
that cannot make its video is refused before it starts. This module imports no MuJoCo.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys

from ..errors import AstrocpgError

#: What `astrocpg.robot` sets when ``MUJOCO_GL`` is unset: EGL renders without a display.
DEFAULT_GL = "egl"
#: Seconds the child may take to import MuJoCo and render one tiny frame.
PROBE_TIMEOUT_S = 120.0

#: The child: one 8x8 frame of an empty model; on failure one line, the reason.
_PROBE = r"""
import re, sys, warnings
with warnings.catch_warnings(record=True) as seen:
    warnings.simplefilter("always")
    try:
        import mujoco
        model = mujoco.MjModel.from_xml_string("<mujoco/>")
        renderer = mujoco.Renderer(model, height=8, width=8)
        renderer.update_scene(mujoco.MjData(model))
        renderer.render()
        renderer.close()
    except BaseException as e:
        said = [str(w.message) for w in seen if "GLFW" in type(w.message).__name__]
        why = (said[0] if said else str(e) or type(e).__name__).strip().splitlines()[0]
        why = re.sub(r"^\(\d+\) b['\"](.*)['\"]$", r"\1", why)  # GLFW's "(65550) b'X11: ...'"
        why = why.split(". ")[0].rstrip(".")
        sys.stdout.write(why[:200])
        sys.stdout.flush()
        import os
        os._exit(1)
"""


#: The values of ``MUJOCO_GL`` that MuJoCo 4.1 takes (``mujoco/rendering/classic/gl_context.py``;
#: compared without case and surrounding spaces): any other makes ``import mujoco`` raise a
#: RuntimeError, in every command that simulates. `tests/test_robot.py` holds them to MuJoCo's.
GL_BACKENDS: dict[str, tuple[str, ...]] = {
    "any": ("", "enable", "enabled", "on", "true", "1", "glfw", "disable", "disabled", "off", "false", "0"),
    "Linux": ("glx", "egl", "osmesa"), "Windows": ("wgl",), "Darwin": ("cgl",),
}


def check_gl_backend() -> None:
    """``MUJOCO_GL`` names a backend MuJoCo takes on this system, asked before MuJoCo is first
    imported (`astrocpg.robot` does): a misspelt value is one line naming it, not MuJoCo's
    RuntimeError traceback from wherever the import happens (a study's trial processes)."""
    import platform

    raw = os.environ.get("MUJOCO_GL")
    if raw is None:
        return
    ok = GL_BACKENDS["any"] + GL_BACKENDS.get(platform.system(), ())
    if raw.lower().strip() not in ok:
        names = [DEFAULT_GL, *(b for b in GL_BACKENDS.get(platform.system(), ()) if b != DEFAULT_GL), "glfw"]
        raise AstrocpgError(param="MUJOCO_GL", value=raw,
                            reason=f"is not a rendering backend MuJoCo takes here: {', '.join(names)} or disable "
                                   f"({DEFAULT_GL} renders without a display and is the default when MUJOCO_GL "
                                   "is unset)")


def check_video(video: bool) -> None:
    """The CLI's check of ``--video`` (nothing to do without it): `check_offscreen`."""
    if video is True:
        check_offscreen()


def check_offscreen(who: str | None = None) -> None:
    """Raise `AstrocpgError` naming ``video`` and ``MUJOCO_GL`` if no offscreen renderer can be made here."""
    backend = os.environ.get("MUJOCO_GL", DEFAULT_GL)
    why = _probe(backend, os.environ.get("DISPLAY", ""))
    if why is None:
        return
    if backend.strip().lower() == DEFAULT_GL:
        fix = "EGL needs its library (libEGL, e.g. Debian's libegl1); or make no video"
    else:
        fix = f"MUJOCO_GL={DEFAULT_GL} (the default when MUJOCO_GL is unset) renders without a display; " \
              "or make no video"
    raise AstrocpgError(param="video", who=who,
                        reason=f"needs offscreen rendering, which MUJOCO_GL={backend!r} cannot give here ({why}): "
                               f"{fix}")


@functools.lru_cache(maxsize=None)
def _probe(backend: str, display: str) -> str | None:
    """None if a renderer can be made with ``MUJOCO_GL=backend``; else why not (one line)."""
    env = {**os.environ, "MUJOCO_GL": backend}
    try:
        r = subprocess.run([sys.executable, "-P", "-c", _PROBE], env=env, capture_output=True, text=True,
                           timeout=PROBE_TIMEOUT_S, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return f"making a renderer took over {PROBE_TIMEOUT_S:g} s"
    if r.returncode == 0:
        return None
    return r.stdout.strip() or f"the renderer's process ended with status {r.returncode}"
