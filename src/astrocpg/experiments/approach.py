"""`astrocpg approach` / `approach()`: walk to targets by rate-coded distance and bearing.

The perception-action loop of the paper's discussion, closed at 100 Hz: every tick the
body's measured position and heading give the distance and bearing to the current
target; the target sensor (`astrocpg.cpg.sensing`) maps them to the sensory drive rate
(far: fast; near: the 5 Hz noise level, where the astrocyte stops the CPG) and the
turn command, which the multi-gait CPG (`astrocpg.cpg.gaits.GaitController`) receives
as Poisson spike trains (seeded) through its command inputs. The robot starts at the
origin facing +x and visits the targets in order: a target counts as reached when the
torso centre comes within ``radius_m`` of it, and the next target then takes over.
After the last one the sensor keeps reporting it, so the drive falls to the noise level
and the robot stops.

``save`` writes ``summary.json``, ``ticks.csv``, ``path.png`` (top-down path, targets and
their radius circles) and, with ``video=True``, ``video.mp4`` (replayed poses).
"""

from __future__ import annotations

import argparse
import csv
import math
from dataclasses import dataclass
from numbers import Real
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..anatomy import LEGS
from ..checks import MAX_PLACE_M, check_duration, check_flag, check_seed, parse_target  # noqa: F401  (parse_target: its old home was here)
from ..cpg.gaits import GaitController, gaits_params
from ..cpg.params import TICK_S, CpgParams
from ..cpg.sensing import TargetSensor, sensing_params
from ..defaults import APPROACH_DURATION_S, APPROACH_RADIUS_M
from ..errors import AstrocpgError
from ..cpg.senses import DangerSensor, SensesConfig, parse_steered, senses_params, steered
from ..loop import ClosedLoop, TargetInput, WalkLog, WalkRecorder, walk_log
from ..loop.senses import DangerInput, SenseInput
from ..robot.obstacles import Obstacle, parse_obstacles
from ..measures import cost_of_transport, path_length
from ..robot import Hexapod
from ..robot.terrain import EDGE_MARGIN_M, Terrain  # noqa: F401  (EDGE_MARGIN_M: its old home was here)
from ..robot.offscreen import check_offscreen
from ..robot.render import replay_video
from .outdir import pyplot, save_figure
from .results import ExperimentResult, resolve_params

DEFAULT_RADIUS_M = APPROACH_RADIUS_M
DEFAULT_DURATION_S = APPROACH_DURATION_S
#: Targets further than this from the origin are refused (the bound of every place in the
#: world, obstacles' too: `astrocpg.checks.MAX_PLACE_M`); on a height field a target keeps
#: `EDGE_MARGIN_M` from its edge (`Terrain.check_covers`).
MAX_TARGET_M = MAX_PLACE_M


@dataclass(kw_only=True)
class ApproachResult(ExperimentResult):
    """The run's per-tick arrays, its targets and what it reached."""

    targets: list[tuple[float, float]]
    radius_m: float
    terrain: str
    terrain_seed: int
    time_s: np.ndarray  # (n,) end of each tick
    position: np.ndarray  # (n, 3) torso centre at the end of the tick
    heading_rad: np.ndarray
    target_index: np.ndarray  # (n,) the target the sensor reported this tick
    distance_m: np.ndarray  # (n,) to that target, measured at the start of the tick
    bearing_rad: np.ndarray
    drive_hz: np.ndarray
    turn: np.ndarray
    fallen: np.ndarray  # (n,) bool
    foot_contacts: np.ndarray  # (n, 6) bool
    qpos: np.ndarray  # (n, nq), for the video
    log: WalkLog | None = None  # every column the loop recorded (forces, joints, counts)
    video: bool = False
    progress: bool = False  # a bar of the video's frames while ``save`` renders it (the run's own ``progress``)
    obstacles: tuple[Obstacle, ...] = ()  # the cylinders standing in the world
    files = ("ticks.csv", "path.png")
    optional_files = ("video.mp4",)

    def write_files(self, outdir: Path) -> None:
        write_ticks_csv(outdir / "ticks.csv", self)
        plot_path(outdir / "path.png", self)
        if self.video:
            replay_video(self.qpos, self.time_s, outdir / "video.mp4", terrain=self.terrain,
                         terrain_seed=self.terrain_seed, obstacles=self.obstacles, progress=self.progress)


