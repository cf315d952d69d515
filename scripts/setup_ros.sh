#!/usr/bin/env bash
# Make ROS 1 (Debian's packages) importable from a virtual environment.
#
#   bash scripts/setup_ros.sh VENV
#
# Idempotent. Steps:
#   1. If Debian's python3 cannot import rospy, install Debian's ROS 1 packages with
#      apt-get (when running as root), else print the exact command and exit 1.
#   2. Write VENV's site-packages/astrocpg_ros_debian.pth naming the folder that holds
#      Debian's rospy, so the venv imports rospy *after* its own packages.
#   3. Check that VENV/bin/python imports rospy and the message packages we use.
#   4. The ROS desktop pieces (Debian): RViz, Xvfb (RViz without a screen),
#      robot_state_publisher, tf2_ros, check_urdf; and into VENV the ROS 2 bag libraries
#      (rosbags writes rosbag2/MCAP, mcap + mcap-ros2-support read it back).
set -euo pipefail

VENV="${1:-.venv}"
SYS_PY="${ASTROCPG_SYSTEM_PYTHON:-/usr/bin/python3}"
PKGS=(ros-core python3-rospy python3-std-msgs python3-sensor-msgs
      python3-geometry-msgs python3-nav-msgs python3-rosgraph python3-rosbag
      python3-rosgraph-msgs python3-visualization-msgs)
TOOL_PKGS=(rviz xvfb ros-robot-state-publisher python3-tf2-ros liburdfdom-tools)
PIP_PKGS=(rosbags mcap mcap-ros2-support)
PTH_NAME="astrocpg_ros_debian.pth"

log() { echo "[setup_ros] $*"; }

if [ ! -x "$VENV/bin/python" ]; then
    log "no virtual environment at $VENV (run 'make setup' first)"
    exit 1
fi
if [ ! -x "$SYS_PY" ]; then
    log "no system python at $SYS_PY; Debian's ROS 1 needs Debian's python3"
    exit 1
fi

sys_has_tools() {
    command -v rviz >/dev/null 2>&1 && command -v Xvfb >/dev/null 2>&1 \
        && command -v check_urdf >/dev/null 2>&1 \
        && [ -x /usr/lib/robot_state_publisher/robot_state_publisher ] \
        && "$SYS_PY" -c 'import tf2_ros' >/dev/null 2>&1
}

sys_has_ros() {
    "$SYS_PY" -c 'import rospy, rosbag, std_msgs.msg, sensor_msgs.msg, nav_msgs.msg, geometry_msgs.msg, rosgraph_msgs.msg, visualization_msgs.msg' \
        >/dev/null 2>&1 && command -v roscore >/dev/null 2>&1
}

if ! sys_has_ros; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
        log "installing Debian's ROS 1 packages: ${PKGS[*]}"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends "${PKGS[@]}" >/dev/null
    else
        log "ROS 1 is not installed. Run, as root:"
        echo "    apt-get update && apt-get install -y ${PKGS[*]}"
        log "then run this script again: bash scripts/setup_ros.sh $VENV"
        exit 1
    fi
fi
if ! sys_has_ros; then
    log "Debian's $SYS_PY still cannot import rospy after the install"
    exit 1
fi
if ! sys_has_tools; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
        log "installing Debian's ROS desktop tools: ${TOOL_PKGS[*]}"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends "${TOOL_PKGS[@]}" >/dev/null
    else
        log "RViz and the TF tools are not installed. Run, as root:"
        echo "    apt-get update && apt-get install -y ${TOOL_PKGS[*]}"
        exit 1
    fi
fi
if ! sys_has_tools; then
    log "rviz, Xvfb, check_urdf, robot_state_publisher or tf2_ros still missing after the install"
    exit 1
fi

ROS_DIR="$("$SYS_PY" -c 'import os, rospy; print(os.path.dirname(os.path.dirname(os.path.abspath(rospy.__file__))))')"
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
PTH="$SITE/$PTH_NAME"
if [ ! -f "$PTH" ] || [ "$(cat "$PTH")" != "$ROS_DIR" ]; then
    echo "$ROS_DIR" > "$PTH"
    log "wrote $PTH -> $ROS_DIR"
else
    log "$PTH already names $ROS_DIR"
fi

if "$VENV/bin/python" -c 'import rospy, rosbag, std_msgs.msg, sensor_msgs.msg, nav_msgs.msg, geometry_msgs.msg, rosgraph_msgs.msg'; then
    log "ok: $VENV/bin/python imports rospy, rosbag and the message packages"
else
    log "the virtual environment still cannot import rospy"
    exit 1
fi

if ! "$VENV/bin/python" -c 'import rosbags.rosbag2, mcap.reader, mcap_ros2.reader' >/dev/null 2>&1; then
    log "installing the ROS 2 bag libraries into $VENV: ${PIP_PKGS[*]}"
    "$VENV/bin/python" -m pip install --quiet "${PIP_PKGS[@]}"
fi
if "$VENV/bin/python" -c 'import rosbags.rosbag2, mcap.reader, mcap_ros2.reader, tf2_ros'; then
    log "ok: $VENV/bin/python imports rosbags, mcap, mcap_ros2 and tf2_ros"
else
    log "the virtual environment cannot import the ROS 2 bag libraries or tf2_ros"
    exit 1
fi
