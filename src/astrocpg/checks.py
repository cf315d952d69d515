"""One check per kind of user value: rates, durations, seeds, step counts, places in the world.

Each returns the value normalised or raises `AstrocpgError` naming the parameter
(library name) and the value; the CLI maps the name to its flag. A leaf module
(it imports only `astrocpg.errors`), used by every layer above the chip.
"""

from __future__ import annotations

import math
from numbers import Integral
from pathlib import Path
from typing import Iterable, Sequence

from .errors import AstrocpgError

#: A Poisson input emits at most one spike per 1 ms step.
MAX_RATE_HZ = 1000.0
#: The longest run any command accepts (a day of simulated time).
MAX_DURATION_S = 24 * 3600.0
#: The shortest: one 10 ms control tick (`astrocpg.cpg.params.TICK_S`).
MIN_DURATION_S = 0.01
#: Seeds are unsigned 63-bit integers (they key the counter-based Poisson generator).
MAX_SEED = 2**63 - 1
#: The most walks one study plans: a sweep's grid cells times its trials, a tune's trials
#: times each trial's walks, the fault table's seeds (about a day on a 64-core machine at
#: a minute a walk); more is a typing slip, not a study.
MAX_TRIALS = 100_000
#: The most rates one ``--rates`` grid lists: every 5 Hz over 0..1000 Hz.
MAX_RATES = 201
#: The most local processes or Dask workers a command starts on one machine.
MAX_WORKERS = 64
#: A tune's walks per rate, terrain and gait in a trial; trials asked at a time; NSGA-II's
#: population (it breeds from pairs, so at least 2).
MAX_TUNE_SEEDS, MAX_BATCH, MIN_POPULATION, MAX_POPULATION = 1000, 1024, 2, 100_000
#: The farthest from the robot's start (the origin) a place in the world may be: an approach
#: target, an obstacle's centre (m). The robot walks about 9 cm/s: 20 m is minutes of walking.
MAX_PLACE_M = 20.0


def check_rate(rate_hz: object, param: str = "rate_hz", who: str | None = None) -> float:
    """A Poisson rate in Hz: a finite number in 0..MAX_RATE_HZ."""
    try:
        r = float(rate_hz)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise AstrocpgError(param=param, value=rate_hz, reason="is not a number of Hz", who=who) from None
    if isinstance(rate_hz, bool) or not math.isfinite(r) or r < 0 or r > MAX_RATE_HZ:
        raise AstrocpgError(param=param, value=rate_hz,
                            reason=f"must be a finite rate in 0..{MAX_RATE_HZ:g} Hz", who=who)
    return r


def check_duration(duration_s: object, max_s: float = MAX_DURATION_S, param: str = "duration_s",
                   min_s: float = 0.0, who: str | None = None) -> float:
    """A run's length in seconds: finite, above ``min_s`` (and > 0), at most ``max_s``."""
    try:
        d = float(duration_s)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise AstrocpgError(param=param, value=duration_s, reason="is not a number of seconds", who=who) from None
    if isinstance(duration_s, bool) or not math.isfinite(d) or d <= 0:
        limits = f"{min_s:g}..{max_s:g} s" if min_s > 0 else f"at most {max_s:g} s"
        raise AstrocpgError(param=param, value=duration_s,
                            reason=f"must be a positive, finite number of seconds ({limits})", who=who)
    if d < min_s:
        raise AstrocpgError(param=param, value=duration_s, reason=f"is shorter than the {min_s:g} s this needs",
                            who=who)
    if d > max_s:
        raise AstrocpgError(param=param, value=duration_s, reason=f"is more than the {max_s:g} s allowed", who=who)
    return d


def check_seed(seed: object, param: str = "seed", who: str | None = None) -> int:
    """A seed: an integer in 0..2**63-1."""
    if isinstance(seed, bool) or not isinstance(seed, Integral) or not 0 <= int(seed) <= MAX_SEED:
        raise AstrocpgError(param=param, value=seed, reason="must be an integer in 0..2**63-1", who=who)
    return int(seed)


def check_count(n: object, param: str, lo: int = 1, hi: int | None = None, who: str | None = None) -> int:
    """A whole number in lo..hi (trials, workers, steps)."""
    if isinstance(n, bool) or not isinstance(n, Integral) or int(n) < lo or (hi is not None and int(n) > hi):
        rng = f"{lo}..{hi}" if hi is not None else f">= {lo}"
        raise AstrocpgError(param=param, value=n, reason=f"must be an integer {rng}", who=who)
    return int(n)


def check_place(x: float, y: float, param: str, value: object, who: str | None = None) -> tuple[float, float]:
    """A place in the world, (x, y) in m: finite and at most `MAX_PLACE_M` from the start. The one
    rule of targets and obstacles (``value``: what the user wrote, named in the refusal); on a
    height field the terrain also bounds them (`astrocpg.robot.terrain.Terrain.check_covers`)."""
    if not (math.isfinite(x) and math.isfinite(y)):
        raise AstrocpgError(param=param, value=value, reason="must be finite", who=who)
    if math.hypot(x, y) > MAX_PLACE_M:
        raise AstrocpgError(param=param, value=value, reason=f"is more than {MAX_PLACE_M:g} m from the start", who=who)
    return x, y


def check_flag(value: object, param: str, who: str | None = None) -> bool:
    """A yes/no option: True or False only (a string such as "no" is not quietly truthy)."""
    import numpy as np  # here, not at the top: the CLI's parsers use this module without numpy

    if not isinstance(value, (bool, np.bool_)):
        raise AstrocpgError(param=param, value=value, reason="must be True or False", who=who)
    return bool(value)