def approach(targets: Sequence[str | Sequence[float]], *, radius_m: float = DEFAULT_RADIUS_M,
             duration_s: float = DEFAULT_DURATION_S, terrain: Terrain | str | None = None, seed: int = 1,
             params: CpgParams | str | Path | None = None, gait: str = "tripod", video: bool = False,
             progress: bool = False, senses: str | None = None,
             obstacles: Sequence[str | Sequence[float]] | None = None, danger: bool = True) -> ApproachResult:
    """Walk from the origin (facing +x) to each target in turn; writes nothing.

    ``targets``: ``"X,Y"`` strings or (x, y) pairs in metres (one target alone: itself, ``"1,0"``). ``terrain``: ``"flat"``,
    ``"rough:H_MM"`` (bumps from ``seed``), ``"slope:DEG"``, ``"steps:H_MM"``.
    ``senses``: the body's senses and reflexes (``"on"``, ``"off"``, ...; docs/senses.md).
    ``obstacles``: ``"X,Y,R"`` cylinders in the world, each also seen by the danger loop,
    which drives the robot away while the target draws it on, in the same network
    (``danger=False``: the obstacles stand there unseen, for a comparison).
    """
    sense_cfg = parse_steered(senses)  # a list that names the heading hold is refused (steered)
    ground = Terrain.parse(terrain)
    obs = parse_obstacles(obstacles, ground)  # each on the ground, bounded as the targets are
    # one target alone, as an obstacle may be: "1,0" or (1.0, 0.0) is [that target]
    if isinstance(targets, str) or (isinstance(targets, (list, tuple)) and len(targets) == 2
                                    and all(isinstance(v, Real) and not isinstance(v, bool) for v in targets)):
        targets = [targets]  # type: ignore[list-item]
    if not isinstance(targets, (list, tuple)) or len(targets) == 0:
        raise AstrocpgError(param="target", value=targets,
                            reason="needs at least one target: a list of X,Y strings (or (x, y) pairs) in metres")
    tg = [parse_target(t) for t in targets]
    for t, (x, y) in zip(targets, tg):
        for o in obs:
            if math.hypot(x - o.x, y - o.y) <= o.r:
                raise AstrocpgError(param="target", value=t if isinstance(t, str) else f"{x:g},{y:g}",
                                    reason=f"is inside the obstacle at {o.x:g},{o.y:g} (radius {o.r:g} m): "
                                           "the robot cannot reach it")
    duration_s = check_duration(duration_s, min_s=TICK_S, who="approach")
    seed = check_seed(seed)
    video = check_flag(video, "video", who="approach")
    if video:
        check_offscreen(who="approach")
    progress = check_flag(progress, "progress", who="approach")
    from ..cpg.commands import check_gait

    gait = check_gait(gait)  # the one gait rule, which the command line applies while parsing
    p = resolve_params(params)
    sensor = TargetSensor(sensing_params(p))
    try:
        r = float(radius_m)
    except (TypeError, ValueError):
        raise AstrocpgError(param="radius_m", value=radius_m, reason="is not a number of metres") from None
    if not math.isfinite(r) or r <= 0 or r > 2.0:
        raise AstrocpgError(param="radius_m", value=radius_m, reason="must be in (0, 2] m")
    if r < sensor.params.stop_m:
        raise AstrocpgError(param="radius_m", value=radius_m,
                            reason=f"is inside the sensor's stop distance sensing.stop_m = {sensor.params.stop_m:g} m: "
                                   "the robot stops before it")
    for t, (x, y) in zip(targets, tg):  # on a height field: inside its edge, as every obstacle
        ground.check_covers(x, y, "target", t if isinstance(t, str) else f"{x:g},{y:g}")
    bar: Any = None
    on_tick: Callable[[int], Any] | None = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=int(round(duration_s / TICK_S)), unit="tick", desc="approach", leave=False)

        def on_tick(k: int) -> None:
            if k % 100 == 99:
                bar.update(100)
    try:
        res = run_approach(tg, r, duration_s, ground, seed, p, gait, sensor, on_tick, senses=sense_cfg,
                           obstacles=obs, danger=danger)
    finally:
        if bar is not None:
            bar.close()
    res.video = video
    res.progress = progress
    return res


