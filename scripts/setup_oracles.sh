#!/usr/bin/env bash
# Reference simulators ("oracles"), each in its own virtual environment under
# .venv-oracles/ (gitignored), so that their pins do not collide with the project's.
#
#   .venv-oracles/nengo   Python 3.11, nengo-loihi 1.1.0 + nengo 3.2.0 + numpy<2
#   .venv-oracles/lava    Python 3.10 (only if one is found), lava-nc 0.10.0
#   .venv-oracles/brian2  Python 3.11, brian2 + numpy<2.4 (benchmark only)
#
# Idempotent: each finished venv carries a stamp file (.astrocpg-done) whose content
# is its package list; a rerun with the same list does nothing.
# Environment: PYTHON (default python3.11), PYTHON310 (force a 3.10 interpreter).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD/.venv-oracles"
PYTHON="${PYTHON:-python3.11}"
mkdir -p "$ROOT"

say() { printf 'setup_oracles: %s\n' "$*"; }

# usable_python CMD VERSION: CMD runs and is that major.minor (pyenv shims may exist
# on PATH and still fail, so run it rather than trusting `command -v`).
usable_python() {
    local v
    v=$("$1" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null) || return 1
    [ "$v" = "$2" ]
}

find_python310() {
    local c
    for c in "${PYTHON310:-}" python3.10 "$HOME"/.pyenv/versions/3.10*/bin/python \
             /usr/local/bin/python3.10 /usr/bin/python3.10; do
        [ -n "$c" ] || continue
        if usable_python "$c" 3.10; then
            command -v "$c" 2>/dev/null || echo "$c"
            return 0
        fi
    done
    return 1
}

# make_venv NAME PYTHON PACKAGES...
make_venv() {
    local name="$1" py="$2"; shift 2
    local dir="$ROOT/$name" stamp="$ROOT/$name/.astrocpg-done" want="$*"
    if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x "$dir/bin/python" ]; then
        say "$name: already set up ($want), skipping"
        return 0
    fi
    say "$name: creating $dir with $("$py" --version 2>&1)"
    rm -rf "$dir"
    "$py" -m venv "$dir"
    say "$name: pip install $want"
    "$dir/bin/python" -m pip install --quiet --upgrade pip
    "$dir/bin/python" -m pip install --quiet "$@"
    printf '%s' "$want" > "$stamp"
    say "$name: done"
}

if ! usable_python "$PYTHON" 3.11; then
    say "ERROR: $PYTHON is not a working Python 3.11 (set PYTHON=...)" >&2
    exit 1
fi

make_venv nengo "$PYTHON" nengo-loihi==1.1.0 nengo==3.2.0 "numpy<2"
make_venv brian2 "$PYTHON" brian2 "numpy<2.4"

if PY310=$(find_python310); then
    make_venv lava "$PY310" lava-nc==0.10.0
else
    say "**********************************************************************"
    say "NOTE: no Python 3.10 found (tried \$PYTHON310, python3.10 on PATH,"
    say "      ~/.pyenv/versions/3.10*). lava-nc 0.10.0 requires Python 3.10,"
    say "      so the Lava oracle is NOT installed; its tests will be skipped."
    say "**********************************************************************"
fi
say "all done"
