"""What a walk measured, one rule each: speeds, yaw rate, cycle period, duty factor,
gait, support and static stability, settle windows and cost figures.

Above the body (`robot`) and the controller (`cpg`), below the loop's users: every
experiment, the studies, the report and the benchmarks read their figures here. The
functions take arrays (a `WalkLog`'s columns), so a log read back from ticks.csv or a
ROS bag is measured by the same rules.

Speeds, each named for what it measures:

- ``body_frame_speed``: each tick's horizontal displacement projected on the heading
  (the mean of the tick's two headings), summed, over the elapsed time: how fast the
  robot walks where it faces (negative walking backward; turning is not penalised);
- ``progress_along``: displacement projected on one fixed heading (e.g. the commanded
  direction): how fast it gets where it was sent;
- ``x_speed`` / ``segment_x_speeds``: world-x displacement over time, where a figure
  asks for it (the paper's Fig. 5 and Fig. 6 walk along +x).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .anatomy import LEGS
from .cpg.analysis import median_interval
from .cpg.params import TICK_S

__all__ = [
    "TICK_S", "TIME_DECIMALS", "tick_time", "GAIT_SETTLE_S", "FAULT_SETTLE_S", "PATH_SAMPLE_TICKS", "COT_MIN_DISTANCE_M",
    "body_frame_speed", "progress_along", "x_speed", "segment_x_speeds", "window_x_speed", "yaw_rate",
    "path_length", "legs_in_swing", "duty_factors", "swing_shares", "detect_gait", "stability_margin",
    "stability_margins", "segment_summaries", "swing_onsets", "cycle_period_s", "cycle_variation", "feet_down",
    "support_force_N", "servo_power_W", "servo_work_J", "cost_of_transport", "walk_figures",
]

#: Settle windows: how long after a change a segment's steady figures start (s).
#: After a gait command changes (gait, direction, turn): the transition allowance before
#: the gait is judged (a ring hands over within ~2 cycles at 35 Hz).
GAIT_SETTLE_S = 4.0
#: After a fault (or the walk's start) for the fault table's speeds: the transient is left
#: out of the steady figures, but not of falls and support.
FAULT_SETTLE_S = 2.0
#: Path length is measured on positions this many ticks apart (0.1 s), not on every
#: tick's body sway.
PATH_SAMPLE_TICKS = 10
#: Below this path length (m) a walk has no cost of transport (it stood).
COT_MIN_DISTANCE_M = 0.01

#: Times written to a summary are rounded to this many decimals: the tick is 10 ms, so
#: nothing is lost, and no float noise (25.000000001) reaches summary.json.
TIME_DECIMALS = 6


def tick_time(t_s: float) -> float:
    """A time (s) as written to a summary: rounded to `TIME_DECIMALS` (``0.0`` for ``-0.0``)."""
    return round(float(t_s), TIME_DECIMALS) + 0.0


# -- speeds and heading ----------------------------------------------------------------------
def yaw_rate(time_s: np.ndarray, heading_rad: np.ndarray) -> float:
    """Mean yaw rate (rad/s, + = counter-clockwise) from unwrapped headings."""
    t = np.asarray(time_s, dtype=float)
    if len(t) < 2 or t[-1] <= t[0]:
        return 0.0
    h = np.unwrap(np.asarray(heading_rad, dtype=float))
    return float((h[-1] - h[0]) / (t[-1] - t[0]))


def body_frame_speed(time_s: np.ndarray, position: np.ndarray, heading_rad: np.ndarray) -> float:
    """Mean forward speed in the body frame (m/s; negative walking backward): each tick's
    displacement projected on that tick's heading, summed, over the elapsed time."""
    t = np.asarray(time_s, dtype=float)
    if len(t) < 2 or t[-1] <= t[0]:
        return 0.0
    p = np.asarray(position, dtype=float)[:, :2]
    h = np.unwrap(np.asarray(heading_rad, dtype=float))
    d = np.diff(p, axis=0)
    hm = 0.5 * (h[1:] + h[:-1])
    fwd = d[:, 0] * np.cos(hm) + d[:, 1] * np.sin(hm)
    return float(fwd.sum() / (t[-1] - t[0]))


