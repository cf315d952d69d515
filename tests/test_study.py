"""Studies: seeds by trial index, results.csv the same however the study is spread (local
processes, a real 2-worker Dask cluster on loopback), resumed after an interruption, and a
dead worker costing one trial's rerun."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest

from astrocpg.errors import AstrocpgError
from astrocpg.experiments.study import (
    TIMING_COLUMNS, WALK_COLUMNS, Axis, StudySpec, make_executor, parse_param, parse_values, run_study,
    trial_seed,
)

TESTS = Path(__file__).resolve().parent
VENV_BIN = Path(sys.executable).parent
#: `astrocpg sweep` in a fresh process (the code under test, whichever tree it is in).
SWEEP = [sys.executable, "-c", "import sys; from astrocpg.cli import main; sys.exit(main())", "sweep"]
#: The two-parameter study of the identity and resume tests: 2 coxa delays x 2 rates x 2 trials of 2 s.
STUDY_ARGS = ["--param", "motor.coxa_delay=2:4:2", "--rates", "30,45", "--trials", "2", "--duration", "2",
              "--seed", "11"]


def study_spec() -> StudySpec:
    return StudySpec(axes=(parse_param("motor.coxa_delay=2:4:2"), Axis("rate_hz", (30.0, 45.0))),
                     trials=2, duration_s=2.0, seed=11)


def without_timing(path: Path) -> str:
    """results.csv minus the timing columns (who ran a trial and how long it took)."""
    lines = path.read_text().splitlines()
    n = len(lines[0].split(",")) - len(TIMING_COLUMNS)
    assert lines[0].split(",")[n:] == list(TIMING_COLUMNS)
    return "\n".join(",".join(line.split(",")[:n]) for line in lines) + "\n"


# -- the grid and the seeds ---------------------------------------------------------------

def test_seeds_come_from_seedsequence_by_trial_index() -> None:
    children = np.random.SeedSequence(11).spawn(8)
    for i, child in enumerate(children):
        assert trial_seed(11, i) == int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))
    spec = study_spec()
    assert spec.n_trials == 8
    seeds = [spec.trial(i)["seed"] for i in range(8)]
    assert len(set(seeds)) == 8 and all(0 <= s < 2**63 for s in seeds)
    # Row-major grid, replicates innermost: trial 5 = delay 4, 30 Hz, replicate 1.
    assert spec.trial(5)["inputs"] == {"motor.coxa_delay": 4, "rate_hz": 30.0, "rep": 1}
    # A bigger study keeps the seeds of the trials it shares by index.
    assert StudySpec(axes=spec.axes, trials=5, duration_s=2.0, seed=11).trial(5)["seed"] == seeds[5]


def test_parse_values() -> None:
    assert parse_values("2:10:4", "x") == (2, 6, 10)
    assert parse_values("20:50:5", "x") == tuple(range(20, 51, 5))
    assert parse_values("0.5:1.5:0.5", "x") == (0.5, 1.0, 1.5)
    assert parse_values("tripod,wave", "x") == ("tripod", "wave")
    assert parse_param("triplet_bn.am.vth_mant=100,200") == Axis("triplet_bn.am.vth_mant", (100, 200))
    for bad in ("1:0:1", "1:2:0", "1:2", "a:b:c", "", "1,,2"):
        with pytest.raises(AstrocpgError):
            parse_values(bad, "x")
    with pytest.raises(AstrocpgError):
        parse_param("novalue")


@pytest.mark.parametrize("text, what, words", [
    ("1:200000:1", "x", "lists 200,000 values: a grid axis holds at most 100,000"),
    ("0:" + str(10**30) + ":1", "x", "lists more than 10^12 values"),   # not listed first (nor len(range))
    ("0:1e300:1e-300", "x", "lists more than 10^12 values"),            # HI-LO over STEP is inf
    ("-1e308:1e308:1", "x", "lists more than 10^12 values"),
    ("0:1000:1", "rates", "lists 1,001 rates: a grid holds at most 201"),
])
def test_a_range_of_too_many_values_is_refused_before_it_is_listed(text, what, words) -> None:
    with pytest.raises(AstrocpgError, match=re.escape(words)):
        parse_values(text, what)
    if what != "rates":  # a swept key says the same, naming the whole --param
        with pytest.raises(AstrocpgError, match=re.escape(f"param = 'motor.coxa_delay={text}' {words}")):
            parse_param(f"motor.coxa_delay={text}")


def test_sweep_refuses_a_study_of_too_many_walks_before_it_starts(tmp_path) -> None:
    from astrocpg.experiments.sweep import sweep

    with pytest.raises(AstrocpgError, match=re.escape("trials = 50001 gives 100,002 walks (2 grid cells")):
        sweep(rates=[20, 30], trials=50_001, duration_s=1.0, out=tmp_path / "s")
    assert list(tmp_path.iterdir()) == []


def test_an_input_swept_twice_is_refused_as_written() -> None:
    from astrocpg.experiments.study import check_spec

    twice = (Axis("motor.coxa_delay", (2, 4)), Axis("motor.coxa_delay", (1, 2)))
    with pytest.raises(AstrocpgError, match=re.escape("param = 'motor.coxa_delay=1,2' sweeps motor.coxa_delay again")):
        check_spec(StudySpec(axes=twice, trials=1, duration_s=1.0, seed=1))


def test_the_largest_grids_are_accepted() -> None:
    from astrocpg.checks import MAX_RATES, MAX_TRIALS
    from astrocpg.experiments.grid import parse_rates

    assert len(parse_rates("0:1000:5")) == MAX_RATES
    assert len(parse_values(f"1:{MAX_TRIALS}:1", "x")) == MAX_TRIALS


@pytest.mark.parametrize("argv, words", [
    (["--param", "motor.nosuch=1:2:1"], "motor.nosuch"),
    (["--param", "nosuch=1:2:1"], "is not a parameter of the set"),
    (["--param", "motor.coxa_delay=1:99999:50000"], "motor.coxa_delay"),
    (["--rates", "30,2000"], "2000"),
    (["--trials", "0"], "trials"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
])
def test_bad_study_is_refused_before_any_output(tmp_path: Path, argv: list[str], words: str) -> None:
    out = tmp_path / "o"
    r = subprocess.run([*SWEEP, "--out", str(out), "--no-progress", "--duration", "1", *argv],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()


# -- spread over processes and over a real Dask cluster -------------------------------------

@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    """A `dask scheduler` and two `dask worker` processes on loopback, started here."""
    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")]),
           "ASTROCPG_TEST_MARKERS": str(d / "markers"), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    (d / "markers").mkdir()
    procs = [subprocess.Popen([str(VENV_BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(sched_file)],
                              env=env, stdout=subprocess.DEVNULL, stderr=open(d / "scheduler.log", "w"))]
    try:
        for _ in range(600):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for k in range(2):
            procs.append(subprocess.Popen(
                [str(VENV_BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
                 "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "60", "--name", f"w{k}"],
                env=env, stdout=subprocess.DEVNULL, stderr=open(d / f"worker{k}.log", "w")))
        from distributed import Client

        with Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        yield {"address": address, "markers": d / "markers"}
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("local")
    res = run_study(study_spec(), out, make_executor(processes=2), progress=False)
    assert res.trials_run == 8 and res.trials_reused == 0
    res.save(out)
    return out / "results.csv"


def test_local_study_rows(local_run: Path) -> None:
    lines = local_run.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:5] == ["trial", "seed", "motor.coxa_delay", "rate_hz", "rep"]
    assert set(WALK_COLUMNS) <= set(header)
    rows = [dict(zip(header, line.split(","))) for line in lines[1:]]
    assert [int(r["trial"]) for r in rows] == list(range(8))
    for r in rows:
        assert r["fell"] == "0"
        assert float(r["speed_m_s"]) > 0.01  # walking at 30 and 45 Hz
        assert float(r["energy_sanafe2025_uJ_per_s"]) > float(r["energy_davies2018_uJ_per_s"]) > 0
        assert float(r["energy_davies2018_uJ_per_m"]) > 0
    # Faster at 45 Hz than at 30 Hz, for both delays (mean of the trials).
    for delay in ("2", "4"):
        v = {rate: np.mean([float(r["speed_m_s"]) for r in rows if r["motor.coxa_delay"] == delay
                            and r["rate_hz"] == rate]) for rate in ("30.0", "45.0")}
        assert v["45.0"] > v["30.0"], v
    summary = json.loads((local_run.parent / "summary.json").read_text())
    assert summary["trials_total"] == 8 and summary["falls"] == 0
    for name in ("study_motor_coxa_delay.png", "study_rate_hz.png", "study_heatmap.png"):
        assert (local_run.parent / name).stat().st_size > 1000


def test_dask_cluster_gives_the_same_results_csv(local_run: Path, dask_cluster: dict[str, Any],
                                                 tmp_path: Path) -> None:
    res = run_study(study_spec(), tmp_path, make_executor(scheduler=dask_cluster["address"]), progress=False)
    assert res.trials_run == 8
    assert without_timing(tmp_path / "results.csv") == without_timing(local_run)
    workers = {line.rsplit(",", 1)[1] for line in (tmp_path / "results.csv").read_text().splitlines()[1:]}
    assert len(workers) == 2, f"both workers ran trials: {workers}"


def test_local_dask_cluster_gives_the_same_results_csv(local_run: Path, tmp_path: Path) -> None:
    run_study(study_spec(), tmp_path, make_executor(workers=2), progress=False)
    assert without_timing(tmp_path / "results.csv") == without_timing(local_run)


def test_interrupted_study_resumes(local_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "resumed"
    cmd = [*SWEEP, *STUDY_ARGS, "--processes", "1", "--no-progress", "--out", str(out)]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    csv_path = out / "results.csv"
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline and p.poll() is None:
            if csv_path.exists() and len(csv_path.read_text().splitlines()) >= 4:  # header + 3 trials
                break
            time.sleep(0.05)
        assert p.poll() is None, "the study finished before it could be interrupted"
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the study and its worker process, mid-trial
        p.wait()
    done_before = len(csv_path.read_text().splitlines()) - 1
    assert 3 <= done_before < 8
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["trials_reused"] == done_before and s["trials_run"] == 8 - done_before
    assert without_timing(csv_path) == without_timing(local_run)
    # Nothing left to do: a third run reuses everything.
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert "0 trials run, 8 reused" in r.stdout


def descendants(pid: int) -> set[int]:
    """The processes under ``pid`` (its children, theirs, ...), from /proc."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    out: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {c for c, pp in parents.items() if pp in frontier} - out
        out |= frontier
    return out


