"""Bad input: each a clear NetworkError (the project's AstrocpgError, a ValueError) naming
the field and the value, raised while the network is described, loaded or compiled, before
any step runs. Rates are checked by the project's one `check_rate` (an AstrocpgError)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from astrocpg.errors import AstrocpgError
from astrocpg.loihi import Emulator, Join, Network, NetworkError, compile_network, load_network

OK = dict(decay_u=4096, decay_v=0, vth_mant=10)


def base() -> Network:
    net = Network()
    net.add_compartment("a", **OK)
    net.add_compartment("b", **OK)
    net.add_input("i", spikes=[1, 2])
    net.add_input("p", rate_hz=10.0, seed=1)
    net.add_synapse("i", "a", 5)
    return net


def raises(*words: str, error: type[Exception] = NetworkError):
    """pytest.raises(NetworkError) whose message contains every word (literally)."""
    return pytest.raises(error, match="(?s)" + "".join(f"(?=.*{re.escape(w)})" for w in words))


def test_network_error_is_a_value_error():
    assert issubclass(NetworkError, AstrocpgError) and issubclass(NetworkError, ValueError)


# --- registers ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "field, value",
    [
        ("decay_u", 5000),
        ("decay_v", 5000),
        ("decay_u", -1),
        ("vth_mant", -1),
        ("vth_mant", 2**17),
        ("bias_mant", 4096),
        ("bias_mant", -4097),
        ("bias_exp", 8),
        ("bias_exp", -1),
        ("refractory", 0),
        ("refractory", 64),
        ("vmin", 1),
        ("vmax", -1),
        ("vmax", 2**23),
    ],
)
def test_out_of_range_register(field, value):
    net = Network()
    with raises("'x'", field, str(value)):
        net.add_compartment("x", **{**OK, field: value})
    assert "x" not in net.compartments


@pytest.mark.parametrize("value", [2.5, "7", None, True])
def test_non_integer_register(value):
    with raises("decay_v", repr(value)):
        Network().add_compartment("x", **{**OK, "decay_v": value})


def test_unknown_register_and_bad_threshold():
    with raises("'x'", "vth"):
        Network().add_compartment("x", decay_u=1, decay_v=1, vth=3)
    with pytest.raises(NetworkError) as e:
        Network().add_compartment("x", decay_u=1, vth_mant=3)
    assert str(e.value) == "compartment 'x' needs 'decay_v' (every compartment sets decay_u, decay_v, vth_mant)"
    assert "positional" not in str(e.value)
    with raises("threshold", "'fire'"):
        Network().add_compartment("x", **OK, threshold="fire")


@pytest.mark.parametrize("w", [300, -256, 256, 1000])
def test_nine_bit_weight_mantissa(w):
    net = base()
    with raises("weight", str(w), "'i'"):
        net.add_synapse("i", "b", w)


@pytest.mark.parametrize("kw, word", [({"exp": 8}, "exp"), ({"exp": -9}, "exp"), ({"delay": 63}, "delay"),
                                      ({"delay": -1}, "delay")])
def test_bad_weight_exponent_and_delay(kw, word):
    with raises(word, str(next(iter(kw.values())))):
        base().add_synapse("i", "b", 1, **kw)


def test_weight_count_mismatch_and_empty_post():
    with raises("weight", "2 targets"):
        base().add_synapse("i", ["a", "b"], [1, 2, 3])
    with raises("post"):
        base().add_synapse("i", [], 1)


# --- structure (checked by compile_network / Emulator, before stepping) -----------------
def test_dendrite_cycle():
    net = Network()
    net.add_compartment("a", **OK, join=Join("add", dendrites=("b",)))
    net.add_compartment("b", **OK, join=Join("or", dendrites=("c",)))
    net.add_compartment("c", **OK, join=Join("and", dendrites=("a",)))
    with raises("cycle", "a", "b", "c"):
        compile_network(net)
    with raises("cycle"):
        Emulator(net)


def test_self_join_is_a_cycle():
    with raises("'a'", "cycle"):
        Network().add_compartment("a", **OK, join=Join("add", dendrites=("a",)))


def test_two_parents():
    net = Network()
    net.add_compartment("p1", **OK, join=Join("add", dendrites=("kid",)))
    net.add_compartment("p2", **OK, join=Join("pass", gate="kid", value="other"))
    net.add_compartment("kid", **OK)
    net.add_compartment("other", **OK)
    with raises("'kid'", "two parents", "'p1'", "'p2'"):
        Emulator(net)


@pytest.mark.parametrize(
    "join",
    [Join("add", dendrites=("ghost",)), Join("pass", gate="ghost", value="b"), Join("block", gate="b", value="ghost")],
)
def test_join_naming_an_unknown_compartment(join):
    net = base()
    net.add_compartment("c", **OK, join=join)
    with raises("'c'", "'ghost'", "unknown"):
        Emulator(net)


def test_join_naming_an_input():
    net = base()
    net.add_compartment("c", **OK, join=Join("or", dendrites=("i",)))
    with raises("'i'", "input"):
        Emulator(net)


def test_join_shape_errors():
    with raises("op", "'xor'"):
        Join("xor", dendrites=("a",))
    with raises("gate", "value"):
        Join("pass", gate="a")
    with raises("'pass'", "dendrites"):
        Join("pass", dendrites=("a", "b"), gate="a", value="b")
    with raises("gate", "value", "'a'"):
        Join("block", gate="a", value="a")
    with raises("'add'", "dendrite"):
        Join("add")
    with raises("twice"):
        Join("or", dendrites=("a", "a"))
    net = base()
    net.add_compartment("c", **OK)
    net.add_compartment("q", **OK, join=Join("add", dendrites=("a", "b", "c")))
    with raises("'q'", "binary", "3"):
        Emulator(net)


def test_synapse_naming_unknown_pre_or_post():
    net = base()
    net.add_synapse("ghost", "a", 1)
    with raises("pre", "'ghost'"):
        Emulator(net)
    net = base()
    net.add_synapse("i", "ghost", 1)
    with raises("post", "'ghost'"):
        Emulator(net)
    net = base()
    net.add_synapse("a", "p", 1)
    with raises("'p'", "input"):
        Emulator(net)


def test_empty_network():
    with raises("no compartments"):
        Emulator(Network())


# --- names ---------------------------------------------------------------------------
@pytest.mark.parametrize("second", ["compartment", "input"])
def test_duplicate_names(second):
    net = base()
    with raises("'a'", "twice"):
        if second == "compartment":
            net.add_compartment("a", **OK)
        else:
            net.add_input("a", spikes=[1])
    assert net.compartments["a"].vth_mant == 10


@pytest.mark.parametrize("name", ["", "a b", "x-y", "s.spikes", "s.v", "s.u", "s.flag"])
def test_bad_names(name):
    with raises(repr(name)):
        Network().add_compartment(name, **OK)


# --- inputs and rates ----------------------------------------------------------------
@pytest.mark.parametrize("rate", [math.nan, -1.0, math.inf, 1000.5, "fast"])
def test_bad_rate(rate):
    with raises("rate_hz", repr(rate), error=AstrocpgError):
        Network().add_input("p", rate_hz=rate)
    emu = Emulator(base())
    with raises("rate_hz", repr(rate), error=AstrocpgError):
        emu.set_rate("p", rate)
    with raises("rate_hz", error=AstrocpgError):
        emu.set_rate("p", [rate])
    with raises("rate_hz", error=AstrocpgError):
        Emulator(base(), rates={"p": rate})


def test_bad_input_specs():
    with raises("'s'", "exactly one"):
        Network().add_input("s")
    with raises("'s'", "exactly one"):
        Network().add_input("s", spikes=[1], rate_hz=3.0)
    with raises("'s'", "step 0"):
        Network().add_input("s", spikes=[0, 3])
    with raises("'s'", "step 3", "twice"):
        Network().add_input("s", spikes=[3, 1, 3])
    with raises("'s'", "2.5"):
        Network().add_input("s", spikes=[2.5])
    with raises("'s'", "seed", "-1"):
        Network().add_input("s", rate_hz=1.0, seed=-1)


def test_set_rate_errors():
    emu = Emulator(base())
    with raises("'ghost'"):
        emu.set_rate("ghost", 1.0)
    with raises("'i'", "explicit spikes"):
        emu.set_rate("i", 1.0)


def test_emulator_argument_errors():
    with raises("batch", "0"):
        Emulator(base(), batch=0)
    with raises("seeds", "'p'", "1 entries", "batch = 2"):
        Emulator(base(), batch=2, seeds={"p": [1]})
    with raises("seeds", "'ghost'"):
        Emulator(base(), seeds={"ghost": [1]})
    with raises("'i'", "explicit spikes"):
        Emulator(base(), seeds={"i": [1]})
    with raises("spikes", "'i'", "batch = 2"):
        Emulator(base(), batch=2, spikes={"i": [[1]]})
    with raises("'i'", "step 0"):
        Emulator(base(), spikes={"i": [[0]]})
    with raises("seeds", "-3"):
        Emulator(base(), seeds={"p": [-3]})


# --- probes --------------------------------------------------------------------------
@pytest.mark.parametrize("probe, word", [("a.w", "a.w"), ("a", "'a'"), (".v", ".v"), ("ghost.v", "ghost"),
                                         ("i.spikes", "'i'")])
def test_bad_probe_names(probe, word):
    with raises(word):
        Emulator(base(), probes=[probe])


# --- steps ---------------------------------------------------------------------------
@pytest.mark.parametrize("steps", [-1, -100, 2.0, "5", True])
def test_bad_step_count_before_any_step(steps):
    emu = Emulator(base(), probes=["a.v"])
    with raises("steps", repr(steps)):
        emu.run(steps)
    with raises("steps", repr(steps)):
        emu.run_epoch(steps)
    assert emu.t == 0 and emu.probe_data()["a.v"].shape == (1, 0)
    assert not emu.u.any() and not emu.total_counts.any()


# --- TOML ----------------------------------------------------------------------------
GOOD = """
[compartment.a]
decay_u = 4096
decay_v = 0
vth_mant = 10
{comp_extra}
[compartment.b]
decay_u = 4096
decay_v = 0
vth_mant = 10
join = {{ op = "add", dendrites = ["a"]{join_extra} }}

