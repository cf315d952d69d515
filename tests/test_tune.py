"""astrocpg tune: a short tune killed and resumed gives the trials of an uninterrupted one, writes
a parameter set that --params loads and a report that a real browser shows; constraints are
Optuna constraints that keep an infeasible trial from being chosen; a real Dask scheduler with
two workers gives the trials of local processes; bad input is refused before anything runs."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import optuna  # the test extra installs it (make test)

from astrocpg.cpg.params import default_params, load_params  # noqa: E402
from astrocpg.errors import AstrocpgError  # noqa: E402
from astrocpg.experiments.tune import make_spec, tune  # noqa: E402
from astrocpg.experiments.tune.objectives import conditions, let_go, silence_5hz, tune_trial, walk_seed  # noqa: E402
from astrocpg.experiments.tune.runner import TuneResult  # noqa: E402
from test_study import dask_cluster  # noqa: E402,F401  (the real scheduler and two workers)
from test_study import stop_with_sigterm  # noqa: E402

CLI = [sys.executable, "-c", "import sys; from astrocpg.cli import main; sys.exit(main())", "tune"]
#: The short tune: 6 trials of one 3 s walk at 50 Hz, two parameters, batches of 2.
TUNE_ARGS = ["--param", "decoder.coxa_range[1]=0.2:0.45", "--param", "motor.coxa_delay=10:30", "--trials", "6",
             "--duration", "3", "--seeds", "1", "--batch", "2", "--seed", "5", "--study-name", "short"]
TRIALS = 6


def trial_table(db: Path | str, study: str = "short") -> list[tuple[Any, ...]]:
    """Every trial's number, state, values and parameters as the store (a sqlite file or a URL) has them."""
    s = optuna.load_study(study_name=study, storage=db if isinstance(db, str) else f"sqlite:///{db}")
    return [(t.number, t.state.name, t.values, sorted(t.params.items()),
             sorted(t.user_attrs.get("constraints", {}).items()), t.user_attrs.get("seeds"))
            for t in s.get_trials(deepcopy=False)]