def progress_along(time_s: np.ndarray, position: np.ndarray, heading_rad: float) -> float:
    """Mean speed (m/s) along one fixed heading (rad): the horizontal displacement from the
    first to the last sample projected on it, over the elapsed time."""
    t = np.asarray(time_s, dtype=float)
    if len(t) < 2 or t[-1] <= t[0]:
        return 0.0
    p = np.asarray(position, dtype=float)
    dx, dy = p[-1, 0] - p[0, 0], p[-1, 1] - p[0, 1]
    return float((dx * np.cos(heading_rad) + dy * np.sin(heading_rad)) / (t[-1] - t[0]))


def straight_line_speed(time_s: np.ndarray, position: np.ndarray) -> float:
    """Mean ground speed (m/s) as the crow flies: the horizontal straight-line displacement
    from the first to the last sample, over the elapsed time. A robot that drifts off its
    heading is credited for the distance it covers, not only its progress along x (the
    terrain table's speed, docs/terrain.md)."""
    t = np.asarray(time_s, dtype=float)
    if len(t) < 2 or t[-1] <= t[0]:
        return 0.0
    p = np.asarray(position, dtype=float)
    return float(np.hypot(p[-1, 0] - p[0, 0], p[-1, 1] - p[0, 1]) / (t[-1] - t[0]))


def x_speed(position: np.ndarray, duration_s: float) -> float:
    """World-x displacement over ``duration_s`` (m/s), from the first to the last sample."""
    p = np.asarray(position)
    return float(p[-1, 0] - p[0, 0]) / duration_s


def segment_x_speeds(time_s: np.ndarray, position: np.ndarray, schedule: Any) -> list[dict[str, float]]:
    """Mean world-x speed (x displacement / time) in each segment of a rate schedule
    (``schedule.segments``: (t0, t1, rate)); tick k ends at ``time_s[k]``."""
    out = []
    x = position[:, 0]
    t = time_s
    duration = float(t[-1]) if len(t) else 0.0
    for t0, t1, r in schedule.segments(duration + 1e-9):
        i0 = int(np.searchsorted(t, t0 + 1e-9))
        i1 = int(np.searchsorted(t, t1 - 1e-9))
        i1 = min(i1, len(t) - 1)
        x0 = x[i0 - 1] if i0 > 0 else position[0, 0]
        span = t[i1] - (t[i0 - 1] if i0 > 0 else 0.0)
        speed = float((x[i1] - x0) / span) if span > 0 else 0.0
        out.append({"t0_s": tick_time(t0), "t1_s": tick_time(min(t1, duration)), "rate_hz": r,
                    "mean_speed_m_s": speed})
    return out


def window_x_speed(time_s: np.ndarray, position: np.ndarray, window_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, world-x speed over the last ``window_s``), from the first full window on."""
    w = max(1, int(round(window_s / TICK_S)))
    x, t = np.asarray(position)[:, 0], np.asarray(time_s)
    if len(t) <= w:
        return np.zeros(0), np.zeros(0)
    return t[w:], (x[w:] - x[:-w]) / (t[w:] - t[:-w])


def path_length(position: np.ndarray, sample_ticks: int = PATH_SAMPLE_TICKS) -> float:
    """Horizontal path length (m) of the torso from the origin-side start: positions
    ``sample_ticks`` apart (and the last one), so the body's sway is not counted."""
    pos = np.asarray(position)
    samples = pos[sample_ticks - 1 :: sample_ticks, :2]
    start = np.array([[0.0, 0.0]]) if len(pos) == 0 else pos[:1, :2]
    path = np.vstack([start, samples, pos[-1:, :2]])
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


# -- gait --------------------------------------------------------------------------------------
#: "Rare": at most this share of ticks (gaits.md: "a few percent at most").
RARE = 0.05
#: "Common": at least this share of ticks.
COMMON = 0.20


