"""The ROS layer's pure parts: rate checks, schedules, pacing, the lockstep mailbox.
No roscore needed."""

import math
import threading

import numpy as np
import pytest

from astrocpg.errors import AstrocpgError
from astrocpg.ros.names import check_namespace
from astrocpg.ros.protocol import MAX_RATE_HZ, OnceLog, RateSchedule, Topics, rate_or_reason
from astrocpg.ros.timing import (PERIOD_NS, IterationStats, PacedClock, TickMailbox, nsec_to_tick,
                                 tick_to_nsec)


@pytest.mark.parametrize("bad,why", [(math.nan, "finite rate"), (math.inf, "finite rate"), (-1.0, "0..1000 Hz"),
                                     (MAX_RATE_HZ + 1, "0..1000 Hz"), ("x", "not a number"), (None, "not a number")])
def test_check_rate_rejects(bad, why):
    rate, reason = rate_or_reason(bad)
    assert rate is None and why in reason and repr(bad) in reason


@pytest.mark.parametrize("good", [0.0, 5.0, 30.0, MAX_RATE_HZ])
def test_check_rate_accepts(good):
    assert rate_or_reason(good) == (good, None)


def test_topics_follow_ros_control_convention():
    t = Topics("hexapod/")
    assert t.command("LF_coxa") == "/hexapod/LF_coxa_position_controller/command"
    assert t.input_rate == "/hexapod/input_rate"
    assert Topics("/").command("RH_tibia") == "/RH_tibia_position_controller/command"


@pytest.mark.parametrize("ns", ["/hexapod", "hexapod", "hexapod/", "/robot_2/legs", "_x", "", "/"])
def test_a_namespace_both_ros_versions_take_is_kept(ns):
    assert check_namespace(ns) == ns
    assert Topics(ns).input_rate.endswith("/input_rate")


@pytest.mark.parametrize("ns", ["bad name", "9lives", "/robot/2d", "a-b", "/a//b", "~private", "{node}", "h\u00e9xapod",
                                "x" * 200, None, 3])
def test_a_namespace_that_is_no_ros_graph_name_is_refused_by_name(ns):
    """One rule for ROS 1 and ROS 2 (the nodes, the launches' configs, every --ns): refused
    in one line naming ns and the value, not by rospy or rclpy once the nodes run."""
    for check in (check_namespace, Topics):
        with pytest.raises(AstrocpgError) as e:
            check(ns)
        assert e.value.param == "ns" and str(e.value).startswith(f"ns = {ns!r} "), str(e.value)
    assert "not starting with a digit" in str(e.value) or not isinstance(ns, str) or len(ns) > 180


def test_walk_schedule_is_fig5_compressed_and_round_trips():
    s = RateSchedule.from_spec("walk", 10.0)
    assert list(zip(s.times_s, s.rates_hz)) == [(0.0, 5.0), (2.0, 20.0), (4.0, 30.0), (6.0, 45.0), (8.0, 20.0)]
    assert RateSchedule.from_spec(s.spec()) == s
    odd = RateSchedule.from_spec("walk", 7.0)  # times that %g would round
    assert RateSchedule.from_spec(odd.spec()) == odd


def test_schedule_ticks_match_the_in_process_loop():
    """rate_at_tick resolves segment edges exactly as astrocpg.loop.run_walk does."""
    s = RateSchedule.from_spec("0:5,0.3:20,1.7:45")
    n = 300
    times = np.arange(n) * 0.01
    starts = np.asarray(s.times_s)
    ref = np.asarray(s.rates_hz)[np.searchsorted(starts, times + 1e-12, side="right") - 1]
    assert [s.rate_at_tick(k, 0.01) for k in range(n)] == ref.tolist() == s.rates_at_ticks(n, 0.01).tolist()


@pytest.mark.parametrize("spec", ["0:-5", "0:nan", "1:20", "0:20,0:30", "fast"])
def test_bad_schedules_are_value_errors(spec):
    with pytest.raises(ValueError):
        RateSchedule.from_spec(spec)


def test_tick_stamps_are_exact():
    for k in (0, 1, 99, 123456, 10**7):
        assert nsec_to_tick(tick_to_nsec(k)) == k
    assert tick_to_nsec(1) == PERIOD_NS == 10_000_000


def test_once_log_logs_once_and_counts():
    seen = []
    log = OnceLog(seen.append)
    assert log("a", "first") and not log("a", "again") and log("b", "other")
    assert seen == ["first", "other"] and log.counts == {"a": 2, "b": 1}


def test_mailbox_waits_for_exact_tick_and_detects_out_of_step():
    box = TickMailbox()
    threading.Timer(0.05, box.put, args=(0, "m0")).start()
    assert box.wait_for(0, timeout=2.0) == "m0"
    assert box.wait_for(1, timeout=0.05) is None  # timeout
    box.put(2, "m2")
    assert not box.put(1, "late")  # older than the newest: ignored
    with pytest.raises(LookupError):
        box.wait_for(1, timeout=0.1)