def running(pid: int) -> bool:
    """Whether ``pid`` is a process that has not ended (a zombie, ended but not reaped, has)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return False


def stop_with_sigterm(cmd: list[str], ready: Any, workers: int, timeout_s: float = 600,
                      sig: int = signal.SIGTERM, group: bool = False) -> tuple[int, str, set[int]]:
    """Run ``cmd`` until ``ready()`` and ``workers`` worker processes run under it, send it
    (it alone, as `kill` does; its whole process group with ``group``, as a terminal's Ctrl-C
    does) ``sig``; its exit status, its stderr and the processes it had started that still run
    a few seconds after it ended."""
    import tempfile

    log = tempfile.TemporaryFile("w+")  # not a pipe: a process left behind would hold it open
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + timeout_s
        kids: set[int] = set()
        while time.monotonic() < deadline and p.poll() is None:
            kids = descendants(p.pid)
            spawned = [k for k in kids if "spawn_main" in Path(f"/proc/{k}/cmdline").read_text(errors="replace")
                       ] if kids else []
            if len(spawned) >= workers and ready():
                break
            time.sleep(0.05)
        assert p.poll() is None, "the command ended before it could be stopped"
        kids |= descendants(p.pid)
        if group:
            os.killpg(p.pid, sig)
        else:
            p.send_signal(sig)
        p.wait(timeout=120)
        log.seek(0)
        err = log.read()
        left = set(kids)
        for _ in range(100):  # the resource tracker ends once its last writer has
            left = {k for k in left if running(k)}
            if not left:
                break
            time.sleep(0.1)
        return p.returncode, err, left
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)  # the command and whatever it left behind (its session's group)
        except ProcessLookupError:
            pass
        p.wait()
        log.close()


def test_ctrl_c_stops_a_sweep_on_a_local_dask_cluster_in_one_line(tmp_path: Path) -> None:
    """Ctrl-C reaches the sweep's whole process group, its local Dask cluster's worker
    processes included: the one line and exit status 130, no KeyboardInterrupt traceback from
    the workers, none of them left, the finished trials kept."""
    import distributed  # noqa: F401  (the test extra installs it: a missing one fails here, not skips)
    out = tmp_path / "ctrl-c"
    csv_path = out / "results.csv"
    cmd = [*SWEEP, "--rates", "30", "--trials", "3", "--duration", "6", "--workers", "2", "--no-progress",
           "--out", str(out)]

    def one_done() -> bool:
        return csv_path.exists() and len(csv_path.read_text().splitlines()) >= 2  # header + 1 trial

    rc, err, left = stop_with_sigterm(cmd, one_done, workers=2, sig=signal.SIGINT, group=True)
    assert rc == 128 + signal.SIGINT, err
    assert err.strip() == ("astrocpg sweep: interrupted; files already written are kept "
                           "(sweep, tune and reproduce resume from them)"), err
    assert not left, f"processes of the sweep still run: {sorted(left)}"
    assert len(csv_path.read_text().splitlines()) >= 2


def test_sigterm_stops_the_sweep_and_its_workers(tmp_path: Path) -> None:
    """SIGTERM to the sweep alone (not its process group, as Ctrl-C is): its worker processes
    stop with it, the finished trials are kept, one line, exit status 143; a rerun resumes."""
    out = tmp_path / "st"
    csv_path = out / "results.csv"
    cmd = [*SWEEP, "--rates", "30", "--trials", "3", "--duration", "6", "--processes", "2", "--no-progress",
           "--out", str(out)]

    def two_done() -> bool:
        return csv_path.exists() and len(csv_path.read_text().splitlines()) >= 3  # header + 2 trials

    rc, err, left = stop_with_sigterm(cmd, two_done, workers=2)
    assert rc == 128 + signal.SIGTERM, err
    assert err.strip() == ("astrocpg sweep: interrupted by SIGTERM; files already written are kept "
                           "(sweep, tune and reproduce resume from them)"), err
    assert not left, f"processes of the sweep still run: {sorted(left)}"
    rows = csv_path.read_text().splitlines()
    assert 3 <= len(rows) <= 4, rows  # the finished trials (the third one may have finished as it was stopped)


def test_resume_refuses_another_study(local_run: Path, tmp_path: Path) -> None:
    import shutil

    shutil.copy(local_run, tmp_path / "results.csv")
    shutil.copy(local_run.parent / "study.json", tmp_path / "study.json")
    other = StudySpec(axes=study_spec().axes, trials=2, duration_s=2.0, seed=12)
    with pytest.raises(AstrocpgError, match="differs from the study in") as e:
        run_study(other, tmp_path, make_executor(processes=1), progress=False)
    assert e.value.param == "seed" and e.value.value == 12, str(e.value)


def _folder_of(spec: StudySpec, d: Path) -> Path:
    """A folder that holds ``spec``'s study (its study.json and a results.csv)."""
    (d / "study.json").write_text(json.dumps({"study": spec.to_dict(), "digest": spec.digest()}))
    (d / "results.csv").write_text(",".join(spec.header) + "\n")
    return d


