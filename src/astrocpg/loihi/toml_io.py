"""The TOML file format of a network (documented in docs/network-format.md).

One table per compartment (``[compartment.NAME]``) and per input
(``[input.NAME]``), and an array of synapses (``[[synapse]]``). Unknown keys are
errors, so a typo never silently becomes a default.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import tomli_w

from .network import REQUIRED_REGISTERS, Compartment, Network, NetworkError

TOP_KEYS = {"compartment", "input", "synapse"}
COMPARTMENT_KEYS = {f for f in Compartment.__dataclass_fields__ if f != "name"}
INPUT_KEYS = {"spikes", "rate_hz", "seed"}
SYNAPSE_KEYS = {"pre", "post", "weight", "exp", "delay"}


def _unknown(where: str, got: dict[str, Any], allowed: set[str]) -> None:
    extra = sorted(set(got) - allowed)
    if extra:
        raise NetworkError(f"{where}: unknown key(s) {extra}; allowed: {sorted(allowed)}")


def _named_tables(d: dict[str, Any], kind: str, allowed: set[str], source: str) -> list[tuple[str, dict[str, Any]]]:
    """The ``[kind.NAME]`` tables of a file, each checked for unknown keys."""
    tables = d.get(kind, {})
    if not isinstance(tables, dict):
        raise NetworkError(f"{source}: {kind} must be a table of tables")
    out = []
    for name, t in tables.items():
        if not isinstance(t, dict):
            raise NetworkError(f"{source}: {kind}.{name} must be a table")
        _unknown(f"{source}: {kind}.{name}", t, allowed)
        out.append((name, t))
    return out


def network_from_dict(d: dict[str, Any], source: str = "network") -> Network:
    """Build a Network from the parsed TOML tables."""
    if not isinstance(d, dict):
        raise NetworkError(f"{source}: a network must be a table, not {type(d).__name__}")
    _unknown(source, d, TOP_KEYS)
    net = Network()
    for name, regs in _named_tables(d, "compartment", COMPARTMENT_KEYS, source):
        missing = [k for k in REQUIRED_REGISTERS if k not in regs]
        if missing:  # as a synapse's: the file, the table and the key
            raise NetworkError(f"{source}: compartment {name!r} needs {' and '.join(map(repr, missing))} "
                               f"(every compartment sets {', '.join(REQUIRED_REGISTERS)})")
        net.add_compartment(name, **regs)
    for name, spec in _named_tables(d, "input", INPUT_KEYS, source):
        net.add_input(name, **spec)
    syns = d.get("synapse", [])
    if not isinstance(syns, list):
        raise NetworkError(f"{source}: synapse must be an array of tables ([[synapse]])")
    for k, s in enumerate(syns):
        if not isinstance(s, dict):
            raise NetworkError(f"{source}: synapse[{k}] must be a table")
        _unknown(f"{source}: synapse[{k}]", s, SYNAPSE_KEYS)
        for req in ("pre", "post", "weight"):
            if req not in s:
                raise NetworkError(f"{source}: synapse[{k}] needs {req!r}")
        net.add_synapse(s["pre"], s["post"], s["weight"], exp=s.get("exp", 0), delay=s.get("delay", 0))
    return net


#: The networks that ship with the package (``load_network("gated_integrator")``; the source
#: repository's examples/ has the same files).
NETWORKS_DIR = Path(__file__).resolve().parent / "networks"


def shipped_networks() -> list[str]:
    """The names of the networks that ship with the package, sorted."""
    return sorted(p.stem for p in NETWORKS_DIR.glob("*.toml"))


def load_network(path: str | Path) -> Network:
    """Read a network from a TOML file, or a shipped network by name (``"gated_integrator"``,
    `shipped_networks`) where no such file exists; errors name the file, the field and the value."""
    import os

    if not isinstance(path, (str, os.PathLike)) or str(path) == "":
        raise NetworkError(param="path", value=path, reason="must be the path of a TOML network file")
    p = Path(path)
    if isinstance(path, str) and "/" not in path and "\x00" not in path and path in shipped_networks():
        if not _exists(p):
            p = NETWORKS_DIR / f"{path}.toml"
    elif isinstance(path, str) and "/" not in path and not _exists(p):
        raise NetworkError(f"cannot read network file {path!r}: No such file or directory "
                           f"(nor a shipped network: {', '.join(shipped_networks())})")
    return network_from_dict(read_toml(p, "network file"), source=p.name)


def _exists(p: Path) -> bool:
    try:
        return p.exists()
    except OSError:  # a name the system refuses (too long, ...): read_toml says so
        return True


#: Files larger than this are refused before they are read (a network of 10,000
#: compartments is ~1 MB of TOML).
MAX_FILE_BYTES = 64 * 2**20


def read_toml(path: str | Path, what: str = "file") -> dict[str, Any]:
    """Parse a TOML file; a missing, unreadable, huge, non-UTF-8 or malformed (truncated)
    file is a NetworkError naming the file and what is wrong with it."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_FILE_BYTES:
            raise NetworkError(f"{what} {str(p)!r}: {size} bytes is more than the {MAX_FILE_BYTES} allowed")
        raw = p.read_bytes()
    except OSError as e:
        raise NetworkError(f"cannot read {what} {str(p)!r}: {e.strerror or e}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise NetworkError(
            f"{p.name}: not UTF-8 text (byte 0x{raw[e.start]:02x} at offset {e.start}, line {line})"
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise NetworkError(f"{p.name}: not valid TOML (truncated or malformed): {e}") from None
    except RecursionError:
        raise NetworkError(f"{p.name}: not valid TOML: nested too deeply") from None


def network_to_dict(net: Network) -> dict[str, Any]:
    """The TOML tables of a Network (defaults left out)."""
    out: dict[str, Any] = {"compartment": {}, "input": {}, "synapse": []}
    defaults = Compartment("x", 0, 0, 0)
    for name, c in net.compartments.items():
        t: dict[str, Any] = {}
        for f in COMPARTMENT_KEYS:
            val = getattr(c, f)
            if f == "join":
                if val is not None:
                    j: dict[str, Any] = {"op": val.op}
                    if val.op in ("pass", "block"):
                        j.update(gate=val.gate, value=val.value)
                    else:
                        j["dendrites"] = list(val.dendrites)
                    t["join"] = j
            elif f in ("decay_u", "decay_v", "vth_mant") or val != getattr(defaults, f):
                t[f] = val
        out["compartment"][name] = dict(sorted(t.items()))
    for name, i in net.inputs.items():
        out["input"][name] = (
            {"spikes": list(i.spikes or ())} if not i.poisson else {"rate_hz": i.rate_hz, "seed": i.seed}
        )
    for s in net.synapses:
        row: dict[str, Any] = {"pre": s.pre, "post": list(s.post), "weight": list(s.weight)}
        if s.exp:
            row["exp"] = s.exp
        if s.delay:
            row["delay"] = s.delay
        out["synapse"].append(row)
    return out


def dump_network(net: Network, path: str | Path) -> None:
    """Write a Network as TOML (round-trips through `load_network`)."""
    Path(path).write_text(tomli_w.dumps(network_to_dict(net)))