def run_approach(targets: list[tuple[float, float]], radius_m: float, duration_s: float, terrain: Terrain,
                 seed: int, params: CpgParams, gait: str, sensor: TargetSensor,
                 on_tick: Callable[[int], Any] | None = None, senses: SensesConfig | None = None,
                 obstacles: Sequence[Obstacle] = (), danger: bool = True) -> ApproachResult:
    """The closed loop (`astrocpg.loop`) with the target sensor as its input:
    measure -> sense -> command -> CPG tick -> decode -> physics 10 ms; with obstacles, the
    danger loop beside it; with senses, the body's senses too."""
    n = int(round(duration_s / TICK_S))
    # the target sensor steers by the bearing, which is the heading to hold: the heading
    # reflex would hold the old one against it, so it stays out of this loop (steered)
    cfg = steered(senses or SensesConfig())
    seen = bool(obstacles) and danger
    ctl = GaitController(params, seed=seed, senses=cfg, danger=seen)
    hx = Hexapod(terrain=terrain, terrain_seed=seed, obstacles=obstacles)
    hx.reset()
    sense = TargetInput(targets, radius_m, sensor, gait, gaits_params(params))
    recorder = WalkRecorder(hx, n, len(ctl.motor_names))
    inputs: list[Any] = [sense]
    if cfg.on:
        inputs.append(SenseInput())
    watch = DangerInput(DangerSensor([(o.x, o.y, o.r) for o in obstacles], senses_params(params))) if obstacles else None
    if watch is not None:
        inputs.append(watch)
    loop = ClosedLoop(ctl, hx, inputs, recorder=recorder)
    loop.run(n, on_tick=on_tick)
    log = walk_log(loop, recorder, terrain=str(terrain), terrain_seed=seed)
    res = ApproachResult(targets=targets, radius_m=radius_m, terrain=str(terrain), terrain_seed=seed,
                         time_s=np.array([round((k + 1) * TICK_S, 2) for k in range(n)]), position=log.position,
                         heading_rad=log.heading_rad, target_index=sense.target_index, distance_m=sense.distance_m,
                         bearing_rad=sense.bearing_rad, drive_hz=sense.drive_hz, turn=sense.turn, fallen=log.fallen,
                         foot_contacts=log.foot_contacts, qpos=log.qpos, log=log)
    res.summary = summarize(res, sense.reached_at, sense.closest, loop.wall_s, seed, gait, params, sensor)
    if cfg.on:  # (senses off: the summary as it always was)
        res.summary["senses"] = str(cfg)
    res.obstacles = tuple(obstacles)
    if watch is not None:
        res.summary["obstacles"] = [str(o) for o in obstacles]
        res.summary["danger_loop"] = seen
        # the torso centre's closest distance to any obstacle's surface (< 0: within its radius)
        res.summary["closest_obstacle_clearance_m"] = float(np.min(watch.clearance_m))
        res.summary["obstacle_touched_ticks"] = int(watch.touching.sum())
    return res


def summarize(res: ApproachResult, reached_at: list[float | None], closest: list[float], wall_s: float,
              seed: int, gait: str, params: CpgParams, sensor: TargetSensor) -> dict[str, Any]:
    params_version = params.version
    pos = res.position
    duration = float(res.time_s[-1]) if len(res.time_s) else 0.0
    after_last = None
    t_last = reached_at[-1]
    if t_last is not None:
        i = int(np.searchsorted(res.time_s, t_last + 1e-9))
        if i < len(pos):
            p0 = pos[max(i - 1, 0), :2]
            after_last = float(np.hypot(*(pos[i:, :2] - p0).T).max())
    return {
        "targets": [
            {"x_m": x, "y_m": y, "reached": t is not None, "time_to_reach_s": t, "attempted": not math.isinf(c),
             "closest_m": None if math.isinf(c) else float(c)}
            for (x, y), t, c in zip(res.targets, reached_at, closest)
        ],
        "radius_m": res.radius_m,
        "all_reached": all(t is not None for t in reached_at),
        "path_length_m": path_length(pos),
        "fell": bool(res.fallen.any()),
        "final_position_m": [float(pos[-1, 0]), float(pos[-1, 1])],
        "moved_after_last_target_m": after_last,
        "real_time_factor": duration / wall_s if wall_s > 0 else None,
        "duration_s": duration,
        "seed": seed,
        "terrain": res.terrain,
        "gait": gait,
        "params_version": params_version,
        "params": params.provenance(),
        "sensing": {k: getattr(sensor.params, k) for k in sensor.params.__dataclass_fields__},
        **({"cost_of_transport": cost_of_transport(res.log)} if res.log is not None else {}),
    }


def target_outcome(t: dict[str, Any]) -> str:
    """One target's line in the report: reached when, missed by how much, or never tried."""
    if t["reached"]:
        return f"reached at {t['time_to_reach_s']:.1f} s"
    if t["closest_m"] is None:
        return "not reached (an earlier target was never reached)"
    return f"not reached, closest {t['closest_m']:.2f} m"


