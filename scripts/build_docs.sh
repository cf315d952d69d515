#!/usr/bin/env bash
# The API reference from the docstrings (pdoc): every module of the package, into build/api.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-.venv/bin/python}
mods=$("$PY" - <<'PY'
import pkgutil, astrocpg
import importlib
names = ["astrocpg"] + sorted(m.name for m in pkgutil.walk_packages(astrocpg.__path__, "astrocpg.")
                              if not m.name.endswith("__main__"))
# pdoc documents a package's submodules itself unless the package's __all__ leaves them out:
# a module reached that way is not named again (it would be documented twice)
# (every package is documented, named or reached, so its own __all__ decides)
def reached(n):
    parent = n.rpartition(".")[0]
    return bool(parent) and not hasattr(importlib.import_module(parent), "__all__")
print(" ".join(n for n in names if not reached(n)))
PY
)
# the defaults pdoc would hide as possible secrets are the package's own loopback addresses (127.0.0.1,
# equal to ROS_IP where a roscore runs)
export PDOC_DISPLAY_ENV_VARS=1
MUJOCO_GL=${MUJOCO_GL:-egl} "$PY" -m pdoc --docformat restructuredtext -o build/api $mods
echo "API reference: build/api/index.html"
