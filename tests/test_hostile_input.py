"""Hostile input, generated (issue 12.4): malformed network files, rate schedules, fault
specs, command lines and parameter files.

Each property asserts that the only exception that comes out is the project's own
(`AstrocpgError`, of which loihi's `NetworkError` is one), in one line that names a
field. Example counts (settings below): 3,500 network tables + 2,500 corrupt network
files + 2,500 schedules + 1,500 fault specs + 700 parameter files + 120 emulate command lines = 10,820. Every
example is a parse and a build with at most a few steps, so the file takes a few tens
of seconds (derandomized: the same examples on every run).
"""

from __future__ import annotations

import copy
import math
import datetime as dt
from pathlib import Path
from typing import Any

import tomli_w
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from astrocpg.cpg.schedule import RateSchedule
from astrocpg.errors import AstrocpgError
from astrocpg.loihi import Emulator, load_network
from astrocpg.loihi.toml_io import COMPARTMENT_KEYS, INPUT_KEYS, SYNAPSE_KEYS, TOP_KEYS

FAST = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                                    HealthCheck.filter_too_much], derandomize=True)

#: A message names a field when it contains one of these (every key of the format, and
#: the words of the whole-file and structural errors: the file, its encoding, its names).
NETWORK_FIELDS = (
    set(TOP_KEYS) | set(COMPARTMENT_KEYS) | INPUT_KEYS | SYNAPSE_KEYS
    | {"net.toml", "name", "dendrite", "gate", "value", "op", "parents", "cycle"}
)

VALID: dict[str, Any] = {
    "compartment": {
        "a": {"decay_u": 4096, "decay_v": 0, "vth_mant": 10},
        "b": {"decay_u": 100, "decay_v": 2048, "vth_mant": 50, "threshold": "pass"},
        "c": {"decay_u": 4096, "decay_v": 100, "vth_mant": 40, "bias_mant": 3, "bias_exp": 1, "refractory": 2,
              "vmin": -1000, "vmax": 100000, "join": {"op": "or", "dendrites": ["b"]}},
        "d": {"decay_u": 10, "decay_v": 10, "vth_mant": 5, "threshold": "pass",
              "join": {"op": "pass", "gate": "e", "value": "f"}},
        "e": {"decay_u": 10, "decay_v": 10, "vth_mant": 5, "threshold": "pass"},
        "f": {"decay_u": 10, "decay_v": 10, "vth_mant": 5, "threshold": "pass"},
    },
    "input": {"i": {"spikes": [1, 3, 5]}, "p": {"rate_hz": 40.0, "seed": 3}},
    "synapse": [
        {"pre": "i", "post": ["a", "b"], "weight": [20, -3]},
        {"pre": "p", "post": "e", "weight": 7, "exp": -2, "delay": 3},
        {"pre": "a", "post": "f", "weight": 5},
    ],
}

text_values = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=6)
hostile_values = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70),
    st.integers(min_value=-5, max_value=5000),
    st.floats(allow_nan=True, allow_infinity=True),
    text_values,
    st.sampled_from(["a", "b", "i", "p", "ghost", "a.v", "", "spike", "pass", "or", "add"]),
    st.booleans(),
    st.lists(st.one_of(st.integers(-3, 10), text_values, st.floats()), max_size=4),
    st.dictionaries(st.sampled_from(["op", "dendrites", "gate", "value", "x"]),
                    st.one_of(st.integers(-2, 3), st.sampled_from(["a", "b", "add", "pass"]),
                              st.lists(st.sampled_from(["a", "b", "c", "i"]), max_size=3)), max_size=4),
    st.dates(min_value=dt.date(1900, 1, 1), max_value=dt.date(2100, 1, 1)),
)


