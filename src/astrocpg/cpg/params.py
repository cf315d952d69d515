"""The CPG's one parameter set: every register, weight, burst length, tolerance and range.

The default set is `default_params.toml` beside this file (versioned by its
``version`` key); docs/parameters.md explains each value's role. A set is loaded
strictly: an unknown name or a missing one is an error naming it.
"""

from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import tomli_w

from ..loihi.network import Compartment, NetworkError

DEFAULT_PATH = Path(__file__).with_name("default_params.toml")
REGISTER_KEYS = {f for f in Compartment.__dataclass_fields__ if f not in ("name", "join", "threshold")}

# The shape of a parameter set: section -> key -> kind ("reg" = a compartment's
# registers, "int", "float", "range" = [lo, hi] in radians).
SCHEMA: dict[str, dict[str, str]] = {
    "timing": {"t_epoch": "int", "step_ms": "float"},
    "input": {"w_inp": "int", "w_am": "int", "exp": "int", "delay_r": "int"},
    "triplet_bn": {
        "inp": "reg", "am": "reg", "ci": "reg", "s": "reg", "in": "reg",
        "burst_spikes": "int", "w_s_in": "int", "w_in_ci": "int", "exp_in_ci": "int",
    },
    "tibia_bn": {
        "inp": "reg", "am": "reg", "ci": "reg", "s": "reg", "in": "reg",
        "burst_spikes": "int", "w_s_in": "int", "w_in_ci": "int", "exp_in_ci": "int",
        "w_drive_inp": "int", "w_drive_am": "int", "exp_drive": "int",
    },
    "network": {"w_mutual": "int", "exp_mutual": "int", "w_handover": "int", "exp_handover": "int"},
    "motor": {
        "fmn": "reg", "emn": "reg", "et": "reg", "tonic_bias_mant": "int",
        "w_bnt_fmn": "int", "w_bnt_emn": "int", "w_bnt_coxa": "int",
        "w_contra_emn": "int", "w_lower": "int", "exp_lower": "int", "exp": "int", "exp_inh": "int",
        "coxa_delay": "int",
    },
    "decoder": {
        "coxa_range": "range", "tibia_range": "range",
        "coxa_tolerance": "int", "tibia_tolerance": "int",
    },
}


@dataclass(frozen=True)
class CpgParams:
    """A checked parameter set; ``data`` holds the tables, ``version`` names the set."""

    version: str
    data: dict[str, dict[str, Any]]

    def section(self, name: str) -> dict[str, Any]:
        return self.data[name]

    def __getitem__(self, name: str) -> dict[str, Any]:
        return self.data[name]

    @property
    def t_epoch(self) -> int:
        return int(self.data["timing"]["t_epoch"])

    def to_dict(self) -> dict[str, Any]:
        return {"version": self.version, **copy.deepcopy(self.data)}

    def with_updates(self, updates: dict[str, dict[str, Any]]) -> "CpgParams":
        """A copy with some values replaced (``{"section": {"key": value}}``), checked again."""
        d = self.to_dict()
        for sec, kv in updates.items():
            if sec not in SCHEMA:
                raise NetworkError(f"parameters: unknown section {sec!r}")
            for k, v in kv.items():
                if k not in SCHEMA[sec]:
                    raise NetworkError(f"parameters: unknown parameter {sec}.{k}")
                if SCHEMA[sec][k] == "reg" and isinstance(v, dict):
                    d[sec][k] = {**d[sec][k], **v}
                else:
                    d[sec][k] = v
        return params_from_dict(d)

    def dump(self, path: str | Path) -> None:
        Path(path).write_text(tomli_w.dumps(self.to_dict()))


def _check(sec: str, key: str, kind: str, val: Any) -> Any:
    where = f"parameters: {sec}.{key}"
    if kind == "reg":
        if not isinstance(val, dict):
            raise NetworkError(f"{where} must be a table of compartment registers")
        extra = sorted(set(val) - REGISTER_KEYS)
        if extra:
            raise NetworkError(f"{where}: unknown register(s) {extra}; allowed: {sorted(REGISTER_KEYS)}")
        for req in ("decay_u", "decay_v"):
            if req not in val:
                raise NetworkError(f"{where}: needs {req}")
        Compartment(f"{sec}.{key}", **{"vth_mant": 0, **val})  # range checks
        return dict(val)
    if kind == "int":
        if isinstance(val, bool) or not isinstance(val, int):
            raise NetworkError(f"{where} = {val!r} must be an integer")
        return val
    if kind == "float":
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise NetworkError(f"{where} = {val!r} must be a number")
        return float(val)
    if kind == "range":
        if (
            not isinstance(val, list)
            or len(val) != 2
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in val)
            or not val[0] < val[1]
        ):
            raise NetworkError(f"{where} = {val!r} must be [lo, hi] with lo < hi (radians)")
        return [float(val[0]), float(val[1])]
    raise AssertionError(kind)


def params_from_dict(d: dict[str, Any]) -> CpgParams:
    """Check every section and key; unknown or missing names are errors."""
    d = dict(d)
    version = d.pop("version", None)
    if not isinstance(version, str) or not version:
        raise NetworkError("parameters: a non-empty string 'version' is required")
    extra = sorted(set(d) - set(SCHEMA))
    if extra:
        raise NetworkError(f"parameters: unknown section(s) {extra}; known: {sorted(SCHEMA)}")
    out: dict[str, dict[str, Any]] = {}
    for sec, keys in SCHEMA.items():
        got = d.get(sec)
        if not isinstance(got, dict):
            raise NetworkError(f"parameters: missing section [{sec}]")
        unknown = sorted(set(got) - set(keys))
        if unknown:
            raise NetworkError(f"parameters: unknown parameter(s) {[f'{sec}.{k}' for k in unknown]}")
        missing = sorted(set(keys) - set(got))
        if missing:
            raise NetworkError(f"parameters: missing parameter(s) {[f'{sec}.{k}' for k in missing]}")
        out[sec] = {k: _check(sec, k, kind, got[k]) for k, kind in keys.items()}
    if out["timing"]["t_epoch"] < 1:
        raise NetworkError(f"parameters: timing.t_epoch = {out['timing']['t_epoch']} must be >= 1")
    for sec in ("triplet_bn", "tibia_bn"):
        if out[sec]["burst_spikes"] < 1 or out[sec]["w_s_in"] < 1:
            raise NetworkError(f"parameters: {sec}.burst_spikes and w_s_in must be >= 1")
    for k in ("coxa_tolerance", "tibia_tolerance"):
        if out["decoder"][k] < 1:
            raise NetworkError(f"parameters: decoder.{k} = {out['decoder'][k]} must be >= 1")
    return CpgParams(version=version, data=out)


def load_params(path: str | Path | None = None) -> CpgParams:
    """Load a parameter set (default: the package's `default_params.toml`)."""
    p = Path(path) if path is not None else DEFAULT_PATH
    try:
        d = tomllib.loads(p.read_text())
    except OSError as e:
        raise NetworkError(f"cannot read parameter file {str(p)!r}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise NetworkError(f"{p.name}: not valid TOML: {e}") from None
    return params_from_dict(d)


_DEFAULT: CpgParams | None = None


def default_params() -> CpgParams:
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_params()
    return _DEFAULT