def write_ticks_csv(path: Path, r: ApproachResult) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "x_m", "y_m", "z_m", "heading_rad", "target", "distance_m", "bearing_rad",
                    "drive_hz", "turn", "fallen", *[f"contact_{leg}" for leg in LEGS]])
        for k in range(len(r.time_s)):
            w.writerow([f"{r.time_s[k]:.2f}", *(f"{v:.6f}" for v in r.position[k]), f"{r.heading_rad[k]:.6f}",
                        int(r.target_index[k]), f"{r.distance_m[k]:.6f}", f"{r.bearing_rad[k]:.6f}",
                        f"{r.drive_hz[k]:.3f}", f"{r.turn[k]:.4f}", int(r.fallen[k]),
                        *(int(c) for c in r.foot_contacts[k])])


def plot_path(path: Path, r: ApproachResult) -> None:
    """Top-down: the torso's path (coloured by time), start, targets and their radius circles,
    and the obstacles (`draw_obstacles`)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 6))
    xs = [0.0, *(t[0] for t in r.targets), *r.position[:, 0],
          *(o.x - o.r for o in r.obstacles), *(o.x + o.r for o in r.obstacles)]
    ys = [0.0, *(t[1] for t in r.targets), *r.position[:, 1],
          *(o.y - o.r for o in r.obstacles), *(o.y + o.r for o in r.obstacles)]
    pad = 0.3
    x0, x1, y0, y1 = min(xs) - pad, max(xs) + pad, min(ys) - pad, max(ys) + pad
    hf = Terrain.parse(r.terrain).heightfield(r.terrain_seed)
    if hf is not None:
        c0, c1 = max(int((x0 - hf.x0) / hf.grid), 0), min(int((x1 - hf.x0) / hf.grid) + 1, hf.ncol - 1)
        r0, r1 = max(int((y0 - hf.y0) / hf.grid), 0), min(int((y1 - hf.y0) / hf.grid) + 1, hf.nrow - 1)
        im = ax.imshow(1000 * hf.heights[r0 : r1 + 1, c0 : c1 + 1], origin="lower", cmap="Greys", alpha=0.6,
                       extent=(hf.x0 + c0 * hf.grid, hf.x0 + c1 * hf.grid, hf.y0 + r0 * hf.grid,
                               hf.y0 + r1 * hf.grid))
        fig.colorbar(im, ax=ax, shrink=0.7, label=f"ground height (mm), {r.terrain}")
    sc = ax.scatter(r.position[::10, 0], r.position[::10, 1], c=r.time_s[::10], s=2, cmap="viridis")
    fig.colorbar(sc, ax=ax, shrink=0.7, label="time (s)")
    ax.plot(r.position[:, 0], r.position[:, 1], lw=0.5, color="k", alpha=0.5)
    ax.plot([0.0], [0.0], "ks", label="start (facing +x)")
    ax.annotate("", xy=(0.15, 0.0), xytext=(0.0, 0.0), arrowprops={"arrowstyle": "->"})
    from .gaitplots import draw_obstacles

    draw_obstacles(ax, r.obstacles)
    targets = r.summary.get("targets", [])
    for i, (tx, ty) in enumerate(r.targets):
        ok = bool(targets[i]["reached"]) if i < len(targets) else False
        color = "tab:green" if ok else "tab:red"
        ax.add_patch(plt.Circle((tx, ty), r.radius_m, fill=False, color=color, lw=1.5))
        ax.plot([tx], [ty], "x", color=color, ms=9, mew=2)
        t = targets[i]["time_to_reach_s"] if i < len(targets) else None
        label = f"{i + 1}" + (f" ({t:.1f} s)" if t is not None else " (not reached)")
        ax.annotate(label, (tx, ty), xytext=(6, 6), textcoords="offset points", color=color)
    if r.fallen.any():
        k = int(np.argmax(r.fallen))
        ax.plot([r.position[k, 0]], [r.position[k, 1]], "r*", ms=14, label=f"fell at {r.time_s[k]:.1f} s")
    ax.plot(r.position[-1:, 0], r.position[-1:, 1], "o", color="tab:blue", label="end")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"approach on {r.terrain}: {sum(t['reached'] for t in targets)}/{len(r.targets)} targets "
                 f"within {r.radius_m:g} m")
    save_figure(fig, path)


def _main(a: argparse.Namespace) -> int:
    r = approach(a.target, radius_m=a.radius, duration_s=a.duration, terrain=a.terrain, seed=a.seed,
                 params=a.params, gait=a.gait, video=a.video, progress=not a.no_progress, senses=a.senses,
                 obstacles=a.obstacle)
    out = r.save(a.out)
    s = r.summary
    got = ", ".join(f"({t['x_m']:g}, {t['y_m']:g}): " + target_outcome(t) for t in s["targets"])
    print(f"approach on {s['terrain']}: {got}; path {s['path_length_m']:.2f} m; fell: {s['fell']}; "
          f"real-time factor {s['real_time_factor']:.1f}; results in {out}")
    return 0
