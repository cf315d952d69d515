"""`astrocpg walk` / `astrocpg.walk()`: the paper's Fig. 5, the hexapod walking under a rate schedule.

The result holds the per-tick log of the closed loop (`astrocpg.loop.WalkLog`);
``save`` writes ``summary.json``, ``ticks.csv``, ``walk.png`` and, when asked,
``video.mp4`` (rendered offscreen by replaying the logged poses).
"""

from __future__ import annotations

import argparse
import csv
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from ..anatomy import LEGS, MOTOR_NEURONS
from ..checks import check_duration, check_flag, check_seed
from ..cpg.commands import CommandSchedule
from ..cpg.gaits import build_gait_cpg
from ..cpg.params import CpgParams
from ..cpg.reflex_figures import network_size
from ..cpg.schedule import FIG5_DURATION_S, FIG5_SCHEDULE, RateSchedule
from ..cpg.senses import SensesConfig
from ..robot.obstacles import parse_obstacles
from ..extras import require_extra
from ..faults import Fault, FaultSchedule, as_fault_schedule
from ..loihi.energy import walk_energy
from ..loop import TICK_S, WalkLog, run_walk
from ..measures import cost_of_transport, feet_down, segment_summaries, segment_x_speeds, tick_time
from ..robot.terrain import Terrain
from .faults import fault_summary
from ..robot.offscreen import check_offscreen
from ..robot.render import replay_video
from .outdir import pyplot, save_figure
from .results import ExperimentResult, resolve_params

#: Body length of the MJCF hexapod (m), for speeds in body lengths per second.
BODY_LENGTH_M = 0.22
#: Moving-average window for the speed plot (s).
SMOOTH_S = 2.0


@dataclass(kw_only=True)
class WalkResult(ExperimentResult):
    """Fig. 5: the closed loop's per-tick log and the schedule that drove it."""

    log: WalkLog
    schedule: RateSchedule
    video: bool = False
    #: A bar of the video's frames on stderr while ``save`` renders it (the walk's own ``progress``).
    progress: bool = False
    #: A ROS 2 bag (rosbag2 directory, MCAP storage) to write; a relative path is under the output folder.
    bag: str | None = None
    # a --commands run adds gait.png (gait diagram) and path.png (top-down), a run among obstacles path.png
    files = ("ticks.csv", "walk.png")
    optional_files = ("gait.png", "path.png", "video.mp4")
    #: Where ``save`` wrote the bag (None until then, or without a bag).
    bag_written: Path | None = None

    def write_files(self, outdir: Path) -> None:
        write_ticks_csv(outdir / "ticks.csv", self.log)
        plot_walk(outdir / "walk.png", self.log, self.schedule)
        if self.log.commands is not None:
            from .gaitplots import plot_gait_diagram, plot_path

            segs = self.summary["segments"]
            plot_gait_diagram(outdir / "gait.png", self.log.time_s, self.log.foot_contacts, segs, TICK_S)
            plot_path(outdir / "path.png", self.log.position, self.log.time_s, segs, obstacles=self.log.obstacles)
        elif self.log.obstacles:  # a schedule's walk among obstacles: where it went past them
            from .gaitplots import plot_path

            plot_path(outdir / "path.png", self.log.position, self.log.time_s, self.summary["segments"],
                      obstacles=self.log.obstacles)
        if self.video:
            replay_video(self.log.qpos, self.log.time_s, outdir / "video.mp4", terrain=self.log.terrain,
                         terrain_seed=self.log.terrain_seed, obstacles=self.log.obstacles, progress=self.progress)
        if self.bag is not None:
            self.bag_written = self.save_bag(bag_path(self.bag, outdir))

    def save_bag(self, path: str | Path) -> Path:
        """Write the run as a ROS 2 bag (MCAP) with the URDF on /robot_description; a bag
        named relative to the output folder replaces an earlier run's there."""
        from ..robot.urdf import URDF_PATH
        from ..ros.bag2 import write_bag2

        return write_bag2(self.log, path, urdf=URDF_PATH.read_text(), overwrite=not Path(self.bag or path).is_absolute())


