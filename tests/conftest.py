"""Fixtures shared by the ROS test modules: one roscore and one rospy node per test process."""

from __future__ import annotations

import pytest

from astrocpg.ros.master import SETUP_HINT, Roscore, apply_loopback_env


@pytest.fixture(scope="session")
def roscore():
    """The loopback roscore that scripts/with_roscore.sh started (reused, never a stranger's)."""
    try:
        import rospy  # noqa: F401
    except ImportError:
        pytest.fail(SETUP_HINT, pytrace=False)
    apply_loopback_env()
    core = Roscore().start()
    yield core
    core.stop()


@pytest.fixture(scope="session")
def node(roscore):
    """This test process as a rospy node (to publish commands and bad input, and to listen)."""
    import rospy

    if not rospy.core.is_initialized():  # rospy allows one node per process
        rospy.init_node("astrocpg_test", anonymous=True, disable_signals=True)
    yield rospy
    if not rospy.is_shutdown():
        rospy.signal_shutdown("tests done")


@pytest.fixture(scope="module")
def rospy_node(node, roscore):
    """(rospy, the roscore) for tests that need both."""
    return node, roscore


@pytest.fixture
def bench_refusal():
    """Run ``benchmarks/SCRIPT.py ARGS`` in ``cwd`` and check it refuses: exit status 2, no
    traceback, nothing on standard output, one line on stderr; returns that line."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]

    def run(script: str, args: list[str], cwd: Path) -> str:
        r = subprocess.run([sys.executable, str(root / "benchmarks" / f"{script}.py"), *args],
                           capture_output=True, text=True, timeout=120, cwd=cwd)
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr and r.stdout == "", r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, r.stderr  # one line: no usage block above it
        return lines[0]
    return run
