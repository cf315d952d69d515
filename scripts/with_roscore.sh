#!/usr/bin/env bash
# Run a command with a ROS 1 master on loopback.
#
#   bash scripts/with_roscore.sh CMD [ARGS...]
#
# Uses the master at ROS_MASTER_URI (default http://127.0.0.1:11311) if one answers;
# otherwise starts a roscore there, waits until it answers, runs CMD, and stops the
# roscore it started (and its rosmaster/rosout children) on any exit. Exits with
# CMD's status.
set -uo pipefail

if [ "$#" -eq 0 ]; then
    echo "usage: $0 CMD [ARGS...]" >&2
    exit 2
fi

export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
export ROS_IP="${ROS_IP:-127.0.0.1}"
unset ROS_HOSTNAME
SYS_PY="${ASTROCPG_SYSTEM_PYTHON:-/usr/bin/python3}"
PORT="$(echo "$ROS_MASTER_URI" | sed -E 's#.*:([0-9]+)/?$#\1#')"

log() { echo "[with_roscore] $*" >&2; }

master_up() {
    "$SYS_PY" - <<'EOF' >/dev/null 2>&1
import os, socket, xmlrpc.client
socket.setdefaulttimeout(1.0)
code, _, _ = xmlrpc.client.ServerProxy(os.environ["ROS_MASTER_URI"]).getPid("/with_roscore")
raise SystemExit(0 if code == 1 else 1)
EOF
}

CORE_PID=""
stop_core() {
    [ -n "$CORE_PID" ] || return 0
    if kill -0 "$CORE_PID" 2>/dev/null; then
        # roscore shuts rosmaster and rosout down on SIGINT; the process group is
        # ours (setsid), so anything left is ended with it.
        kill -INT "$CORE_PID" 2>/dev/null
        for _ in $(seq 50); do
            kill -0 "$CORE_PID" 2>/dev/null || break
            sleep 0.1
        done
    fi
    kill -TERM -- "-$CORE_PID" 2>/dev/null
    sleep 0.2
    kill -KILL -- "-$CORE_PID" 2>/dev/null
    wait "$CORE_PID" 2>/dev/null
    log "stopped the roscore it started (pid $CORE_PID)"
    CORE_PID=""
}
trap stop_core EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

if master_up; then
    log "using the ROS master already answering at $ROS_MASTER_URI"
else
    if ! command -v roscore >/dev/null 2>&1; then
        log "roscore not found: run 'bash scripts/setup_ros.sh .venv' (or 'make ros') first"
        exit 1
    fi
    LOG_FILE="${TMPDIR:-/tmp}/astrocpg_roscore_${PORT}.log"
    setsid roscore -p "$PORT" >"$LOG_FILE" 2>&1 &
    CORE_PID=$!
    for _ in $(seq 150); do
        master_up && break
        if ! kill -0 "$CORE_PID" 2>/dev/null; then
            log "roscore exited while starting; its log:"
            tail -n 20 "$LOG_FILE" >&2
            CORE_PID=""
            exit 1
        fi
        sleep 0.1
    done
    if ! master_up; then
        log "roscore did not answer at $ROS_MASTER_URI within 15 s"
        exit 1
    fi
    log "started roscore at $ROS_MASTER_URI (pid $CORE_PID)"
fi

"$@"
STATUS=$?
exit "$STATUS"
