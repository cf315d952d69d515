"""Faults injected on purpose: the walk keeps going, or says it fell.

Targets (docs/reliability.md): one stuck coxa or one silenced motor neuron: no fall on
10 of 10 seeds and the documented share of the fault-free speed (the table's slowest:
74 % for a stuck coxa, 48 % for a silenced tibia extensor, 67 % for a tibia flexor,
within 4 points); a 1 s dropout of the sensory
input: the robot stops (astrocyte off) and walks again within 2 s of the input's
return; never a NaN, never a crash; a fall is reported.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from astrocpg.anatomy import LEGS
from astrocpg.cli import main
from astrocpg.cpg.controller import CpgController
from astrocpg.cpg.schedule import RateSchedule
from astrocpg.errors import AstrocpgError
from astrocpg.experiments.faults import SETTLE_S, dropout_recovery, segment_metrics
from astrocpg.faults import FaultSchedule, parse_fault
from astrocpg.loihi.faults import is_silenced, silence, spiking_compartments
from astrocpg.loop import WalkLog, run_walk

RATE = 30.0
T_FAULT = 3.0
DURATION = 13.0
SEEDS = range(1, 11)


def walk(specs: list[str], seed: int, duration: float = DURATION) -> tuple[WalkLog, FaultSchedule]:
    fs = FaultSchedule(specs)
    return run_walk(RateSchedule.constant(RATE), duration, seed=seed, faults=fs), fs


def steady_speed(log: WalkLog) -> float:
    return segment_metrics(log, T_FAULT + SETTLE_S, log.duration_s)["speed_m_s"]


def all_finite(log: WalkLog) -> bool:
    return all(np.isfinite(a).all() for a in (log.position, log.heading_rad, log.targets, log.joint_positions,
                                               log.foot_forces, log.qpos))


@pytest.fixture(scope="module")
def fault_free() -> dict[int, float]:
    return {s: steady_speed(walk([], s)[0]) for s in SEEDS}


# The worst legs of the table in docs/reliability.md, with its slowest share of the fault-free
# speed for their class (25 s walks, fault at 5 s, seeds 1-10): a middle coxa stuck (74 %, the
# most drift of the coxas), a middle tibia extensor silenced (the slowest motor neuron fault,
# 48 %), a middle tibia flexor silenced (the most drift, 67 %).
DOC_MIN_SHARE = {f"{T_FAULT:g}:stuck:LM_coxa": 0.74, f"{T_FAULT:g}:silence:E_T_LM": 0.48,
                 f"{T_FAULT:g}:silence:F_T_RM": 0.67}
#: Stated tolerance, in shares: these walks are 13 s with the fault at 3 s, the table's 25 s
#: (measured here, seeds 1-10: 0.743-0.762, 0.481-0.528, 0.668-0.710).
SHARE_TOL = 0.04


@pytest.mark.parametrize("spec", list(DOC_MIN_SHARE))
def test_one_stuck_coxa_or_one_silenced_motor_neuron_walks_on(spec: str, fault_free: dict[int, float]) -> None:
    shares = []
    for seed in SEEDS:
        log, fs = walk([spec], seed)
        assert [str(f) for _, f in fs.applied] == [spec]
        assert not log.fell, f"{spec}: fell on seed {seed}"
        assert all_finite(log)
        shares.append(steady_speed(log) / fault_free[seed])
    doc = DOC_MIN_SHARE[spec]
    assert min(shares) >= doc - SHARE_TOL, \
        f"{spec}: speed down to {100 * min(shares):.1f} % of fault-free, documented {100 * doc:.0f} % - {100 * SHARE_TOL:.0f}"
    # and no better than documented either (the same fault on the same legs): the slowest seed
    # lies within the tolerance of the table's slowest
    assert min(shares) <= doc + SHARE_TOL, f"{spec}: slowest {100 * min(shares):.1f} %, documented {100 * doc:.0f} %"


def test_a_one_second_dropout_stops_the_robot_and_it_walks_again_within_2s() -> None:
    for seed in range(1, 6):
        log, fs = walk(["6:dropout:sensory:1"], seed, duration=12.0)
        before = segment_metrics(log, SETTLE_S, 6.0)["progress_x_m_s"]
        d = dropout_recovery(log, fs.faults[0], fs.astrocyte_on, before)
        assert d["astrocyte_off_after_s"] is not None and d["astrocyte_off_after_s"] < 1.0, d
        assert d["stopped"], f"seed {seed}: did not stop: {d}"
        assert d["walking_again_after_return_s"] is not None and d["walking_again_after_return_s"] < 2.0, d
        t = log.time_s
        # no motor spike once the astrocyte is off and the last burst has ended, until the input is back
        quiet = (t > 6.0 + d["astrocyte_off_after_s"] + 0.3) & (t <= 7.0)
        assert log.counts[quiet].sum() == 0
        assert fs.astrocyte_on[(t > 7.0 + d["astrocyte_on_again_after_return_s"])].mean() > 0.8


def test_a_fall_is_reported_and_the_loop_keeps_going(tmp_path) -> None:
    specs = [f"2:limp:{leg}_tibia" for leg in ("LF", "LM", "LH", "RF", "RM", "RH")]
    out = tmp_path / "fall"
    args = ["walk", "--schedule", "0:30", "--duration", "6", "--no-progress", "--out", str(out)]
    for s in specs:
        args += ["--fault", s]
    assert main(args) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["fell"] is True
    assert [f["spec"] for f in s["faults"]] == specs
    before, after = s["fault_segments"]
    assert (before["t0_s"], before["t1_s"], after["t0_s"], after["t1_s"]) == (0.0, 2.0, 2.0, 6.0)
    assert before["fell"] is False and before["faults_acting"] == []
    assert after["fell"] is True and after["first_fall_s"] > 2.0 and after["faults_acting"] == specs
    assert before["finite"] and after["finite"]
    rows = (out / "ticks.csv").read_text().splitlines()
    assert len(rows) == 1 + 600 and "nan" not in (out / "ticks.csv").read_text().lower()


def test_summary_lists_faults_and_segments(tmp_path) -> None:
    out = tmp_path / "w"
    assert main(["walk", "--schedule", "0:30", "--duration", "5", "--no-progress", "--out", str(out),
                 "--fault", "3:noise:sensory:10", "--fault", "1:dropout:sensory:0.5"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert [f["spec"] for f in s["faults"]] == ["1:dropout:sensory:0.5", "3:noise:sensory:10"]
    assert [(g["t0_s"], g["t1_s"]) for g in s["fault_segments"]] == [(0, 1), (1, 1.5), (1.5, 3), (3, 5)]
    assert s["fault_segments"][1]["faults_acting"] == ["1:dropout:sensory:0.5"]
    assert s["fault_segments"][3]["faults_acting"] == ["3:noise:sensory:10"]
    ticks = (out / "ticks.csv").read_text().splitlines()[1:]
    rates = [float(r.split(",")[1]) for r in ticks]
    assert rates[50] == 30 and rates[120] == 0 and rates[200] == 30 and rates[400] == 40
    assert len(s["dropouts"]) == 1


def test_silence_acts_on_the_live_emulator_only() -> None:
    ctl = CpgController(None, seed=1)
    emu = ctl.emulator
    shared = emu.net.cparams
    before = shared.copy()
    assert "F_C_LF" in spiking_compartments(emu) and "BN_L.CI" not in spiking_compartments(emu)
    for _ in range(300):
        ctl.step_counts(40.0)
    silence(emu, "BN_T_LF.S")
    silence(emu, "F_T_RM")
    assert is_silenced(emu, "F_T_RM") and not is_silenced(emu, "F_T_LF")
    assert np.array_equal(shared, before), "the compiled network it started from is not modified"
    i, j = emu.index("BN_T_LF.S"), emu.index("F_T_RM")
    c0 = emu.total_counts[0, [i, j]].copy()
    for _ in range(300):
        ctl.step_counts(40.0)
    assert (emu.total_counts[0, [i, j]] == c0).all(), "a silenced compartment never spikes again"
    assert emu.total_counts[0, emu.index("F_T_LM")] > 0
    with pytest.raises(AstrocpgError, match="BN_L.CI"):
        silence(emu, "BN_L.CI")
    with pytest.raises(AstrocpgError, match="ghost"):
        silence(emu, "ghost")


@pytest.mark.parametrize("spec, words", [
    ("2:stuck:LF_cox", ["LF_cox", "joint"]),
    ("2:melt:LF_coxa", ["melt", "silence"]),
    ("2:dropout:sensory", ["needs a value"]),
    ("2:dropout:sensory:-1", ["positive"]),
    ("2:noise:sensory:inf", ["finite"]),
    ("2:noise:sensory:5000", ["1000"]),
    ("2:stuck:LF_coxa:3", ["takes none"]),
    ("-1:limp:LF_coxa", ["-1"]),
    ("nan:limp:LF_coxa", ["nan"]),
    ("2:dropout:motor:1", ["sensory"]),
    ("2:stuck", ["T:KIND:TARGET"]),
])
def test_bad_fault_specs(spec: str, words: list[str]) -> None:
    with pytest.raises(AstrocpgError) as e:
        parse_fault(spec)
    assert e.value.param == "fault" and all(w in str(e.value) for w in words), str(e.value)


@pytest.mark.parametrize("fault, needle", [
    ("2:stuck:LF_cox", "LF_cox"),
    ("9:stuck:LF_coxa", "after the end"),
    ("2:silence:F_C_XX", "F_C_XX"),
    ("2:silence:BN_L.CI", "pass compartment"),
    ("2:dropout:sensory", "needs a value"),
])
def test_walk_rejects_a_bad_fault_before_any_output(tmp_path, capsys, fault: str, needle: str) -> None:
    out = tmp_path / "never"
    rc = main(["walk", "--schedule", "0:30", "--duration", "4", "--no-progress", "--out", str(out),
               "--fault", fault])
    err = capsys.readouterr().err
    assert rc == 2 and needle in err and "--fault" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


@pytest.mark.parametrize("commands", [None, "0:rate=30"])
def test_a_silence_target_of_no_compartment_is_refused_with_whole_names_and_no_progress_bar(
        tmp_path, capsys, commands) -> None:
    """The refusal names compartments like the target whole (those that extend it first, at most
    8, then '...'), and it is the only thing on stderr: the progress bar starts after the check."""
    out = tmp_path / "never"
    drive = ["--commands", commands] if commands else ["--schedule", "0:30"]
    rc = main(["walk", *drive, "--duration", "4", "--out", str(out), "--fault", "2:silence:BN_L"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "\r" not in err and "tick" not in err, repr(err)
    assert err.startswith("astrocpg walk: error: --fault = '2:silence:BN_L' has target 'BN_L'"), err
    hint = err.split("(spiking ones like it: ")[1].rstrip().removesuffix(")")
    names = hint.split(", ")
    assert names[:2] == ["BN_L.S", "BN_L.IN"] and names[-1] == "..." and len(names) == 9, hint
    assert not out.exists()


def test_the_same_servo_or_neuron_faulted_twice_is_refused() -> None:
    with pytest.raises(AstrocpgError, match="already"):
        FaultSchedule(["2:stuck:LF_coxa", "3:limp:LF_coxa"])
    with pytest.raises(AstrocpgError, match="already"):
        FaultSchedule(["2:silence:F_C_LF", "3:silence:F_C_LF"])
    assert len(FaultSchedule(["2:noise:sensory:5", "3:noise:sensory:5"])) == 2


@pytest.mark.parametrize("only, duration, needs", [("stuck", "2", "7"), ("dropout 2", "13", "14"), (None, "5", "14")])
def test_fault_table_shorter_than_its_faults_is_refused_before_any_walk(tmp_path, capsys, only, duration,
                                                                         needs) -> None:
    """A table whose walks end before their faults act (and settle) measures nothing: refused up front."""
    out = tmp_path / "never"
    argv = ["faults", "--seeds", "1", "--workers", "1", "--duration", duration, "--out", str(out)]
    rc = main(argv + (["--only", only] if only else []))
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and f"--duration = {float(duration)}" in lines[0], err
    assert f"more than {needs} s" in lines[0], lines[0]
    assert not out.exists()


def test_only_takes_every_row_name_the_tables_print() -> None:
    """faults.md's rows are the classes (``stuck coxa``, ``baseline``), faults_per_target.md's the
    labels (``stuck LM_coxa``, ``none``): each picks its own conditions, and the baseline always."""
    from astrocpg.experiments.faults import chosen_conditions, conditions

    for c in conditions():
        for name in (c.label, c.group):
            chosen = chosen_conditions(name)
            assert chosen[0].group == "baseline" and c in chosen, name
    assert [c.label for c in chosen_conditions("stuck coxa")] == ["none"] + [f"stuck {leg}_coxa" for leg in LEGS]
    assert [c.label for c in chosen_conditions("baseline")] == ["none"]


@pytest.mark.parametrize("only", ["stuck coxa", "baseline"])
def test_only_a_class_name_reaches_the_tables_other_checks(tmp_path, capsys, only) -> None:
    """``--only "stuck coxa"`` is taken (the refusal is the too-short walk's, not --only's)."""
    rc = main(["faults", "--only", only, "--seeds", "1", "--duration", "0.5", "--out", str(tmp_path / "never")])
    err = capsys.readouterr().err
    assert rc == 2 and "--duration = 0.5 is too short" in err and "--only" not in err, err


def test_only_that_matches_no_row_says_what_it_takes(tmp_path, capsys) -> None:
    assert main(["faults", "--only", "stuck femur", "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--only = 'stuck femur' is in no row name of faults.md or faults_per_target.md" \
        " (e.g. stuck, LM, stuck coxa, stuck LM_coxa, dropout, baseline)" in err[0], err


@pytest.mark.parametrize("only", ["", "  "])
def test_an_empty_only_is_refused_not_taken_as_every_row(tmp_path, capsys, monkeypatch, only) -> None:
    """``--only ""`` (an empty shell variable) is in every row name: it ran the whole table, 630 walks."""
    import astrocpg.experiments.faults as faults_mod

    monkeypatch.setattr(faults_mod, "run_table", lambda *a, **k: pytest.fail("a walk was started"))
    assert main(["faults", "--only", only, "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"--only = {only!r} is empty: give part of a row name" in err[0], err
    assert not (tmp_path / "never").exists()


def test_fault_table_markdown_shows_a_group_whose_runs_all_crashed() -> None:
    from astrocpg.experiments.faults import aggregate, table_markdown

    rows = [{"label": "stuck LF_coxa", "group": "stuck coxa", "seed": s, "crash": "RuntimeError: x"} for s in (1, 2)]
    line = table_markdown(aggregate(rows)).splitlines()[-1]
    assert line.startswith("| stuck coxa | 2 | 0 | 2/0 | - (-) | - % |"), line


def _no_nan(table: str) -> bool:
    """No NaN in a markdown table's rows (its header names a "crash/NaN" column)."""
    return "nan" not in "\n".join(table.splitlines()[2:]).lower()