def legs_in_swing(contacts: np.ndarray) -> np.ndarray:
    """Per tick, how many of the six feet are off the floor (contacts: (n, 6) bool)."""
    return (~np.asarray(contacts, dtype=bool)).sum(axis=1)


def duty_factors(contacts: np.ndarray) -> np.ndarray:
    """Per leg, the share of ticks in stance."""
    return np.asarray(contacts, dtype=bool).mean(axis=0)


def swing_shares(contacts: np.ndarray) -> dict[int, float]:
    """Share of ticks with k legs in swing, k = 0..6."""
    n = legs_in_swing(contacts)
    return {k: float((n == k).mean()) if len(n) else 0.0 for k in range(7)}


def detect_gait(contacts: np.ndarray) -> str:
    """The gait of a stretch of contacts by docs/gaits.md's rule (the reference's):

    wave if ticks with >= 2 legs in swing are rare and every leg swings; tetrapod if
    ticks with >= 3 in swing are rare and ticks with exactly 2 common; tripod if ticks
    with exactly 3 are common; ``standing`` if no leg swings; else ``irregular``.
    """
    c = np.asarray(contacts, dtype=bool)
    if len(c) == 0:
        return "irregular"
    n = legs_in_swing(c)
    if not n.any():
        return "standing"
    share = lambda mask: float(mask.mean())  # noqa: E731
    if share(n >= 2) <= RARE and (duty_factors(c) < 1.0).all():
        return "wave"
    if share(n >= 3) <= RARE and share(n == 2) >= COMMON:
        return "tetrapod"
    if share(n == 3) >= COMMON:
        return "tripod"
    return "irregular"


def stability_margin(com_xy: np.ndarray, feet_xy: np.ndarray, contacts: np.ndarray) -> float:
    """Static stability margin of one tick (m): the distance from the centre of mass's
    vertical projection to the edge of the support polygon (the convex hull of the feet
    in contact), positive inside, negative outside; -inf with fewer than 3 feet down."""
    pts = np.asarray(feet_xy, dtype=float)[np.asarray(contacts, dtype=bool)]
    if len(pts) < 3:
        return float("-inf")
    hull = _convex_hull(pts)
    if len(hull) < 3:
        return float("-inf")
    c = np.asarray(com_xy, dtype=float)
    best = float("inf")
    inside = True
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        e = b - a
        # counter-clockwise hull: inside is to the left of every edge
        cross = e[0] * (c[1] - a[1]) - e[1] * (c[0] - a[0])
        if cross < 0:
            inside = False
        L = float(np.hypot(*e))
        tt = float(np.clip(np.dot(c - a, e) / (L * L), 0.0, 1.0)) if L > 0 else 0.0
        best = min(best, float(np.hypot(*(a + tt * e - c))))
    return best if inside else -best


def stability_margins(com_xy: np.ndarray, feet_xy: np.ndarray, contacts: np.ndarray) -> np.ndarray:
    """Per tick margins: com_xy (n, 2), feet_xy (n, 6, 2), contacts (n, 6)."""
    return np.array([stability_margin(com_xy[k], feet_xy[k], contacts[k]) for k in range(len(com_xy))])