def _paths(d: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path of a nested dict/list (tables, keys, list entries)."""
    out = [prefix] if prefix else []
    if isinstance(d, dict):
        for k, v in d.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out += _paths(v, prefix + (i,))
    return out


ALL_PATHS = _paths(VALID)


@st.composite
def mutated_networks(draw: st.DrawFn) -> dict[str, Any]:
    """The valid network with 1-3 of its values replaced, keys deleted or unknown keys added."""
    d = copy.deepcopy(VALID)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(ALL_PATHS))
        node: Any = d
        try:
            for k in path[:-1]:
                node = node[k]
            how = draw(st.sampled_from(["set", "set", "set", "delete", "add"]))
            if how == "set":
                node[path[-1]] = draw(hostile_values)
            elif how == "delete":
                del node[path[-1]]
            elif isinstance(node, dict):
                node[draw(st.sampled_from(["rate", "decay", "weights", "x", "spike"]))] = draw(hostile_values)
        except (KeyError, IndexError, TypeError):
            pass  # an earlier mutation replaced a table on this path
    return d


def check_error(e: AstrocpgError, fields: set[str]) -> None:
    msg = str(e)
    assert "\n" not in msg, f"more than one line: {msg!r}"
    assert any(f in msg for f in fields), f"names no field: {msg!r}"


def load_and_build(path: Path) -> None:
    """Everything `astrocpg emulate` checks before its first step."""
    try:
        net = load_network(path)
        Emulator(net, probes=[f"{n}.v" for n in net.compartments]).run(2)
    except AstrocpgError as e:
        check_error(e, NETWORK_FIELDS)


@settings(max_examples=3500, **FAST)
@given(d=mutated_networks())
def test_malformed_network_tables(tmp_path_factory, d: dict[str, Any]) -> None:
    try:
        text = tomli_w.dumps(d)
    except (TypeError, ValueError):
        assume(False)  # not expressible as TOML
    p = tmp_path_factory.getbasetemp() / "net.toml"
    p.write_text(text)
    load_and_build(p)


@settings(max_examples=2500, **FAST)
@given(
    cut=st.integers(0, 2000),
    junk=st.binary(max_size=8),
    where=st.integers(0, 2000),
    how=st.sampled_from(["truncate", "insert", "overwrite", "garble"]),
)
def test_truncated_and_corrupt_network_bytes(tmp_path_factory, cut: int, junk: bytes, where: int, how: str) -> None:
    raw = tomli_w.dumps(VALID).encode()
    cut, where = cut % (len(raw) + 1), where % (len(raw) + 1)
    if how == "truncate":
        data = raw[:cut]
    elif how == "insert":
        data = raw[:where] + junk + raw[where:]
    elif how == "overwrite":
        data = raw[:where] + junk + raw[where + len(junk):]
    else:
        data = raw[:where] + (b"\xff" if not junk else bytes([junk[0] | 0x80])) + raw[where + 1:cut or None]
    p = tmp_path_factory.getbasetemp() / "net.toml"
    p.write_bytes(data)
    load_and_build(p)


# --- schedules -------------------------------------------------------------------------
SCHEDULE_FIELDS = {"schedule", "rate", "time", "segment", "t:rate"}
number_text = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**400), 10**400).map(str),
    st.sampled_from(["", " ", "nan", "-inf", "1e400", "0x10", "1_0", "--1", "5.", ".5", "1e-400", "abc"]),
)


@st.composite
def schedule_texts(draw: st.DrawFn) -> str:
    if draw(st.booleans()):
        return draw(st.text(alphabet="0123456789.:,-+e infa", max_size=30))
    parts = [f"{draw(number_text)}{draw(st.sampled_from([':', ':', '::', ';', '']))}{draw(number_text)}"
             for _ in range(draw(st.integers(0, 4)))]
    return draw(st.sampled_from([",", ", ", ",,"])).join(parts)


@settings(max_examples=2500, **FAST)
@given(text=schedule_texts())
def test_malformed_schedules(text: str) -> None:
    try:
        s = RateSchedule.parse(text)
    except AstrocpgError as e:
        check_error(e, SCHEDULE_FIELDS)
        return
    # what parses is a schedule the loop can follow
    assert s.times_s[0] == 0 and all(0 <= r <= 1000 for r in s.rates_hz)


# --- fault specs (walk --fault) --------------------------------------------------------
FAULT_FIELDS = {"fault"}


@st.composite
def fault_texts(draw: st.DrawFn) -> str:
    if draw(st.integers(0, 4)) == 0:
        return draw(st.text(max_size=30))
    fields = [
        draw(number_text),
        draw(st.sampled_from(["silence", "stuck", "limp", "dropout", "noise", "", "Stuck", "melt"])),
        draw(st.sampled_from(["LF_coxa", "RH_tibia", "F_C_LF", "BN_L.S", "sensory", "", "ghost", "LF-coxa",
                              "a b", "E_T_RM"])),
    ]
    if draw(st.booleans()):
        fields.append(draw(number_text))
    if draw(st.integers(0, 5)) == 0:
        fields.append(draw(number_text))
    return ":".join(fields)


@settings(max_examples=1500, **FAST)
@given(text=fault_texts())
def test_malformed_fault_specs(text: str) -> None:
    from astrocpg.faults import FAULT_KINDS, FaultSchedule, parse_fault

    try:
        f = parse_fault(text)
        FaultSchedule([f, f])  # the same fault twice (on a compartment or a servo) is refused
    except AstrocpgError as e:
        check_error(e, FAULT_FIELDS)
        assert e.param == "fault"
        return
    assert f.kind in ("dropout", "noise") and f.kind in FAULT_KINDS  # twice is fine on the input


# --- parameter files -----------------------------------------------------------------------
def _param_table() -> dict[str, Any]:
    import tomllib

    from astrocpg.cpg.params import DEFAULT_VERSION, SETS_DIR

    return tomllib.loads((SETS_DIR / f"{DEFAULT_VERSION}.toml").read_text())


PARAMS = _param_table()
PARAM_PATHS = _paths(PARAMS)
hostile_param_values = st.one_of(
    hostile_values,
    st.sampled_from([float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 10**30, -(10**30),
                     2**63, 0, -1, 4097, 1e-320, [float("nan"), 1.0], [-1e300, 1e300], [1.0, 0.5]]),
)


@st.composite
def mutated_params(draw: st.DrawFn) -> tuple[dict[str, Any], tuple[Any, ...]]:
    d = copy.deepcopy(PARAMS)
    path = draw(st.sampled_from(PARAM_PATHS))
    node: Any = d
    for k in path[:-1]:
        node = node[k]
    how = draw(st.sampled_from(["set", "set", "set", "set", "delete", "add"]))
    if how == "set":
        node[path[-1]] = draw(hostile_param_values)
    elif how == "delete":
        del node[path[-1]]
    elif isinstance(node, dict):
        node[draw(st.sampled_from(["rate", "decay", "x", "vth"]))] = draw(hostile_param_values)
    return d, path


def _param_fields(path: tuple[Any, ...]) -> set[str]:
    """A message about a change at ``path`` names some part of it (or the file, or the set)."""
    return {str(p) for p in path if not isinstance(p, int)} | {"params.toml", "version", "parameter"}


@settings(max_examples=700, **FAST)
@given(case=mutated_params())
def test_malformed_parameter_files(tmp_path_factory, case: tuple[dict[str, Any], tuple[Any, ...]]) -> None:
    from astrocpg.cpg.controller import CpgController
    from astrocpg.cpg.params import load_params

    d, path = case
    try:
        text = tomli_w.dumps(d)
    except (TypeError, ValueError):
        assume(False)
    p = tmp_path_factory.getbasetemp() / "params.toml"
    p.write_text(text)
    try:
        params = load_params(p)
        ctl = CpgController(params, seed=1)  # builds and compiles the network: every register checked
        for _ in range(3):
            ctl.decode(ctl.step_counts(40.0))
    except AstrocpgError as e:
        check_error(e, _param_fields(path))
        return
    # what loads is finite everywhere
    for key, value in params.items():
        if isinstance(value, float):
            assert math.isfinite(value), (key, value)


# --- command lines ---------------------------------------------------------------------------
#: Step counts: junk, small valid ones, and counts far beyond the cap (never a long run).
step_texts = st.one_of(
    st.sampled_from(["", " ", "nan", "-inf", "1e400", "0x10", "1_0", "--1", "5.", ".5", "abc", "1e3", "-0"]),
    st.integers(-5, 50).map(str),
    st.integers(10**9, 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


@settings(max_examples=120, **FAST)
@given(
    steps=step_texts,
    probes=st.lists(st.sampled_from(["a.v", "a.u", "a.spikes", "b.flag", "a", ".v", "ghost.v", "i.spikes", "a.w",
                                     "", "a.v.v"]), max_size=3),
    net=st.sampled_from(["good", "missing", "folder", "bytes"]),
    extra=st.lists(st.sampled_from(["--no-plot", "--steps", "--probe", "-x", "--out"]), max_size=2),
)
def test_hostile_emulate_command_lines(tmp_path_factory, capsys, steps: str, probes: list[str], net: str,
                                       extra: list[str]) -> None:
    from astrocpg.cli import main

    base = tmp_path_factory.getbasetemp()
    paths = {"good": base / "good.toml", "missing": base / "missing.toml", "folder": base, "bytes": base / "b.toml"}
    paths["good"].write_text(tomli_w.dumps(VALID))
    paths["bytes"].write_bytes(b"\xff\xfe[compartment.a]\n")
    out = base / "emulate_out"
    argv = ["emulate", str(paths[net]), "--steps", steps, "--out", str(out), "--no-plot"]
    for p in probes:
        argv += ["--probe", p]
    argv += extra
    try:
        rc = main(argv)
    except SystemExit as e:  # argparse: a malformed command line, one usage line and the error
        rc = int(e.code or 0)
        assert rc == 2
        capsys.readouterr()
        return
    err = capsys.readouterr().err
    assert rc in (0, 2)
    if rc == 2:
        assert len(err.strip().splitlines()) == 1 and "error" in err, err