[input.i]
spikes = [1]
{input_extra}
[[synapse]]
pre = "i"
post = "a"
weight = 3
{syn_extra}
{top_extra}
"""


def write(tmp_path: Path, **extra) -> Path:
    keys = dict(comp_extra="", join_extra="", input_extra="", syn_extra="", top_extra="")
    keys.update(extra)
    p = tmp_path / "net.toml"
    p.write_text(GOOD.format(**keys))
    return p


def test_good_toml_loads(tmp_path):
    net = load_network(write(tmp_path))
    Emulator(net).run(3)


@pytest.mark.parametrize(
    "extra, words",
    [
        (dict(top_extra="[neuron.x]\ndecay = 1\n"), ["net.toml", "neuron"]),
        (dict(comp_extra="decay = 7\n"), ["net.toml", "compartment.a", "'decay'"]),
        (dict(join_extra=', weight = 2'), ["'b'", "join", "'weight'"]),
        (dict(input_extra="rate = 3.0\n"), ["net.toml", "input.i", "'rate'"]),
        (dict(syn_extra="weight_exp = 2\n"), ["net.toml", "synapse[0]", "'weight_exp'"]),
        (dict(comp_extra="decay_v = 5000\n".replace("decay_v", "bias_exp")), ["'a'", "bias_exp", "5000"]),
        (dict(syn_extra="delay = 99\n"), ["delay", "99"]),
        (dict(comp_extra='threshold = "never"\n'), ["threshold", "'never'"]),
        (dict(input_extra="seed = -4\n"), ["seed", "-4"]),
    ],
)
def test_bad_toml(tmp_path, extra, words):
    with raises(*words):
        load_network(write(tmp_path, **extra))


def test_toml_out_of_range_decay_and_weight(tmp_path):
    p = write(tmp_path)
    p.write_text(p.read_text().replace("decay_u = 4096\ndecay_v = 0\nvth_mant = 10\n\n[compartment.b]",
                                       "decay_u = 5000\ndecay_v = 0\nvth_mant = 10\n\n[compartment.b]"))
    with raises("'a'", "decay_u", "5000"):
        load_network(p)
    p = write(tmp_path)
    p.write_text(p.read_text().replace("weight = 3", "weight = -256"))
    with raises("weight", "-256"):
        load_network(p)


def test_toml_structure_errors(tmp_path):
    p = write(tmp_path)
    p.write_text(p.read_text().replace('dendrites = ["a"]', 'dendrites = ["ghost"]'))
    with raises("'b'", "'ghost'"):
        Emulator(load_network(p))
    p.write_text(p.read_text().replace('dendrites = ["ghost"]', 'dendrites = ["b"]'))
    with raises("'b'", "cycle"):
        load_network(p)
    p.write_text("[compartment.a]\ndecay_u = 1\n")
    with raises("'a'"):
        load_network(p)
    with pytest.raises(NetworkError) as e:  # the compartment and the keys, not Python's "positional argument"
        load_network(p)
    assert str(e.value) == ("net.toml: compartment 'a' needs 'decay_v' and 'vth_mant' "
                            "(every compartment sets decay_u, decay_v, vth_mant)")
    p.write_text("[[synapse]]\npre = 'x'\n")
    with raises("synapse[0]", "'post'"):
        load_network(p)
    p.write_text("this is = = not toml")
    with raises("net.toml", "TOML"):
        load_network(p)
    p.write_text(write(tmp_path).read_text() + "\n[input.a]\nspikes = [2]\n")
    with raises("'a'", "twice"):
        load_network(p)


# --- per-copy argument shapes and seed ranges (clear errors, not numpy's) -----------------
def test_per_copy_rates_of_the_wrong_length_name_the_input():
    emu = Emulator(base(), batch=2)
    with raises("'p'", "3"):
        emu.set_rate("p", [1.0, 2.0, 3.0])
    with raises("'p'", "3"):
        Emulator(base(), batch=2, rates={"p": [1.0, 2.0, 3.0]})


def test_out_of_range_seed_is_a_network_error():
    # an Input's seed must be in 0..2**63-1; a per-copy seed should be checked the same way
    with raises("seed", str(2**64)):
        Emulator(base(), seeds={"p": [2**64]})


# --- hostile files: a number where a list belongs, wrong types, bytes, truncation (issue 12) --
@pytest.mark.parametrize(
    "old, new, words",
    [
        ('post = "a"', "post = 5", ["post", "5"]),
        ('post = "a"', "post = [5]", ["post", "5"]),
        ('post = "a"', "post = {x = 1}", ["post", "{'x': 1}"]),
        ("spikes = [1]", "spikes = 5", ["'i'", "spikes", "5"]),
        ("spikes = [1]", 'spikes = "12"', ["'i'", "spikes", "'12'"]),
        ("spikes = [1]", "spikes = [99999999999999999999]", ["spikes", "99999999999999999999"]),
        ('pre = "i"', "pre = 5", ["pre", "5"]),
        ("weight = 3", 'weight = "3"', ["weight", "'3'"]),
        ("weight = 3", "weight = {a = 1}", ["weight"]),
        ('dendrites = ["a"]', "dendrites = 5", ["'b'", "dendrites", "5"]),
        ('op = "add", dendrites = ["a"]', 'op = "pass", gate = [1], value = "a"', ["'b'", "gate", "[1]"]),
        ('op = "add"', "op = 7", ["'b'", "op", "7"]),
        ("vth_mant = 10", "vth_mant = nan", ["'a'", "vth_mant", "nan"]),
        ("vth_mant = 10", "vth_mant = inf", ["'a'", "vth_mant", "inf"]),
        ("vth_mant = 10", "vth_mant = 1979-05-27", ["'a'", "vth_mant", "1979"]),
        ("spikes = [1]", "rate_hz = 3.0\nseed = 1e30", ["seed"]),
    ],
)
def test_wrong_types_in_a_toml_file(tmp_path, old, new, words):
    p = write(tmp_path)
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new, 1))
    with raises(*words):
        load_network(p)


def test_not_utf8_truncated_deep_and_missing_files(tmp_path):
    text = write(tmp_path).read_text().encode()
    p = tmp_path / "bytes.toml"
    p.write_bytes(text[:30] + b"\xff\xfe" + text[30:])
    with raises("bytes.toml", "UTF-8", "0xff", "offset 30"):
        load_network(p)
    for cut in (7, len(text) // 2, len(text) - 3):
        p.write_bytes(text[:cut])
        try:
            load_network(p)  # a cut at a line end can still be a valid, smaller file
        except NetworkError as e:
            assert "bytes.toml" in str(e) or "'" in str(e)
    p.write_bytes(text[: text.index(b"decay_v") + 4])
    with raises("bytes.toml", "TOML"):
        load_network(p)
    p.write_text("x = " + "[" * 5000 + "]" * 5000)
    with raises("bytes.toml"):
        load_network(p)
    with raises("cannot read", "nothing.toml"):
        load_network(tmp_path / "nothing.toml")
    with raises("cannot read"):
        load_network(tmp_path)  # a folder


def test_huge_step_counts_are_refused_from_the_memory_they_need():
    from astrocpg.loihi.network import check_steps

    with raises("steps", "10000000000", "373 GiB", "available"):
        check_steps(10**10, n_probes=5, available=2**34)
    with raises("steps", "2**62"):
        check_steps(2**63)
    assert check_steps(10**10, n_probes=0) == 10**10  # no traces to hold
    assert check_steps(1000, batch=4, n_probes=3, available=2**20) == 1000


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    from astrocpg.loihi import toml_io

    p = write(tmp_path)
    monkeypatch.setattr(toml_io, "MAX_FILE_BYTES", 100)
    with raises("net.toml", "bytes", "100 allowed"):
        load_network(p)


def test_the_emulator_refuses_a_step_count_its_probes_cannot_hold():
    emu = Emulator(base(), probes=["a.v", "b.v"])
    with raises("steps", str(10**12), "GiB", "available"):
        emu.run(10**12)
    with raises("steps", "GiB"):
        emu.run_epoch(10**12)
    assert emu.t == 0 and emu.probe_data()["a.v"].shape == (1, 0)
    Emulator(base()).run_epoch(10)  # no probes: nothing to hold, a short epoch as always


@pytest.mark.parametrize("field, col", [("bias", "C_BIAS"), ("vmax", "C_VMAX"), ("decay_u", "C_DU")])
def test_register_the_32_bit_kernel_cannot_hold_is_refused(field, col):
    """A compiled register edited beyond 32 bits (only possible by hand: compiling checks
    the chip's ranges) is refused with its compartment and field, not truncated."""
    import dataclasses

    from astrocpg.loihi import compile as comp

    net = Network()
    net.add_compartment("a", decay_u=0, decay_v=0, vth_mant=10, bias_mant=10)
    emu = Emulator(net)
    emu.run(5)
    cp = emu.net.cparams.copy()
    cp[0, getattr(comp, col)] = 2**40
    emu.net = dataclasses.replace(emu.net, cparams=cp)
    with pytest.raises(NetworkError, match=rf"'a': {field} = {2**40} is outside"):
        emu.run(5)