def _convex_hull(pts: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain, counter-clockwise, no repeated end point."""
    p = sorted(map(tuple, pts))
    if len(p) <= 2:
        return np.array(p)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for q in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def segment_summaries(time_s: np.ndarray, position: np.ndarray, heading_rad: np.ndarray, contacts: np.ndarray,
                      com_xy: np.ndarray, feet_xy: np.ndarray, fallen: np.ndarray, schedule: Any,
                      settle_s: float = GAIT_SETTLE_S) -> list[dict[str, Any]]:
    """Per command segment: the commanded values and what the body did.

    Tick k ends at ``time_s[k]``. Speed, yaw rate, gait, duty factor and static
    stability are measured from ``settle_s`` after the segment starts (the transition
    allowance; the whole segment if it is shorter than twice that); ``fell`` over all of it.
    """
    t = np.asarray(time_s, dtype=float)
    out: list[dict[str, Any]] = []
    duration = float(t[-1]) if len(t) else 0.0
    for t0, t1, cmd in schedule.segments(duration + 1e-9):
        t1 = tick_time(min(t1, duration))
        allow = settle_s if t1 - t0 >= 2 * settle_s else 0.0
        seg = (t > t0 + 1e-9) & (t <= t1 + 1e-9)
        m = (t > t0 + allow + 1e-9) & (t <= t1 + 1e-9)
        # include the tick before the measured window so that displacements start at its edge
        idx = np.nonzero(m)[0]
        if idx.size and idx[0] > 0:
            idx = np.concatenate([[idx[0] - 1], idx])
        c = np.asarray(contacts, dtype=bool)[m]
        margins = stability_margins(np.asarray(com_xy)[m], np.asarray(feet_xy)[m], c) if c.size else np.zeros(0)
        shares = swing_shares(c) if c.size else {k: 0.0 for k in range(7)}
        out.append({
            "t0_s": tick_time(t0), "t1_s": t1, "measured_from_s": tick_time(t0 + allow),
            **cmd.as_dict(), "gait_run": cmd.resolved_gait,
            "mean_speed_m_s": body_frame_speed(t[idx], np.asarray(position)[idx], np.asarray(heading_rad)[idx]),
            "yaw_rate_rad_s": yaw_rate(t[idx], np.asarray(heading_rad)[idx]),
            "gait_detected": detect_gait(c),
            "duty_factor": float(duty_factors(c).mean()) if c.size else 1.0,
            "duty_factor_per_leg": {leg: float(v) for leg, v in zip(LEGS, duty_factors(c))} if c.size else {},
            "share_ticks_by_legs_in_swing": {str(k): round(v, 4) for k, v in shares.items()},
            "statically_stable_share": float((margins > 0).mean()) if margins.size else 0.0,
            "min_stability_margin_m": float(margins.min()) if margins.size else float("nan"),
            "fell": bool(np.asarray(fallen)[seg].any()),
        })
    return out


# -- rhythm of a walk ----------------------------------------------------------------------
def swing_onsets(targets: np.ndarray) -> list[np.ndarray]:
    """Per leg, the ticks at which a swing starts (its tibia target rises above 0: a
    commanded lift); targets (n, 12) in JOINTS order (coxa, tibia per leg)."""
    lift = np.asarray(targets)[:, 1::2] > 1e-9
    return [np.nonzero(lift[1:, leg] & ~lift[:-1, leg])[0] + 1 for leg in range(lift.shape[1])]


def cycle_period_s(targets: np.ndarray, tick_s: float = TICK_S) -> float | None:
    """A walk's step cycle (s): the one period rule (`cpg.analysis.median_interval`) on each
    leg's swing onsets, each leg's first onset (start-up) skipped. For the tripod: the
    triplet cycle. None without two cycles."""
    ticks = median_interval(*swing_onsets(targets), skip=1)
    return None if ticks is None else ticks * tick_s


def cycle_variation(targets: np.ndarray, settle_s: float = GAIT_SETTLE_S, tick_s: float = TICK_S) -> float | None:
    """How even a walk's step cycle is: the coefficient of variation (standard deviation over
    mean) of the intervals between a leg's successive swing onsets (`swing_onsets`), pooled over
    the six legs, each leg's first onset skipped, after ``settle_s`` (in a walk shorter than
    twice that: its second half). The commanded targets only, so a controller's rhythm is
    measured without a body (the targets of a controller without senses do not depend on it).
    None without two intervals."""
    tg = np.asarray(targets)
    k = min(int(round(settle_s / tick_s)), len(tg) // 2)
    gaps = [np.diff(o[1:]) for o in swing_onsets(tg[k:]) if len(o) > 2]
    g = np.concatenate(gaps) if gaps else np.zeros(0)
    return float(g.std() / g.mean()) if len(g) > 1 else None


# -- support -----------------------------------------------------------------------------------
def feet_down(contacts: np.ndarray) -> np.ndarray:
    """Per tick, how many feet carry load."""
    return np.asarray(contacts, dtype=bool).sum(axis=1)


def support_force_N(foot_forces: np.ndarray) -> np.ndarray:
    """Per tick, the third-largest foot force (N): what the weakest of the three most
    loaded feet carries (0: fewer than three feet down)."""
    f = np.asarray(foot_forces)
    return np.sort(f, axis=1)[:, -3] if len(f) else np.zeros(0)


# -- cost --------------------------------------------------------------------------------------
def servo_power_W(actuator_forces: np.ndarray, joint_velocities: np.ndarray) -> np.ndarray:
    """Per tick, the servos' positive mechanical power (W): actuator force (N m) times joint
    velocity (rad/s), the positive part of each joint's, summed over the joints; sampled at
    each tick's end. Negative work (a servo braking) is not recovered, as in a real servo."""
    p = np.asarray(actuator_forces) * np.asarray(joint_velocities)
    return np.clip(p, 0.0, None).sum(axis=1)


