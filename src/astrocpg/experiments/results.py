"""The shape every experiment shares: compute returns a result; ``save`` writes its files.

``result.summary`` is exactly the dict the CLI writes as ``summary.json``;
``result.save(dir)`` writes that and every other file the command writes (plots,
tables, video). Computing writes nothing, so experiments compose in scripts and
studies without touching the disk.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

from ..cpg.params import CpgParams, as_params
from .outdir import OutputError, prepare_outdir, write_json


def counted(n: int, noun: str) -> str:
    """``n`` and its noun in words for a summary line: "1 trial", "2 trials"."""
    return f"{n} {noun}{'' if n == 1 else 's'}"


@dataclass(kw_only=True)
class ExperimentResult:
    """What an experiment computed: its summary and the data behind its files."""

    summary: dict[str, Any] = field(default_factory=dict)

    #: The files `save` writes besides summary.json (subclasses set it).
    files: ClassVar[tuple[str, ...]] = ()
    #: Files the command writes only when asked (a video, extra plots): also the command's own.
    optional_files: ClassVar[tuple[str, ...]] = ()

    def save(self, out: str | Path) -> Path:
        """Write summary.json and the experiment's other files into ``out``; returns the folder.

        A folder used before is reused: every file this command owns (summary.json, ``files``,
        ``optional_files``) is set aside first, so no plot or video of an earlier run is left
        beside the new summary; any other file in the folder is left alone. The earlier files
        are removed only once the new ones are written: a save that fails (a name taken by a
        folder, a file that cannot be moved, a full disk) puts them back and raises
        OutputError naming the folder.
        """
        outdir = prepare_outdir(out)
        owned = [outdir / name for name in dict.fromkeys(("summary.json", *self.files, *self.optional_files))]
        taken = [f for f in owned if f.is_dir() and not f.is_symlink()]
        if taken:
            raise OutputError(param="out", value=str(outdir),
                              reason=f"holds a folder {taken[0].name!r} where this command writes a file")
        aside: list[tuple[Path, Path]] = []
        writing = False
        try:
            for f in owned:
                if f.is_file() or f.is_symlink():
                    old = f.with_name(f".{f.name}.earlier")
                    os.replace(f, old)
                    aside.append((f, old))
            writing = True  # from here on, an owned file in the folder is this save's
            self.write_files(outdir)
            write_json(outdir / "summary.json", self.summary)
        except OSError as e:
            for f in owned if writing else ():  # what this save wrote, then the earlier run's files back
                if f.is_file() or f.is_symlink():
                    f.unlink(missing_ok=True)
            for f, old in aside:
                os.replace(old, f)
            where = f" ({e.filename})" if getattr(e, "filename", None) else ""
            raise OutputError(param="out", value=str(outdir), reason=f"could not be written{where}: "
                              f"{e.strerror or e}; the earlier run's files in it are kept") from None
        for _, old in aside:
            old.unlink(missing_ok=True)
        return outdir

    def write_files(self, outdir: Path) -> None:
        """Write the files other than summary.json (plots, tables)."""


def resolve_params(params: CpgParams | str | Path | None) -> CpgParams:
    """A parameter set from an object, a shipped version name, a TOML path, or None (the default)."""
    return as_params(params)
