#!/usr/bin/env bash
# Print a Python >= 3.11 that can create virtual environments. On a fresh Debian or
# Ubuntu machine the system Python lacks `venv` until python3-venv is installed; as root
# this installs it, otherwise it says the one command to run.
set -euo pipefail
for py in "${PYTHON:-}" python3.11 python3.12 python3.13 python3; do
    [ -n "$py" ] || continue
    command -v "$py" >/dev/null 2>&1 || continue
    "$py" -c 'import sys; raise SystemExit(0 if sys.version_info >= (3, 11) else 1)' 2>/dev/null || continue
    if "$py" -c 'import ensurepip, venv' 2>/dev/null; then
        echo "$py"
        exit 0
    fi
    ver=$("$py" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "[python_for_venv] installing python${ver}-venv with apt-get" >&2
        apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "python${ver}-venv" >&2
        echo "$py"
        exit 0
    fi
    echo "[python_for_venv] $py has no venv module; run: sudo apt-get install -y python${ver}-venv" >&2
    exit 1
done
echo "[python_for_venv] no Python >= 3.11 found; install python3.11 (Debian 12: apt-get install -y python3 python3-venv)" >&2
exit 1
