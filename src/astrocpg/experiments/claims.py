"""The paper's claims as data: the words, the rule, and the measurement each one reads.

Every row of the reproduction report is one `Claim`: the figure, the paper's words
(a short quotation: the claim itself), the rule written out as the report shows it, the
keys of the measurement it reads (a part of `astrocpg reproduce` measures them, see
``reproduce_parts.py``), the function that applies the rule, and the sentence that says what
was measured. The report (report.html, report.md), ``claims.json`` and the tests all read
this one list, so a rule is stated once and the text beside it cannot drift from it.

Two tables: ``PAPER`` (what the paper claims of its network and robot) and ``BEYOND``
(what this project adds: gaits beyond the paper's tripod, steering, walking backward,
walking to targets, the body's senses and reflexes). A row of kind ``ESTIMATE`` is shown with its model but has no rule
(the paper measured no power; an emulator cannot either) and is not counted.

Adding a row is one entry in `CLAIMS` (and, for a new measurement, one `Part` in
``reproduce_parts.PARTS`` whose ``measure`` returns the keys the row reads).

Thresholds are module constants used both in the rule's text and in its check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from ..docpages import doc
from .network_summary import PAPER_CONNECTIONS

#: Tables of the report.
PAPER = "paper"
BEYOND = "beyond"
#: Kinds of row: a claim with a rule, or an estimate shown beside a measured figure.
CLAIM = "claim"
ESTIMATE = "estimate"
#: Status of a judged row.
HOLDS, FAILS, NOT_RUN, NOT_CHECKED = "holds", "fails", "not run", "estimate"

Measurement = Mapping[str, Any]

# -- the paper's figures and the thresholds of the rules -----------------------------------------

#: Fig. 2C: "64 compartments and 68 connections", "less than 10% of resources of a single Loihi core".
PAPER_COMPARTMENTS = 64
#: The connections this network adds to the paper's (docs/cpg.md: BN_L.IN -> BN_R.CI and back).
HANDOVERS = 2
CORE_COMPARTMENTS = 1024
CORE_SHARE_MAX_PCT = 10.0
#: Fig. 3: the switch to 40 Hz and back to 5 Hz (s), and when bursting must be over (ms).
FIG3_ON_MS, FIG3_OFF_MS, FIG3_OVER_MS = 500, 3500, 5000
FIG3_MIN_BURSTS = 3
#: Fig. 4: the inverse fit of period on rate must explain this much of the variance.
FIG4_MIN_R2 = 0.98
#: Fig. 5: standing still at 5 Hz means a mean speed under this (m/s).
STILL_M_S = 0.005
#: Fig. 6: "speed as a function of input frequency": rank correlation of mean speed with rate.
FIG6_MIN_RANK = 0.9
#: Fig. 7: the paper's RTF.
PAPER_RTF = 1.6
#: The measured Loihi figure the paper cites (Discussion): a 15K-compartment network that consumed 9 mW.
CITED_POWER_MW, CITED_COMPARTMENTS = 9.0, 15_000
#: Beyond the paper: yaw rates (rad/s) that count as turning and as going straight; backward speed (m/s).
TURN_MIN_RAD_S, STRAIGHT_MAX_RAD_S, BACKWARD_MAX_M_S = 0.05, 0.05, -0.01
#: Approach: the speed near the target against far from it, and how far it may roll on (m).
NEAR_SPEED_SHARE, MOVED_AFTER_MAX_M = 0.5, 0.25
#: Senses (docs/senses.md): on steps:40 the open loop stays at the first riser (x under this, m) and
#: the reflexes pass two risers (x at least this, m); rough:25's speed with them, as a share of flat.
STEPS_STUCK_M, STEPS_CLIMBED_M, ROUGH_SHARE_MIN = 0.3, 0.6, 0.7


@dataclass(frozen=True)
class Claim:
    """One row: who says it, the rule, what it reads, and how the rule is applied."""

    id: str
    figure: str
    part: str
    words: str
    rule: str
    reads: tuple[str, ...]
    check: Callable[[Measurement], bool] | None
    measured: Callable[[Measurement], str]
    table: str = PAPER
    kind: str = CLAIM
    #: Whose words: the paper (and where), or the project's document.
    source: str = "the paper"


# -- helpers the measured texts share ----------------------------------------------------------------

def _num(x: float, fmt: str) -> str:
    """``x`` as ``fmt`` writes it, a negative number that rounds to zero as 0 (a standing
    robot's -0.00004 m/s is 0.00 cm/s, not -0.00)."""
    text = f"{x:{fmt}}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text


def _rng(v: list[float], fmt: str = ".0f", unit: str = "") -> str:
    v = [x for x in v if x is not None]
    if not v:
        return "n/a"
    lo, hi = min(v), max(v)
    return f"{_num(lo, fmt)}{unit}" if lo == hi else f"{_num(lo, fmt)}-{_num(hi, fmt)}{unit}"


def _cm(v: float | None) -> str:
    return "n/a" if v is None else _num(100 * v, ".2f")


def _diff(k: int) -> str:
    return "none" if k == 0 else f"{k:+d}"


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


# -- Fig. 2C ---------------------------------------------------------------------------------------

def _net_ok(m: Measurement) -> bool:
    return (m["compartments"] == PAPER_COMPARTMENTS and m["handovers"] == HANDOVERS
            and m["connections"] - m["handovers"] == PAPER_CONNECTIONS and m["core_share_pct"] < CORE_SHARE_MAX_PCT)


def _net_text(m: Measurement) -> str:
    n, c, h = m["compartments"], m["connections"], m["handovers"]
    return (f"{n} compartments (paper {PAPER_COMPARTMENTS}, difference {_diff(n - PAPER_COMPARTMENTS)}), "
            f"{m['core_share_pct']:.2f} % of a core's {CORE_COMPARTMENTS}; {c} connections (paper "
            f"{PAPER_CONNECTIONS}, difference {_diff(c - PAPER_CONNECTIONS)}: {h} burst handovers, "
            f"{c - h} others); {m['synapses']} compartment-level synapses")


# -- Fig. 3 ----------------------------------------------------------------------------------------

def _fig3_gated(m: Measurement) -> bool:
    return all(e == 0 and am is not None and FIG3_ON_MS < am and first is not None and am < first
               and n >= FIG3_MIN_BURSTS
               for e, am, first, n in zip(m["early_bursts"], m["am_crossing_ms"], m["first_burst_ms"],
                                          m["bursts_40hz"]))


def _fig3_gated_text(m: Measurement) -> str:
    k = len(m["seeds"])
    quiet = sum(1 for e, am in zip(m["early_bursts"], m["am_crossing_ms"]) if e == 0 and (am is None or am > FIG3_ON_MS))
    return (f"{k} seeds: quiet in the first 0.5 s for {quiet}; AM crossed its threshold at "
            f"{_rng(m['am_crossing_ms'])} ms, first burst at {_rng(m['first_burst_ms'])} ms; "
            f"{_rng(m['bursts_40hz'])} bursts per seed at 40 Hz")


def _fig3_size(m: Measurement) -> bool:
    return (m["burst_sizes"] == [m["burst_spikes"]] and m["adjusted_sizes"] == [m["adjusted_spikes"]]
            and m["burst_spikes"] != m["adjusted_spikes"])


def _fig3_size_text(m: Measurement) -> str:
    return (f"complete bursts at 40 Hz: {m['burst_sizes']} S spikes with N = {m['burst_spikes']}; "
            f"{m['adjusted_sizes']} with N = {m['adjusted_spikes']} ({len(m['seeds'])} seeds each)")


def _fig3_stop_text(m: Measurement) -> str:
    k = len(m["seeds"])
    late = sum(1 for n in m["late_bursts"] if n)
    return (f"{_rng(m['bursts_40hz'])} bursts per seed at 40 Hz; back at 5 Hz from {FIG3_OFF_MS / 1000:g} s, runs of "
            f"{m['duration_s']:g} s: bursting over by {FIG3_OVER_MS / 1000:g} s for {k - late} of {k} seeds")


# -- Fig. 4 ----------------------------------------------------------------------------------------

def _fig4_period(m: Measurement) -> bool:
    p, fit = m["period_ms"], m["fit"]
    return (fit is not None and all(_finite(x) for x in p) and fit["b_ms_hz"] > 0 and fit["r2"] >= FIG4_MIN_R2
            and all(q < r for r, q in zip(p, p[1:])))


def _fig4_period_text(m: Measurement) -> str:
    table = ", ".join(f"{r:g} Hz: {'n/a' if p is None else f'{p:.0f} ms'}" for r, p in zip(m["rates_hz"], m["period_ms"]))
    fit = m["fit"]
    tail = (f"; period = {fit['a_ms']:.0f} + {fit['b_ms_hz']:.0f}/rate ms, R^2 = {fit['r2']:.3f}" if fit
            else "; no fit (a rate without a rhythm)")
    return f"triplet cycle ({len(m['seeds'])} seeds x {m['duration_s']:g} s) {table}{tail}"


# -- Fig. 5 and energy -------------------------------------------------------------------------------

def _fig5_rise_text(m: Measurement) -> str:
    segs = ", ".join(f"{r:g} Hz: {_cm(v)} cm/s" for r, v in m["segments"])
    return (f"seed {m['seeds'][0]}: {segs}; the speed rises over the {', '.join(f'{r:g}' for r in m['rising_rates'])} "
            f"Hz steps for {sum(m['rising'])} of {len(m['rising'])} seeds; at 5 Hz |speed| <= "
            f"{_cm(m['still_speed_max_m_s'])} cm/s")


def _energy_text(m: Measurement) -> str:
    e = m["energy"]
    per_c = 1000.0 * CITED_POWER_MW / CITED_COMPARTMENTS
    scaled = per_c * m["compartments"]

    def model(k: str, name: str) -> str:
        v = e[k]
        per_m = "n/a" if v["uJ_per_m"] is None else f"{v['uJ_per_m']:.1f} uJ/m"
        return f"{v['uJ_per_s']:.2f} uW and {per_m} ({name})"

    return (f"estimated dynamic chip power of the seed-{m['seeds'][0]} Fig. 5 walk, from the operations the emulator "
            f"counted: {model('davies2018', 'per-operation energies of Davies et al. 2018')}, "
            f"{model('sanafe2025', 'SANA-FE, Boyle et al. 2025')}; the per-step visit of the {m['compartments']} "
            f"compartments is {100 * m['fixed_share']:.0f} % of it, the spikes the rest. Left out: "
            f"{e['davies2018']['leaves_out']}. Measured on Loihi, for comparison: the {CITED_POWER_MW:g} mW of the "
            f"{CITED_COMPARTMENTS // 1000}K-compartment network the paper cites, {per_c:.2f} uW per compartment, "
            f"{scaled:.0f} uW scaled to {m['compartments']} compartments (a scaling by size only; what that "
            f"figure includes the paper does not say); the estimate is "
            f"{e['davies2018']['uJ_per_s'] / scaled:.2f} of it ({doc('energy')})")


# -- Fig. 6 ----------------------------------------------------------------------------------------

def _fig6_text(m: Measurement) -> str:
    txt = ", ".join(f"{r:g} Hz: {_cm(v)} ({_cm(lo)}-{_cm(hi)})"
                    for r, v, lo, hi in zip(m["rates_hz"], m["mean_m_s"], m["min_m_s"], m["max_m_s"]))
    return (f"mean (min-max) cm/s of {m['trials']} trials of {m['duration_s']:g} s: {txt}; rank correlation of "
            f"speed with rate {m['rank_correlation']:.2f}")


# -- Fig. 7 ----------------------------------------------------------------------------------------

def _fig7_ok(m: Measurement) -> bool:
    ls = m["lockstep_real_time_factor"]
    return _finite(m["headroom"]) and m["headroom"] >= PAPER_RTF and _finite(ls) and ls > 1.0


def _fig7_text(m: Measurement) -> str:
    ls = m["lockstep_real_time_factor"]
    return (f"paper: RTF {PAPER_RTF:g}; here t_wc / mean t_exec = {m['headroom']:.1f} (t_exec / t_wc = "
            f"{m['texec_over_twc']:.3f}): paced at 100 Hz for {m['duration_s']:g} s, {m['iterations']} iterations, "
            f"mean t_exec {m['mean_ms']:.3f} ms of {m['t_wc_ms']:g} ms, p99 {m['p99_ms']:.3f} ms, "
            f"{m['deadline_misses']} deadline misses; lockstep "
            + (f"{ls:.1f}x faster than real time over {m['lockstep_duration_s']:g} s" if _finite(ls)
               else "run gave no result"))


# -- beyond the paper ---------------------------------------------------------------------------------

def _approach_ok(m: Measurement) -> bool:
    b = m["bands"]
    n = m["runs"]
    return (m["reached"] == m["targets"] and m["falls"] == 0 and all(len(b[k]) == n for k in ("far", "mid", "near"))
            and all(f[1] > mid[1] > q[1] and q[0] < NEAR_SPEED_SHARE * f[0]
                    for f, mid, q in zip(b["far"], b["mid"], b["near"]))
            and len(m["moved_after_m"]) == n and max(m["moved_after_m"]) < MOVED_AFTER_MAX_M)


def _approach_text(m: Measurement) -> str:
    def band(name: str) -> str:
        return ", ".join(f"{100 * sp:.1f} cm/s at {hz:.0f} Hz" for sp, hz in m["bands"][name]) or "n/a"

    return (f"{m['runs']} run(s) to {' then '.join(m['target_specs'])} m: {m['reached']} of {m['targets']} targets "
            f"reached, {m['falls']} falls; mean speed and drive farther than {m['far_m']:g} m: {band('far')}; "
            f"between {m['stop_m']:g} and {m['far_m']:g} m: {band('mid')}; within {m['stop_m']:g} m: {band('near')}; "
            f"moved after the last target: {', '.join(f'{v:.2f}' for v in m['moved_after_m']) or 'n/a'} m")


def _senses_ok(m: Measurement) -> bool:
    n = len(m["steps_on_x_m"])
    flat = sum(m["flat_on_m_s"]) / n if n else 0.0
    return (n > 0 and max(m["steps_off_x_m"]) < STEPS_STUCK_M and min(m["steps_on_x_m"]) >= STEPS_CLIMBED_M
            and m["steps_on_falls"] == 0 and m["rough_on_falls"] == 0
            and all(a > b for a, b in zip(m["rough_on_m_s"], m["rough_off_m_s"]))
            and sum(m["rough_on_m_s"]) / n >= ROUGH_SHARE_MIN * flat > 0)


def _senses_text(m: Measurement) -> str:
    n = len(m["steps_on_x_m"])
    flat = sum(m["flat_on_m_s"]) / n if n else 0.0

    def share(v: list[float]) -> str:
        return f"{sum(v) / n / flat:.2f}" if n and flat > 0 else "n/a"

    return (f"{n} seed(s), tripod at {m['rate_hz']:g} Hz, {m['duration_s']:g} s, senses {m['senses']}: steps:40 "
            f"x {_rng(m['steps_off_x_m'], '.2f')} m off, {_rng(m['steps_on_x_m'], '.2f')} m on "
            f"({m['steps_on_falls']} falls); rough:25 {_rng([100 * v for v in m['rough_off_m_s']], '.1f')} cm/s off "
            f"({share(m['rough_off_m_s'])} of flat), {_rng([100 * v for v in m['rough_on_m_s']], '.1f')} cm/s on "
            f"({share(m['rough_on_m_s'])} of flat, {m['rough_on_falls']} falls); flat with senses "
            f"{_rng([100 * v for v in m['flat_on_m_s']], '.1f')} cm/s")


CLAIMS: tuple[Claim, ...] = (
    Claim("fig2c-size", "Fig. 2C", "network",
          "Our SNN CPG controller utilized less than 10% of resources of a single Loihi core (64 compartments and "
          "68 connections).",
          f"exactly the paper's {PAPER_COMPARTMENTS} compartments; exactly its {PAPER_CONNECTIONS} connections besides "
          f"the {HANDOVERS} burst handovers this network adds ({doc('cpg')}); under {CORE_SHARE_MAX_PCT:g} % of one "
          f"core's {CORE_COMPARTMENTS} compartments",
          ("compartments", "connections", "handovers", "core_share_pct", "synapses"), _net_ok, _net_text,
          source="the paper, Sec. 2.4"),
    Claim("fig3-noise", "Fig. 3", "fig3",
          "it was only when the frequency increased to 40 Hz that CI started integrating the voltage of its child "
          "node, Inp, into its own.",
          f"for every seed: no burst and no AM crossing in the first {FIG3_ON_MS / 1000:g} s at 5 Hz; AM crosses after "
          f"the switch to 40 Hz and before the first burst; at least {FIG3_MIN_BURSTS} bursts at 40 Hz",
          ("seeds", "early_bursts", "am_crossing_ms", "first_burst_ms", "bursts_40hz"), _fig3_gated, _fig3_gated_text,
          source="the paper, Sec. 3.1"),
    Claim("fig3-size", "Fig. 3", "fig3",
          "By modifying the number of spikes from S that were necessary to make the IN compartment spike and reset "
          "CI, we obtained a bursting neuron with adjustable burst duration.",
          "every complete burst at 40 Hz has exactly N S spikes, for the set's N and for another N, over every seed",
          ("burst_spikes", "burst_sizes", "adjusted_spikes", "adjusted_sizes"), _fig3_size, _fig3_size_text,
          source="the paper, Sec. 2.1"),
    Claim("fig3-stop", "Fig. 3", "fig3",
          "A Bursting Neuron Responding Only to Meaningful Stimuli",
          f"for every seed: at least {FIG3_MIN_BURSTS} bursts at 40 Hz, and back at 5 Hz from {FIG3_OFF_MS / 1000:g} s "
          f"no burst ends after {FIG3_OVER_MS / 1000:g} s",
          ("seeds", "bursts_40hz", "late_bursts", "duration_s"),
          lambda m: bool(m["seeds"]) and min(m["bursts_40hz"]) >= FIG3_MIN_BURSTS and not any(m["late_bursts"]),
          _fig3_stop_text,
          source="the paper, Sec. 3.1 (title)"),
    Claim("fig4-alternate", "Fig. 4", "fig4",
          "two mutually inhibiting bursting neurons (BN_L and BN_R), which fired in an alternating fashion [...] the "
          "two triplets never moved simultaneously",
          "in every run (each rate x seed): BN_L's and BN_R's bursts never overlap and strictly take turns after "
          "each one's first burst, at least 3 each",
          ("runs", "alternation_failures"), lambda m: m["runs"] > 0 and not m["alternation_failures"],
          lambda m: (f"{m['runs'] - len(m['alternation_failures'])} of {m['runs']} runs ({len(m['rates_hz'])} rates x "
                     f"{len(m['seeds'])} seeds x {m['duration_s']:g} s)"),
          source="the paper, Sec. 2.3"),
    Claim("fig4-tibia", "Fig. 4", "fig4",
          "We designed the BN_Ti to have a bursting frequency that is double the frequency of the triplet cycle.",
          "in every run, every BN_T bursts exactly twice in each whole phase of its triplet's BN (phases ending "
          "within 250 ms of the run's end left out)",
          ("runs", "tibia_failures"), lambda m: m["runs"] > 0 and not m["tibia_failures"],
          lambda m: f"{m['runs'] - len(m['tibia_failures'])} of {m['runs']} runs",
          source="the paper, Sec. 2.3"),
    Claim("fig4-period", "Fig. 4", "fig4",
          "the period of the gait cycle was inversely proportional to the frequency of the sensory input.",
          f"the mean triplet cycle falls from each rate to the next (20-50 Hz), and period = a + b / rate fits it "
          f"with b > 0 and R^2 >= {FIG4_MIN_R2:g}",
          ("rates_hz", "period_ms", "fit"), _fig4_period, _fig4_period_text, source="the paper, Discussion"),
    Claim("fig5-noise", "Fig. 5", "fig4",
          "this baseline sensory activity was insufficient to depolarize the AM compartment of the BN_L and BN_R, "
          "and consequently, could not generate any robot motion.",
          "at 5 Hz, over every seed: no spike of BN_L's or BN_R's S compartment (they cannot burst unless AM "
          "crosses) and no motor-neuron spike; while the same network has a rhythm in every run at 20-50 Hz",
          ("noise_seeds", "noise_bn_spikes", "noise_motor_spikes", "runs", "rhythm_runs"),
          lambda m: (m["noise_seeds"] > 0 and m["noise_bn_spikes"] == 0 and m["noise_motor_spikes"] == 0
                     and m["runs"] > 0 and m["rhythm_runs"] == m["runs"]),
          lambda m: (f"{m['noise_seeds']} seeds x {m['noise_duration_s']:g} s at 5 Hz: {m['noise_bn_spikes']} "
                     f"half-centre spikes, {m['noise_motor_spikes']} motor-neuron spikes; a rhythm in "
                     f"{m['rhythm_runs']} of {m['runs']} runs at 20-50 Hz"),
          source="the paper, Sec. 3.3"),
    Claim("fig5-speed", "Fig. 5", "fig5",
          "This resulted in a smooth increase of the robot's average speed",
          f"for every seed the mean speed rises from the 20 to the 30 to the 45 Hz segment; at 5 Hz it stays under "
          f"{100 * STILL_M_S:g} cm/s",
          ("segments", "rising", "still_speed_max_m_s"),
          lambda m: bool(m["rising"]) and all(m["rising"]) and m["still_speed_max_m_s"] < STILL_M_S, _fig5_rise_text,
          source="the paper, Sec. 3.3"),
    Claim("fig5-support", "Fig. 5", "fig5",
          "To achieve a tripod gait, in which at least three of the robot's legs were always in contact with the "
          "ground for stability",
          f"in every walk: no 10 ms tick with fewer than three feet carrying load (> 0.1 N), no fall, and every "
          f"segment above 5 Hz walks (mean speed > {100 * STILL_M_S:g} cm/s)",
          ("walks", "unsupported_ticks", "falls", "slowest_walking_m_s"),
          lambda m: (m["walks"] > 0 and m["unsupported_ticks"] == 0 and m["falls"] == 0
                     and m["slowest_walking_m_s"] > STILL_M_S),
          lambda m: (f"{m['walks']} walks of {m['duration_s']:g} s: {m['unsupported_ticks']} of {m['ticks']} ticks "
                     f"with fewer than three loaded feet, {m['falls']} falls; slowest segment above 5 Hz "
                     f"{_cm(m['slowest_walking_m_s'])} cm/s"),
          source="the paper, Sec. 2.3"),
    Claim("energy", "Energy", "fig5",
          "Although we did not measure the power consumption of our network, [...] it reasonable to expect "
          "significant power efficiency.",
          "none: an estimate beside a measured figure, not a claim (the paper measured no power; an emulator "
          "cannot)",
          ("energy", "compartments", "fixed_share"), None, _energy_text, kind=ESTIMATE,
          source="the paper, Discussion"),
    Claim("fig6-speed", "Fig. 6", "fig6",
          "We tracked the robot's speed as a function of input frequency over the whole functional range of our "
          "CPG network.",
          f"mean speed rises with the rate: rank correlation >= {FIG6_MIN_RANK:g}, and 50 Hz faster than 20 Hz",
          ("rates_hz", "mean_m_s", "rank_correlation"),
          lambda m: m["rank_correlation"] >= FIG6_MIN_RANK and m["mean_m_s"][-1] > m["mean_m_s"][0], _fig6_text,
          source="the paper, Sec. 3.4"),
    Claim("fig6-falls", "Fig. 6", "fig6",
          "a Loihi-run CPG can be used to control a walking robot with robustness to sensory noise and varying speed "
          "profiles",
          f"no trial falls, at any rate, and every trial walks (mean speed > {100 * STILL_M_S:g} cm/s)",
          ("trials_total", "falls", "min_m_s"),
          lambda m: m["trials_total"] > 0 and m["falls"] == 0 and min(m["min_m_s"]) > STILL_M_S,
          lambda m: f"{m['trials_total']} trials of {m['duration_s']:g} s under Poisson input at 20-50 Hz: "
                    f"{m['falls']} falls; slowest trial {_cm(min(m['min_m_s']))} cm/s",
          source="the paper, abstract"),
    Claim("fig6-support", "Fig. 6", "fig6",
          "at least three of the robot's legs were always in contact with the ground",
          f"in every trial: no 10 ms tick with fewer than three feet carrying load (> 0.1 N), while walking (every "
          f"trial's mean speed > {100 * STILL_M_S:g} cm/s)",
          ("trials_total", "unsupported_ticks", "ticks", "min_m_s"),
          lambda m: m["trials_total"] > 0 and m["unsupported_ticks"] == 0 and min(m["min_m_s"]) > STILL_M_S,
          lambda m: (f"{m['unsupported_ticks']} of {m['ticks']} ticks ({m['trials_total']} trials) with fewer than "
                     "three loaded feet" + (f"; least loaded support foot down to {m['min_support_N']:.2f} N"
                                            if _finite(m.get("min_support_N")) else "")),
          source="the paper, Sec. 2.3"),
    Claim("fig7-rtf", "Fig. 7", "fig7",
          "When averaged over all the iterations, we obtained an RTF of 1.6, which is far above the minimum "
          "requirement of a real-time system",
          f"t_wc / mean t_exec >= {PAPER_RTF:g}, the paper's RTF (its formula, t_exec / t_wc, would put 1.6 below "
          "real time; only this reading is \"far above the minimum\"), over a paced run; and a lockstep run that "
          "finishes faster than real time (sim / wall > 1): no lockstep result fails",
          ("headroom", "texec_over_twc", "mean_ms", "lockstep_real_time_factor"), _fig7_ok, _fig7_text,
          source="the paper, Sec. 3.5"),
    # -- beyond the paper -------------------------------------------------------------------------------
    Claim("gaits", "Gaits", "gaits",
          "three gaits, tripod, tetrapod and wave, from one network under a rate-coded command (the paper's "
          "abstract says two gait patterns; its results show the tripod)",
          "in every walk: the gait recognised from the feet's contacts is the commanded one in every straight "
          "segment; no fall",
          ("segments_checked", "wrong_gaits", "falls"),
          lambda m: m["segments_checked"] > 0 and not m["wrong_gaits"] and m["falls"] == 0,
          lambda m: (f"{m['walks']} walk(s) at 35 Hz: {m['segments_checked'] - len(m['wrong_gaits'])} of "
                     f"{m['segments_checked']} segments recognised as commanded ({m['speeds']}); {m['falls']} falls"),
          table=BEYOND, source=f"astrocpg, {doc('gaits')}"),
    Claim("steering", "Steering", "gaits",
          "turn -1..1 turns the robot, positive counter-clockwise seen from above",
          f"turn = 0.6: yaw rate > {TURN_MIN_RAD_S:g} rad/s in every walk; straight: |yaw rate| < "
          f"{STRAIGHT_MAX_RAD_S:g} rad/s",
          ("yaw_turn", "yaw_straight"),
          lambda m: bool(m["yaw_turn"]) and min(m["yaw_turn"]) > TURN_MIN_RAD_S
          and max(m["yaw_straight"]) < STRAIGHT_MAX_RAD_S,
          lambda m: (f"turn = 0.6: yaw rate {_rng(m['yaw_turn'], '.3f')} rad/s; straight: |yaw rate| <= "
                     f"{max(m['yaw_straight']):.3f} rad/s"),
          table=BEYOND, source=f"astrocpg, {doc('gaits')}"),
    Claim("backward", "Backward", "gaits",
          "direction = backward walks the robot backward",
          f"mean speed below {100 * BACKWARD_MAX_M_S:g} cm/s (negative = backward) in every walk",
          ("backward_m_s",), lambda m: bool(m["backward_m_s"]) and max(m["backward_m_s"]) < BACKWARD_MAX_M_S,
          lambda m: f"direction = backward: mean speed {', '.join(_cm(v) for v in m['backward_m_s'])} cm/s",
          table=BEYOND, source=f"astrocpg, {doc('gaits')}"),
    Claim("approach", "Approach", "approach",
          "A large distance would be encoded as high input frequency and cause the robot to move fast towards its "
          "target; As the robot approaches the target, the speed decreases.",
          f"every target reached, no fall; in every run the drive falls from far to middle to near, the speed near "
          f"the target is under {NEAR_SPEED_SHARE:g} of the far speed, and the robot moves less than "
          f"{MOVED_AFTER_MAX_M:g} m after the last target",
          ("reached", "targets", "falls", "bands", "moved_after_m"), _approach_ok, _approach_text,
          table=BEYOND, source="the paper's outlook (Discussion), built here: astrocpg approach"),
    Claim("senses", "Senses", "senses",
          "SNN-based CPG controllers mostly operate in open-loop, which inhibits their ability to change their behavior in "
          "response to their environment",
          f"senses off against on, every seed, 20 s at 35 Hz: on steps:40 off stays at the first riser (x < "
          f"{STEPS_STUCK_M:g} m) and on passes two (x >= {STEPS_CLIMBED_M:g} m) without falling; on rough:25 on is "
          f"faster than off on every seed, without falling, at >= {ROUGH_SHARE_MIN:g} of its flat speed (means)",
          ("steps_off_x_m", "steps_on_x_m", "steps_on_falls", "rough_off_m_s", "rough_on_m_s", "rough_on_falls",
           "flat_on_m_s", "senses", "rate_hz", "duration_s"), _senses_ok, _senses_text,
          table=BEYOND, source=f"the paper's Introduction (the weakness it names), built here: {doc('senses')}"),
)

#: Part -> its claims, in report order.
BY_PART: dict[str, tuple[Claim, ...]] = {}
for _c in CLAIMS:
    BY_PART[_c.part] = BY_PART.get(_c.part, ()) + (_c,)
assert len({c.id for c in CLAIMS}) == len(CLAIMS), "claim ids are unique"


def judge(claim: Claim, part: Mapping[str, Any]) -> dict[str, Any]:
    """One row of claims.json from a part's report entry (its status and measurements).

    A part that did not run leaves its rows unchecked (``holds`` null, status "not run"); a
    part that failed, or a measurement the rule cannot read, fails the claim.
    """
    row: dict[str, Any] = {"id": claim.id, "figure": claim.figure, "table": claim.table, "kind": claim.kind,
                           "source": claim.source, "claim": claim.words, "rule": claim.rule,
                           "reads": {"part": claim.part, "keys": list(claim.reads)}, "values": None}
    status = part.get("status")
    if status == "not run":
        return {**row, "measured": f"not run: {part.get('reason') or ''}".strip(), "holds": None, "status": NOT_RUN}
    if status == "failed":
        return {**row, "measured": f"the part failed: {part.get('reason') or ''}".strip(),
                "holds": None if claim.check is None else False, "status": FAILS}
    m: Measurement = part.get("measurements") or {}
    row["values"] = {k: m.get(k) for k in claim.reads}
    try:
        text = claim.measured(m)
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as e:
        text = f"the measurement cannot be read ({type(e).__name__}: {e})"
        if claim.check is not None:
            return {**row, "measured": text, "holds": False, "status": FAILS}
    if claim.check is None:
        return {**row, "measured": text, "holds": None, "status": NOT_CHECKED}
    try:
        ok = bool(claim.check(m))
    except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as e:
        return {**row, "measured": f"{text} (the rule cannot read it: {type(e).__name__}: {e})", "holds": False,
                "status": FAILS}
    return {**row, "measured": text, "holds": ok, "status": HOLDS if ok else FAILS}


def judge_all(parts: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Every row of every part that was asked for, in the order of `CLAIMS`."""
    by_name = {p["name"]: p for p in parts}
    return [judge(c, by_name[c.part]) for c in CLAIMS if c.part in by_name]


def counts(rows: Sequence[Mapping[str, Any]], table: str) -> dict[str, int]:
    """How many claims of a table hold, fail, were not run; estimates are counted apart."""
    t = [r for r in rows if r["table"] == table]
    return {"claims": sum(1 for r in t if r["kind"] == CLAIM),
            "hold": sum(1 for r in t if r["status"] == HOLDS),
            "fail": sum(1 for r in t if r["status"] == FAILS and r["kind"] == CLAIM),
            "not_run": sum(1 for r in t if r["status"] == NOT_RUN and r["kind"] == CLAIM),
            "estimates": sum(1 for r in t if r["kind"] == ESTIMATE)}