@pytest.mark.parametrize("change, param, message", [
    (dict(seed=12), "seed", "seed = 12 differs from the study in {d!r}, which has 11: resume it with its own values"),
    (dict(trials=3, duration_s=4.0), "trials", "trials = 3 differs from the study in {d!r}, which has 2; duration differs too"),
    (dict(axes=(parse_param("motor.coxa_delay=2:4:2"), Axis("rate_hz", (30.0, 50.0)))), "rates",
     "rates = '30,50' differs from the study in {d!r}, which has 30,45:"),
    (dict(axes=(Axis("rate_hz", (30.0, 45.0)),)), "param",
     "param (not given: no swept parameter) differs from the study in {d!r}, which has motor.coxa_delay=2,4:"),
    (dict(axes=(parse_param("motor.coxa_delay=2:4:2"), Axis("terrain", ("flat",)), Axis("rate_hz", (30.0, 45.0)))),
     "terrain", "terrain = 'flat' differs from the study in {d!r}, which has none (flat ground, no terrain column):"),
    (dict(axes=(parse_param("motor.coxa_delay=2:4:2"), Axis("senses", ("on",)), Axis("rate_hz", (30.0, 45.0)))),
     "senses", "senses = 'on' differs from the study in {d!r}, which has none (senses off, no senses column):"),
    ("astrocpg-cpg-1.2", "params", "params differs from the study in {d!r}, which has the package's parameter set"),
])
def test_resume_of_another_study_names_the_field_that_differs(tmp_path: Path, change, param, message) -> None:
    """As a tune's: the first option that differs, its value now and in the folder, the others that differ."""
    import dataclasses

    d = _folder_of(study_spec(), tmp_path)
    if isinstance(change, str):  # a parameter set's name: its tables are the study's
        from astrocpg.cpg.params import load_params

        change = dict(base_params=load_params(change).to_dict())
    with pytest.raises(AstrocpgError) as e:
        run_study(dataclasses.replace(study_spec(), **change), d, make_executor(processes=1), progress=False)
    assert e.value.param == param and str(e.value).startswith(message.format(d=str(d))), str(e.value)
    assert "\n" not in str(e.value) and "'none'" not in str(e.value)