def bag_path(bag: str | Path, outdir: str | Path) -> Path:
    """The bag's path: as given if absolute, else under the output folder."""
    b = Path(bag)
    return b if b.is_absolute() else Path(outdir) / b


def as_schedule(schedule: RateSchedule | str) -> RateSchedule:
    """A schedule object, or one parsed from ``"t:rate,..."``."""
    if isinstance(schedule, RateSchedule):
        return schedule
    if not isinstance(schedule, str):
        from ..errors import AstrocpgError

        raise AstrocpgError(param="schedule", value=schedule,
                            reason="must be a RateSchedule or a string 't:rate,...' (seconds:Hz)")
    return RateSchedule.parse(schedule)


def clip_segments(segments: list[dict[str, Any]], starts_s: Sequence[float],
                  duration_s: float) -> tuple[list[dict[str, Any]], str | None]:
    """The segments the walk ran, and a note on the scheduled ones it cut or never reached.

    A schedule entry at or after the walk's end has no ticks: it is dropped (not reported as
    a 0 cm/s segment) and named in the note; a segment the end cuts short is named too.
    """
    eps = 1e-9
    kept = [g for g in segments if g["t0_s"] < duration_s - eps]
    notes = []
    late = [t for t in starts_s if t >= duration_s - eps]
    if late:
        notes.append(f"the schedule's entries at {', '.join(f'{t:g}' for t in late)} s start at or after the "
                     f"walk's end ({duration_s:g} s) and were not run")
    later = [t for t in starts_s if t > (kept[-1]["t0_s"] if kept else 0.0) + eps]
    if kept and later and later[0] > duration_s + eps:
        notes.append(f"the segment from {kept[-1]['t0_s']:g} s was scheduled to {later[0]:g} s and is cut at the "
                     f"walk's end ({duration_s:g} s)")
    return kept, "; ".join(notes) if notes else None