def check_names(value: object, param: str, who: str | None = None) -> tuple[str, ...]:
    """A sequence of names (a list or tuple of strings); a lone string is refused, not split into letters."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple)) \
            or not all(isinstance(v, str) for v in value):
        raise AstrocpgError(param=param, value=value, reason="must be a list of names (strings)", who=who)
    return tuple(value)


def check_path(value: object, param: str, who: str | None = None) -> str:
    """A file or folder name: a non-empty str or os.PathLike, without NUL bytes."""
    import os

    if not isinstance(value, (str, os.PathLike)) or str(value) == "" or "\x00" in str(value):
        raise AstrocpgError(param=param, value=value, reason="must be a file path (a non-empty string)", who=who)
    return str(value)


#: A file name's length where the file system does not say (Linux's NAME_MAX).
NAME_MAX = 255


def nearest_existing(path: str | Path, param: str, what: str = "name",
                     error: type[AstrocpgError] = AstrocpgError, shown: object = None) -> Path:
    """Where ``path``, to be made, meets the file system: ``path`` itself if it exists, else
    its nearest existing parent, after proving that the parts still to be made are names
    the file system takes (each at most its NAME_MAX bytes) and that it answers for the
    whole (not too long). ``error`` (naming ``param`` and ``shown``, by default ``path``)
    instead of an OSError."""
    import os

    value = str(path) if shown is None else shown

    def exists(q: Path) -> bool:
        try:
            return q.exists()
        except OSError as e:
            raise error(param=param, value=value, reason=f"is not a usable {what}: {e.strerror or e}") from None

    p = Path(path)
    if exists(p):
        return p
    probe = p.absolute().parent
    while not exists(probe):
        probe = probe.parent
    try:
        name_max = os.pathconf(probe, "PC_NAME_MAX") if probe.is_dir() else NAME_MAX
    except (OSError, ValueError):
        name_max = NAME_MAX
    for part in p.absolute().relative_to(probe).parts:
        if len(os.fsencode(part)) > name_max:
            raise error(param=param, value=value, reason=f"has a part of {len(os.fsencode(part))} bytes, "
                                                        f"more than the {name_max} a name may have here")
    return probe


def writable_folder(folder: str | Path) -> bool:
    """Whether files can be made in the existing folder ``folder``: its permission bits
    (``os.access``) and the file system itself, asked by making a folder there and removing
    it at once (no trace: /proc, or a read-only mount, refuses it even where the bits let
    root write). Every check of an output path (folder, bag, node file) asks this."""
    import os
    import tempfile

    f = Path(folder)
    if not f.is_dir() or not os.access(f, os.W_OK | os.X_OK):
        return False
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".astrocpg-check-", dir=f))
    except OSError:
        return False
    return True


def check_file_to_write(path: object, param: str, example: str) -> Path:
    """A file a command writes (a ROS node's ``--stats`` and ``--log``, ``ros urdf --out``, an
    example's ``--plot``) can be written there: a file name, not a folder, under folders only
    (missing ones are made), writable; AstrocpgError naming ``param`` otherwise, before the run."""
    import os

    if not isinstance(path, (str, os.PathLike)) or str(path) == "" or "\x00" in str(path):
        raise AstrocpgError(param=param, value=path, reason=f"is not a file name (e.g. {example})")
    p = Path(path)
    probe = nearest_existing(p, param, "file name")  # a name the system takes, or one line
    if p.is_dir():
        raise AstrocpgError(param=param, value=str(path), reason=f"is not a file name (e.g. {example})")
    if probe == p:  # a file of an earlier run: written over, in its folder
        probe = p.absolute().parent
    if not probe.is_dir():
        raise AstrocpgError(param=param, value=str(path),
                            reason=f"cannot be created: {str(probe)!r} is not a folder")
    if not writable_folder(probe) or (p.exists() and not os.access(p, os.W_OK)):
        raise AstrocpgError(param=param, value=str(path), reason="is not writable")
    return p


def case_hint(value: object, names: Iterable[str]) -> str:
    """The one case rule for names (terrain kinds, gaits, directions, command keys, fault kinds,
    legs and joints): they are written exactly as the docs write them, case included, and
    anything else is refused. For a name that differs only in case, the refusal says which
    spelling is meant (`` (names are case-sensitive: 'rough')``); else it adds nothing."""
    if not isinstance(value, str):
        return ""
    match = [n for n in names if n.casefold() == value.casefold() and n != value]
    return f" (names are case-sensitive: {match[0]!r})" if match else ""


def parse_target(text: str | Sequence[float]) -> tuple[float, float]:
    """``"X,Y"`` (metres) or a pair of numbers -> (x, y); AstrocpgError naming ``target``. Pure
    Python, so the command line refuses a bad ``--target`` before the walk's modules load."""
    if isinstance(text, str):
        parts = text.split(",")
        if len(parts) != 2:
            raise AstrocpgError(param="target", value=text, reason="must be X,Y in metres, e.g. 1.0,0.5")
        try:
            x, y = float(parts[0]), float(parts[1])
        except ValueError:
            raise AstrocpgError(param="target", value=text, reason="must be X,Y in metres, e.g. 1.0,0.5") from None
    else:
        try:
            x, y = (float(v) for v in text)
        except (TypeError, ValueError):
            raise AstrocpgError(param="target", value=text, reason="must be a pair (x, y) in metres") from None
    return check_place(x, y, "target", text)
