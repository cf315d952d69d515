"""Output folders and files: checked before any work, written only by a result's ``save``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ..checks import nearest_existing, writable_folder
from ..errors import AstrocpgError


class OutputError(AstrocpgError):
    """An output folder that cannot be written."""


def check_outdir(path: str | Path) -> Path:
    """Prove that ``path`` could be created and written, leaving nothing (so a bad run leaves no trace)."""
    p = Path(path)
    if str(path) == "" or "\x00" in str(path):
        raise OutputError(param="out", value=str(path), reason="is not a folder name")
    probe = nearest_existing(p, "out", "folder name", OutputError)  # a name the system takes, or one line
    if probe == p:
        if not p.is_dir():
            raise OutputError(param="out", value=str(p), reason="exists and is not a folder")
    elif not probe.is_dir():
        raise OutputError(param="out", value=str(p), reason=f"cannot be created: {str(probe)!r} is not a folder")
    if not writable_folder(probe):
        raise OutputError(param="out", value=str(p), reason=f"is not writable (nothing can be made in {str(probe)!r})")
    return p


def prepare_outdir(path: str | Path) -> Path:
    """Create ``path`` if needed and prove it writable; raise OutputError naming it otherwise."""
    p = check_outdir(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / ".astrocpg-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OutputError(param="out", value=str(p), reason=f"is not a writable folder: {e.strerror or e}") from None
    return p


def json_safe(value: Any) -> Any:
    """``value`` with every non-finite float (NaN, +-inf: no JSON number) replaced by None.

    Python's json module writes them as bare ``NaN`` and ``-Infinity``, which strict
    parsers (JavaScript's JSON.parse, jq) refuse; a measure that does not exist is null.
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and callable(value.item) and getattr(value, "shape", None) == ():
        return json_safe(value.item())  # a numpy scalar
    return value


def dumps(data: Any) -> str:
    """Deterministic, strict JSON (sorted keys, no NaN): the same seed gives the same file."""
    return json.dumps(json_safe(data), indent=2, sort_keys=True, allow_nan=False) + "\n"


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Write ``dumps(data)`` to ``path``."""
    path.write_text(dumps(data))


def save_figure(fig: Any, path: Path, dpi: int = 110) -> None:
    """Lay out, write (PNG) and close a matplotlib figure: every plot of the experiments."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def pyplot() -> Any:
    """matplotlib's pyplot on the file-only Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