class FakeTime:
    """A virtual clock for PacedClock: sleep advances it, and each reading advances it 1 us
    (so a busy wait ends). The pacing logic is tested without timing the machine."""

    def __init__(self, t: float = 100.0):
        self.t = t

    def perf_counter(self) -> float:
        self.t += 1e-6
        return self.t

    monotonic = perf_counter

    def sleep(self, s: float) -> None:
        self.t += max(float(s), 0.0)


@pytest.fixture
def fake_time(monkeypatch):
    import astrocpg.ros.timing as timing

    ft = FakeTime()
    monkeypatch.setattr(timing, "time", ft)
    return ft


def test_paced_clock_holds_its_period_without_drift(fake_time):
    clk = PacedClock(100.0)
    clk.start()
    for _ in range(500):
        clk.wait_next()
        t = clk.begin()
        fake_time.sleep(0.004)  # 4 ms of work in each 10 ms slot
        clk.end(t)
    start = np.asarray(clk.stats.start_s)
    # absolute deadlines t0 + k * 10 ms: iteration k starts at k * 10 ms, no drift after 500
    np.testing.assert_allclose(start, np.arange(500) * 0.01, atol=1e-4)
    assert clk.stats.misses == 0 and len(clk.stats.exec_s) == 500


def test_paced_clock_counts_a_miss_and_reanchors(fake_time):
    clk = PacedClock(100.0)
    clk.start()
    for k in range(8):
        clk.wait_next()
        t = clk.begin()
        fake_time.sleep(0.035 if k == 2 else 0.001)  # iteration 2 takes three and a half periods
        clk.end(t)
    assert clk.stats.misses == 1 and clk.stats.miss_iterations == [2]
    start = np.asarray(clk.stats.start_s)
    # after the late one, the next iterations start on fresh slots (multiples of 10 ms,
    # after its end), one period apart, not in a burst
    assert start[3] >= start[2] + 0.035
    np.testing.assert_allclose(start[3:] / 0.01, np.round(start[3:] / 0.01), atol=1e-2)
    np.testing.assert_allclose(np.diff(start[3:]), 0.01, atol=1e-4)


def test_paced_clock_fills_its_waits_with_idle_work_but_never_its_last_margin(fake_time):
    """The middleware's callbacks run in the ticking thread's waits (`idle`): each call may
    wait only until IDLE_MARGIN_S before the deadline, and the ticks keep their slots."""
    from astrocpg.ros.timing import IDLE_MARGIN_S

    calls: list[tuple[float, float, float]] = []  # (called at, its timeout, the deadline)
    clk = PacedClock(100.0)
    clk.start()

    def idle(timeout: float) -> None:
        deadline = clk.t0 + clk.k * clk.period
        calls.append((fake_time.t, timeout, deadline))
        fake_time.sleep(min(timeout, 0.0023))  # a callback came after 2.3 ms (or the wait timed out)

    for _ in range(50):
        assert clk.wait_next(idle=idle)
        t = clk.begin()
        fake_time.sleep(0.002)
        clk.end(t)
    at, timeout, deadline = (np.asarray(c) for c in zip(*calls))
    assert len(calls) >= 50 * 3  # about 8 ms of each slot, in pieces of 2.3 ms
    assert np.all(at + timeout <= deadline - IDLE_MARGIN_S + 1e-9)
    np.testing.assert_allclose(np.asarray(clk.stats.start_s), np.arange(50) * 0.01, atol=1e-4)
    assert clk.stats.misses == 0


def test_cpu_steal_reads_proc_stat(tmp_path, monkeypatch):
    """The hypervisor's steal: the 8th number of /proc/stat's cpu line over the clock ticks."""
    import builtins
    import os

    from astrocpg.ros.rtf_figure import cpu_steal_s

    stat = tmp_path / "stat"
    stat.write_text("cpu  100 0 50 9000 3 0 2 250 0 0\ncpu0 50 0 25 4500 1 0 1 125 0 0\n")
    real_open = builtins.open
    monkeypatch.setattr(builtins, "open", lambda f, *a, **k: real_open(stat if f == "/proc/stat" else f, *a, **k))
    assert cpu_steal_s() == pytest.approx(250 / os.sysconf("SC_CLK_TCK"))
    stat.write_text("intr 1 2 3\n")
    assert cpu_steal_s() is None


def test_iteration_summary_fields():
    st = IterationStats()
    for i in range(100):
        st.record(i * 0.01, 0.001 * (1 + (i == 99)), 0.0, False)
    s = st.summary()
    for key in ("iterations", "p50_ms", "p99_ms", "deadline_misses", "real_time_factor",
                "paper_rtf_texec_over_twc"):
        assert key in s
    assert s["iterations"] == 100 and s["deadline_misses"] == 0
    assert s["p50_ms"] == pytest.approx(1.0)
    assert s["paper_rtf_texec_over_twc"] == pytest.approx(0.101)
