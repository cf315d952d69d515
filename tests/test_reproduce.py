"""`astrocpg reproduce`: the paper's 14 claims hold in the quick run (13 and one "not run"
where ROS 1 is missing), the 5 beyond the paper too; claims.json has its schema; every
rule fails on a broken measurement; a broken parameter set (no input onto the astrocytes)
exits 1 with the report written; the report shows each figure; a second run reuses the
finished parts; bad input is refused before anything is written."""

from __future__ import annotations

import copy
import html
import json
import re
import shutil
from pathlib import Path
from typing import Any, Callable

import pytest

from astrocpg.cli import main
from astrocpg.experiments import claims as cl
from astrocpg.experiments.reproduce_parts import PARTS

#: docs/reproduce.md: the paper's claims with a rule (the energy row is an estimate, not counted).
PAPER_CLAIMS = 14
BEYOND_CLAIMS = 5
ROS_MISSING = next((p.unavailable() for p in PARTS if p.name == "fig7"), None)
ROW_KEYS = {"id", "figure", "table", "kind", "source", "claim", "rule", "reads", "values", "measured", "holds",
            "status"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce")
    rc = main(["reproduce", "--quick", "--out", str(out)])
    assert rc == 0, [(r["id"], r["measured"]) for r in _doc(out)["claims"] if r["status"] == "fails"]
    return out


def _doc(out: Path) -> dict[str, Any]:
    return json.loads((out / "claims.json").read_text())


def test_the_papers_claims_hold(quick: Path) -> None:
    doc = _doc(quick)
    rows = doc["claims"]
    paper = [r for r in rows if r["table"] == "paper" and r["kind"] == "claim"]
    assert len(paper) == PAPER_CLAIMS == sum(1 for c in cl.CLAIMS if c.table == cl.PAPER and c.check)
    failing = [(r["id"], r["measured"]) for r in rows if r["status"] == "fails"]
    assert not failing, failing
    n = doc["counts"]["paper"]
    if ROS_MISSING:
        assert (n["hold"], n["not_run"]) == (PAPER_CLAIMS - 1, 1)
        assert [r["id"] for r in rows if r["status"] == "not run"] == ["fig7-rtf"]
        assert "ROS" in next(r["measured"] for r in rows if r["id"] == "fig7-rtf")
    else:
        assert n == {"claims": PAPER_CLAIMS, "hold": PAPER_CLAIMS, "fail": 0, "not_run": 0, "estimates": 1}
    assert doc["counts"]["beyond"] == {"claims": BEYOND_CLAIMS, "hold": BEYOND_CLAIMS, "fail": 0, "not_run": 0,
                                       "estimates": 0}
    # The project's own claims are not among the paper's.
    assert {r["id"] for r in rows if r["table"] == "beyond"} == {"gaits", "steering", "backward", "approach", "senses"}
    energy = next(r for r in rows if r["id"] == "energy")
    assert (energy["kind"], energy["holds"], energy["status"]) == ("estimate", None, "estimate")
    assert "9 mW" in energy["measured"] and "Left out" in energy["measured"]


def test_claims_json_schema(quick: Path) -> None:
    doc = _doc(quick)
    assert set(doc) == {"schema", "title", "command", "created_utc", "quick", "params_version", "counts", "claims"}
    assert doc["schema"] == "astrocpg-claims/1" and doc["quick"] is True
    assert [r["id"] for r in doc["claims"]] == [c.id for c in cl.CLAIMS]
    names = {p.name for p in PARTS}
    for r, c in zip(doc["claims"], cl.CLAIMS):
        assert set(r) == ROW_KEYS, r["id"]
        assert (r["figure"], r["table"], r["kind"], r["claim"], r["rule"], r["source"]) == (
            c.figure, c.table, c.kind, c.words, c.rule, c.source)
        assert r["reads"] == {"part": c.part, "keys": list(c.reads)} and c.part in names
        assert r["status"] in ("holds", "fails", "not run", "estimate")
        assert r["holds"] is {"holds": True, "fails": False}.get(r["status"])
        assert isinstance(r["measured"], str) and r["measured"]
        if r["status"] != "not run":
            assert set(r["values"]) == set(c.reads) and all(v is not None for v in r["values"].values()), r["id"]
    for table in ("paper", "beyond"):
        t = [r for r in doc["claims"] if r["table"] == table]
        assert doc["counts"][table]["claims"] == sum(1 for r in t if r["kind"] == "claim")
    # Strict JSON: no NaN or Infinity anywhere.
    json.loads((quick / "claims.json").read_text(), parse_constant=lambda s: pytest.fail(f"bare {s}"))


def _measurements(out: Path) -> dict[str, dict[str, Any]]:
    return {p["name"]: p["measurements"] for p in json.loads((out / "summary.json").read_text())["parts"]}


#: For each rule, a measurement of a broken build: the rule must fail on it.
BREAK: dict[str, Callable[[dict[str, Any]], None]] = {
    "fig2c-size": lambda m: m.update(connections=m["connections"] + 1),
    "fig3-noise": lambda m: m["early_bursts"].__setitem__(0, 1),
    "fig3-size": lambda m: m.update(adjusted_sizes=m["burst_sizes"]),
    "fig3-stop": lambda m: m["late_bursts"].__setitem__(-1, 1),
    "fig4-alternate": lambda m: m["alternation_failures"].append([20.0, 0]),
    "fig4-tibia": lambda m: m["tibia_failures"].append([20.0, 0]),
    "fig4-period": lambda m: m["period_ms"].__setitem__(-1, m["period_ms"][0] + 1),
    "fig5-noise": lambda m: m.update(rhythm_runs=m["runs"] - 1),
    "fig5-speed": lambda m: m.update(still_speed_max_m_s=0.01),
    "fig5-support": lambda m: m.update(slowest_walking_m_s=0.0),
    "fig6-speed": lambda m: m.update(rank_correlation=0.8),
    "fig6-falls": lambda m: m.update(falls=1),
    "fig6-support": lambda m: m.update(unsupported_ticks=1),
    "fig7-rtf": lambda m: m.update(lockstep_real_time_factor=None),
    "gaits": lambda m: m["wrong_gaits"].append("wave seen as tetrapod"),
    "steering": lambda m: m["yaw_turn"].__setitem__(0, 0.0),
    "backward": lambda m: m["backward_m_s"].__setitem__(0, 0.0),
    "approach": lambda m: m.update(reached=m["reached"] - 1),
    "senses": lambda m: m["steps_on_x_m"].__setitem__(0, 0.14),  # the reflexes did not lift the feet
}


def test_every_rule_fails_on_a_broken_measurement(quick: Path) -> None:
    assert set(BREAK) == {c.id for c in cl.CLAIMS if c.check is not None}
    measured = _measurements(quick)
    for c in cl.CLAIMS:
        if c.check is None or c.part not in measured or not measured[c.part]:
            continue  # an estimate; a part this machine cannot run
        good = {"status": "ran", "measurements": measured[c.part]}
        assert cl.judge(c, good)["holds"] is True, c.id
        bad = copy.deepcopy(good)
        BREAK[c.id](bad["measurements"])
        row = cl.judge(c, bad)
        assert (row["holds"], row["status"]) == (False, "fails"), c.id
        # No rule holds on nothing.
        assert cl.judge(c, {"status": "ran", "measurements": {}})["holds"] is False, c.id
        assert cl.judge(c, {"status": "failed", "reason": "RuntimeError: x"})["holds"] is False, c.id


def test_fig2c_and_fig7_rules() -> None:
    net = next(c for c in cl.CLAIMS if c.id == "fig2c-size")
    m = {"compartments": 64, "connections": 70, "handovers": 2, "core_share_pct": 6.25, "synapses": 78}
    assert cl.judge(net, {"status": "ran", "measurements": m})["holds"] is True
    row = cl.judge(net, {"status": "ran", "measurements": {**m, "compartments": 63, "core_share_pct": 6.15}})
    assert row["holds"] is False and "difference -1" in row["measured"]
    assert cl.judge(net, {"status": "ran", "measurements": {**m, "connections": 69}})["holds"] is False
    rtf = next(c for c in cl.CLAIMS if c.id == "fig7-rtf")
    m7 = {"duration_s": 10.0, "iterations": 1000, "mean_ms": 0.2, "p99_ms": 0.5, "deadline_misses": 0,
          "t_wc_ms": 10.0, "headroom": 50.0, "texec_over_twc": 0.02, "lockstep_real_time_factor": 3.0,
          "lockstep_duration_s": 5.0}
    row = cl.judge(rtf, {"status": "ran", "measurements": m7})
    assert row["holds"] is True and "paper: RTF 1.6" in row["measured"] and "t_wc / mean t_exec = 50.0" in row["measured"]
    assert cl.judge(rtf, {"status": "ran", "measurements": {**m7, "headroom": 1.5}})["holds"] is False
    assert cl.judge(rtf, {"status": "ran", "measurements": {**m7, "lockstep_real_time_factor": 0.9}})["holds"] is False
    row = cl.judge(rtf, {"status": "ran", "measurements": {**m7, "lockstep_real_time_factor": None}})
    assert row["holds"] is False and "no result" in row["measured"]


def test_a_standing_robots_speed_is_reported_as_0_not_minus_0() -> None:
    """Fig. 5's row said 'seed 1: 5 Hz: -0.00 cm/s' for a robot that stood (-7e-12 m/s); a
    speed that rounds to zero is 0.00, a real backward speed keeps its sign."""
    assert cl._cm(-7.2e-12) == "0.00" and cl._cm(-0.0) == "0.00" and cl._cm(-0.012) == "-1.20"
    assert cl._rng([-0.0004, 0.3], ".1f") == "0.0-0.3" and cl._rng([-0.2, -0.2], ".1f", " cm/s") == "-0.2 cm/s"
    text = cl._fig5_rise_text({"segments": [(5.0, -7.2e-12), (20.0, 0.0486)], "seeds": [1], "rising_rates": [20.0],
                               "rising": [True], "still_speed_max_m_s": 7.2e-12})
    assert text.startswith("seed 1: 5 Hz: 0.00 cm/s, 20 Hz: 4.86 cm/s;") and "-0.00" not in text, text


def test_a_parts_seeds_are_written_as_ranges(tmp_path: Path) -> None:
    """Fig. 3's 256 seeds were listed one by one ('seeds 0, 1, 2, ..., 255') at its section's head
    and in the seeds table: runs of three or more are a range."""
    from astrocpg.experiments.report import _seeds, render_html, render_markdown

    assert _seeds(list(range(256))) == "0-255" and _seeds([1, 2, 3, 7, 9, 10]) == "1-3, 7, 9, 10"
    assert _seeds([5]) == "5" and _seeds([]) == ""
    part = {"name": "fig3", "figure": "Fig. 3", "title": "a bursting neuron", "status": "ran", "run_s": 1.0,
            "seeds": list(range(256)), "inputs": {}, "images": [], "dir": "parts/fig3"}
    report = {"title": "t", "parts": [part], "claims": [], "counts": {}, "params": {}}
    page, md = render_html(report, tmp_path), render_markdown(report)
    assert "ran in 1.0 s; seeds 0-255</p>" in page and "<td>0-255</td>" in page and "0, 1, 2" not in page
    assert "ran in 1.0 s; seeds 0-255." in md and "0, 1, 2" not in md


def test_a_broken_parameter_set_exits_1_with_the_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import astrocpg

    broken = tmp_path / "broken.toml"
    # No input onto the astrocyte: AM never crosses, so no neuron can burst.
    astrocpg.load_params().replace({"input.w_am": 0}, version="broken-no-astrocyte").dump(broken)
    out = tmp_path / "broken"
    assert main(["reproduce", "--quick", "--parts", "network,fig3,fig4,fig5", "--params", str(broken),
                 "--out", str(out)]) == 1
    text = capsys.readouterr().out
    doc = _doc(out)
    status = {r["id"]: r["status"] for r in doc["claims"]}
    # The robot stands still: it keeps three feet down, but a support rule that only counts
    # feet would hold on a dead network; these also ask that it walks.
    assert status == {"fig2c-size": "holds", "energy": "estimate", **{i: "fails" for i in (
        "fig3-noise", "fig3-size", "fig3-stop", "fig4-alternate", "fig4-tibia", "fig4-period", "fig5-noise",
        "fig5-speed", "fig5-support")}}
    assert doc["counts"]["paper"]["fail"] == 9 and doc["params_version"] == "broken-no-astrocyte"
    assert "the paper's claims: 1 of 10 hold, 9 fail" in text and text.count("  fails: ") == 9
    page = (out / "report.html").read_text()
    assert page.count('<span class="holds no">no</span>') == 2 * 9  # in the table and beside its figure


def test_report_embeds_each_figure_and_both_tables(quick: Path) -> None:
    page = (quick / "report.html").read_text()
    summary = json.loads((quick / "summary.json").read_text())
    images = [im for p in summary["parts"] for im in p["images"]]
    assert len(images) >= 6 + (0 if ROS_MISSING else 1)  # Fig. 3, 4, 5, 6, gaits, approach (and Fig. 7)
    assert page.count('<img src="data:image/png;base64,') == len(images)
    # One self-contained page: nothing is fetched from anywhere.
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert 'id="claims-table"' in page and 'id="beyond-table"' in page
    assert page.index('id="claims-table"') < page.index('id="beyond-table"')
    for c in _doc(quick)["claims"]:
        assert html.escape(c["claim"]) in page and html.escape(c["rule"]) in page
    for section in ("parameters", "seeds", "versions", "machine", "times"):
        assert f'id="{section}"' in page
    md = (quick / "report.md").read_text()
    links = re.findall(r"\]\(([^)]+\.png)\)", md)
    assert len(links) == len(images) and all((quick / f).is_file() for f in links)
    assert "| figure | claim (the paper's words) | rule | measured | holds |" in md
    assert "| figure | what astrocpg adds | rule | measured | holds |" in md


def test_second_run_reuses_and_a_missing_part_reruns_alone(quick: Path, tmp_path: Path) -> None:
    out = tmp_path / "again"
    shutil.copytree(quick, out)
    (out / "parts" / "fig3" / "part.json").unlink()
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    status = {p["name"]: p["status"] for p in json.loads((out / "summary.json").read_text())["parts"]}
    expected = {p.name: "not run" if p.unavailable() else "reused" for p in PARTS}
    expected["fig3"] = "ran"
    assert status == expected
    assert [r["status"] for r in _doc(out)["claims"]] == [r["status"] for r in _doc(quick)["claims"]]


def test_a_report_of_some_parts_names_the_others_the_folder_holds(quick: Path, tmp_path: Path,
                                                                  capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "some"
    shutil.copytree(quick, out)
    capsys.readouterr()
    assert main(["reproduce", "--quick", "--parts", "fig3", "--out", str(out)]) == 0
    said = capsys.readouterr().err
    others = sorted(p.name for p in PARTS if p.name != "fig3" and (quick / "parts" / p.name).is_dir())
    assert others and f"note: the report covers fig3; {str(out / 'parts')!r} also holds {', '.join(others)}" in said
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0  # every part again, all reused: no note
    assert "note: the report covers" not in capsys.readouterr().err


def test_bad_input_exits_2_before_any_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never"
    assert main(["reproduce", "--out", str(out), "--workers", "0"]) == 2
    assert main(["reproduce", "--out", str(out), "--parts", "fig3,fig99"]) == 2
    assert main(["reproduce", "--out", str(out), "--parts", ""]) == 2  # not "every part"
    assert main(["reproduce", "--out", str(out), "--senses", "elevator,wings"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and "--workers" in err[0] and "fig99" in err[1] and "--parts" in err[2]
    assert "--senses" in err[3] and "wings" in err[3]
    assert not out.exists()


def test_help_names_every_part(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["reproduce", "--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert all(p.name in text for p in PARTS)


def test_the_python_api_checks_like_the_cli(tmp_path: Path) -> None:
    from astrocpg import AstrocpgError, reproduce

    out = tmp_path / "never"
    for kwargs, name in (({"parts": "fig3"}, "parts"), ({"parts": ["fig3", "fig99"]}, "parts"), ({"parts": []}, "parts"),
                         ({"quick": "yes"}, "quick"), ({"workers": 0}, "workers"), ({"log": "stderr"}, "log"),
                         ({"params": {"input.w_am": 0}}, "params"), ({"command": 3}, "command"),
                         ({"senses": "On"}, "senses")):
        with pytest.raises(AstrocpgError) as e:
            reproduce(out, **kwargs)
        assert e.value.param == name, (kwargs, e.value)
    assert not out.exists()


def test_a_part_that_raises_fails_its_claims(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from astrocpg.experiments import reproduce as rep
    from astrocpg.experiments import reproduce_parts as rp

    def boom(inputs: dict[str, Any], folder: Path, ctx: Any) -> dict[str, Any]:
        raise RuntimeError("the chip is gone\n  (second line)")

    monkeypatch.setattr(rp, "PARTS", tuple(rp.Part(p.name, p.figure, p.title, p.inputs, boom)
                                           if p.name == "network" else p for p in rp.PARTS))
    res = rep.reproduce(tmp_path / "r", quick=True, parts=["network"], log=lambda msg: None)
    assert res.exit_status == 1
    assert [(c["id"], c["holds"], c["measured"]) for c in res.claims] == [
        ("fig2c-size", False, "the part failed: RuntimeError: the chip is gone (second line)")]


def test_the_quick_runs_documented_figures(quick: Path) -> None:
    """docs/reproduce.md's quick-run figures, within the tolerances it states (same seeds: the
    simulations are deterministic; the tolerances allow for floating-point differences)."""
    m = _measurements(quick)
    net = m["network"]
    assert (net["compartments"], net["connections"], net["handovers"]) == (64, 70, 2)
    f3 = m["fig3"]
    assert len(f3["seeds"]) == 32 and (f3["burst_sizes"], f3["adjusted_sizes"]) == ([92], [60])
    assert (min(f3["am_crossing_ms"]), max(f3["am_crossing_ms"])) == (688, 1145)
    assert (min(f3["bursts_40hz"]), max(f3["bursts_40hz"])) == (5, 7)
    fit = m["fig4"]["fit"]
    assert fit["a_ms"] == pytest.approx(355, abs=5) and fit["b_ms_hz"] == pytest.approx(11_053, rel=0.01)
    assert fit["r2"] == pytest.approx(0.989, abs=0.002)
    f5 = m["fig5"]
    assert [round(100 * v, 1) for _, v in f5["segments"]] == pytest.approx([0.0, 4.9, 8.5, 9.2, 5.6], abs=0.1)
    assert f5["energy"]["davies2018"]["uJ_per_s"] == pytest.approx(3.39, abs=0.01)
    assert f5["energy"]["davies2018"]["uJ_per_m"] == pytest.approx(60.4, abs=0.5)
    assert f5["energy"]["sanafe2025"]["uJ_per_s"] == pytest.approx(4.83, abs=0.01)
    assert f5["fixed_share"] == pytest.approx(0.98, abs=0.005)
    f6 = m["fig6"]
    assert (f6["unsupported_ticks"], f6["ticks"], f6["falls"]) == (0, 28_000, 0)
    assert [100 * v for v in f6["mean_m_s"]] == pytest.approx([4.96, 6.68, 8.14, 8.58, 8.87, 8.98, 8.98], abs=0.05)
    g = m["gaits"]
    assert (g["segments_checked"], g["wrong_gaits"]) == (3, [])
    assert g["yaw_turn"][0] == pytest.approx(0.172, abs=0.005) and g["backward_m_s"][0] == pytest.approx(-0.090, abs=0.001)
    s = m["senses"]  # the senses row: tripod at 35 Hz, seeds 1 and 2, 20 s
    assert s["steps_off_x_m"] == pytest.approx([0.141, 0.132], abs=0.005)
    assert s["steps_on_x_m"] == pytest.approx([0.971, 0.919], abs=0.01) and s["steps_on_falls"] == 0
    assert [100 * v for v in s["rough_on_m_s"]] == pytest.approx([7.11, 7.36], abs=0.05)
    assert [100 * v for v in s["rough_off_m_s"]] == pytest.approx([3.74, 0.27], abs=0.05)


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_an_installed_package_inside_another_repository_reports_no_git_commit(tmp_path):
    """A wheel installed into a project's own .venv sits inside that project's git repository:
    the report's versions name no commit then (that repository's is not this code's); a
    checkout's src/astrocpg names its own."""
    import subprocess

    from astrocpg.experiments.reproduce import source_revision

    def git(*a: str, cwd: Path) -> None:
        subprocess.run(["git", "-c", "user.email=t@t", "-c", "user.name=t", *a], cwd=cwd, check=True,
                       capture_output=True)

    project = tmp_path / "project"
    installed = project / ".venv" / "lib" / "python3.11" / "site-packages" / "astrocpg"
    installed.mkdir(parents=True)
    git("init", "-q", cwd=project)
    git("commit", "-q", "--allow-empty", "-m", "a project", cwd=project)
    assert source_revision(installed) is None

    checkout = tmp_path / "astrocpg"
    (checkout / "src" / "astrocpg").mkdir(parents=True)
    (checkout / "pyproject.toml").write_text("[project]\nname = 'astrocpg'\n")
    git("init", "-q", cwd=checkout)
    git("add", "pyproject.toml", cwd=checkout)
    git("commit", "-q", "-m", "astrocpg", cwd=checkout)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=checkout, capture_output=True,
                          text=True).stdout.strip()
    assert source_revision(checkout / "src" / "astrocpg") == head
    # a checkout without its own repository, unpacked inside the project's: no commit either
    unpacked = project / "astrocpg-0.2.0"
    (unpacked / "src" / "astrocpg").mkdir(parents=True)
    (unpacked / "pyproject.toml").write_text("[project]\nname = 'astrocpg'\n")
    assert source_revision(unpacked / "src" / "astrocpg") is None
