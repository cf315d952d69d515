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
