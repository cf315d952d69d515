"""Walking through faults: what each segment of a faulted walk measured, and the
reliability table of docs/reliability.md.

`fault_summary(log, faults)` splits a walk at every fault's start (and a dropout's
end) and measures each segment: speed, heading drift, falls, support margin,
astrocyte activity; for a dropout, whether the robot stopped and how long after the
input's return it walked again. `astrocpg walk --fault ...` puts it in summary.json.

`astrocpg faults --seeds 10 --out results/faults` runs every
kind of fault on every leg or joint class over several seeds (in parallel worker
processes) and writes ``faults.json`` and the markdown table ``faults.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..anatomy import LEG_JOINTS, LEGS, MOTOR_KINDS
from ..checks import MAX_WORKERS, check_count, check_duration, check_rate
from ..defaults import FAULT_TABLE_DURATION_S, FAULT_TABLE_RATE_HZ, FAULT_TABLE_WORKERS
from ..faults import Fault, FaultSchedule
from .grid import check_planned
from ..loop import WalkLog
from ..measures import FAULT_SETTLE_S as SETTLE_S, body_frame_speed, feet_down, support_force_N, window_x_speed
from .outdir import OutputError, json_safe, prepare_outdir

#: A robot "stops" when its speed over the last second falls below this share of its
#: speed before the fault, and "walks again" when it is back above RESUME_SHARE.
STOP_SHARE = 0.2
RESUME_SHARE = 0.5
WINDOW_S = 1.0


def _index(t: np.ndarray, x: float) -> int:
    return int(np.clip(np.searchsorted(t, x + 1e-9), 0, len(t) - 1))


def segment_metrics(log: WalkLog, t0: float, t1: float, astrocyte_on: np.ndarray | None = None) -> dict[str, Any]:
    """What the walk did over [t0, t1): speeds, heading, falls, support, astrocyte."""
    t = log.time_s
    i0, i1 = _index(t, t0), _index(t, t1 - 1e-9)
    i1 = max(i1, i0)
    span = float(t[i1] - t[i0 - 1]) if i0 > 0 else float(t[i1])
    pos = log.position
    p0 = pos[i0 - 1] if i0 > 0 else pos[0]
    heading = np.unwrap(log.heading_rad)
    h0 = heading[i0 - 1] if i0 > 0 else heading[0]
    # the body-frame speed over the window, from the tick before it (its start)
    w = slice(max(i0 - 1, 0), i1 + 1)
    tw = t[w] if i0 > 0 else np.concatenate([[0.0], t[: i1 + 1]])
    pw = pos[w] if i0 > 0 else np.vstack([pos[:1], pos[: i1 + 1]])
    hw = log.heading_rad[w] if i0 > 0 else np.concatenate([log.heading_rad[:1], log.heading_rad[: i1 + 1]])
    sl = slice(i0, i1 + 1)
    third = support_force_N(log.foot_forces[sl])
    feet = feet_down(log.foot_contacts[sl])
    fallen = log.fallen[sl]
    finite = all(bool(np.isfinite(a[sl]).all()) for a in (log.position, log.heading_rad, log.targets,
                                                           log.joint_positions, log.foot_forces))
    out: dict[str, Any] = {
        "t0_s": round(float(t0), 4),
        "t1_s": round(float(t1), 4),
        "speed_m_s": body_frame_speed(tw, pw, hw) if span > 0 else 0.0,
        "progress_x_m_s": float(pos[i1, 0] - p0[0]) / span if span > 0 else 0.0,
        "heading_change_deg": float(np.degrees(heading[i1] - h0)),
        "heading_drift_deg_s": float(np.degrees(heading[i1] - h0)) / span if span > 0 else 0.0,
        "fell": bool(fallen.any()),
        "first_fall_s": float(t[i0 + int(np.argmax(fallen))]) if fallen.any() else None,
        "min_support_force_N": float(third.min()) if len(third) else None,
        "ticks_with_fewer_than_3_feet_down": int((feet < 3).sum()),
        "share_fewer_than_3_feet_down": float((feet < 3).mean()) if len(feet) else 0.0,
        "motor_spikes_per_s": float(log.counts[sl].sum()) / span if span > 0 else 0.0,
        "finite": finite,
    }
    if astrocyte_on is not None and len(astrocyte_on) == len(t):
        out["astrocyte_on_share"] = float(astrocyte_on[sl].mean())
    return {k: _round(v) for k, v in out.items()}


def _round(v: Any) -> Any:
    """Floats to 6 decimals (micrometres, microseconds): summary.json stays readable."""
    return round(v, 6) if isinstance(v, float) else v


def window_speed(log: WalkLog, window_s: float = WINDOW_S) -> tuple[np.ndarray, np.ndarray]:
    """(t, world-x speed over the last ``window_s``), from the first full window on."""
    return window_x_speed(log.time_s, log.position, window_s)


def dropout_recovery(log: WalkLog, fault: Fault, astrocyte_on: np.ndarray, speed_before: float) -> dict[str, Any]:
    """Did the robot stop during a dropout (astrocyte off), and when did it walk again?"""
    t = log.time_s
    start, end = fault.time_s, fault.end_s
    during = (t > start) & (t <= end + 2.0)
    off = np.flatnonzero(during & ~astrocyte_on[: len(t)]) if len(astrocyte_on) else np.zeros(0, int)
    tw, v = window_speed(log)
    stop = np.flatnonzero((tw > start) & (tw <= end + 2.0) & (np.abs(v) < STOP_SHARE * abs(speed_before)))
    stop_t = float(tw[stop[0]]) if stop.size else None
    after = max(end, stop_t if stop_t is not None else end)
    res = np.flatnonzero((tw > after) & (v >= RESUME_SHARE * speed_before))
    spikes = log.counts.sum(axis=1)
    first_spike = np.flatnonzero((t > end) & (spikes > 0))
    am_back = np.flatnonzero((t > end) & astrocyte_on[: len(t)]) if len(astrocyte_on) else np.zeros(0, int)
    walking_before = abs(speed_before) >= 0.005  # 5 mm/s: was it walking at all?
    out = {
        "fault": str(fault),
        "walking_before": walking_before,
        "astrocyte_off_after_s": float(t[off[0]] - start) if off.size else None,
        "stopped": stop_t is not None and off.size > 0,
        "stopped_at_s": stop_t,
        "astrocyte_on_again_after_return_s": float(t[am_back[0]] - end) if am_back.size else None,
        "first_motor_spike_after_return_s": float(t[first_spike[0]] - end) if first_spike.size else None,
        "walking_again_after_return_s": float(tw[res[0]] - end) if res.size and walking_before else None,
    }
    if not walking_before:
        out["stopped"] = False
    return {k: _round(v) for k, v in out.items()}


def fault_summary(log: WalkLog, faults: FaultSchedule) -> dict[str, Any]:
    """The faults, and the walk split at each change of what acts (for summary.json)."""
    dur = log.duration_s
    on = faults.astrocyte_on if len(faults.astrocyte_on) == len(log.time_s) else None
    bounds = faults.boundaries(dur)
    segs = []
    for a, b in zip(bounds, bounds[1:]):
        s = segment_metrics(log, a, b, on)
        s["faults_acting"] = faults.active(a, b)
        segs.append(s)
    out: dict[str, Any] = {"faults": faults.as_list(), "fault_segments": segs}
    drops = [f for f in faults.faults if f.kind == "dropout"]
    if drops and on is not None:
        first = faults.faults[0].time_s
        before = segment_metrics(log, min(SETTLE_S, first / 2), first, on)["progress_x_m_s"]
        out["dropouts"] = [dropout_recovery(log, f, on, before) for f in drops]
    return out


# --- the reliability table ---------------------------------------------------------------
@dataclass(frozen=True)
class Condition:
    """One row of the table: a label, the class it belongs to, the fault specs."""

    label: str
    group: str
    specs: tuple[str, ...]


def conditions(t_fault: float = 5.0) -> list[Condition]:
    """Every kind on every leg or joint class (and a fault-free baseline)."""
    out = [Condition("none", "baseline", ())]
    for m in MOTOR_KINDS:
        for leg in LEGS:
            out.append(Condition(f"silence {m}_{leg}", f"silence {m}", (f"{t_fault:g}:silence:{m}_{leg}",)))
    for leg in LEGS:
        out.append(Condition(f"silence BN_T_{leg}.S", "silence BN_T.S", (f"{t_fault:g}:silence:BN_T_{leg}.S",)))
    for bn in ("BN_L", "BN_R"):
        out.append(Condition(f"silence {bn}.S", "silence BN.S", (f"{t_fault:g}:silence:{bn}.S",)))
    for kind in ("stuck", "limp"):
        for j in LEG_JOINTS:
            for leg in LEGS:
                out.append(Condition(f"{kind} {leg}_{j}", f"{kind} {j}", (f"{t_fault:g}:{kind}:{leg}_{j}",)))
    for s in (0.5, 1.0, 2.0):
        out.append(Condition(f"dropout {s:g} s", f"dropout {s:g} s", (f"{2 * t_fault:g}:dropout:sensory:{s:g}",)))
    for hz in (5.0, 10.0, 20.0):
        out.append(Condition(f"noise +{hz:g} Hz", f"noise +{hz:g} Hz", (f"{t_fault:g}:noise:sensory:{hz:g}",)))
    return out


def run_condition(args: tuple[Condition, int, float, float]) -> dict[str, Any]:
    """Walk one condition on one seed; the metrics after the (first) fault."""
    from ..cpg.schedule import RateSchedule
    from ..loop import run_walk

    cond, seed, rate, duration = args
    fs = FaultSchedule(list(cond.specs))
    try:
        log = run_walk(RateSchedule.constant(rate), duration, seed=seed, faults=fs)
    except Exception as e:  # a crash is a result of the table, not the end of it
        return {"label": cond.label, "group": cond.group, "seed": seed, "crash": f"{type(e).__name__}: {e}"}
    t_f = fs.faults[0].time_s if fs.faults else 5.0
    on = fs.astrocyte_on if len(fs.astrocyte_on) == len(log.time_s) else None
    before = segment_metrics(log, SETTLE_S, t_f, on)
    during = segment_metrics(log, t_f, duration, on)  # falls, support: from the fault on
    steady = segment_metrics(log, min(t_f + SETTLE_S, duration - 1.0), duration, on)
    row: dict[str, Any] = {"label": cond.label, "group": cond.group, "seed": seed, "crash": None,
                           "before": before, "after": during, "steady": steady}
    drops = [f for f in fs.faults if f.kind == "dropout"]
    if drops and on is not None:
        row["dropout"] = dropout_recovery(log, drops[0], on, before["progress_x_m_s"])
    return row


def matches(cond: Condition, only: str) -> bool:
    """Whether ``--only`` picks ``cond``: its label (a row of faults_per_target.md, ``stuck LM_coxa``,
    ``none``) or its class (a row of faults.md, ``stuck coxa``, ``baseline``) contains ``only``:
    a row name the tables print is one the option takes."""
    return only in cond.label or only in cond.group


def chosen_conditions(only: str | None = None) -> list[Condition]:
    """The conditions `matches` picks (all when ``only`` is None), and always the fault-free
    baseline first: every share of the table is a share of its speed."""
    return [c for c in conditions() if c.group == "baseline" or only is None or matches(c, only)]


def run_table(seeds: Sequence[int], rate: float = FAULT_TABLE_RATE_HZ, duration: float = FAULT_TABLE_DURATION_S,
              workers: int = FAULT_TABLE_WORKERS,
              only: str | None = None) -> list[dict[str, Any]]:
    """Every chosen condition (`chosen_conditions`: the baseline included) on every seed."""
    jobs = [(c, s, rate, duration) for c in chosen_conditions(only) for s in seeds]
    if workers <= 1:
        return [run_condition(j) for j in jobs]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(workers) as ex:
        return list(ex.map(run_condition, jobs, chunksize=4))


def baseline_speed(rows: list[dict[str, Any]]) -> float | None:
    """The fault-free runs' mean steady speed; None when there is none to compare with
    (no baseline run, all of them crashed, or it did not walk forward)."""
    base = [r["steady"]["speed_m_s"] for r in rows if r["group"] == "baseline" and not r["crash"]]
    v0 = float(np.mean(base)) if base else math.nan
    return v0 if math.isfinite(v0) and v0 > 0 else None


def aggregate(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One line per group (kind x leg or joint class): over all its runs (legs x seeds)."""
    v0 = baseline_speed(rows)
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault(r["group"], []).append(r)
    out = []
    for g, rs in groups.items():
        ok = [r for r in rs if not r["crash"]]
        sp = np.array([r["steady"]["speed_m_s"] for r in ok])
        drift = np.array([abs(r["steady"]["heading_drift_deg_s"]) for r in ok])
        margin = np.array([r["after"]["min_support_force_N"] for r in ok], dtype=float)
        share = np.array([r["after"]["share_fewer_than_3_feet_down"] for r in ok])
        line: dict[str, Any] = {
            "group": g,
            "runs": len(rs),
            "crashes": len(rs) - len(ok),
            "falls": int(sum(r["after"]["fell"] for r in ok)),
            "non_finite": int(sum(not r["after"]["finite"] for r in ok)),
            "speed_cm_s_mean": 100 * float(sp.mean()) if len(sp) else None,
            "speed_cm_s_min": 100 * float(sp.min()) if len(sp) else None,
            "speed_share_min": float(sp.min() / v0) if len(sp) and v0 is not None else None,
            "speed_share_mean": float(sp.mean() / v0) if len(sp) and v0 is not None else None,
            "heading_drift_deg_s_mean": float(drift.mean()) if len(drift) else None,
            "heading_drift_deg_s_max": float(drift.max()) if len(drift) else None,
            "min_support_force_N": float(margin.min()) if len(margin) else None,
            "share_fewer_than_3_feet_down_max": float(share.max()) if len(share) else None,
        }
        dr = [r["dropout"] for r in ok if "dropout" in r]
        if dr:
            back = [d["walking_again_after_return_s"] for d in dr]
            line["dropout_stopped"] = int(sum(d["stopped"] for d in dr))
            line["dropout_walking_again_after_return_s_max"] = (
                None if any(b is None for b in back) else float(max(back)))
            line["dropout_astrocyte_off_after_s_max"] = max(
                (d["astrocyte_off_after_s"] for d in dr if d["astrocyte_off_after_s"] is not None), default=None)
        out.append(line)
    return out


