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

from .network import Compartment, Network, NetworkError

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
    _unknown(source, d, TOP_KEYS)
    net = Network()
    for name, regs in _named_tables(d, "compartment", COMPARTMENT_KEYS, source):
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


def load_network(path: str | Path) -> Network:
    """Read a network from a TOML file; errors name the file, the field and the value."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise NetworkError(f"cannot read network file {str(p)!r}: {e.strerror}") from None
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise NetworkError(f"{p.name}: not valid TOML: {e}") from None
    return network_from_dict(d, source=p.name)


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