def servo_work_J(actuator_forces: np.ndarray, joint_velocities: np.ndarray, tick_s: float = TICK_S) -> float:
    """The servos' positive mechanical work over a walk (J): `servo_power_W` x tick, summed."""
    return float(servo_power_W(actuator_forces, joint_velocities).sum() * tick_s)


def cost_of_transport(log: Any) -> dict[str, Any]:
    """Mechanical cost of transport of a walk: servo work / (weight x path length), dimensionless.

    ``log``: a `WalkLog` (``actuator_forces``, ``joint_velocities``, ``position``,
    ``weight_N``, ``duration_s``). The cost is None when the path is under
    ``COT_MIN_DISTANCE_M`` (the robot stood) or the log has no servo forces.
    """
    f, v = np.asarray(log.actuator_forces), np.asarray(log.joint_velocities)
    dist = path_length(log.position)
    if f.shape != v.shape or len(f) == 0:
        return {"cost_of_transport": None, "servo_work_J": None, "mechanical_power_W": None,
                "path_length_m": dist, "weight_N": log.weight_N}
    work = servo_work_J(f, v)
    dur = float(log.duration_s)
    cot = work / (log.weight_N * dist) if dist >= COT_MIN_DISTANCE_M and log.weight_N > 0 else None
    return {
        "cost_of_transport": cot,
        "servo_work_J": work,
        "mechanical_power_W": work / dur if dur > 0 else None,
        "path_length_m": dist,
        "weight_N": log.weight_N,
        "label": "servo mechanical work (actuator force x joint velocity, positive part, summed over the "
                 "12 joints, sampled at each 10 ms tick) / (weight x path length)",
    }


# -- one walk's figures (the studies' columns) --------------------------------------------------
def walk_figures(log: Any, walk_energy: Any) -> dict[str, Any]:
    """The measured figures of one walk, as the studies store them: world-x speed (Fig. 6
    walks along +x), drift, falls, support, cycle, spikes, the chip's energy estimate
    (``walk_energy``: `loihi.energy.walk_energy`)."""
    p = log.position
    dx, dy = float(p[-1, 0] - p[0, 0]), float(p[-1, 1] - p[0, 1])
    e = walk_energy(log.energy, log.duration_s, dx)
    return {
        "speed_m_s": dx / log.duration_s,
        "distance_m": dx,
        "lateral_drift_m": dy,
        "fell": int(log.fell),
        "ticks_fewer_than_3_feet": int((feet_down(log.foot_contacts) < 3).sum()),
        "support_margin_N": float(support_force_N(log.foot_forces).min()),
        "cycle_period_s": cycle_period_s(log.targets),
        "motor_spikes": int(log.counts.sum()),
        "energy_davies2018_uJ_per_s": e["davies2018"]["uJ_per_s"],
        "energy_davies2018_uJ_per_m": e["davies2018"]["uJ_per_m"],
        "energy_sanafe2025_uJ_per_s": e["sanafe2025"]["uJ_per_s"],
        "energy_sanafe2025_uJ_per_m": e["sanafe2025"]["uJ_per_m"],
    }
