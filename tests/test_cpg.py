"""The neuronal-astrocytic CPG: noise rejection, Fig. 3, alternation, rate to rhythm,
the 64-compartment network, the parameter set, schedules, the controller and the CLI.

Behaviour tests run many seeds at once in the emulator's batch mode (one copy per
seed and rate) and fail naming the rates and seeds that misbehave.
"""

from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest
import tomli_w

from astrocpg.cli import main
from astrocpg.cpg import CpgParams, build_cpg, default_params, load_params
from astrocpg.cpg.analysis import Burst, alternates, any_overlap, bursts_within, find_bursts, fit_inverse
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.hexapod import LEGS, MOTOR_NEURONS, SENSORY, TRIPLETS
from astrocpg.cpg.params import params_from_dict
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.experiments.burst import FIG3_SCHEDULE, INPUT, run_schedule, single_bn_network
from astrocpg.cpg.analysis import cycle_period_ms
from astrocpg.errors import AstrocpgError
from astrocpg.loihi import Emulator, NetworkError

BN_NAMES = ("BN_L", "BN_R") + tuple(f"BN_T_{leg}" for leg in LEGS)
RHYTHM_RATES = (20, 25, 30, 35, 40, 45, 50)
RHYTHM_SEEDS = tuple(range(8))
RHYTHM_STEPS = 20_000  # 20 s
#: A phase whose burst ends this close to the end of the run may have lost BN_T bursts.
END_MARGIN_MS = 250


# --------------------------------------------------------------------------- noise
def test_noise_rejection_5hz_60s_128_seeds():
    """5 Hz sensory noise for 60 s: AM never flags, no BN spikes at all, no motor spikes.

    128 seeds: AM's margin is thin (its highest voltage reaches 0.87 of threshold over
    these runs, docs/cpg.md), so a change that lowers it shows here."""
    net, _ = build_cpg(rate_hz=5.0)
    seeds = list(range(100, 228))
    probes = ["BN_L.AM.flag", "BN_R.AM.flag"]
    emu = Emulator(net, batch=len(seeds), probes=probes, seeds={SENSORY: seeds})
    emu.run(60_000)
    d = emu.probe_data()
    for p in probes:
        bad = [s for s, row in zip(seeds, d[p]) if row.any()]
        assert not bad, f"{p} set at 5 Hz for seeds {bad}"
    for name in BN_NAMES:
        i = emu.index(f"{name}.S")
        bad = [s for s, n in zip(seeds, emu.total_counts[:, i]) if n]
        assert not bad, f"{name} spiked at 5 Hz for seeds {bad}"
    mot = [emu.index(m) for m in MOTOR_NEURONS]
    bad = [s for s, row in zip(seeds, emu.total_counts[:, mot]) if row.any()]
    assert not bad, f"motor neurons spiked at 5 Hz for seeds {bad}"


# --------------------------------------------------------------------------- Fig. 3
FIG3_SEEDS = tuple(range(128))
#: The documented Fig. 3 figures (README, docs/cpg.md), measured on FIG3_SEEDS: AM's crossing
#: 188-645 ms after the 40 Hz onset (median 412 ms); a burst start every 439 ms (median of the
#: intervals during the 40 Hz input). Stated tolerances: 50 ms on the range, 10 % on the medians.
DOC_AM_CROSSING_MS = (188.0, 645.0, 412.0)
DOC_BURST_INTERVAL_MS = 439.0
FIG3_RANGE_TOL_MS, FIG3_MEDIAN_TOL = 50.0, 0.10