def _fmt(x: Any, nd: int = 1) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return str(x)


def _pct(x: float | None) -> float | None:
    """A share as a percentage; None (no run to measure) stays None, shown as "-"."""
    return None if x is None else 100 * x


def table_markdown(agg: list[dict[str, Any]]) -> str:
    head = ("| fault | runs | falls | crash/NaN | speed cm/s mean (min) | speed vs fault-free, min | "
            "heading drift deg/s mean (max) | least support force N | ticks < 3 feet, worst run |")
    lines = [head, "|" + "---|" * 9]
    for a in agg:
        lines.append(
            f"| {a['group']} | {a['runs']} | {a['falls']} | {a['crashes']}/{a['non_finite']} | "
            f"{_fmt(a['speed_cm_s_mean'])} ({_fmt(a['speed_cm_s_min'])}) | {_fmt(_pct(a['speed_share_min']), 0)} % | "
            f"{_fmt(a['heading_drift_deg_s_mean'], 2)} ({_fmt(a['heading_drift_deg_s_max'], 2)}) | "
            f"{_fmt(a['min_support_force_N'], 2)} | {_fmt(_pct(a['share_fewer_than_3_feet_down_max']), 1)} % |")
    return "\n".join(lines) + "\n"


def per_target_markdown(rows: list[dict[str, Any]]) -> str:
    """One line per fault target (each leg or joint): its seeds aggregated."""
    v0 = baseline_speed(rows)
    labels: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        labels.setdefault(r["label"], []).append(r)
    lines = ["| fault | seeds | falls | speed cm/s mean (min) | vs fault-free | heading drift deg/s, max | "
             "ticks < 3 feet, mean |", "|" + "---|" * 7]
    for lab, rs in labels.items():
        ok = [r for r in rs if not r["crash"]]
        if not ok:
            lines.append(f"| {lab} | {len(rs)} | - | crashed | - | - | - |")
            continue
        sp = np.array([r["steady"]["speed_m_s"] for r in ok])
        dr = max(abs(r["steady"]["heading_drift_deg_s"]) for r in ok)
        sh = float(np.mean([r["after"]["share_fewer_than_3_feet_down"] for r in ok]))
        share = "-" if v0 is None else f"{100 * sp.mean() / v0:.0f} %"
        lines.append(f"| {lab} | {len(rs)} | {sum(r['after']['fell'] for r in ok)} | {100 * sp.mean():.2f} "
                     f"({100 * sp.min():.2f}) | {share} | {dr:.2f} | {100 * sh:.1f} % |")
    return "\n".join(lines) + "\n"


