#!/usr/bin/env bash
# The API reference from the docstrings (pdoc): every module of the package, into build/api.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
mods=$("$PY" - <<'PY'
import pkgutil, astrocpg
print(" ".join(["astrocpg"] + sorted(m.name for m in pkgutil.walk_packages(astrocpg.__path__, "astrocpg.")
                                      if not m.name.endswith("__main__"))))
PY
)
MUJOCO_GL=${MUJOCO_GL:-egl} "$PY" -m pdoc --docformat restructuredtext -o build/api $mods
echo "API reference: build/api/index.html"
