"""Output folders: checked before any work is done, so a run never dies at the end."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any


class OutputError(ValueError):
    """An output folder that cannot be written."""


def prepare_outdir(path: str | Path) -> Path:
    """Create ``path`` if needed and prove it writable; raise OutputError naming it otherwise."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / ".astrocpg-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as e:
        raise OutputError(f"--out {str(p)!r} is not a writable folder: {e.strerror or e}") from None
    if not os.access(p, os.W_OK):
        raise OutputError(f"--out {str(p)!r} is not a writable folder")
    return p


def write_json(path: Path, data: dict[str, Any]) -> None:
    """Deterministic JSON (sorted keys) so that the same seed gives the same file."""
    path.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def save_figure(fig, path: Path, dpi: int = 110) -> None:
    """Lay out, write (PNG) and close a matplotlib figure: every plot of the experiments."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
