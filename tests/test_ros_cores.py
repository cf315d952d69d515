"""What the ROS 1 and ROS 2 nodes share, without a middleware: the CPG node's core (its
tick against the controller's own, the paced loop and its publishing) and the
simulator's joint-command rules. No roscore, no rclpy."""

import gc
import math
import threading
import time

import numpy as np
import pytest

from astrocpg.ros.cpg_core import CpgCore, CpgOutputs, Liveness, TickOut, run_paced
from astrocpg.ros.sim_core import JointTargets
from astrocpg.ros.timing import PERIOD_S, PacedClock

JOINTS = ("a", "b", "c")


# -- the CPG node's core ------------------------------------------------------------------
@pytest.mark.parametrize("seed", [1, 7])
def test_core_ticks_as_the_controller_does_and_logs_each_tick(tmp_path, seed):
    from astrocpg.cpg.gaits import GaitController

    core = CpgCore(seed=seed, initial_rate=30.0, schedule="0:20,0.05:40", duration_s=0.1, log=True)
    ref = GaitController(seed=seed)
    outs = [core.step(k) for k in range(core.n_ticks or 0)]
    assert core.n_ticks == 10 and core.ticks_done == 10
    for k, o in enumerate(outs):
        want_rate = 20.0 if k < 5 else 40.0
        r = ref.tick(want_rate)
        assert o.rate == want_rate
        assert o.targets == np.asarray(r.targets, dtype=np.float64).tolist()  # bit for bit
        assert o.counts == np.asarray(r.counts).tolist()
    core.write_outputs(str(tmp_path / "stats.json"), str(tmp_path / "log.npz"), PacedClock(), {"ticks": 10})
    log = np.load(tmp_path / "log.npz")
    assert log["targets"].shape == (10, 12) and log["counts"].shape == (10, len(core.motor_names))
    np.testing.assert_array_equal(log["rates"], [20.0] * 5 + [40.0] * 5)
    assert (tmp_path / "stats.npz").exists() and "ticks" in (tmp_path / "stats.json").read_text()


class _RecordingSenses:
    """Stands in for `ros.senses.TopicSenses` (isolates the core's order of calls from ROS)."""

    def __init__(self) -> None:
        self.calls: list = []

    def feed(self, ctl, tick, pose, params, wait_s, stop):
        self.calls.append(("feed", tick, wait_s))
        return ("senses:late", "late") if tick == 1 else None

    def command(self, targets):
        self.calls.append(("command", len(targets)))


def test_core_feeds_the_senses_before_each_tick_and_tells_them_the_targets_after():
    core = CpgCore(seed=1, initial_rate=30.0, duration_s=0.03)
    senses, warned = _RecordingSenses(), []
    core.feel_from(senses, 2.5, None, warned.append)
    for k in range(3):
        core.step(k)
    assert senses.calls == [c for k in range(3) for c in (("feed", k, 2.5), ("command", 12))]
    assert warned == [None, ("senses:late", "late"), None]


def test_a_bad_initial_rate_is_refused_naming_it():
    from astrocpg.errors import AstrocpgError

    with pytest.raises(AstrocpgError, match="initial_rate"):
        CpgCore(initial_rate=math.nan)


class _Pub:
    def __init__(self, log, name, delay=0.0):
        self.log, self.name, self.delay = log, name, delay

    def publish(self, m):
        time.sleep(self.delay)
        self.log.append((self.name, getattr(m, "data", None)))


class _Msg:
    def __init__(self):
        self.data = None
        self.position = None
        self.header = type("H", (), {"stamp": None})()


def _outputs(log, paced=False, delay=0.0):
    return CpgOutputs([_Pub(log, f"cmd{i}", delay) for i in range(3)], _Pub(log, "bundle"), _Pub(log, "counts"),
                      _Pub(log, "applied"), [_Msg() for _ in range(3)], _Msg(), _Msg(), _Msg(), paced=paced)


def test_outputs_lockstep_publish_every_topic_the_bundle_last():
    log = []
    out = _outputs(log)
    out.publish(TickOut(0, [0.1, 0.2, 0.3], [1, 2], 30.0), stamp="t0")
    assert [n for n, _ in log] == ["cmd0", "cmd1", "cmd2", "counts", "applied", "bundle"]
    assert log[:3] == [("cmd0", 0.1), ("cmd1", 0.2), ("cmd2", 0.3)] and log[4] == ("applied", 30.0)


