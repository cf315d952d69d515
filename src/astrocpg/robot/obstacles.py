"""Obstacles: vertical cylinders standing in the world, and the one check of them.

Pure Python (no numpy, no MuJoCo), so the command line checks ``--obstacle`` while it parses
its arguments with the library's own rules; `astrocpg.robot.physics` builds the cylinders.
An obstacle's centre is a place in the world, bounded as an approach target is
(`astrocpg.checks.check_place`; on a height field, `Terrain.check_covers`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from ..checks import check_place
from ..errors import AstrocpgError
from .terrain import Terrain

#: Most obstacles a world takes, and the largest radius (m).
MAX_OBSTACLES: int = 16
MAX_OBSTACLE_RADIUS_M: float = 2.0
#: Clearance kept between an obstacle's edge and the robot's start (m).
START_CLEARANCE_M: float = 0.15


@dataclass(frozen=True)
class Obstacle:
    """A vertical cylinder standing on the ground at (x, y) with radius r (m)."""

    x: float
    y: float
    r: float

    @classmethod
    def parse(cls, text: "str | Obstacle | Sequence[float]") -> "Obstacle":
        """``"X,Y,R"`` (metres) or an (x, y, r) triple; AstrocpgError naming the value otherwise."""
        if isinstance(text, Obstacle):
            return text
        if isinstance(text, str):
            parts = text.split(",")
            try:
                vals = [float(p) for p in parts]
            except ValueError:
                vals = []
        else:
            try:
                vals = [float(v) for v in text]
            except (TypeError, ValueError):
                vals = []
        if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
            raise AstrocpgError(param="obstacle", value=text, reason="must be X,Y,R: three finite numbers in m")
        x, y, r = vals
        check_place(x, y, "obstacle", text)  # the bounds of every place in the world, targets' too
        if not 0.0 < r <= MAX_OBSTACLE_RADIUS_M:
            raise AstrocpgError(param="obstacle", value=text,
                                reason=f"needs a radius R in 0 < R <= {MAX_OBSTACLE_RADIUS_M:g} m")
        if math.hypot(x, y) <= r + START_CLEARANCE_M:
            raise AstrocpgError(param="obstacle", value=text, reason="stands on the robot's start "
                                f"(its edge must be > {START_CLEARANCE_M:g} m from the origin)")
        return cls(x, y, r)

    def __str__(self) -> str:
        return f"{self.x:g},{self.y:g},{self.r:g}"


def parse_obstacles(items: "Sequence[str | Obstacle | Sequence[float]] | None",
                    terrain: "Terrain | str | None" = None) -> tuple[Obstacle, ...]:
    """Every obstacle checked (``None``: none); with ``terrain``, each centre on that ground too
    (a height field ends: `Terrain.check_covers`)."""
    if items is None:
        return ()
    if isinstance(items, (str, Obstacle)):
        items = [items]
    out = tuple(Obstacle.parse(o) for o in items)
    if len(out) > MAX_OBSTACLES:
        extra = items[MAX_OBSTACLES]  # the first one too many, as written
        raise AstrocpgError(param="obstacle", value=extra if isinstance(extra, str) else str(out[MAX_OBSTACLES]),
                            reason=f"is obstacle {MAX_OBSTACLES + 1} of {len(out)}: a world takes at most "
                                   f"{MAX_OBSTACLES}")
    if terrain is not None:
        ground = Terrain.parse(terrain)
        for text, o in zip(items, out):
            ground.check_covers(o.x, o.y, "obstacle", text if isinstance(text, str) else str(o))
    return out


def check_obstacles(obstacle: "Sequence[str] | None" = None, terrain: "str | None" = None) -> None:
    """A command's ``--obstacle`` (repeated) on its ``--terrain``, before its modules load."""
    parse_obstacles(obstacle, terrain)