def walk(schedule: RateSchedule | str = FIG5_SCHEDULE, *, duration_s: float = FIG5_DURATION_S, seed: int = 1,
         params: CpgParams | str | Path | None = None, video: bool = False, bag: str | None = None,
         progress: bool = True, terrain: Terrain | str | None = None,
         faults: Sequence[str | Fault] | FaultSchedule | None = None,
         commands: CommandSchedule | str | None = None, senses: str | None = None,
         obstacles: Sequence[str] | None = None, inputs: Sequence[Any] = ()) -> WalkResult:
    """Walk the robot under ``schedule`` (``"t:rate,..."`` in s:Hz); writes nothing.

    ``terrain``: ``"flat"`` (default), ``"rough:H_MM"``, ``"slope:DEG"`` or ``"steps:H_MM"``.
    ``inputs``: more inputs of the loop (`astrocpg.loop.Input`), e.g. the live view's
    (`astrocpg.ros2.live.WalkView`, ``--live``).

    ``video=True`` makes ``save`` also render ``video.mp4``; ``bag="run.mcap"`` makes it
    write a ROS 2 bag there; ``progress`` shows a bar on stderr. ``faults``: specs
    ``"T:KIND:TARGET[:VALUE]"`` (`astrocpg.faults`); summary.json then lists them and
    the segments between them (docs/reliability.md).

    ``commands`` (docs/gaits.md): ``"T:key=value,...;..."`` with keys rate, gait
    (tripod|tetrapod|wave|auto), turn (-1..1, + = counter-clockwise) and direction
    (forward|backward); it replaces ``schedule`` and runs the multi-gait CPG. Its summary
    has one segment per command (speed in the body frame, yaw rate, detected gait, duty
    factor, static stability, fall) and ``save`` adds gait.png and path.png.

    ``senses``: ``"on"``, ``"all"``, ``"off"`` (default) or a list of reflexes
    (``"elevator,posture"``): the body's senses as spike inputs and the reflex circuits
    (docs/senses.md). ``obstacles``: ``"X,Y,R"`` cylinders standing in the world.
    """
    sense_cfg = SensesConfig.parse(senses)
    obs = parse_obstacles(obstacles, terrain)  # each on the ground (a height field ends)
    if commands is not None and schedule is not FIG5_SCHEDULE and schedule != FIG5_SCHEDULE:
        from ..errors import AstrocpgError

        raise AstrocpgError(param="commands", value=str(commands), who="walk",
                            reason="replaces the rate schedule: give a schedule or commands, not both")
    if commands is not None and not isinstance(commands, (CommandSchedule, str)):
        from ..errors import AstrocpgError

        raise AstrocpgError(param="commands", value=commands, who="walk",
                            reason="must be a CommandSchedule or a string 'T:key=value,...;...'")
    cmds = commands if isinstance(commands, CommandSchedule) or commands is None else CommandSchedule.parse(commands)
    sched = as_schedule(schedule) if cmds is None else RateSchedule(cmds.times_s, cmds.rates_hz)
    fs = as_fault_schedule(faults)
    ground = Terrain.parse(terrain)
    if bag is not None:
        from ..ros.config import bag_format

        bag_format(bag, "bag", writes=("ros2",), who="walk")  # the naming rule of every bag option
        require_extra("rosbags", "ros", "writing a ROS 2 bag", param="bag")
    duration_s = check_duration(duration_s, min_s=TICK_S, who="walk")
    seed = check_seed(seed)
    video = check_flag(video, "video", who="walk")
    if video:
        check_offscreen(who="walk")
    progress = check_flag(progress, "progress", who="walk")
    fs.check_run(duration_s)
    p = resolve_params(params)
    bars: list[Any] = []  # the bar, made at the loop's first report (after its inputs started:
    on_progress: Callable[[int, int], None] | None = None  # a refused fault target shows no bar)
    if progress:
        def on_progress(done: int, total: int) -> None:
            if not bars:
                from tqdm import tqdm

                bars.append(tqdm(total=total, unit="tick", desc="walk", leave=False))
            bars[0].update(done - bars[0].n)
    try:
        log = run_walk(sched, duration_s, seed=seed, params=p, progress=on_progress, terrain=ground,
                       faults=fs if fs else None, commands=cmds, senses=sense_cfg, obstacles=obs,
                       inputs=inputs)
    finally:
        for bar in bars:
            bar.close()
    summary = summarize(log, sched, seed, p.version)
    summary["params"] = p.provenance()
    if cmds is not None:
        gn = build_gait_cpg(p)
        summary["commands"] = str(cmds)
        summary["segments"], summary["segments_note"] = clip_segments(
            segment_summaries(log.time_s, log.position, log.heading_rad, log.foot_contacts,
                              log.com_xy, log.feet_xy, log.fallen, cmds), list(cmds.times_s), log.duration_s)
        summary["network"] = {"compartments": gn.compartments, "synapses": gn.synapses, "loihi1_cores": gn.cores}
    if fs:
        summary.update(fault_summary(log, fs))
    if log.senses != "off":  # (senses off: the summary as it always was)
        summary["senses"] = senses_summary(log, p, cmds is not None)
    if obs:
        summary["obstacles"] = [str(o) for o in obs]
    return WalkResult(summary=summary, log=log, schedule=sched, video=video, bag=bag, progress=progress)


def senses_summary(log: WalkLog, params: CpgParams, gaits: bool) -> dict[str, Any]:
    """Which reflexes ran, the network's size with them, and the reflex channels' largest offsets."""
    out: dict[str, Any] = {"reflexes": log.senses}
    if log.senses == "off":
        return out
    from ..cpg.senses import senses_source

    out["values_of"] = senses_source(params)  # whose [senses] values: a shipped set's name, or "own"
    out["network"] = network_size(params, log.senses, gaits)
    if log.reflex_lift_rad.size:
        out["largest_extra_lift_rad"] = float(log.reflex_lift_rad.max())
        out["largest_posture_offset_rad"] = float(np.abs(log.reflex_posture_rad).max())
    return out