def _strict(text: str) -> dict:
    def refuse(name: str) -> None:
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


def test_fault_table_of_one_target_runs_the_baseline_and_writes_strict_json(tmp_path, capsys) -> None:
    """--only picks the faults; the fault-free walks are always run, so every share is defined."""
    out = tmp_path / "f"
    rc = main(["faults", "--only", "LM_coxa", "--seeds", "1", "--workers", "1", "--duration", "8", "--out", str(out)])
    first = capsys.readouterr()
    text = first.out
    assert rc == 0 and _no_nan(text), text
    assert "earlier run" not in first.err, first.err
    data = _strict((out / "faults.json").read_text())
    groups = {g["group"]: g for g in data["groups"]}
    assert set(groups) == {"baseline", "stuck coxa", "limp coxa"}, groups
    assert {r["label"] for r in data["runs"]} == {"none", "stuck LM_coxa", "limp LM_coxa"}
    for g in ("stuck coxa", "limp coxa"):
        assert 0.0 < groups[g]["speed_share_min"] < 1.5, groups[g]
    assert _no_nan((out / "faults_per_target.md").read_text())
    assert main(["faults", "--only", "stuck LM_coxa", "--seeds", "1", "--workers", "1", "--duration", "8",
                 "--out", str(out)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"note: {str(out)!r} held an earlier run's results: this run's files replaced them"], err
    assert {r["label"] for r in _strict((out / "faults.json").read_text())["runs"]} == {"none", "stuck LM_coxa"}


def test_fault_table_without_a_fault_free_speed_shows_no_share_and_no_nan() -> None:
    """Baseline runs that all crashed leave no speed to compare with: the shares are null / "-"."""
    from astrocpg.experiments.faults import aggregate, per_target_markdown, table_markdown
    from astrocpg.experiments.outdir import dumps

    seg = {"speed_m_s": 0.07, "heading_drift_deg_s": 1.0, "min_support_force_N": 1.0,
           "share_fewer_than_3_feet_down": 0.0, "fell": False, "finite": True}
    rows = [{"label": "none", "group": "baseline", "seed": 1, "crash": "RuntimeError: x"},
            {"label": "stuck LF_coxa", "group": "stuck coxa", "seed": 1, "crash": None,
             "before": seg, "after": seg, "steady": seg}]
    agg = aggregate(rows)
    stuck = next(a for a in agg if a["group"] == "stuck coxa")
    assert stuck["speed_share_min"] is None and stuck["speed_share_mean"] is None
    assert _no_nan(table_markdown(agg)) and _no_nan(per_target_markdown(rows))
    _strict(dumps({"groups": agg}))