def fig3_runs(seeds: tuple[int, ...]) -> dict[int, tuple[list[Burst], float | None]]:
    """One BN per seed under the Fig. 3 protocol, the 5 Hz tail run on to 8 s (to see
    whether a burst starts after 4.0 s): each seed's bursts and AM's first flag (ms)."""
    net, bn = single_bn_network(default_params(), 0)
    emu = Emulator(net, batch=len(seeds), probes=[f"{bn.S}.spikes", f"{bn.AM}.flag"],
                   seeds={INPUT: list(seeds)})
    assert run_schedule(emu, INPUT, RateSchedule.parse(FIG3_SCHEDULE + ",4:5"), 8.0) == 8000
    d = emu.probe_data()
    out = {}
    for k, s in enumerate(seeds):
        flag = np.nonzero(d[f"{bn.AM}.flag"][k])[0]
        out[s] = (find_bursts(d[f"{bn.S}.spikes"][k]), float(flag[0] + 1) if flag.size else None)
    return out


@pytest.fixture(scope="module")
def fig3() -> dict[int, tuple[list[Burst], float | None]]:
    return fig3_runs(FIG3_SEEDS)


def test_fig3_over_256_seeds_two_start_late():
    """README, docs/cpg.md: over 256 seeds, 2 start one more burst 0.54 and 0.60 s after the
    return to 5 Hz (stated tolerance: 2 seeds either way, and none later than 0.65 s)."""
    late = {s: [b.start_ms for b in bursts if b.start_ms > 4000] for s, (bursts, _) in fig3_runs(tuple(range(256))).items()}
    late = {s: v for s, v in late.items() if v}
    assert abs(len(late) - 2) <= 2 and all(t <= 4150 for v in late.values() for t in v), late


