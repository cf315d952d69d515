"""Ground under the hexapod: a terrain spec and the height field it makes.

``flat`` (the default) is the MJCF's plane floor, untouched. Every other terrain is a
MuJoCo height field that replaces the plane (same geom name ``floor``, so the feet's
contact sensors keep working):

``rough:H_MM`` (or ``rough:H_MM:L_MM``)
    random bumps, 0 to H mm high, on a lattice of L mm (default 120 mm, about half the
    body length) with smooth (C1) interpolation between lattice points; the bumps come
    from the seed. A shorter L makes steeper, denser bumps for the same height.
``slope:DEG``
    a plane inclined along +x through the origin: height = tan(DEG) * x (a negative
    DEG slopes down along +x).
``bank:DEG``
    a plane inclined *across* the walking direction: height = tan(DEG) * y (the
    ground rises to the robot's left for a positive DEG), so the body rolls while it
    walks along +x.
``steps:H_MM``
    a staircase rising along +x: flat up to x = 0.25 m, then a riser of H mm every
    0.30 m (each riser spans one grid cell, 2 cm, so it is a steep ramp, not a cliff).

A height field covers x in [-4, 12] m and y in [-5, 5] m at a 2 cm grid (the
robot walks about 5 m in 60 s at 35 Hz); beyond its edge there is no ground.
``rough:0``, ``slope:0``, ``bank:0`` and ``steps:0`` are a flat height field, a control for
the height field's own contact model against the plane.

This module is pure numpy: the MuJoCo model is built in ``robot.physics``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from ..checks import case_hint
from ..errors import AstrocpgError
from ..lazy import lazy_module

if TYPE_CHECKING:
    import numpy as np
else:  # loaded on first use: parsing a spec needs none (the CLI checks specs while parsing)
    np = lazy_module("numpy")

TerrainKind = Literal["flat", "rough", "slope", "bank", "steps"]

KINDS: tuple[str, ...] = ("flat", "rough", "slope", "bank", "steps")
#: Grid spacing of every height field (m).
GRID_M: float = 0.02
#: Area a height field covers (m): x from X_RANGE_M[0] to X_RANGE_M[1], likewise y.
X_RANGE_M: tuple[float, float] = (-4.0, 12.0)
Y_RANGE_M: tuple[float, float] = (-5.0, 5.0)
#: Largest bump or riser height (mm): the torso's underside is ~65 mm above the ground.
MAX_HEIGHT_MM: float = 50.0
#: Steepest slope (degrees, either sign).
MAX_SLOPE_DEG: float = 30.0
#: Default lattice spacing of the rough terrain's bumps (m), and the allowed range (mm).
BUMP_SPACING_M: float = 0.12
MIN_SPACING_MM: float = 40.0
MAX_SPACING_MM: float = 1000.0
#: Staircase: where the first riser stands and the tread length (m).
FIRST_RISER_X_M: float = 0.25
TREAD_M: float = 0.30
#: Margin kept between a place the walk uses (an approach target, an obstacle's centre) and a
#: height field's edge (m).
EDGE_MARGIN_M: float = 0.5

_FORMS = "flat, rough:H_MM[:L_MM], slope:DEG, bank:DEG or steps:H_MM"


@dataclass(frozen=True)
class HeightField:
    """Ground heights on a regular grid: ``heights[r, c]`` at (x0 + c * grid, y0 + r * grid).

    Row r runs along y and column c along x, the layout of MuJoCo's ``hfield`` data
    (first row at the lowest y). Between grid points the ground is the two triangles
    of each cell, split along the diagonal from (c, r) to (c + 1, r + 1), as MuJoCo
    collides with it.
    """

    heights: np.ndarray  # (nrow, ncol) m
    x0: float
    y0: float
    grid: float

    @property
    def nrow(self) -> int:
        return int(self.heights.shape[0])

    @property
    def ncol(self) -> int:
        return int(self.heights.shape[1])

    @property
    def x1(self) -> float:
        return self.x0 + (self.ncol - 1) * self.grid

    @property
    def y1(self) -> float:
        return self.y0 + (self.nrow - 1) * self.grid

    @property
    def centre(self) -> tuple[float, float]:
        return 0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1)

    @property
    def half_size(self) -> tuple[float, float]:
        return 0.5 * (self.x1 - self.x0), 0.5 * (self.y1 - self.y0)

    def height_at(self, x: float, y: float) -> float:
        """Ground height (m) at (x, y); outside the field, the height at its nearest edge."""
        g = self.grid
        fx = min(max((x - self.x0) / g, 0.0), self.ncol - 1.0)
        fy = min(max((y - self.y0) / g, 0.0), self.nrow - 1.0)
        c = min(int(fx), self.ncol - 2)
        r = min(int(fy), self.nrow - 2)
        u, v = fx - c, fy - r
        h = self.heights
        h00, h11 = float(h[r, c]), float(h[r + 1, c + 1])
        if u >= v:  # triangle (c, r), (c + 1, r), (c + 1, r + 1)
            return h00 + u * (float(h[r, c + 1]) - h00) + v * (h11 - float(h[r, c + 1]))
        # triangle (c, r), (c + 1, r + 1), (c, r + 1)
        return h00 + v * (float(h[r + 1, c]) - h00) + u * (h11 - float(h[r + 1, c]))

    def max_height_near(self, x: float, y: float, radius: float) -> float:
        """Highest grid point within the square of half-width ``radius`` around (x, y)."""
        g = self.grid
        c0 = max(int(math.floor((x - radius - self.x0) / g)), 0)
        c1 = min(int(math.ceil((x + radius - self.x0) / g)), self.ncol - 1)
        r0 = max(int(math.floor((y - radius - self.y0) / g)), 0)
        r1 = min(int(math.ceil((y + radius - self.y0) / g)), self.nrow - 1)
        if c0 > c1 or r0 > r1:
            return self.height_at(x, y)
        return float(self.heights[r0 : r1 + 1, c0 : c1 + 1].max())


@dataclass(frozen=True)
class Terrain:
    """A terrain spec: ``kind`` and its one number (mm for rough and steps, degrees for slope and bank).

    Build one with ``Terrain.parse("rough:15")`` (or ``Terrain()`` for flat);
    ``str(terrain)`` gives the spec back.
    """

    kind: TerrainKind = "flat"
    value: float = 0.0
    #: rough only: the bumps' lattice spacing (mm)
    spacing_mm: float = 1000.0 * BUMP_SPACING_M

    def __post_init__(self) -> None:
        _check(self.kind, self.value, f"{self.kind}:{self.value}")
        default = 1000.0 * BUMP_SPACING_M
        if self.kind != "rough" and self.spacing_mm != default:
            raise AstrocpgError(param="terrain", value=f"{self.kind}:{self.value}:{self.spacing_mm}",
                                reason="takes one number: only rough has a bump spacing")
        _check_spacing(self.spacing_mm, f"rough:{self.value}:{self.spacing_mm}")

    @classmethod
    def parse(cls, text: "str | Terrain | None") -> "Terrain":
        """``flat``, ``rough:H_MM``, ``slope:DEG``, ``bank:DEG`` or ``steps:H_MM``; AstrocpgError otherwise."""
        if text is None:
            return cls()
        if isinstance(text, Terrain):
            return text
        if not isinstance(text, str):
            raise AstrocpgError(param="terrain", value=text, reason=f"must be a string: {_FORMS}")
        spec = text.strip()  # case-sensitive, as every name (checks.case_hint)
        kind, sep, number = spec.partition(":")
        if kind not in KINDS:
            raise AstrocpgError(param="terrain", value=text,
                                reason=f"is not a terrain: use {_FORMS}{case_hint(kind, KINDS)}")
        if kind == "flat":
            if sep:
                raise AstrocpgError(param="terrain", value=text, reason="takes no number: use flat")
            return cls()
        unit = "DEG" if kind in ("slope", "bank") else "H_MM"
        if not sep or not number.strip():
            raise AstrocpgError(param="terrain", value=text, reason=f"needs a number: use {kind}:{unit}")
        number, sep2, spacing = number.partition(":")
        if sep2 and kind != "rough":
            raise AstrocpgError(param="terrain", value=text, reason=f"takes one number: use {kind}:{unit}")
        try:
            v = float(number)
        except ValueError:
            raise AstrocpgError(param="terrain", value=text,
                                reason=f"has no number after '{kind}:': use {kind}:{unit}") from None
        _check(kind, v, text)
        if not sep2:
            return cls(kind, v)  # type: ignore[arg-type]
        try:
            sp = float(spacing)
        except ValueError:
            raise AstrocpgError(param="terrain", value=text,
                                reason="has no bump spacing after the height: use rough:H_MM:L_MM") from None
        _check_spacing(sp, text)
        return cls("rough", v, sp)

    def __str__(self) -> str:
        if self.kind == "flat":
            return "flat"
        if self.kind == "rough" and self.spacing_mm != 1000.0 * BUMP_SPACING_M:
            return f"rough:{self.value:g}:{self.spacing_mm:g}"
        return f"{self.kind}:{self.value:g}"

    @property
    def is_flat(self) -> bool:
        """True for the plane floor (``flat``), False for every height field."""
        return self.kind == "flat"

    def check_covers(self, x: float, y: float, param: str, value: object) -> None:
        """A place the walk uses (an approach target, an obstacle's centre) is on this ground:
        on a height field, at least `EDGE_MARGIN_M` inside its edge (beyond it there is no
        ground); the plane has no edge. AstrocpgError naming ``param`` and ``value`` otherwise.
        Light: the field's extent is `X_RANGE_M` and `Y_RANGE_M`, nothing is built."""
        if self.kind == "flat":
            return
        x0, x1 = X_RANGE_M[0] + EDGE_MARGIN_M, X_RANGE_M[1] - EDGE_MARGIN_M
        y0, y1 = Y_RANGE_M[0] + EDGE_MARGIN_M, Y_RANGE_M[1] - EDGE_MARGIN_M
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            raise AstrocpgError(param=param, value=value,
                                reason=f"is off the {self} terrain (x {x0:g}..{x1:g}, y {y0:g}..{y1:g} m)")

    def heightfield(self, seed: int = 1) -> HeightField | None:
        """The ground as a height field (None for ``flat``); ``seed`` places rough bumps."""
        if self.kind == "flat":
            return None
        x = np.arange(round((X_RANGE_M[1] - X_RANGE_M[0]) / GRID_M) + 1) * GRID_M + X_RANGE_M[0]
        y = np.arange(round((Y_RANGE_M[1] - Y_RANGE_M[0]) / GRID_M) + 1) * GRID_M + Y_RANGE_M[0]
        if self.kind == "slope":
            row = math.tan(math.radians(self.value)) * x
            h = np.broadcast_to(row, (len(y), len(x))).copy()
        elif self.kind == "bank":
            col = math.tan(math.radians(self.value)) * y
            h = np.broadcast_to(col[:, None], (len(y), len(x))).copy()
        elif self.kind == "steps":
            # Riser k (k = 1, 2, ...) between the grid columns just below and at
            # FIRST_RISER_X_M + (k - 1) * TREAD_M.
            k = np.floor((x - FIRST_RISER_X_M) / TREAD_M + 1e-9) + 1.0
            row = 1e-3 * self.value * np.clip(k, 0.0, None)
            h = np.broadcast_to(row, (len(y), len(x))).copy()
        else:
            h = 1e-3 * self.value * _bumps(x, y, seed, 1e-3 * self.spacing_mm)
        return HeightField(heights=h, x0=float(x[0]), y0=float(y[0]), grid=GRID_M)


def _check(kind: str, v: float, text: str) -> None:
    if kind not in KINDS:
        raise AstrocpgError(param="terrain", value=text, reason=f"is not a terrain: use {_FORMS}")
    if kind == "flat":
        if v != 0.0:
            raise AstrocpgError(param="terrain", value=text, reason="takes no number: use flat")
        return
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise AstrocpgError(param="terrain", value=text, reason="needs a finite number")
    if kind in ("slope", "bank"):
        if abs(v) > MAX_SLOPE_DEG:
            raise AstrocpgError(param="terrain", value=text,
                                reason=f"is too steep: {kind}:DEG needs |DEG| <= {MAX_SLOPE_DEG:g}")
    elif not 0.0 <= v <= MAX_HEIGHT_MM:
        raise AstrocpgError(param="terrain", value=text,
                            reason=f"is out of range: {kind}:H_MM needs 0 <= H_MM <= {MAX_HEIGHT_MM:g}")


def _check_spacing(sp: float, text: str) -> None:
    if isinstance(sp, bool) or not isinstance(sp, (int, float)) or not math.isfinite(sp) \
            or not MIN_SPACING_MM <= sp <= MAX_SPACING_MM:
        raise AstrocpgError(param="terrain", value=text,
                            reason=f"has a bump spacing out of range: rough:H_MM:L_MM needs "
                                   f"{MIN_SPACING_MM:g} <= L_MM <= {MAX_SPACING_MM:g}")


def _bumps(x: np.ndarray, y: np.ndarray, seed: int, spacing_m: float) -> np.ndarray:
    """Heights in [0, 1) at the grid (y rows, x columns): a seeded lattice, smoothstep-interpolated."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x7E22A1]))
    n = spacing_m
    gx = (x - x[0]) / n
    gy = (y - y[0]) / n
    lattice = rng.random((int(gy[-1]) + 2, int(gx[-1]) + 2))
    cx = np.floor(gx).astype(int)
    cy = np.floor(gy).astype(int)
    ux = gx - cx
    uy = gy - cy
    sx = ux * ux * (3.0 - 2.0 * ux)
    sy = uy * uy * (3.0 - 2.0 * uy)
    a = lattice[np.ix_(cy, cx)]
    b = lattice[np.ix_(cy, cx + 1)]
    c = lattice[np.ix_(cy + 1, cx)]
    d = lattice[np.ix_(cy + 1, cx + 1)]
    top = a + (b - a) * sx[None, :]
    bot = c + (d - c) * sx[None, :]
    return top + (bot - top) * sy[:, None]