def test_resume_without_an_axis_the_study_has_says_what_it_walks_in_words(tmp_path: Path) -> None:
    """A study crossed with terrains, resumed without --terrain: the refusal says what the
    option's absence walks (flat ground), not a value nobody typed ('none')."""
    import dataclasses

    stored = dataclasses.replace(study_spec(), axes=(*study_spec().axes[:1], Axis("terrain", ("flat", "rough:15")),
                                                     *study_spec().axes[1:]))
    d = _folder_of(stored, tmp_path)
    with pytest.raises(AstrocpgError) as e:
        run_study(study_spec(), d, make_executor(processes=1), progress=False)
    assert e.value.param == "terrain" and not e.value.has_value, str(e.value)
    assert str(e.value).startswith(f"terrain (not given: flat ground, no terrain column) differs from the study in "
                                   f"{str(d)!r}, which has flat,rough:15: resume it"), str(e.value)


# -- a worker that dies mid-trial ------------------------------------------------------------

def crash_once_trial(inputs: dict[str, Any], seed: int, duration_s: float,
                     base_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """A stand-in trial: records each attempt; trial with rep 1 at 30 Hz kills its process the first time."""
    markers = Path(os.environ["ASTROCPG_TEST_MARKERS"])
    key = f"{inputs['rate_hz']}-{inputs['rep']}"
    attempt = len(list(markers.glob(f"{key}.*")))
    (markers / f"{key}.{attempt}").write_text(str(os.getpid()))
    time.sleep(0.2)
    if key == "30.0-1" and attempt == 0:
        os._exit(17)  # the worker process dies mid-trial
    return {"speed_m_s": float(seed % 1000) / 1000, "fell": 0}


def crash_spec() -> StudySpec:
    return StudySpec(axes=(Axis("rate_hz", (30.0, 45.0)),), trials=4, duration_s=1.0, seed=3,
                     trial_fn="test_study:crash_once_trial", columns=("speed_m_s", "fell"))


def test_dead_dask_worker_costs_one_trial_rerun(dask_cluster: dict[str, Any], tmp_path: Path) -> None:
    markers = dask_cluster["markers"]
    res = run_study(crash_spec(), tmp_path, make_executor(scheduler=dask_cluster["address"]), progress=False)
    assert res.trials_run == 8 and len(res.rows) == 8
    attempts = sorted(p.name for p in markers.iterdir())
    assert attempts.count("30.0-1.1") == 1 and len(attempts) == 9, attempts  # 8 trials + one rerun


def test_dead_local_process_reruns_only_unfinished_trials(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    markers = tmp_path / "markers"
    markers.mkdir()
    monkeypatch.setenv("ASTROCPG_TEST_MARKERS", str(markers))
    monkeypatch.syspath_prepend(str(TESTS))
    res = run_study(crash_spec(), tmp_path / "out", make_executor(processes=2), progress=False)
    assert len(res.rows) == 8
    finished_first = {p.name.rsplit(".", 1)[0] for p in markers.glob("*.0")}
    assert len(finished_first) == 8
    # The crash breaks the pool: the dead trial runs again, and so do the trials in flight beside
    # it (the other process's, and a result on its way back when the pool broke), not the study.
    reruns = [p for p in markers.iterdir() if not p.name.endswith(".0")]
    assert 1 <= len(reruns) <= 3 and any(p.name == "30.0-1.1" for p in reruns), sorted(p.name for p in reruns)


# -- astrocpg sweep on the study runner ------------------------------------------------------

def test_sweep_command_crosses_parameters_and_terrain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from astrocpg.cli import main

    out = tmp_path / "sweep"
    assert main(["sweep", "--param", "motor.coxa_delay=2:4:2", "--rates", "30,45", "--terrain", "flat,rough:10",
                 "--trials", "2", "--duration", "2", "--processes", "2", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["rates_hz"] == [30.0, 45.0] and s["terrain"] == ["flat", "rough:10"]
    assert s["swept"] == {"motor.coxa_delay": [2, 4], "terrain": ["flat", "rough:10"], "rate_hz": [30.0, 45.0]}
    assert s["trials_total"] == 16 and s["falls"] == 0
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[0].startswith("trial,seed,motor.coxa_delay,terrain,rate_hz,rep,") and len(rows) == 17
    header = rows[0].split(",")
    table = [dict(zip(header, line.split(","))) for line in rows[1:]]
    # Every figure per combination of the swept inputs, never pooled across them: each
    # combination's mean, min and max at a rate are those of its own two trials in results.csv.
    assert "mean_speed_m_s" not in s  # a pooled per-rate mean would average delays and terrains
    combos = s["combinations"]
    assert [c["inputs"] for c in combos] == [{"motor.coxa_delay": d, "terrain": t}
                                             for d in (2, 4) for t in ("flat", "rough:10")]
    printed = capsys.readouterr().out
    for c in combos:
        assert c["label"] == f"motor.coxa_delay={c['inputs']['motor.coxa_delay']}, terrain={c['inputs']['terrain']}"
        assert c["trials"] == 2 and all(v > 0 for v in c["energy_uJ_per_s"]["sanafe2025"])
        for k, rate in enumerate((30.0, 45.0)):
            mine = [float(r["speed_m_s"]) for r in table if r["motor.coxa_delay"] == str(c["inputs"]["motor.coxa_delay"])
                    and r["terrain"] == c["inputs"]["terrain"] and float(r["rate_hz"]) == rate]
            assert len(mine) == 2 and sorted(c["trial_speeds_m_s"][k]) == sorted(mine)
            assert (c["min_speed_m_s"][k], c["max_speed_m_s"][k]) == (min(mine), max(mine))
            assert c["mean_speed_m_s"][k] == pytest.approx(np.mean(mine), rel=1e-12)
            # stdout: the combination's heading, then its own mean and range at each rate.
            line = (f"{rate:5g} Hz: {100 * np.mean(mine):6.2f} cm/s "
                    f"(range {100 * min(mine):.2f}-{100 * max(mine):.2f} over 2 trials)")
            block = printed.split(c["label"] + ":\n", 1)[1].split(":\n", 1)[0]
            assert line in block, (line, printed)
    # The study's per-axis figures are per combination of the other swept inputs too.
    per_delay = s["per_axis"]["motor.coxa_delay"]["speed_m_s"]
    assert [e["fixed"] for e in per_delay] == [{"terrain": t, "rate_hz": r} for t in ("flat", "rough:10")
                                               for r in (30.0, 45.0)]
    assert all(e["n"] == [2, 2] for e in per_delay)
    assert (out / "speeds.csv").read_text().splitlines()[0] == \
        "rate_hz,motor.coxa_delay,terrain,trial,seed,mean_speed_m_s,ticks_with_fewer_than_3_feet_down"
    for name in ("sweep.png", "study_motor_coxa_delay.png", "study_rate_hz.png", "study_heatmap.png"):
        assert (out / name).stat().st_size > 1000


def test_sweep_of_rates_alone_keeps_fig6_figures_at_the_top(tmp_path: Path) -> None:
    from astrocpg.experiments.sweep import sweep

    r = sweep(rates="30,45", trials=2, duration_s=2.0, processes=1, progress=False)
    s = r.summary
    assert len(s["combinations"]) == 1 and s["combinations"][0]["inputs"] == {}
    for k in ("mean_speed_m_s", "min_speed_m_s", "max_speed_m_s", "trial_speeds_m_s"):
        assert s[k] == s["combinations"][0][k]
    assert [len(x) for x in s["trial_speeds_m_s"]] == [2, 2]
    assert r.lines()[0].startswith("   30 Hz: ") and "over 2 trials" in r.lines()[0]


@pytest.mark.parametrize("argv, words", [
    (["--terrain", "lava:3"], "--terrain"),
    (["--param", "decoder.nosuch=1,2"], "decoder.nosuch"),
    (["--processes", "2", "--workers", "2"], "--workers"),
    # a parameter no walk of the sweep reads would change nothing: the trials would differ by seed alone
    (["--params", "astrocpg-cpg-1.13", "--param", "senses.err_floor_rad=0.3,0.6"],
     "--param = 'senses.err_floor_rad=0.3,0.6' is a [senses] value, which no walk here reads"),
    (["--params", "astrocpg-cpg-1.13", "--param", "senses.err_floor_rad=0.3,0.6", "--senses", "off"],
     "add walks with them: --senses on, or off,on"),
    (["--params", "astrocpg-cpg-1.3", "--param", "gaits.w_gate=2,4"],
     "--param = 'gaits.w_gate=2,4' is a [gaits] value, which only the multi-gait network reads"),
])
def test_sweep_command_refuses_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                         words: str) -> None:
    from astrocpg.cli import main

    out = tmp_path / "never"
    assert main(["sweep", "--out", str(out), "--duration", "1", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0], err
    assert not out.exists()


def test_a_senses_value_is_swept_on_a_set_without_senses(tmp_path: Path) -> None:
    """The paper's set has no [senses]; --senses on walks it with SENSES_VERSION's. A --param of a
    [senses] value changes those (it was refused: the set has no [senses] section to change), and
    at the default's own value the walk is the plain --senses on walk."""
    from astrocpg.cli import main
    from astrocpg.cpg.senses import DEFAULT_SENSES

    floor = DEFAULT_SENSES.err_floor_rad
    common = ["--senses", "on", "--terrain", "steps:40", "--rates", "35", "--trials", "1", "--duration", "2",
              "--processes", "1", "--no-progress"]
    assert main(["sweep", *common, "--param", f"senses.err_floor_rad={floor:g},3", "--out", str(tmp_path / "a")]) == 0
    assert main(["sweep", *common, "--out", str(tmp_path / "b")]) == 0

    def speeds(out: Path) -> list[float]:
        rows = [line.split(",") for line in (out / "results.csv").read_text().splitlines()]
        return [float(r[rows[0].index("speed_m_s")]) for r in rows[1:]]

    assert speeds(tmp_path / "a")[0] == speeds(tmp_path / "b")[0]  # the same seed, the same senses
    assert main(["sweep", *common, "--param", "senses.err_floor_rad=-1", "--out", str(tmp_path / "c")]) == 2


def test_sweep_command_crosses_gaits(tmp_path: Path) -> None:
    from astrocpg.cli import main

    out = tmp_path / "gaits"
    assert main(["sweep", "--rates", "35", "--gait", "tripod,wave", "--trials", "1", "--duration", "6",
                 "--processes", "2", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["gait"] == ["tripod", "wave"] and s["falls"] == 0
    rows = [line.split(",") for line in (out / "results.csv").read_text().splitlines()]
    assert rows[0][:5] == ["trial", "seed", "gait", "rate_hz", "rep"]
    speed = {r[2]: float(r[rows[0].index("speed_m_s")]) for r in rows[1:]}
    assert speed["tripod"] > 2 * speed["wave"] > 0  # docs/gaits.md: the wave is the slow gait


# -- behaviour kept across changes of the study code ------------------------------------------

#: results.csv (timing columns aside) of `sweep --param motor.coxa_delay=10,20 --rates 30,45
#: --trials 1 --duration 3 --seed S`, as the single-module study code wrote it (SHA-256).
RESULTS_SHA256 = {
    1: "fb111513f72b6e70a2c007b1385f4d6e6eb8ee0278938783e66f3756bb560b30",
    2: "f1cd8ff9b6bf56d2f8249b0d4fa9a920c7a280ff27d702213836721ff6ff4333",
    3: "65cba0bdb653af197f3f4132e62bf5961491d2ff2f7da0001bd05dc196ab8835",
}


@pytest.mark.parametrize("seed", sorted(RESULTS_SHA256))
def test_results_csv_unchanged_for_the_same_seed(tmp_path: Path, seed: int) -> None:
    import hashlib

    spec = StudySpec(axes=(Axis("motor.coxa_delay", (10, 20)), Axis("rate_hz", (30.0, 45.0))), trials=1,
                     duration_s=3.0, seed=seed)
    run_study(spec, tmp_path, make_executor(processes=1), progress=False)
    assert hashlib.sha256(without_timing(tmp_path / "results.csv").encode()).hexdigest() == RESULTS_SHA256[seed]


@pytest.mark.parametrize("argv", [
    ["sweep", "--rates", "30", "--trials", "1", "--duration", "1", "--no-progress"],
    ["tune", "--param", "motor.coxa_delay=10:20", "--trials", "1", "--seeds", "1", "--duration", "1", "--no-progress"],
    ["reproduce", "--quick"],
], ids=["sweep", "tune", "reproduce"])
@pytest.mark.parametrize("address, needle", [
    ("tcp://127.0.0.1:1", "cannot be reached (Connection refused): is a Dask scheduler running there?"),
    ("tcp://127.0.0.1:99999", "has no port number in 0..65535"),
], ids=["nothing-listens", "port-out-of-range"])
def test_a_scheduler_that_is_not_there_is_one_line_before_anything_is_written(tmp_path: Path, argv: list[str],
                                                                               address: str, needle: str) -> None:
    """--scheduler at an address where no scheduler runs (or no port can be): one line naming it,
    exit status 2, no output folder; not a traceback after 30 s and the study's first files."""
    import distributed  # noqa: F401  (the test extra installs it: a missing one fails here, not skips)
    out = tmp_path / "never"
    r = subprocess.run([sys.executable, "-m", "astrocpg", *argv, "--scheduler", address, "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    err = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(err) == 1, r.stderr[-3000:]
    assert f"--scheduler = '{address}' {needle}" in err[0], err
    assert not out.exists() and r.stdout == ""


@pytest.mark.parametrize("flag", [["--scheduler", "tcp://127.0.0.1:1"], ["--workers", "2"]])
def test_dask_run_without_distributed_names_the_extra(tmp_path: Path, flag: list[str]) -> None:
    # A plain install (no cluster extra): the import of distributed fails as it would there.
    code = "import sys; sys.modules['distributed'] = None; from astrocpg.cli import main; sys.exit(main())"
    out = tmp_path / "never"
    r = subprocess.run([sys.executable, "-c", code, "sweep", *flag, "--out", str(out), "--no-progress"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and flag[0] in err[0], err
    assert "'distributed'" in err[0] and "pip install 'astrocpg[cluster]'" in err[0], err
    assert not out.exists() and r.stdout == ""


SCRIPT = """import astrocpg
{indent_head}r = astrocpg.sweep(rates="30", trials=1, duration_s=1.0, processes=1, progress=False)
{indent}print("speed", r.summary["mean_speed_m_s"][0])
"""


def test_sweep_from_a_script_without_main_guard_fails_at_once(tmp_path: Path) -> None:
    script = tmp_path / "unguarded.py"
    script.write_text(SCRIPT.format(indent_head="", indent=""))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 1 and "speed" not in r.stdout
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("astrocpg.errors.AstrocpgError: sweep() runs its trials in new processes"), r.stderr
    assert 'if __name__ == "__main__":' in last and "unguarded.py" in last and "line 2" in last
    assert "RuntimeError" not in r.stderr and r.stderr.count("Traceback") == 1  # no worker started


def test_sweep_from_a_script_with_main_guard_runs(tmp_path: Path) -> None:
    script = tmp_path / "guarded.py"
    script.write_text(SCRIPT.format(indent_head='if __name__ == "__main__":\n    ', indent="    "))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout.split()[-1]) > 0.01


@pytest.mark.parametrize("where", ["processes=2", "workers=2"])
def test_sweep_from_a_piped_script_runs(tmp_path: Path, where: str) -> None:
    """``python - < study.py``: the script's file name is ``<stdin>``; the spawned workers (local
    processes, a local Dask cluster's) must not try to re-run it (they need none of it)."""
    script = SCRIPT.format(indent_head="", indent="").replace("processes=1", where)
    r = subprocess.run([sys.executable, "-"], input=script, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout.split()[-1]) > 0.01 and "Traceback" not in r.stderr


def test_sweep_through_python_m_astrocpg_runs(tmp_path: Path) -> None:
    """A package's __main__ is never re-imported by spawned workers: no guard is needed there."""
    r = subprocess.run([sys.executable, "-m", "astrocpg", "sweep", "--rates", "30", "--trials", "2", "--duration", "1",
                        "--processes", "2", "--no-progress", "--out", str(tmp_path / "s")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "2 trials run, 0 reused" in r.stdout


def test_a_standing_robot_prints_zero_not_minus_zero(tmp_path):
    """A standing robot drifts by fractions of a millimetre; the printed speed is 0.00, never -0.00."""
    from astrocpg.experiments.sweep import sweep

    for seed in (1, 2, 3):
        r = sweep(rates=[20.0], trials=2, duration_s=1.0, seed=seed, processes=1, progress=False,
                  out=tmp_path / f"s{seed}")
        minus_zero = re.compile(r"(^|[\s(]|-)-0\.00\b")  # "-0.00" as a number, not the range's dash
        assert r.lines() and not any(minus_zero.search(line) for line in r.lines()), r.lines()


def test_a_refused_param_is_shown_as_swept_not_as_its_first_value(tmp_path):
    from astrocpg import AstrocpgError
    from astrocpg.experiments.sweep import sweep

    with pytest.raises(AstrocpgError) as e:
        sweep(rates=[30.0], trials=1, duration_s=1.0, param=["motor.nothing=1:2:1"], processes=1, progress=False,
              out=tmp_path / "s")
    assert e.value.param == "param" and "'motor.nothing=1:2:1'" in str(e.value) and "unknown parameter" in str(e.value)
    assert not (tmp_path / "s").exists()
    with pytest.raises(AstrocpgError) as e:  # an Axis built in Python has no text: its values are shown
        sweep(rates=[30.0], trials=1, duration_s=1.0, param=[Axis("motor.nothing", (1, 2))], processes=1,
              progress=False, out=tmp_path / "s")
    assert "'motor.nothing=1,2'" in str(e.value)


def test_sweep_takes_a_list_element_as_tune_does(tmp_path: Path) -> None:
    """``--param decoder.coxa_range[1]=a,b`` sweeps one end of the coxa stroke (tune's KEY[i]):
    each trial walks with that element set and the other kept, the plot's file name has no brackets,
    and an element the list does not have is refused naming the axis as written."""
    from astrocpg.cli import main
    from astrocpg.cpg.params import default_params
    from astrocpg.experiments.study.spec import params_for
    from astrocpg.experiments.sweep import sweep

    base = default_params().decoder.coxa_range
    p = params_for({"decoder.coxa_range[1]": 0.2, "rate_hz": 30.0}, None)
    assert tuple(p.decoder.coxa_range) == (base[0], 0.2)
    out = tmp_path / "s"
    assert main(["sweep", "--param", "decoder.coxa_range[1]=0.2,0.3", "--rates", "30", "--trials", "1",
                 "--duration", "1", "--processes", "1", "--no-progress", "--out", str(out)]) == 0
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[0].startswith("trial,seed,decoder.coxa_range[1],rate_hz,") and len(rows) == 3
    assert (out / "study_decoder_coxa_range_1.png").is_file()
    with pytest.raises(AstrocpgError) as e:
        sweep(rates=[30.0], trials=1, duration_s=1.0, param=["decoder.coxa_range[2]=0.2,0.3"], processes=1,
              progress=False, out=tmp_path / "t")
    assert e.value.param == "param" and "'decoder.coxa_range[2]=0.2,0.3'" in str(e.value)
    assert "no element 2" in str(e.value) and not (tmp_path / "t").exists()


def pid_trial(inputs: dict[str, Any], seed: int, duration_s: float,
              base_params: dict[str, Any] | None = None) -> dict[str, Any]:
    """A stand-in trial that returns at once: the process that ran it."""
    return {"pid": os.getpid()}


def test_an_idle_local_worker_takes_ctrl_c_silently(tmp_path: Path, capfd: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    """Ctrl-C reaches every process of the group: a local worker waiting for its next trial (a
    tune's pool between batches) printed a KeyboardInterrupt traceback and died. It ignores
    SIGINT; the study stops it as it stops."""
    from astrocpg.experiments.study.executors import LocalExecutor

    monkeypatch.syspath_prepend(str(TESTS))
    payload = {"index": 0, "fn": "test_study:pid_trial", "inputs": {}, "seed": 1, "duration_s": 1.0,
               "base_params": None}
    with LocalExecutor(1, keep_pool=True) as ex:
        pid = list(ex.run([payload]))[0]["measured"]["pid"]
        time.sleep(0.5)  # the worker is idle now, waiting for its next trial
        os.kill(pid, signal.SIGINT)
        time.sleep(1.0)
        alive = ex._pool._processes[pid].is_alive()
        assert alive, "the worker died of the Ctrl-C"
        again = list(ex.run([{**payload, "index": 1}]))[0]["measured"]["pid"]
    assert again == pid
    err = capfd.readouterr().err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err


def test_a_python_sweep_saved_to_a_folder_is_resumed_by_the_command(tmp_path: Path) -> None:
    """sweep(...).save(DIR) writes study.json beside results.csv, so the same sweep run later as a
    command into DIR reuses every trial (it re-ran them all and replaced results.csv)."""
    from astrocpg.experiments.sweep import sweep

    d = tmp_path / "s"
    r = sweep(rates="30", trials=2, duration_s=1.0, seed=5, processes=1, progress=False)
    r.save(d)
    assert (d / "study.json").is_file()
    before = (d / "results.csv").read_text()
    c = subprocess.run([sys.executable, "-m", "astrocpg", "sweep", "--rates", "30", "--trials", "2", "--duration", "1",
                        "--seed", "5", "--processes", "1", "--no-progress", "--out", str(d)],
                       capture_output=True, text=True, timeout=300)
    assert c.returncode == 0, c.stderr
    assert "0 trials run, 2 reused" in c.stdout, c.stdout
    assert (d / "results.csv").read_text() == before