def test_paced_loop_times_the_bundle_and_publishes_the_rest_after_every_tick_in_order():
    log: list = []
    out = _outputs(log, paced=True)
    clock = PacedClock()
    stop = threading.Event()
    timed_at_after, seen_at_after = [], []

    def tick(k):
        o = TickOut(k, [float(k)] * 3, [k], 30.0)
        out.publish(o, stamp=k)
        return o

    def after(o, t):
        timed_at_after.append(len(clock.stats.exec_s))  # the iteration was timed before
        seen_at_after.append([n for n, _ in log[-1:]])  # ... with the bundle its last message
        out.after_tick(o, t)

    gc_was = gc.isenabled()
    start, end = run_paced(clock, stop, 20, tick, after)
    assert gc.isenabled() == gc_was and end > start
    assert timed_at_after == list(range(1, 21)) and all(s == ["bundle"] for s in seen_at_after)
    assert [n for n, _ in log].count("bundle") == 20 and len(log) == 20 * 6  # nothing dropped
    assert [v for n, v in log if n == "cmd0"] == [float(k) for k in range(20)]  # in order
    assert len(out.done_s) == 20 and out.summary()["all_published_late"] == out.late


def test_a_tick_whose_messages_left_after_its_slot_is_counted_late():
    out = _outputs([], paced=True, delay=0.001)  # 3 x 1 ms of per-joint commands
    out.after_tick(TickOut(0, [0.0] * 3, [0], 30.0), time.perf_counter() + 1.0)  # a slot that ends later
    out.after_tick(TickOut(1, [0.0] * 3, [0], 30.0), time.perf_counter() - 0.5)  # began long before
    assert out.late == 1 and out.done_s[1] > PERIOD_S
    assert out.summary()["all_published_late"] == out.late


def test_liveness_says_once_when_a_topic_goes_quiet_and_once_when_it_resumes(monkeypatch):
    import astrocpg.ros.cpg_core as core

    now = [100.0]
    monkeypatch.setattr(core.time, "monotonic", lambda: now[0])
    live = Liveness(1.0)
    assert live.check() is None  # never seen: nothing to say
    live.seen()
    now[0] += 0.5
    assert live.check() is None
    now[0] += 1.0
    assert live.check() == "stale" and live.check() is None
    live.seen()
    assert live.check() == "resumed" and live.check() is None


# -- the simulator's joint commands -------------------------------------------------------
def test_paced_targets_take_per_joint_commands_and_bundles_and_refuse_bad_entries():
    jt = JointTargets(JOINTS, lockstep=False, hold_s=0.5, bundle_topic="/ns/joint_command")
    assert jt.on_joint(1, 0.25) == []
    [(key, text)] = jt.on_joint(2, math.nan)
    assert key == "cmd:2" and "non-finite" in text and "c" in text and "holding 0.0000 rad" in text
    warns = jt.on_bundle(0, ["a", "zz", "c"], [0.5, 1.0, math.inf])
    np.testing.assert_array_equal(jt.latest(), [0.5, 0.25, 0.0])  # a set, c held, b untouched
    assert {k for k, _ in warns} == {"unknown:zz", "bundle:nan:c"}
    assert any("known: a, b, c" in t for _, t in warns)
    warns = jt.on_bundle(1, ["a", "b"], [1.0])
    assert warns[0][0] == "bundle:len" and "2 names but 1 positions" in warns[0][1]
    np.testing.assert_array_equal(jt.latest(), [0.5, 0.25, 0.0])


def test_lockstep_targets_take_the_stamped_bundle_of_each_tick_only():
    jt = JointTargets(JOINTS, lockstep=True, hold_s=0.5, bundle_topic="/ns/joint_command")
    assert jt.on_joint(0, 0.7) == []  # per-joint commands do not step a lockstep run
    np.testing.assert_array_equal(jt.latest(), [0.0, 0.0, 0.0])
    assert jt.on_bundle(0, ["b"], [0.3]) == []
    parsed = jt.box.wait_for(0, 0.1)
    np.testing.assert_array_equal(jt.apply(parsed), [0.0, 0.3, 0.0])
    assert jt.on_bundle(2, ["a"], [0.1]) == []
    assert jt.on_bundle(1, ["a"], [0.2])[0][0] == "bundle:stale"  # older than the newest
    np.testing.assert_array_equal(jt.apply(jt.box.wait_for(2, 0.1)), [0.1, 0.3, 0.0])


def test_targets_are_held_when_commands_stop(monkeypatch):
    import astrocpg.ros.cpg_core as core

    now = [10.0]
    monkeypatch.setattr(core.time, "monotonic", lambda: now[0])
    jt = JointTargets(JOINTS, lockstep=False, hold_s=0.5, bundle_topic="/ns/joint_command")
    assert jt.hold_change() is None
    jt.on_bundle(0, ["a"], [0.1])
    now[0] += 0.6
    assert jt.hold_change() == "stale"
    jt.on_joint(0, 0.2)
    assert jt.hold_change() == "resumed"