def complete_count(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1) as c:
            return int(c.execute("select count(*) from trials where state = 'COMPLETE'").fetchone()[0])
    except sqlite3.Error:
        return 0


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tune-whole")
    r = subprocess.run([*CLI, *TUNE_ARGS, "--processes", "2", "--no-progress", "--out", str(out)],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return out


def test_a_killed_tune_resumes_to_the_same_trials(uninterrupted: Path, tmp_path: Path) -> None:
    out = tmp_path / "resumed"
    cmd = [*CLI, *TUNE_ARGS, "--processes", "2", "--no-progress", "--out", str(out)]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    db = out / "tune.db"
    try:
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and p.poll() is None and complete_count(db) < 2:
            time.sleep(0.05)
        assert p.poll() is None, "the tune finished before it could be killed"
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the tune and its worker processes, mid-batch
        p.wait()
    before = trial_table(db)
    assert 2 <= sum(t[1] == "COMPLETE" for t in before) < TRIALS
    assert any(t[1] == "RUNNING" for t in before) or len(before) < TRIALS
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    after = trial_table(db)
    assert [t[1] for t in after] == ["COMPLETE"] * TRIALS
    # The same trials as a tune never interrupted: parameters, values, constraints and seeds.
    assert after == trial_table(uninterrupted / "tune.db")
    s = json.loads((out / "summary.json").read_text())
    assert s["trials_reused"] + s["trials_run"] >= TRIALS and s["trials_complete"] == TRIALS


@pytest.mark.parametrize("sampler,history", [("tpe", 2), ("tpe", 12), ("cmaes", 12), ("nsga2", 12)])
def test_a_trial_killed_while_it_was_asked_resumes_with_its_parameters(sampler: str, history: int,
                                                                       tmp_path: Path) -> None:
    """A kill can land between two of a trial's parameters being stored: the resumed trial gets
    the parameters an uninterrupted tune asked, not fresh draws for the missing ones."""
    from astrocpg.experiments.results import resolve_params
    from astrocpg.experiments.tune.runner import _params_of, make_sampler

    objective = "speed,cot" if sampler == "nsga2" else "speed"
    spec = make_spec(param=["decoder.coxa_range[1]=0.2:0.45", "motor.coxa_delay=10:30", "motor.w_lower=60:140"],
                     objective=objective, sampler=sampler, seed=5, batch=2)
    base = resolve_params(None)
    dists = {dm.key: dm.distribution() for dm in spec.space}
    rng = np.random.default_rng(0)

    def study(name: str) -> Any:
        s = optuna.create_study(storage=f"sqlite:///{tmp_path / name}", directions=spec.directions,
                                sampler=make_sampler(spec, 0, base))
        for _ in range(history):  # 2: within TPE's random start-up trials; 12: past them
            s.add_trial(optuna.trial.create_trial(
                values=list(rng.uniform(1, 10, len(spec.directions))), distributions=dists,
                params={k: d.to_external_repr(d.to_internal_repr(d.low)) for k, d in dists.items()}))
        return s

    whole, killed = study("whole.db"), study("killed.db")
    asked = []
    for n in (history, history + 1):
        whole.sampler = make_sampler(spec, n, base)
        asked.append(dict(whole.ask(dists).params))
    killed.sampler = make_sampler(spec, history, base)
    killed.ask(dists)
    killed.sampler = make_sampler(spec, history + 1, base)
    partial = killed.ask()  # the batch's second trial, killed after its first parameter was stored
    first = next(iter(dists))
    partial._suggest(first, dists[first])
    frozen = killed.get_trials(deepcopy=False)[history + 1]
    assert set(frozen.params) == {first}
    assert _params_of(killed, spec, base, dists, frozen) == asked[1]
    # and the store now holds them all, so the finished trial lists its parameters
    assert killed.get_trials(deepcopy=False)[history + 1].params == asked[1]
    none = killed.ask()  # a trial killed before any of its parameters was stored
    frozen = killed.get_trials(deepcopy=False)[-1]
    assert frozen.params == {}
    got = _params_of(killed, spec, base, dists, frozen)
    assert set(got) == set(dists) and killed.get_trials(deepcopy=False)[-1].params == got
    del none


def test_sigterm_stops_the_tune_and_its_workers(tmp_path: Path) -> None:
    """SIGTERM to the tune alone (not its process group): its worker processes stop with it,
    the finished trials stay in the store, one line, exit status 143."""
    out = tmp_path / "st"
    db = out / "tune.db"
    cmd = [*CLI, *TUNE_ARGS, "--processes", "2", "--no-progress", "--out", str(out)]
    rc, err, left = stop_with_sigterm(cmd, lambda: complete_count(db) >= 2, workers=2)
    assert rc == 128 + signal.SIGTERM, err
    assert err.strip().splitlines()[-1] == ("astrocpg tune: interrupted by SIGTERM; files already written are kept "
                                           "(sweep, tune and reproduce resume from them)"), err
    assert not left, f"processes of the tune still run: {sorted(left)}"
    assert 2 <= sum(t[1] == "COMPLETE" for t in trial_table(db)) < TRIALS


def test_the_store_keeps_name_fingerprint_and_space(uninterrupted: Path) -> None:
    s = optuna.load_study(study_name="short", storage=f"sqlite:///{uninterrupted / 'tune.db'}")
    assert s.user_attrs["search_space"] == ["decoder.coxa_range[1]=0.2:0.45", "motor.coxa_delay=10:30"]
    assert s.user_attrs["codes"][0].startswith("0.") and "+" in s.user_attrs["codes"][0]
    assert s.user_attrs["tune"]["objectives"] == ["speed"] and len(s.user_attrs["digest"]) == 64
    # Trial 0 is the base set; every walk's seed is the study's SeedSequence child (trial, walk).
    t0 = s.trials[0]
    assert t0.params == {"decoder.coxa_range[1]": 0.27, "motor.coxa_delay": 20}
    for t in s.trials:
        assert t.user_attrs["seeds"] == [walk_seed(5, t.number, 0)]
        assert {k.split(":", 1)[1] for k in t.system_attrs if k.startswith("constraints:")} == \
            {"no_fall", "three_feet", "silence_5hz", "let_go"}


def test_another_tune_under_the_same_name_is_refused(uninterrupted: Path) -> None:
    with pytest.raises(AstrocpgError, match="differs from study 'short'") as e:
        tune(param=["decoder.coxa_range[1]=0.2:0.40"], trials=1, duration_s=3.0, seeds=1, batch=2, seed=5,
             out=uninterrupted, study_name="short", processes=1, progress=False)
    assert e.value.param == "param" and "which has decoder.coxa_range[1]=0.2:0.45,motor.coxa_delay=10:30" in str(e.value)


#: A tune of one trial of one 0.5 s walk and no constraint: a store to resume in seconds.
TINY = ["--param", "motor.coxa_delay=2:6", "--trials", "1", "--duration", "0.5", "--seeds", "1", "--constraint", "none",
        "--processes", "1", "--no-progress"]


@pytest.mark.parametrize("changed, line", [
    (["--objective", "cot"], "--objective = 'cot' differs from study 'astrocpg-tune' in sqlite:///"),
    (["--seeds", "2", "--duration", "1"], "--seeds = 2 differs from study 'astrocpg-tune'"),
    (["--rates", "40"], "--rates = '40' differs"),
    (["--params", "astrocpg-cpg-1.2"], "--params differs from study 'astrocpg-tune'"),
])
def test_a_store_of_another_tune_names_what_differs_not_the_study_name(tmp_path: Path, changed, line) -> None:
    """The store holds a study of this name that tunes something else: the line names the
    option that differs (its value now and in the store), not --study-name, which is right."""
    out = tmp_path / "t"
    first = subprocess.run([*CLI, *TINY, "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    r = subprocess.run([*CLI, *TINY, *changed, "--out", str(out)], capture_output=True, text=True, timeout=600)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and line in lines[0], r.stderr
    assert "--study-name" not in lines[0] and "study_name" not in lines[0]
    if "--seeds" in changed:
        assert "which has 1; duration differs too" in lines[0]
    again = subprocess.run([*CLI, *TINY, "--trials", "2", "--out", str(out)], capture_output=True, text=True,
                           timeout=600)  # its own values resume it
    assert again.returncode == 0 and "1 trial run, 1 reused" in again.stdout, again.stdout + again.stderr


def test_the_best_set_loads_and_walks_as_its_trial(uninterrupted: Path, tmp_path: Path) -> None:
    s = json.loads((uninterrupted / "summary.json").read_text())
    best = s["best"][0]
    text = (uninterrupted / "best.toml").read_text()
    head = [line for line in text.splitlines() if line.startswith("#")]
    assert head[0] == f"# Found by astrocpg tune: study 'short', trial {best['trial']}"
    for word in ("storage: sqlite:///", "objectives: speed = ", "constraints (all met, counts): no_fall 0",
                 "seeds: walk j of trial", "search space: decoder.coxa_range[1]=0.2:0.45", "code: 0.",
                 "command: astrocpg tune --param"):
        assert any(word in line for line in head), (word, head)
    p = load_params(uninterrupted / "best.toml")
    assert p.version == f"short-trial-{best['trial']}"
    assert p.decoder.coxa_range[1] == best["params"]["decoder.coxa_range[1]"]
    assert p.motor.coxa_delay == best["params"]["motor.coxa_delay"]
    # Every other value is the base set's.
    base = dict(default_params().items())
    changed = {k for k, v in p.items() if base.get(k) != v}
    assert changed <= {"decoder.coxa_range", "motor.coxa_delay"}, changed
    # --params FILE loads it, and the walk at the trial's seed gives the trial's speed.
    from astrocpg.cli import main

    seed = walk_seed(5, best["trial"], 0)
    assert main(["walk", "--schedule", "0:50", "--duration", "3", "--seed", str(seed), "--params",
                 str(uninterrupted / "best.toml"), "--out", str(tmp_path / "w"), "--no-progress"]) == 0
    w = json.loads((tmp_path / "w" / "summary.json").read_text())
    assert w["distance_m"] / 3.0 == pytest.approx(best["values"]["speed"], rel=1e-9)


def open_report(path: Path) -> dict[str, Any]:
    """tune.html in headless Chromium (Debian's, driven by playwright): images, console, the chosen table."""
    from playwright.sync_api import sync_playwright
    from test_report_browser import CHROMIUM

    if not Path(CHROMIUM).exists():
        pytest.fail("no chromium: make browser (scripts/setup_browser.sh) installs it", pytrace=False)
    console: list[str] = []
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"], headless=True)
        try:
            page = b.new_page()
            page.on("console", lambda m: console.append(f"{m.type}: {m.text}") if m.type in ("error", "warning")
                    else None)
            page.on("pageerror", lambda e: console.append(f"pageerror: {e}"))
            page.on("requestfailed", lambda r: console.append(f"requestfailed: {r.url[:80]}"))
            page.goto(path.as_uri(), wait_until="load")
            images = page.eval_on_selector_all(
                "img", "els => els.map(e => ({ok: e.complete && e.naturalWidth > 0, w: e.naturalWidth, alt: e.alt}))")
            rows = page.eval_on_selector_all("#best-table tr", "rs => rs.map(r => Array.from(r.cells)"
                                                               ".map(c => c.innerText.trim()))")
            title = page.title()
        finally:
            b.close()
    return {"images": images, "console": console, "rows": rows, "title": title}


def test_the_report_opens_in_a_real_browser(uninterrupted: Path) -> None:
    page = open_report(uninterrupted / "tune.html")
    assert page["title"] == "astrocpg tune: short"
    assert page["console"] == [], page["console"]
    alts = [im["alt"] for im in page["images"]]
    assert alts == ["history_speed.png", "importances_speed.png"], alts
    assert all(im["ok"] and im["w"] > 300 for im in page["images"]), page["images"]
    s = json.loads((uninterrupted / "summary.json").read_text())
    rows = page["rows"]
    assert rows[0] == ["trial", "objectives", "values", "constraints"]
    assert len(rows) == 2 and rows[1][0] == str(s["best"][0]["trial"])
    assert rows[1][1] == f"speed = {s['best'][0]['values']['speed']:.4g}"


def test_a_broken_picture_in_the_report_is_caught(uninterrupted: Path, tmp_path: Path) -> None:
    page = (uninterrupted / "tune.html").read_text()
    i = page.index('<img src="data:image/png;base64,') + len('<img src="data:image/png;base64,')
    broken = tmp_path / "broken.html"
    broken.write_text(page[:i] + "AAAA" + page[i + 200:])
    assert [im["ok"] for im in open_report(broken)["images"]].count(False) == 1


# -- constraints ----------------------------------------------------------------------------------

def test_constraints_count_what_they_name() -> None:
    spec = make_spec(param=["decoder.coxa_range[1]=0.2:0.6"], rates="50", seeds=1, duration_s=6.0, seed=3)
    ts = spec.trial_spec()
    # A stroke too long for three loaded feet (docs/tune.md), and the base set.
    wide = tune_trial({"values": {"decoder.coxa_range[1]": 0.55, "decoder.coxa_range[0]": -0.55,
                                  "decoder.tibia_range[1]": 0.7}, "number": 0, "spec": ts}, 0, 6.0)
    assert wide["constraints"]["three_feet"] == sum(w["ticks_fewer_than_3_feet"] for w in wide["walks"]) > 0
    base = tune_trial({"values": {}, "number": 0, "spec": ts}, 0, 6.0)
    assert base["constraints"] == {"no_fall": 0, "three_feet": 0, "silence_5hz": 0, "let_go": 0}
    assert base["walks"][0]["seed"] == walk_seed(3, 0, 0) and len(base["walks"]) == len(conditions(ts))
    seeds = list(range(8))
    p = default_params()
    assert silence_5hz(p, seeds) == 0 and let_go(p, seeds) == 0
    assert silence_5hz(p.replace({"triplet_bn.am.vth_mant": 3000}), seeds) == 8  # an astrocyte that flags at noise
    assert let_go(p.replace({"triplet_bn.am.vmax": 4000000, "triplet_bn.am.decay_v": 2}), seeds) == 8  # holds on


def test_a_trial_run_again_after_a_stop_while_it_was_recorded_keeps_this_runs_constraints(tmp_path: Path) -> None:
    """A run stopped while it recorded a trial's constraints (a Ctrl-C between two of them) leaves
    some set on a trial still running; the resumed run records it again: its values, and none of
    Optuna's warnings that a constraint is set already."""
    import warnings

    from astrocpg.experiments.tune.runner import _record

    spec = make_spec(param=["motor.coxa_delay=10:30"])
    study = optuna.create_study(storage=f"sqlite:///{tmp_path / 'x.db'}", directions=spec.directions)
    t = study.ask({"motor.coxa_delay": optuna.distributions.IntDistribution(10, 30)})
    t.set_constraint("no_fall", 5.0)  # the stopped run's, before the stop
    cons = {c: 0.0 for c in spec.constraints}
    result = {"measured": {"objectives": {o: 0.08 for o in spec.objectives}, "constraints": cons,
                           "walks": [{"seed": 1}], "chip_seeds": [1]}}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        values = _record(study, t.number, spec, result, 1.0, "here")
    study.tell(t.number, values)
    assert study.trials[0].constraints == {c: 0.0 for c in spec.constraints}


def test_an_infeasible_trial_is_never_chosen() -> None:
    """The faster trial breaks a constraint: neither the best set nor the Pareto set holds it."""
    spec = make_spec(param=["decoder.coxa_range[1]=0.2:0.6"], constraint="no_fall,three_feet")
    for objectives, directions in ((("speed",), ["maximize"]), (("speed", "cot"), ["maximize", "minimize"])):
        s = optuna.create_study(directions=directions)
        dist = {"decoder.coxa_range[1]": optuna.distributions.FloatDistribution(0.2, 0.6)}
        for n, (x, v, cons) in enumerate([(0.3, (0.10, 3.0), [0, 0]), (0.5, (0.15, 2.0), [0, 12]),
                                          (0.35, (0.11, 3.5), [0, 0])]):
            t = optuna.trial.create_trial(params={"decoder.coxa_range[1]": x}, distributions=dist,
                                          values=list(v[:len(objectives)]),
                                          user_attrs={"constraint_values": [float(c) for c in cons]},
                                          system_attrs={f"constraints:{k}": float(c) for k, c in
                                                        zip(("no_fall", "three_feet"), cons)})
            s.add_trial(t)
        r = TuneResult(spec=type(spec)(**{**spec.__dict__, "objectives": objectives}), study=s, name="x",
                       storage="memory")
        chosen = [t.number for t in r.best]
        assert 1 not in chosen
        assert chosen == ([2] if len(objectives) == 1 else [0, 2])
        # Optuna itself sees the constraint: its own best trials leave trial 1 out as well.
        assert 1 not in [t.number for t in s.best_trials]


# -- Dask = local -----------------------------------------------------------------------------------

def test_dask_cluster_gives_the_trials_of_local_processes(uninterrupted: Path, dask_cluster: dict[str, Any],
                                                         tmp_path: Path) -> None:
    r = subprocess.run([*CLI, *TUNE_ARGS, "--scheduler", dask_cluster["address"], "--no-progress",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert trial_table(tmp_path / "tune.db") == trial_table(uninterrupted / "tune.db")
    workers = {t.user_attrs["worker"] for t in optuna.load_study(
        study_name="short", storage=f"sqlite:///{tmp_path / 'tune.db'}").trials}
    assert len(workers) == 2, workers
    assert (tmp_path / "best.toml").read_text().split("\n# storage")[0] == \
        (uninterrupted / "best.toml").read_text().split("\n# storage")[0]


# -- a PostgreSQL store -----------------------------------------------------------------------------

PG_BIN = Path("/usr/lib/postgresql/15/bin")  # Debian's postgresql package


@pytest.fixture(scope="module")
def postgres() -> Any:
    """A private PostgreSQL server on loopback (initdb, pg_ctl; as the postgres user when run as root)."""
    import shutil

    import psycopg  # noqa: F401  (the test extra installs it)
    if not (PG_BIN / "initdb").exists():
        pytest.fail("no PostgreSQL server binaries: make postgres (scripts/setup_postgres.sh) installs them",
                    pytrace=False)
    import tempfile

    d = Path(tempfile.mkdtemp(prefix="astrocpg-pg-"))  # not under pytest's folder: the server's user must enter it
    as_user = ["runuser", "-u", "postgres", "--"] if os.geteuid() == 0 else []
    if as_user:
        shutil.chown(d, "postgres")
    port = 54000 + os.getpid() % 1000
    run = lambda *c: subprocess.run([*as_user, *c], check=True, capture_output=True, timeout=120)  # noqa: E731
    run(str(PG_BIN / "initdb"), "-D", str(d / "data"), "-A", "trust", "-U", "astrocpg")
    run(str(PG_BIN / "pg_ctl"), "-D", str(d / "data"), "-o", f"-k {d} -p {port} -c listen_addresses=127.0.0.1",
        "-l", str(d / "log"), "-w", "start")
    try:
        run(str(PG_BIN / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", "astrocpg", "tune")
        yield f"postgresql+psycopg://astrocpg@127.0.0.1:{port}/tune"
    finally:
        run(str(PG_BIN / "pg_ctl"), "-D", str(d / "data"), "-m", "fast", "stop")
        shutil.rmtree(d, ignore_errors=True)


def test_a_postgresql_store_holds_the_same_tune(uninterrupted: Path, postgres: str, tmp_path: Path) -> None:
    r = subprocess.run([*CLI, *TUNE_ARGS, "--processes", "2", "--storage", postgres, "--no-progress",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert not (tmp_path / "tune.db").exists()
    assert trial_table(postgres) == trial_table(uninterrupted / "tune.db")
    assert f"# storage: {postgres}" in (tmp_path / "best.toml").read_text()
    # Run again: nothing left to do, every trial reused from the server.
    r = subprocess.run([*CLI, *TUNE_ARGS, "--processes", "1", "--storage", postgres, "--no-progress",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0 and r.stdout.startswith("0 trials run, 6 reused"), (r.stdout, r.stderr)


# -- bad input ------------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, words", [
    (["--param", "nosuch.key=1:2"], "nosuch.key"),
    (["--param", "decoder.coxa_range[1]=0.5:0.2"], "HI > LO"),
    (["--param", "decoder.coxa_range[7]=0.1:0.2"], "no element 7"),
    (["--param", "motor.coxa_delay=1.5:9"], "integer"),
    (["--param", "decoder.coxa_range[0]=-0.5:-0.1:log"], "log scale"),
    (["--param", "motor.coxa_delay=2:9", "--objective", "speed,joy"], "--objective"),
    (["--param", "motor.coxa_delay=2:9", "--objective", "speed,cot", "--sampler", "cmaes"], "--sampler"),
    (["--param", "motor.coxa_delay=2:9", "--constraint", "no_fall,happy"], "--constraint"),
    (["--param", "motor.coxa_delay=2:9", "--storage", "nonsense"], "--storage"),
    (["--param", "motor.coxa_delay=2:9", "--storage", "bogus://x"], "--storage = 'bogus://x' cannot be opened"),
    # an in-memory SQLite store would lose the tune it is to resume from
    (["--param", "motor.coxa_delay=2:9", "--storage", "sqlite:///"], "--storage = 'sqlite:///' names no database file"),
    (["--param", "motor.coxa_delay=2:9", "--storage", "sqlite://"], "names no database file"),
    (["--param", "motor.coxa_delay=2:9", "--storage", "sqlite:///:memory:"], "names no database file"),
    (["--param", "motor.coxa_delay=2:9", "--rates", "fast"], "--rates"),
    (["--param", "motor.coxa_delay=2:9", "--processes", "2", "--workers", "2"], "--workers"),
    ([], "--param"),
    # a tune walks with the senses off, and the paper's network unless --gait: these would change no
    # walk, and the best set would be chosen by the walks' seeds alone
    (["--params", "astrocpg-cpg-1.13", "--param", "senses.err_floor_rad=0.3:0.6"],
     "--param = 'senses.err_floor_rad=0.3:0.6' is a [senses] value, which no walk here reads"),
    (["--param", "senses.err_floor_rad=0.3:0.6"], "is a [senses] value"),  # not: the set has no [senses]
    (["--params", "astrocpg-cpg-1.3", "--param", "gaits.w_gate=2:4"],
     "--param = 'gaits.w_gate=2:4' is a [gaits] value, which only the multi-gait network reads"),
])
def test_bad_tune_is_refused_before_any_output(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                               argv: list[str], words: str) -> None:
    from astrocpg.cli import main

    out = tmp_path / "never"
    assert main(["tune", "--out", str(out), "--no-progress", *argv]) == 2
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not out.exists() and cap.out == ""


def test_a_gaits_value_is_searched_with_a_gait() -> None:
    """With --gait the walks are the multi-gait network's, which reads [gaits]: the key is searched."""
    spec = make_spec(param=["gaits.w_gate=2:4"], gait="tripod", params="astrocpg-cpg-1.3")
    assert [d.key for d in spec.space] == ["gaits.w_gate"]


def test_a_sqlite_store_in_a_missing_folder_makes_the_folder(tmp_path: Path, monkeypatch) -> None:
    """``--storage sqlite:///new/dir/x.db``: the folders are made (as --out's is) and the tune runs
    and resumes there; a store that then cannot be opened leaves no folder behind."""
    from astrocpg.cli import main
    from astrocpg.experiments.tune.runner import open_storage

    monkeypatch.chdir(tmp_path)
    argv = ["tune", "--param", "motor.coxa_delay=10:30", "--trials", "1", "--seeds", "1", "--duration", "1",
            "--constraint", "none", "--processes", "1", "--no-progress", "--storage", "sqlite:///new/dir/x.db",
            "--out", "out"]
    assert main(argv) == 0
    assert (tmp_path / "new" / "dir" / "x.db").is_file()
    assert main(argv) == 0  # resumed from it: nothing to run
    assert (tmp_path / "new" / "dir" / "x.db").is_file()
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(AstrocpgError) as e:
        open_storage("sqlite:///file/x.db")
    assert e.value.param == "storage" and "'file'" in str(e.value)


def test_a_cmaes_tune_under_constraints_prints_no_optuna_warning(tmp_path: Path) -> None:
    """CMA-ES does not read the constraints (docs/tune.md says so): the tune's output is its own
    lines, not Optuna's warning of it (with the path of Optuna's file) after every trial."""
    r = subprocess.run([*CLI, "--param", "motor.coxa_delay=10:30", "--param", "decoder.coxa_range[1]=0.2:0.45",
                        "--sampler", "cmaes", "--trials", "2", "--seeds", "1", "--duration", "1",
                        "--processes", "1", "--no-progress", "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Warning" not in r.stderr and "CmaEsSampler" not in r.stderr, r.stderr
    assert "2 trials run" in r.stdout


def test_the_default_store_is_in_the_out_folder_whatever_its_name(tmp_path: Path, monkeypatch) -> None:
    """The default store, sqlite:///OUT/tune.db, is OUT's own file when OUT's name holds characters
    a URL reads (it was 'tune x/tune.db' beside it for --out 'tune%20x', a file 'tune' for 'tune?x=1')."""
    from astrocpg.cli import main

    monkeypatch.chdir(tmp_path)
    argv = ["tune", "--param", "motor.coxa_delay=10:30", "--trials", "1", "--seeds", "1", "--duration", "1",
            "--constraint", "none", "--processes", "1", "--no-progress"]
    for name in ("tune%20x", "tune?x=1#2"):
        assert main([*argv, "--out", name]) == 0
        assert (tmp_path / name / "tune.db").is_file(), sorted(p.name for p in tmp_path.iterdir())
        assert main([*argv, "--out", name]) == 0  # resumed from it
        assert json.loads((tmp_path / name / "summary.json").read_text())["trials_reused"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tune%20x", "tune?x=1#2"]


def test_tune_without_optuna_names_the_extra(tmp_path: Path) -> None:
    code = "import sys; sys.modules['optuna'] = None; from astrocpg.cli import main; sys.exit(main())"
    r = subprocess.run([sys.executable, "-c", code, "tune", "--param", "motor.coxa_delay=2:9", "--out",
                        str(tmp_path / "never")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "'optuna'" in err[0] and "pip install 'astrocpg[tune]'" in err[0], err
    assert not (tmp_path / "never").exists()


def test_walk_seeds_are_seedsequence_children() -> None:
    for t, j in ((0, 0), (3, 1), (17, 5)):
        child = np.random.SeedSequence(5).spawn(t + 1)[t].spawn(j + 1)[j]
        assert walk_seed(5, t, j) == int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


def test_judge_walks_unseen_seeds_of_its_own_sequence(tmp_path: Path) -> None:
    from astrocpg.experiments.study import trial_seed
    from astrocpg.experiments.tune.judge import judge
    from astrocpg.experiments.tune.objectives import measure_walk

    j = judge("astrocpg-cpg-1.2", rates="30,50", trials=1, duration_s=3.0, seed=1001, out=tmp_path, processes=1)
    assert [r["rate_hz"] for r in j["per_rate"]] == [30.0, 50.0]
    w = measure_walk(default_params(), {"rate_hz": 50.0, "terrain": "flat", "gait": None, "rep": 0},
                     trial_seed(1001, 1), 3.0, 0.0)
    r50 = j["per_rate"][1]
    assert r50["mean_speed_m_s"] == pytest.approx(w["speed_m_s"], rel=1e-12)
    assert r50["mean_cot"] == pytest.approx(w["cot"], rel=1e-12) and 2.0 < w["cot"] < 6.0
    assert r50["falls"] == 0 and r50["ticks_fewer_than_3_feet"] == w["ticks_fewer_than_3_feet"]


def test_the_shipped_tuned_set_walks_as_documented(tmp_path: Path) -> None:
    """docs/tune.md: 12.39 cm/s at 50 Hz for set 1.2-tuned against 9.19 for 1.2 (10 unseen seeds x
    60 s); here 2 seeds x 60 s of the same sequence, each set's mean within 3 % of its figure."""
    from astrocpg.experiments.tune.judge import judge

    got = {}
    for name, documented in (("astrocpg-cpg-1.2", 0.0919), ("astrocpg-cpg-1.2-tuned", 0.1239)):
        j = judge(name, rates="50", trials=2, duration_s=60.0, seed=1001, out=tmp_path / name, processes=2)
        r = j["per_rate"][0]
        assert r["falls"] == 0 and r["mean_speed_m_s"] == pytest.approx(documented, rel=0.03), (name, r)
        got[name] = r
    assert got["astrocpg-cpg-1.2-tuned"]["mean_speed_m_s"] >= 1.3 * got["astrocpg-cpg-1.2"]["mean_speed_m_s"]
    p = load_params("astrocpg-cpg-1.2-tuned")
    assert p.version == "astrocpg-cpg-1.2-tuned" and p.triplet_bn == default_params().triplet_bn
