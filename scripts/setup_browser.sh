#!/usr/bin/env bash
# A real browser for the report test (tests/test_report_browser.py), and the cluster
# packages for the study tests.
#
#   bash scripts/setup_browser.sh [VENV]
#
# Idempotent. Steps:
#   1. Debian's Chromium at /usr/bin/chromium: installed with apt-get when running as
#      root and missing; otherwise the exact command is printed and the script exits 1.
#      (playwright's own browser download cannot be used: the test launches this one,
#      executable_path=/usr/bin/chromium, --no-sandbox.)
#   2. Into VENV: playwright (drives the browser), dask[distributed] and dask-jobqueue
#      (studies on a Dask cluster), when VENV cannot import them yet.
#   3. Check: Chromium prints its version; VENV imports playwright and distributed.
set -euo pipefail

VENV="${1:-.venv}"
CHROMIUM="${ASTROCPG_CHROMIUM:-/usr/bin/chromium}"
PIP_PKGS=(playwright "dask[distributed]" dask-jobqueue)

log() { echo "[setup_browser] $*"; }

if [ ! -x "$CHROMIUM" ]; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
        log "installing Debian's chromium"
        apt-get install -y chromium >/dev/null 2>&1 || { apt-get update >/dev/null && apt-get install -y chromium >/dev/null; }
    else
        log "Chromium is missing: run  sudo apt-get install -y chromium  (Debian's package)"
        exit 1
    fi
fi
"$CHROMIUM" --headless --no-sandbox --version 2>/dev/null | head -1 | sed 's/^/[setup_browser] /' || true

if [ ! -x "$VENV/bin/python" ]; then
    log "no virtual environment at $VENV (run 'make setup' first)"
    exit 1
fi
if ! "$VENV/bin/python" -c "import playwright, distributed, dask_jobqueue" >/dev/null 2>&1; then
    log "installing ${PIP_PKGS[*]} into $VENV"
    "$VENV/bin/pip" install --quiet "${PIP_PKGS[@]}"
fi
"$VENV/bin/python" -c "import playwright, distributed, dask_jobqueue; print('[setup_browser] playwright, distributed', distributed.__version__, 'and dask-jobqueue import')"