def _cmd(a: argparse.Namespace) -> int:
    """`astrocpg faults`: the table, every argument checked before a walk starts."""
    seeds = check_count(a.seeds, "seeds", who="faults")
    workers = check_count(a.workers, "workers", 1, MAX_WORKERS, who="faults")
    rate = check_rate(a.rate, who="faults")
    duration = check_duration(a.duration, who="faults")
    if a.only is not None and not a.only.strip():  # (an empty shell variable): not every row, refused
        from ..errors import AstrocpgError

        raise AstrocpgError(param="only", value=a.only, who="faults",
                            reason="is empty: give part of a row name of faults.md or faults_per_target.md "
                                   "(e.g. stuck coxa, stuck LM_coxa, dropout), or leave --only out for every row")
    if a.only is not None and not any(matches(c, a.only) for c in conditions()):
        from ..errors import AstrocpgError

        raise AstrocpgError(param="only", value=a.only, who="faults",
                            reason="is in no row name of faults.md or faults_per_target.md "
                                   "(e.g. stuck, LM, stuck coxa, stuck LM_coxa, dropout, baseline)")
    chosen = chosen_conditions(a.only)
    check_planned(len(chosen), seeds, "conditions", param="seeds")
    # every walk must outlast its fault (a dropout: its end) by the settling time it is measured after
    last = max((f.time_s if math.isinf(f.end_s) else f.end_s
                for c in chosen for f in FaultSchedule(list(c.specs)).faults), default=0.0)
    if duration <= last + SETTLE_S:
        from ..errors import AstrocpgError

        raise AstrocpgError(param="duration", value=duration, who="faults",
                            reason=f"is too short: the table's faults act until {last:g} s and are measured "
                                   f"{SETTLE_S:g} s after, so it needs more than {last + SETTLE_S:g} s")
    rows = run_table(range(1, seeds + 1), rate, duration, workers, a.only)
    agg = aggregate(rows)
    out = prepare_outdir(a.out)
    earlier = (out / "faults.json").is_file()
    data = {"rate_hz": rate, "duration_s": duration, "seeds": seeds, "only": a.only, "groups": agg, "runs": rows}
    try:  # strict JSON: a measure that does not exist is null, never NaN
        (out / "faults.json").write_text(json.dumps(json_safe(data), indent=1, allow_nan=False) + "\n")
        (out / "faults.md").write_text(table_markdown(agg))
        (out / "faults_per_target.md").write_text(per_target_markdown(rows))
    except OSError as e:
        where = f" ({e.filename})" if getattr(e, "filename", None) else ""
        raise OutputError(param="out", value=str(out), reason=f"could not be written{where}: {e.strerror or e}") from None
    print(table_markdown(agg))
    if earlier:  # as every command says it (astrocpg.cli: summary.json)
        sys.stdout.flush()
        print(f"note: {str(out)!r} held an earlier run's results: this run's files replaced them", file=sys.stderr)
    return 0