def summarize(log: WalkLog, schedule: RateSchedule, seed: int, params_version: str) -> dict[str, Any]:
    segs, note = clip_segments(segment_x_speeds(log.time_s, log.position, schedule), list(schedule.times_s),
                               log.duration_s)
    for s in segs:
        s["mean_speed_body_lengths_s"] = s["mean_speed_m_s"] / BODY_LENGTH_M
    p = log.position
    dx, dy = float(p[-1, 0] - p[0, 0]), float(p[-1, 1] - p[0, 1])
    feet = feet_down(log.foot_contacts)
    return {
        "schedule": str(schedule),
        "terrain": log.terrain,
        "seed": seed,
        "params_version": params_version,
        "duration_s": tick_time(log.duration_s),
        "segments": segs,
        "segments_note": note,
        "fell": log.fell,
        "distance_m": dx,
        "lateral_drift_m": dy,
        "final_heading_rad": float(log.heading_rad[-1]),
        "min_body_height_m": float(log.body_height_m.min()),
        "ticks_with_fewer_than_3_feet_down": int((feet < 3).sum()),
        "motor_spikes": int(log.counts.sum()),
        "chip_energy_estimate": log.energy,
        "chip_energy": walk_energy(log.energy, log.duration_s, dx),  # per second and per metre, two models
        "cost_of_transport": cost_of_transport(log),  # the servos' mechanical work per weight and metre
        "body_length_m": BODY_LENGTH_M,
        "real_time_factor": log.real_time_factor,
        "timing_s": {k: round(v, 4) for k, v in log.timing_s.items()},
    }


def write_ticks_csv(path: Path, log: WalkLog) -> None:
    """One row per tick; a --commands run adds the commanded gait (as run), turn and direction."""
    cmds = log.commands
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "rate_hz", "x_m", "y_m", "z_m", "heading_rad", "forward_velocity_m_s",
                    *[f"contact_{leg}" for leg in LEGS], *[f"force_{leg}_N" for leg in LEGS], "fallen",
                    *[f"spikes_{m}" for m in MOTOR_NEURONS], *(("gait", "turn", "direction") if cmds else ())])
        for k in range(len(log.time_s)):
            extra: tuple[Any, ...] = ()
            if cmds is not None:
                c = cmds.commands[int(log.command_index[k])]
                extra = (c.resolved_gait, f"{c.turn:g}", c.direction)
            w.writerow([f"{log.time_s[k]:.2f}", f"{log.rate_hz[k]:g}", *(f"{v:.6f}" for v in log.position[k]),
                        f"{log.heading_rad[k]:.6f}", f"{log.forward_velocity_m_s[k]:.6f}",
                        *(int(c) for c in log.foot_contacts[k]), *(f"{v:.3f}" for v in log.foot_forces[k]),
                        int(log.fallen[k]), *(int(c) for c in log.counts[k]), *extra])


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(x) < n:
        return x.copy()
    c = np.cumsum(np.insert(x, 0, 0.0))
    out = np.full(len(x), np.nan)
    out[n - 1:] = (c[n:] - c[:-n]) / n
    return out