def test_cli_burst_fig3_as_documented(tmp_path):
    """The README's Fig. 3 row for `astrocpg burst` with its defaults (seed 0): AM crosses
    at 850 ms (0.35 s into the 40 Hz input), then 7 bursts of 92 spikes (stated tolerance: 1 ms)."""
    out = tmp_path / "fig3"
    assert main(["burst", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["seed"] == 0 and abs(s["am_crossing_ms"] - 850) <= 1, s["am_crossing_ms"]
    during = [b for b in s["bursts"] if 500 < b["start_ms"] <= 3500]
    assert len(during) == 7 and all(b["spikes"] == 92 for b in during[:-1]), during


def test_fig3_no_burst_before_05s_and_bursts_at_40hz(fig3):
    n = default_params().triplet_bn.burst_spikes
    bad = []
    for s, (bursts, am_ms) in fig3.items():
        during = [b for b in bursts if 500 < b.start_ms <= 3500]
        if any(b.start_ms <= 500 for b in bursts) or len(during) < 3 or am_ms is None or am_ms <= 500:
            bad.append((s, am_ms, [(b.start_ms, b.end_ms) for b in bursts]))
        elif any(b.spikes != n for b in during[:-1]) or am_ms >= during[0].start_ms:
            bad.append((s, am_ms, [(b.start_ms, b.spikes) for b in during]))
    assert not bad, f"(seed, AM crossing ms, bursts): {bad}"


def test_fig3_am_crossing_and_burst_interval_as_documented(fig3):
    onset = 500.0
    am = np.array([am_ms - onset for _, am_ms in fig3.values() if am_ms is not None])
    assert len(am) == len(FIG3_SEEDS)
    lo, hi, med = DOC_AM_CROSSING_MS
    assert lo - FIG3_RANGE_TOL_MS <= am.min() and am.max() <= hi + FIG3_RANGE_TOL_MS, (am.min(), am.max())
    assert abs(np.median(am) / med - 1) <= FIG3_MEDIAN_TOL, np.median(am)
    iv = [b.start_ms - a.start_ms for bursts, _ in fig3.values()
          for a, b in zip(bursts, bursts[1:]) if onset < a.start_ms and b.start_ms <= 3500]
    assert abs(np.median(iv) / DOC_BURST_INTERVAL_MS - 1) <= FIG3_MEDIAN_TOL, np.median(iv)


def test_fig3_no_burst_starts_later_than_05s_after_return_to_5hz(fig3):
    late = {s: [b.start_ms for b in bursts if b.start_ms > 4000] for s, (bursts, _) in fig3.items()}
    late = {s: v for s, v in late.items() if v}
    assert not late, f"bursts starting after 4.0 s (seed: start ms): {late}"


def test_fig3_bursting_stops_within_1s_after_return_to_5hz(fig3):
    """A bound with margin for seeds beyond these (over 256 seeds, 2 start one more burst 0.54
    and 0.60 s after the return): at most one burst starts after 4.0 s and none after 4.5 s,
    nothing at all after 5 s."""
    for s, (bursts, _) in fig3.items():
        late = [b.start_ms for b in bursts if b.start_ms > 4000]
        assert len(late) <= 1 and all(t <= 4500 for t in late), (s, late)
        assert all(b.end_ms <= 5000 for b in bursts), (s, bursts[-1])


# --------------------------------------------------------------------------- rhythms
@pytest.fixture(scope="module")
def rhythms() -> dict[tuple[int, int], dict[str, list[Burst]]]:
    """Every (rate, seed) of RHYTHM_RATES x RHYTHM_SEEDS for 20 s, in one batch: bursts
    of the 8 BNs, and of each triplet's tibia flexors (F_T of its three legs, merged)."""
    net, _ = build_cpg()
    pairs = [(r, s) for r in RHYTHM_RATES for s in RHYTHM_SEEDS]
    probes = [f"{n}.S.spikes" for n in BN_NAMES] + [f"F_T_{leg}.spikes" for leg in LEGS]
    emu = Emulator(net, batch=len(pairs), probes=probes,
                   rates={SENSORY: [float(r) for r, _ in pairs]}, seeds={SENSORY: [s for _, s in pairs]})
    emu.run(RHYTHM_STEPS)
    d = emu.probe_data()
    out = {}
    for k, key in enumerate(pairs):
        b = {n: find_bursts(d[f"{n}.S.spikes"][k]) for n in BN_NAMES}
        for bn, legs in TRIPLETS.items():
            merged = np.maximum.reduce([d[f"F_T_{leg}.spikes"][k] for leg in legs])
            b[f"F_T_{bn}"] = find_bursts(merged, min_spikes=1)
        out[key] = b
    return out


def _failing(rhythms, rate, check):
    return [(s, why) for s in RHYTHM_SEEDS if (why := check(rhythms[(rate, s)]))]


def _half_centres(skip: int):
    def check(b):
        L, R = b["BN_L"][skip:], b["BN_R"][skip:]
        if len(L) < 3 or len(R) < 3:
            return f"too few bursts: {len(L)} BN_L, {len(R)} BN_R"
        ov = [(x.start_ms, x.end_ms, y.start_ms, y.end_ms) for x in L for y in R if x.overlaps(y)]
        if ov:
            return f"BN_L/BN_R overlap (L start, L end, R start, R end) ms: {ov[:3]}"
        if not alternates(L, R):
            return "BN_L and BN_R do not take turns"
        return None
    return check


@pytest.mark.parametrize("rate", RHYTHM_RATES)
def test_half_centres_never_overlap_and_alternate(rhythms, rate):
    bad = _failing(rhythms, rate, _half_centres(skip=0))
    assert not bad, f"{rate} Hz, (seed, failure): {bad}"


@pytest.mark.parametrize("rate", RHYTHM_RATES)
def test_half_centres_alternate_after_startup(rhythms, rate):
    """Without each half-centre's first burst: never overlapping, strictly taking turns."""
    bad = _failing(rhythms, rate, _half_centres(skip=1))
    assert not bad, f"{rate} Hz, (seed, failure): {bad}"


@pytest.mark.parametrize("rate", RHYTHM_RATES)
def test_tibia_bns_burst_twice_per_own_triplet_phase(rhythms, rate):
    """Each BN_T: exactly two bursts in each of its triplet's phases (the first phase and
    phases cut by the end of the run excluded), and none outside its triplet's phases."""
    def check(b):
        for bn, legs in TRIPLETS.items():
            phases = b[bn]
            if len(phases) < 3:
                return f"{bn}: only {len(phases)} phases"
            whole = [ph for ph in phases[1:] if ph.end_ms + END_MARGIN_MS < RHYTHM_STEPS]
            for leg in legs:
                tb = b[f"BN_T_{leg}"]
                counts = [bursts_within(ph, tb) for ph in whole]
                if any(c != 2 for c in counts):
                    return f"BN_T_{leg} bursts per {bn} phase: {counts}"
                stray = [x.start_ms for x in tb if not any(ph.start_ms <= x.start_ms <= ph.end_ms for ph in phases)]
                if stray:
                    return f"BN_T_{leg} bursts outside {bn}'s phases at {stray[:5]} ms"
        return None
    bad = _failing(rhythms, rate, check)
    assert not bad, f"{rate} Hz, (seed, failure): {bad}"


@pytest.mark.parametrize("rate", RHYTHM_RATES)
def test_tibia_flexors_of_the_two_triplets_never_overlap(rhythms, rate):
    def check(b):
        L, R = b["F_T_BN_L"], b["F_T_BN_R"]
        if not L or not R:
            return f"no tibia flexor bursts ({len(L)} left, {len(R)} right triplet)"
        if any_overlap(L, R):
            return f"overlap: {[(x.start_ms, y.start_ms) for x in L for y in R if x.overlaps(y)][:3]}"
        return None
    bad = _failing(rhythms, rate, check)
    assert not bad, f"{rate} Hz, (seed, failure): {bad}"


def rhythm_table(rhythms) -> tuple[list[float], tuple[float, float, float]]:
    """Mean triplet-cycle period (ms) per rate over the seeds, and the fit a + b / rate."""
    periods = []
    for r in RHYTHM_RATES:
        per = [cycle_period_ms(rhythms[(r, s)]["BN_L"], rhythms[(r, s)]["BN_R"]) for s in RHYTHM_SEEDS]
        assert all(x is not None for x in per), f"{r} Hz: no rhythm for seeds {[s for s, x in zip(RHYTHM_SEEDS, per) if x is None]}"
        periods.append(float(np.mean(per)))
    return periods, fit_inverse(np.array(RHYTHM_RATES, float), np.array(periods))


#: The documented rhythm (README "rate to rhythm", docs/cpg.md "Measured rhythms"): mean period
#: per rate (ms) and the fit period = a + b / rate, R^2. Stated tolerances: 2 % on each period,
#: 20 ms on a, 3 % on b, 0.003 on R^2.
DOC_PERIOD_MS = {20: 913, 25: 780, 30: 707, 35: 667, 40: 631, 45: 597, 50: 573}
DOC_FIT = (350.0, 11_051.0, 0.995)
PERIOD_TOL, A_TOL_MS, B_TOL, R2_TOL = 0.02, 20.0, 0.03, 0.003


def test_rate_to_rhythm_monotonic_and_inverse(rhythms):
    """20..50 Hz in 5 Hz steps: the triplet-cycle frequency rises monotonically, each mean
    period is the documented one and the fit a + b / rate has the documented a, b and R^2."""
    periods, (a, b, r2) = rhythm_table(rhythms)
    freqs = [1000.0 / p for p in periods]
    table = ", ".join(f"{r} Hz: {p:.0f} ms" for r, p in zip(RHYTHM_RATES, periods))
    fit = f"period = {a:.0f} + {b:.0f}/rate, R^2 = {r2:.3f} ({table})"
    assert all(f2 > f1 for f1, f2 in zip(freqs, freqs[1:])), f"not monotonic: {table}"
    for r, p in zip(RHYTHM_RATES, periods):
        assert abs(p / DOC_PERIOD_MS[r] - 1) <= PERIOD_TOL, f"{r} Hz: {p:.0f} ms, documented {DOC_PERIOD_MS[r]}: {table}"
    a_doc, b_doc, r2_doc = DOC_FIT
    assert abs(a - a_doc) <= A_TOL_MS and abs(b / b_doc - 1) <= B_TOL, f"{fit}; documented {a_doc:.0f} + {b_doc:.0f}/rate"
    assert abs(r2 - r2_doc) <= R2_TOL, f"{fit}; documented R^2 = {r2_doc}"


#: docs/cpg.md, "The edge of the astrocyte's gate": seeds 0..7 x 60 s. The share of cycles
#: longer than 2 s per rate (stated tolerance: 3 points at 20 Hz, 1 point at 25 Hz, none from
#: 30 Hz), the mean cycle at 20 Hz (1.28 s, within 5 %) and AM's share of time above its
#: threshold at 20 Hz (0.67 on average, within 0.05).
DOC_LONG_SHARE = {20: (0.153, 0.03), 25: (0.008, 0.01), 30: (0.0, 0.0)}
DOC_MEAN_CYCLE_20HZ_MS, DOC_AM_ON_20HZ = 1282.0, 0.67


def test_20hz_edge_of_the_gate_as_documented():
    net, _ = build_cpg()
    pairs = [(r, s) for r in DOC_LONG_SHARE for s in range(8)]
    emu = Emulator(net, batch=len(pairs), probes=["BN_L.S.spikes", "BN_R.S.spikes", "BN_L.AM.flag"],
                   rates={SENSORY: [float(r) for r, _ in pairs]}, seeds={SENSORY: [s for _, s in pairs]})
    emu.run(60_000)
    d = emu.probe_data()
    for rate, (doc, tol) in DOC_LONG_SHARE.items():
        iv, am = [], []
        for k, (r, _) in enumerate(pairs):
            if r == rate:
                for bn in ("BN_L", "BN_R"):
                    starts = [b.start_ms for b in find_bursts(d[f"{bn}.S.spikes"][k])][1:]
                    iv += list(np.diff(starts).astype(float))
                am.append(float(d["BN_L.AM.flag"][k].mean()))
        share = float(np.mean(np.array(iv) > 2000))
        assert abs(share - doc) <= tol, f"{rate} Hz: {100 * share:.1f} % of cycles over 2 s, documented {100 * doc:.1f} %"
        if rate == 20:
            assert abs(np.mean(iv) / DOC_MEAN_CYCLE_20HZ_MS - 1) <= 0.05, np.mean(iv)
            assert abs(np.mean(am) - DOC_AM_ON_20HZ) <= 0.05, am


#: docs/cpg.md: without the two handover connections 29 of 32 runs (20, 30, 40, 50 Hz x seeds
#: 0..7, 20 s) fail to take turns after start-up (stated tolerance: 3 runs).
DOC_NO_HANDOVER_FAILS, NO_HANDOVER_TOL = 29, 3


def test_without_handover_the_half_centres_do_not_take_turns():
    net, _ = build_cpg(default_params().replace({"network.w_handover": 0}))
    pairs = [(r, s) for r in (20, 30, 40, 50) for s in range(8)]
    emu = Emulator(net, batch=len(pairs), probes=["BN_L.S.spikes", "BN_R.S.spikes"],
                   rates={SENSORY: [float(r) for r, _ in pairs]}, seeds={SENSORY: [s for _, s in pairs]})
    emu.run(RHYTHM_STEPS)
    d = emu.probe_data()
    check = _half_centres(skip=1)
    fails = sum(bool(check({bn: find_bursts(d[f"{bn}.S.spikes"][k]) for bn in ("BN_L", "BN_R")}))
                for k in range(len(pairs)))
    assert abs(fails - DOC_NO_HANDOVER_FAILS) <= NO_HANDOVER_TOL, f"{fails} of {len(pairs)} fail without the handover"


# --------------------------------------------------------------------------- network
def test_network_has_64_compartments_and_70_connections():
    net, conns = build_cpg()
    assert len(net.compartments) == 64
    assert len([c for c in net.compartments if c.startswith("BN")]) == 40
    assert all(m in net.compartments for m in MOTOR_NEURONS) and len(set(MOTOR_NEURONS)) == 24
    assert len(conns) == 70
    roles = [c.role for c in conns]
    assert roles.count("burst handover") == 2 and roles.count("mutual inhibition") == 2
    assert roles.count("sensory input") == 2 and roles.count("triplet pacing") == 6
    assert sum(c.synapses for c in conns) == len(net.synapses) == sum(len(s.post) for s in net.synapses)
    assert all(c.sign in "+-" for c in conns)
    # every motor neuron has at least one input connection
    posts = {c.post for c in conns}
    assert set(MOTOR_NEURONS) <= posts


# --------------------------------------------------------------------------- parameters
def test_params_round_trip(tmp_path):
    p = default_params()
    f = tmp_path / "p.toml"
    p.dump(f)
    q = load_params(f)
    assert isinstance(q, CpgParams) and q.to_dict() == p.to_dict()
    q.dump(tmp_path / "q.toml")
    assert (tmp_path / "q.toml").read_text() == f.read_text()


def _dict():
    return default_params().to_dict()


def test_params_unknown_name_is_named(tmp_path):
    d = _dict()
    d["triplet_bn"]["burst_spikez"] = 3
    with pytest.raises(AstrocpgError, match=r"triplet_bn\.burst_spikez"):
        params_from_dict(d)
    f = tmp_path / "bad.toml"
    f.write_text(tomli_w.dumps(d))
    with pytest.raises(AstrocpgError, match=r"triplet_bn\.burst_spikez"):
        load_params(f)
    with pytest.raises(AstrocpgError, match=r"motor\.nope"):
        default_params().replace({"motor.nope": 1})


def test_params_missing_one_is_named():
    d = _dict()
    del d["motor"]["tonic_bias_mant"]
    with pytest.raises(AstrocpgError, match=r"motor\.tonic_bias_mant"):
        params_from_dict(d)
    d = _dict()
    del d["network"]
    with pytest.raises(AstrocpgError, match=r"network"):
        params_from_dict(d)


def test_params_out_of_range_register():
    d = _dict()
    d["triplet_bn"]["am"]["decay_u"] = 5000
    with pytest.raises(AstrocpgError, match="decay_u"):
        params_from_dict(d)
    d = _dict()
    d["tibia_bn"]["ci"]["vth"] = 5
    with pytest.raises(AstrocpgError, match="vth"):
        params_from_dict(d)
    with pytest.raises(AstrocpgError, match="burst_spikes"):
        default_params().replace({"triplet_bn.burst_spikes": 0})


def test_default_params_file_is_the_documented_one():
    import re
    from pathlib import Path

    from astrocpg.cpg.params import DEFAULT_VERSION, SETS_DIR
    doc = (Path(__file__).resolve().parents[1] / "docs" / "parameters.md").read_text()
    documented = re.search(r"the default is `([^`]+)`", doc)
    assert documented, "docs/parameters.md names no default set"
    raw = tomllib.loads((SETS_DIR / f"{DEFAULT_VERSION}.toml").read_text())
    # the documented name, the file's own version key and the loaded set agree
    assert documented.group(1) == DEFAULT_VERSION == raw["version"] == default_params().version


# --------------------------------------------------------------------------- schedules
@pytest.mark.parametrize("text, match", [
    ("0:-5", "rate"),
    ("0:nan", "rate"),
    ("0:5,0.5:inf", "rate"),
    ("0:5,1:10,1:20", "increase"),
    ("0:5,2:10,1:20", "increase"),
    ("1:5", "start at 0"),
    ("abc", "t:rate"),
    ("0:5,1", "t:rate"),
    ("0:5:3", "t:rate"),
    ("0:x", "non-number"),
    ("", "t:rate"),
])
def test_schedule_errors(text, match):
    with pytest.raises(AstrocpgError, match=match):
        RateSchedule.parse(text)


@pytest.mark.parametrize("text", ["0:-5", "", "1:5", "0:x", "0:5,1:10,1:20"])
def test_a_schedule_error_names_the_option_and_the_whole_text(text, tmp_path, capsys):
    """`--schedule = '<text>' ...`: the flag and the value, in one line, exit 2, nothing written."""
    from astrocpg.cli import main

    with pytest.raises(AstrocpgError) as e:
        RateSchedule.parse(text)
    assert e.value.param == "schedule" and e.value.value == text
    out = tmp_path / "never"
    assert main(["walk", "--schedule", text, "--duration", "1", "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--schedule = {text!r} " in lines[0], lines
    assert not out.exists()


def test_schedule_parse_and_segments():
    s = RateSchedule.parse(FIG3_SCHEDULE)
    assert s.segments(4.0) == [(0.0, 0.5, 5.0), (0.5, 3.5, 40.0), (3.5, 4.0, 5.0)]
    assert s.rate_at(0.49) == 5 and s.rate_at(0.5) == 40 and s.rate_at(3.7) == 5


# --------------------------------------------------------------------------- controller
@pytest.mark.parametrize("rate", [math.nan, -1.0, math.inf, 1001.0])
def test_controller_rejects_bad_rate(rate):
    c = CpgController(seed=1)
    with pytest.raises(AstrocpgError, match="rate"):
        c.tick(rate)
    assert c.ticks == 0


def test_controller_ticks():
    c = CpgController(seed=1)
    outs = [c.tick(40.0) for _ in range(150)]
    assert c.ticks == 150 and c.emulator.t == 150 * c.t_epoch
    assert outs[-1].targets.shape == (12,) and outs[-1].counts.shape == (24,)
    assert sum(o.counts.sum() for o in outs) > 0


# --------------------------------------------------------------------------- CLI
def test_cli_network_summary(capsys):
    assert main(["network", "--summary"]) == 0
    out = capsys.readouterr().out
    assert "compartments: 64" in out and "connections: 70 (paper: 68" in out
    assert "compartment-level synapses: 78" in out
    assert "BN_L.IN" in out and "burst handover" in out
    assert len([ln for ln in out.splitlines() if ln[:3].strip().isdigit()]) == 70


def test_cli_network_params(tmp_path, capsys):
    f = tmp_path / "p.toml"
    default_params().dump(f)
    assert main(["network", "--params", str(f)]) == 0
    d = _dict()
    d["input"]["w_imp"] = 1
    f.write_text(tomli_w.dumps(d))
    assert main(["network", "--params", str(f)]) == 2
    assert "input.w_imp" in capsys.readouterr().err


def test_cli_burst_writes_files(tmp_path):
    out = tmp_path / "b"
    assert main(["burst", "--seed", "3", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert (out / "fig3.png").stat().st_size > 10_000
    assert s["seed"] == 3 and s["schedule"] == "0:5,0.5:40,3.5:5"
    assert s["bursts"] and all(set(b) >= {"start_ms", "end_ms", "spikes"} for b in s["bursts"])
    assert s["am_crossing_ms"] is not None and s["am_crossing_ms"] > 500
    assert s["am_crossing_ms"] < s["bursts"][0]["start_ms"]


def test_cli_gait_writes_files(tmp_path):
    out = tmp_path / "g"
    assert main(["gait", "--rate", "35", "--seed", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert (out / "raster.png").stat().st_size > 10_000
    assert s["duration_s"] >= 2.0 and s["rate_hz"] == 35
    # docs/cpg.md: 667 ms at 35 Hz (mean of seeds 0..7, 20 s runs); a single 3 s run of one
    # seed lies within 20 % of it (seeds 0..3 give 576-716 ms).
    assert s["cycle_period_ms"] is not None and abs(s["cycle_period_ms"] - 667) <= 0.2 * 667
    assert s["bn_l_bursts"] and s["bn_r_bursts"] and s["motor_spikes"] > 0
    assert set(s["bn_t_bursts"]) == set(LEGS)
    assert s["motor_spikes"] == sum(s["motor_spikes_per_neuron"].values())


def test_cli_gait_fig4_as_documented(tmp_path):
    """The README's Fig. 4 row, `astrocpg gait --rate 40` with its defaults (seed 0, 3 s): the
    half-centres alternate, every BN_T bursts twice per phase of its triplet, and the triplet
    cycle is the documented 646 ms (stated tolerance 1 ms: one step either way)."""
    out = tmp_path / "fig4"
    assert main(["gait", "--rate", "40", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["seed"] == 0 and s["duration_s"] == 3.0
    assert s["cycle_period_ms"] is not None and abs(s["cycle_period_ms"] - 646) <= 1, s["cycle_period_ms"]
    phases = sorted([(a, b, "BN_L") for a, b in s["bn_l_bursts"]] + [(a, b, "BN_R") for a, b in s["bn_r_bursts"]])
    names = [p[2] for p in phases]
    assert len(names) >= 4 and all(x != y for x, y in zip(names, names[1:])), phases  # strict turns
    assert all(b1 < a2 for (_, b1, _), (a2, _, _) in zip(phases, phases[1:])), phases  # no overlap
    for bn, legs in TRIPLETS.items():
        own = [(a, b) for a, b, who in phases if who == bn and b + END_MARGIN_MS < 3000]
        for leg in legs:
            tb = s["bn_t_bursts"][leg]
            counts = [sum(a <= x0 <= b for x0, _ in tb) for a, b in own[1:]]
            assert counts and all(c == 2 for c in counts), (leg, counts)


def test_cli_gait_silent_at_5hz(tmp_path):
    out = tmp_path / "g5"
    assert main(["gait", "--rate", "5", "--duration", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["cycle_period_ms"] is None and s["bn_l_bursts"] == [] and s["motor_spikes"] == 0


@pytest.mark.parametrize("argv, needle", [
    (["gait", "--rate", "-5"], "--rate = -5.0"),
    (["gait", "--rate", "nan"], "--rate = nan"),
    (["gait", "--rate", "2000"], "--rate = 2000.0"),
    (["gait", "--rate", "30", "--duration", "0"], "--duration = 0.0"),
    (["gait", "--rate", "30", "--duration", "inf"], "--duration = inf"),
    (["gait", "--rate", "30", "--seed", "-1"], "--seed = -1"),
    (["burst", "--seed", "-2"], "--seed = -2"),
    (["burst", "--params", "no-such-file.toml"], "no-such-file.toml"),
    (["gait", "--rate", "30", "--params", "no-such-file.toml"], "no-such-file.toml"),
])
def test_cli_bad_input_exit_2_before_any_work(tmp_path, capsys, argv, needle):
    out = tmp_path / "never"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"astrocpg {argv[0]}: error:" in err and needle in err, err
    assert not out.exists()


def test_cli_unwritable_out(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["gait", "--rate", "30", "--out", str(f / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


def test_network_summary_counts_what_a_set_builds() -> None:
    """`astrocpg network` says what a set changes: the stance pacer's set leaves out the six
    BN_T -> opposite E_C connections and runs SG, SP_L and SP_R beside the CPG."""
    from astrocpg.experiments.network_summary import summary_text

    text = summary_text(load_params("astrocpg-cpg-1.2-stroke-fast"))
    assert "connections: 64 (paper: 68; with the 2 BN_L/BN_R burst handovers 70; this set leaves out 6" in text
    assert "compartments: 64 (the controller runs 67: this set adds 3 beside the CPG" in text
    assert "the 2 extra" not in text
