"""The typed parameter set: the dataclasses are the schema, the docs are checked against them."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from astrocpg.cpg.params import (DEFAULT_VERSION, SECTIONS, CpgParams, ParamsError, Registers, default_params,
                                 load_params, shipped_versions)
from astrocpg.errors import AstrocpgError

DOCS = Path(__file__).resolve().parents[1] / "docs" / "parameters.md"


def shown(v: object) -> str:
    """A value as docs/parameters.md writes it."""
    if isinstance(v, Registers):
        return ", ".join(f"{k} {x}" for k, x in v.to_toml().items())
    if isinstance(v, tuple):
        return f"[{v[0]:g}, {v[1]:g}] rad"
    return f"{v:g}" if isinstance(v, float) and not v.is_integer() else str(v)


def doc_rows() -> dict[str, dict[str, str]]:
    """{section: {key: value column}} from the docs' tables."""
    rows: dict[str, dict[str, str]] = {}
    sec = None
    for line in DOCS.read_text().splitlines():
        m = re.match(r"## `\[(\w+)\]`", line)
        if m:
            sec = m.group(1)
            rows[sec] = {}
            continue
        m = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if m and sec is not None:
            rows[sec][m.group(1)] = m.group(2).strip()
    return rows


def test_docs_document_every_parameter_with_the_default_value():
    p = default_params()
    rows = doc_rows()
    assert set(rows) == set(SECTIONS)
    for sec in SECTIONS:
        obj = getattr(p, sec)
        keys = {f.metadata.get("toml") or f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
        assert set(rows[sec]) == set(keys), sec
        for k, v in keys.items():
            assert rows[sec][k] == shown(v), f"{sec}.{k}: docs say {rows[sec][k]!r}, the set has {shown(v)!r}"


def test_every_field_has_a_one_line_doc():
    for cls in (*SECTIONS.values(), Registers):
        for f in dataclasses.fields(cls):
            assert f.metadata.get("doc") and "\n" not in f.metadata["doc"], f"{cls.__name__}.{f.name}"


def test_sections_are_frozen_dataclasses():
    p = default_params()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.motor.coxa_delay = 3  # type: ignore[misc]


def test_shipped_set_loads_by_version_and_round_trips(tmp_path):
    assert DEFAULT_VERSION in shipped_versions()
    p = load_params(DEFAULT_VERSION)
    assert p == default_params() and isinstance(p, CpgParams)
    p.dump(tmp_path / "p.toml")
    assert load_params(tmp_path / "p.toml") == p


def test_dotted_get_and_replace():
    p = default_params()
    assert p.get("triplet_bn.in.decay_v") == p.triplet_bn.in_.decay_v == 0
    q = p.replace({"motor.coxa_delay": 7, "triplet_bn.am.vth_mant": 14000, "decoder.coxa_range": (-0.2, 0.2)})
    assert (q.motor.coxa_delay, q.triplet_bn.am.vth_mant, q.decoder.coxa_range) == (7, 14000, (-0.2, 0.2))
    assert p.motor.coxa_delay != 7  # the original is untouched
    assert dict(q.items())["motor.coxa_delay"] == 7 and len(dict(p.items())) == len(list(p.items()))


@pytest.mark.parametrize("updates, needle", [
    ({"timing.t_epoch": 20}, "timing.t_epoch = 20 is not supported"),
    ({"timing.step_ms": 0.5}, "timing.step_ms = 0.5 is not supported"),
    ({"motor.w_lower": 300}, "motor.w_lower = 300 is out of range -255..255"),
    ({"motor.coxa_delay": 63}, "motor.coxa_delay = 63 is out of range 0..62"),
    ({"triplet_bn.am.decay_u": 5000}, "triplet_bn.am.decay_u = 5000 is out of range 0..4096"),
    ({"decoder.coxa_range": (0.3, 0.1)}, "decoder.coxa_range"),
    ({"decoder.tibia_range": (0.0, float("nan"))}, "decoder.tibia_range = nan must be a finite number"),
    ({"input.w_inp": 1.5}, "input.w_inp = 1.5 must be an integer"),
    ({"motor.nope": 1}, "unknown parameter 'motor.nope'"),
    ({"nosection.x": 1}, "unknown section 'nosection'"),
    ({"motor": 1}, "names a section"),
])
def test_bad_values_are_refused_by_name(updates, needle):
    with pytest.raises(ParamsError) as e:
        default_params().replace(updates)
    assert needle in str(e.value)
    assert isinstance(e.value, AstrocpgError)


def test_bad_files_are_refused_by_name(tmp_path):
    f = tmp_path / "bin.toml"
    f.write_bytes(b"version = '\xff\xfe'")
    with pytest.raises(AstrocpgError, match="not UTF-8"):
        load_params(f)
    f.write_text("version = 'x'\n[timing")
    with pytest.raises(AstrocpgError, match="not valid TOML"):
        load_params(f)
    with pytest.raises(ParamsError, match="neither a readable file"):
        load_params(tmp_path / "missing.toml")


@pytest.mark.parametrize("text, why", [
    ("", "a non-empty string 'version' is required"),
    ("x = [\n", "not valid TOML"),
    ("version = 'mine'\n", "missing section(s)"),
    (None, "motor.coxa_delay = -3 is out of range 0..62"),
])
def test_a_users_bad_file_is_named_as_the_params_option(tmp_path, capsys, text, why):
    """What is wrong inside a user's file comes after `--params = 'FILE'`, in one line."""
    from astrocpg.cli import main
    from astrocpg.cpg.params import SETS_DIR

    f = tmp_path / "mine.toml"
    if text is None:
        shipped = (SETS_DIR / f"{DEFAULT_VERSION}.toml").read_text()
        text = re.sub(r"(?m)^coxa_delay = .*$", "coxa_delay = -3", shipped)
    f.write_text(text)
    with pytest.raises(ParamsError) as e:
        load_params(f)
    assert e.value.param == "params" and str(e.value).startswith(f"params = {str(f)!r} ") and why in str(e.value)
    out = tmp_path / "never"
    assert main(["gait", "--rate", "40", "--params", str(f), "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--params = {str(f)!r} is not a usable parameter set: " in lines[0], lines
    assert why in lines[0] and not out.exists()


def test_docs_list_every_shipped_set():
    """docs/parameters.md's table of shipped sets names each set that ships, once, and no other."""
    from astrocpg.cpg.params import shipped_versions

    text = DOCS.read_text()
    table = text[text.index("## Shipped sets"):text.index("## `version`")]
    listed = re.findall(r"^\| `(astrocpg-cpg-[^`]+)` \|", table, flags=re.M)
    assert sorted(listed) == sorted(shipped_versions()) and len(set(listed)) == len(listed)


def test_shipped_sets_are_listed_in_version_order():
    """1.9 before 1.10 (not the strings' order), a variant right after its base."""
    from astrocpg.cpg.params import shipped_versions

    v = shipped_versions()
    assert v.index("astrocpg-cpg-1.9") < v.index("astrocpg-cpg-1.10")
    assert v.index("astrocpg-cpg-1.2") < v.index("astrocpg-cpg-1.2-tuned") < v.index("astrocpg-cpg-1.3")


def test_a_missing_section_names_a_set_that_has_one() -> None:
    """A key of a section the set lacks (the paper's 1.2 has no [gaits]) is refused with a set to
    take instead: the first shipped one with that section."""
    from astrocpg.cpg.params import ParamsError, default_params

    with pytest.raises(ParamsError, match=r"has no \[gaits\] section to change \('gaits.w_gate'\); "
                                          r"set 'astrocpg-cpg-1.3' has one"):
        default_params().replace({"gaits.w_gate": 10})
    with pytest.raises(ParamsError, match=r"has no \[gaits\] section \('gaits.w_gate'\); set 'astrocpg-cpg-1.3'"):
        default_params().get("gaits.w_gate")