def plot_walk(path: Path, log: WalkLog, schedule: RateSchedule) -> None:
    plt = pyplot()

    t = log.time_s
    fig, ax = plt.subplots(4, 1, figsize=(10, 8), sharex=True, gridspec_kw={"height_ratios": [1, 1.4, 1.2, 1.2]})
    ax[0].step(t, log.rate_hz, where="post", color="k")
    ax[0].set_ylabel("input rate (Hz)")
    speed = np.gradient(log.position[:, 0], t) if len(t) > 1 else np.zeros(len(t))
    ax[1].plot(t, 100 * speed, lw=0.4, color="0.6", label="speed")
    ax[1].plot(t, 100 * moving_average(speed, int(SMOOTH_S / TICK_S)), "r:", lw=2, label=f"{SMOOTH_S:g} s moving average")
    ax[1].set_ylabel("forward speed (cm/s)")
    ax[1].legend(loc="upper left", fontsize=8)
    for row, kind in ((2, "F"), (3, "E")):
        names = [m for m in MOTOR_NEURONS if m.startswith(kind)]
        for i, m in enumerate(names):
            k = MOTOR_NEURONS.index(m)
            ts = t[log.counts[:, k] > 0]
            ax[row].vlines(ts, i + 0.1, i + 0.9, lw=0.5, color="tab:blue" if kind == "F" else "tab:red")
        ax[row].set_yticks(np.arange(len(names)) + 0.5)
        ax[row].set_yticklabels(names, fontsize=6)
        ax[row].set_ylabel("FMN" if kind == "F" else "EMN")
    ax[-1].set_xlabel("time (s)")
    fig.suptitle(f"walk under schedule {schedule}")
    save_figure(fig, path)


def _shown(x: float, digits: int) -> str:
    """``x`` to ``digits`` decimals, a standing robot's -0.0 shown as 0.0."""
    return f"{round(x, digits) + 0.0:.{digits}f}"


def _main(a: argparse.Namespace) -> int:
    if a.commands is not None and a.schedule is not None:
        from ..errors import AstrocpgError

        raise AstrocpgError(param="commands", value=a.commands, reason="replaces --schedule: give one of them")
    if a.bag is not None:
        from ..ros.bag2 import check_bag2_path

        require_extra("rosbags", "ros", "writing a ROS 2 bag", param="bag")
        # a bag under --out is the command's own file: an earlier run's is replaced, as its other files are
        check_bag2_path(bag_path(a.bag, a.out), overwrite=not Path(a.bag).is_absolute())
    from ..ros2.config import live_options

    # --live-host and --live-port need --live; the address (also checked before this module loaded)
    a.live_host, a.live_port = live_options(a.live, a.live_host, a.live_port)
    live = None
    if a.live:  # the run over the Foxglove WebSocket protocol, paced to real time (docs/ros2.md)
        from ..ros2.live import start_walk_view

        live = start_walk_view(a.live_host, a.live_port)
    try:
        r = walk(FIG5_SCHEDULE if a.schedule is None else a.schedule, duration_s=a.duration, seed=a.seed,
                 params=a.params, video=a.video, bag=a.bag, progress=not a.no_progress and live is None,
                 terrain=a.terrain, faults=a.fault or (), commands=a.commands, senses=a.senses,
                 obstacles=a.obstacle, inputs=(live,) if live is not None else ())
    finally:
        if live is not None:
            live.close()
    out = r.save(a.out)
    s = r.summary
    segs = ", ".join(f"{g['rate_hz']:g} Hz: {_shown(100 * g['mean_speed_m_s'], 1)} cm/s" for g in s["segments"])
    if a.commands is not None:
        segs = ", ".join(f"{g['t0_s']:g}-{g['t1_s']:g} s {g['gait_run']}"
                         f"{' backward' if g.get('direction') == 'backward' else ''} commanded, "
                         f"{g['gait_detected']} detected, "
                         f"{_shown(100 * g['mean_speed_m_s'], 1)} cm/s {round(g['yaw_rate_rad_s'], 2) + 0.0:+.2f} rad/s"
                         for g in s["segments"])
    print(f"walked {_shown(s['distance_m'], 2)} m in {s['duration_s']:g} s ({segs}); fell: {s['fell']}; "
          f"real-time factor {s['real_time_factor']:.1f}; results in {out}")
    if s.get("segments_note"):
        print(f"note: {s['segments_note']}")
    if r.bag_written is not None:
        print(f"ROS 2 bag: {r.bag_written}")
    return 0
