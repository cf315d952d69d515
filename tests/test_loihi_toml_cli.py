"""The TOML network format (load, dump, round trip) and `astrocpg emulate`."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from astrocpg.cli import main
from astrocpg.loihi import Emulator, Join, Network, dump_network, load_network, network_to_dict
from test_loihi_reference import RC, RefNet, ref_run

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "src" / "astrocpg" / "loihi" / "networks" / "gated_integrator.toml"
ALL_KEYS = Path(__file__).parent / "data" / "loihi_all_keys.toml"


def traces(net: Network, steps: int, batch: int = 1):
    probes = [f"{n}.{k}" for n in net.compartments for k in ("u", "v", "spikes", "flag")]
    emu = Emulator(net, batch=batch, probes=probes)
    emu.run(steps)
    return emu.probe_data()


def test_example_loads_as_described():
    net = load_network(EXAMPLE)
    assert list(net.compartments) == ["gate", "src", "integ", "soma"]
    assert net.compartments["integ"].join == Join("pass", gate="gate", value="src")
    assert net.compartments["soma"].join == Join("or", dendrites=("integ",))
    assert net.compartments["soma"].threshold == "spike"
    assert net.compartments["gate"].threshold == "pass"
    assert net.compartments["soma"].refractory == 1 and net.compartments["soma"].bias_mant == 0
    assert net.inputs["drive"].spikes == (5, 10, 15)
    s0, s1 = net.synapses
    assert (s0.pre, s0.post, s0.weight, s0.exp, s0.delay) == ("drive", ("gate", "src"), (20, 20), 0, 0)
    assert (s1.pre, s1.post, s1.weight) == ("soma", ("src",), (-100,))


def test_the_example_ships_with_the_package_by_name(tmp_path, monkeypatch, capsys):
    """``load_network("gated_integrator")`` works without the source repository (the README's
    snippet from an installed wheel): by name it is its file's network; a file of that name in
    the folder is read first; a bare name that is neither says which networks ship."""
    from astrocpg.loihi.toml_io import NetworkError, shipped_networks

    assert shipped_networks() == ["gated_integrator"]
    monkeypatch.chdir(tmp_path)
    assert network_to_dict(load_network("gated_integrator")) == network_to_dict(load_network(EXAMPLE))
    with pytest.raises(NetworkError, match=r"cannot read network file 'gated_integrater': No such file or "
                                           r"directory \(nor a shipped network: gated_integrator\)"):
        load_network("gated_integrater")
    (tmp_path / "gated_integrator").write_text('[compartment.x]\ndecay_u = 1\ndecay_v = 1\nvth_mant = 1\n')
    assert list(load_network("gated_integrator").compartments) == ["x"]  # the user's own file first
    (tmp_path / "gated_integrator").unlink()
    assert main(["emulate", "gated_integrator", "--steps", "60", "--probe", "soma.spikes", "--no-plot",
                 "--out", str(tmp_path / "e")]) == 0
    assert (tmp_path / "e" / "probes.csv").read_text().startswith("step,soma.spikes\n")


def test_example_trace_matches_the_pure_reference():
    rn = RefNet(
        comps={
            "soma": RC(du=4096, dv=100, vth=80, op="or", kids=("integ",)),
            "integ": RC(du=4096, dv=100, vth=40, mode="pass", op="pass", gate="gate", value="src"),
            "gate": RC(du=100, dv=2048, vth=50, mode="pass"),
            "src": RC(du=4096, dv=2048, vth=50, mode="pass"),
        },
        inputs={"drive": [5, 10, 15]},
        syns=[("drive", "gate", 20, 0, 0), ("drive", "src", 20, 0, 0), ("soma", "src", -100, 0, 0)],
    )
    exp = ref_run(rn, 60)
    d = traces(load_network(EXAMPLE), 60)
    for n in rn.comps:
        for k in ("u", "v", "flag"):
            assert d[f"{n}.{k}"][0].tolist() == exp[n][k], (n, k)
    assert d["soma.spikes"][0].tolist() == exp["soma"]["spikes"]
    assert sum(exp["soma"]["spikes"]) > 0  # the example does something


@pytest.mark.parametrize("path", [EXAMPLE, ALL_KEYS], ids=["example", "all_keys"])
def test_round_trip_gives_the_identical_network_and_traces(path, tmp_path):
    net = load_network(path)
    out = tmp_path / "again.toml"
    dump_network(net, out)
    again = load_network(out)
    assert again == net
    assert network_to_dict(again) == network_to_dict(net)
    out2 = tmp_path / "again2.toml"
    dump_network(again, out2)
    assert out2.read_text() == out.read_text()  # the dump is deterministic
    a, b = traces(net, 200, batch=2), traces(again, 200, batch=2)
    assert a.keys() == b.keys()
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_all_keys_fixture_is_read_exactly():
    net = load_network(ALL_KEYS)
    s = net.compartments["soma"]
    assert (s.decay_u, s.decay_v, s.vth_mant, s.bias_mant, s.bias_exp, s.refractory, s.vmin, s.vmax) == (
        4096, 300, 30, -3, 2, 3, -50000, 40000,
    )
    assert s.join == Join("and", dendrites=("left", "right"))
    assert net.compartments["left"].join == Join("block", gate="lg", value="lv")
    assert net.inputs["noise"].rate_hz == 120.5 and net.inputs["noise"].seed == 42
    syn = net.synapses[2]
    assert (syn.weight, syn.exp, syn.delay) == ((-60,), -2, 2)
    d = traces(net, 300)
    assert d["ra.spikes"].any() and d["lg.flag"].any() and d["soma.spikes"].any()


def test_defaults_are_left_out_of_the_dump(tmp_path):
    net = Network()
    net.add_compartment("a", decay_u=4096, decay_v=0, vth_mant=0)
    net.add_input("i", rate_hz=5.0)
    net.add_synapse("i", "a", 1)
    d = network_to_dict(net)
    assert d["compartment"]["a"] == {"decay_u": 4096, "decay_v": 0, "vth_mant": 0}
    assert d["synapse"] == [{"pre": "i", "post": ["a"], "weight": [1]}]
    dump_network(net, tmp_path / "n.toml")
    assert load_network(tmp_path / "n.toml") == net


# --- the CLI -----------------------------------------------------------------------
def read_csv(path: Path):
    with path.open() as f:
        rows = list(csv.reader(f))
    return rows[0], [[int(x) for x in r] for r in rows[1:]]


def test_emulate_writes_probes_csv_and_png(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["emulate", str(EXAMPLE), "--steps", "60", "--probe", "integ.v",
               "--probe", "soma.spikes", "--probe", "gate.u", "--out", str(out)])
    assert rc == 0
    header, rows = read_csv(out / "probes.csv")
    assert header == ["step", "integ.v", "soma.spikes", "gate.u"]
    assert [r[0] for r in rows] == list(range(1, 61))
    d = traces(load_network(EXAMPLE), 60)
    for j, p in enumerate(header[1:], start=1):
        assert [r[j] for r in rows] == d[p][0].tolist(), p
    png = out / "probes.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "probes.csv" in capsys.readouterr().out


def test_emulate_input_spike_at_k_shows_at_k_plus_1_in_the_csv(tmp_path):
    # the example's drive spikes at 5: gate.u is 20 * 64 = 1280 at step 6 and 0 before
    out = tmp_path / "run"
    assert main(["emulate", str(EXAMPLE), "--steps", "8", "--probe", "gate.u", "--out", str(out), "--no-plot"]) == 0
    _, rows = read_csv(out / "probes.csv")
    assert [r[1] for r in rows[:6]] == [0, 0, 0, 0, 0, 1280]
    assert not (out / "probes.png").exists()


def test_emulate_default_probes(tmp_path):
    out = tmp_path / "run"
    assert main(["emulate", str(EXAMPLE), "--steps", "5", "--out", str(out), "--no-plot"]) == 0
    header, rows = read_csv(out / "probes.csv")
    assert header == ["step", "gate.v", "src.v", "integ.v", "soma.v", "soma.spikes"]
    assert len(rows) == 5


def test_emulate_zero_steps_writes_a_header_only(tmp_path):
    out = tmp_path / "run"
    assert main(["emulate", str(EXAMPLE), "--steps", "0", "--probe", "soma.v", "--out", str(out), "--no-plot"]) == 0
    header, rows = read_csv(out / "probes.csv")
    assert header == ["step", "soma.v"] and rows == []


@pytest.mark.parametrize(
    "args, words",
    [
        (["--steps", "-5"], ["steps", "-5"]),
        (["--steps=-1"], ["steps", "-1"]),
        (["--steps", "10", "--probe", "soma.w"], ["soma.w"]),
        (["--steps", "10", "--probe", "nosuch.v"], ["nosuch"]),
        (["--steps", "10", "--probe", "drive.spikes"], ["drive"]),
        (["--steps", "10", "--probe", "soma"], ["soma"]),
    ],
)
def test_emulate_bad_arguments_exit_2_with_message_and_no_output(tmp_path, capsys, args, words):
    out = tmp_path / "run"
    rc = main(["emulate", str(EXAMPLE), *args, "--out", str(out)])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("astrocpg emulate: error:")
    for w in words:
        assert w in err
    assert not (out / "probes.csv").exists()


def test_emulate_bad_network_file_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("vth_mant = 80", "vth_mnt = 80"))
    rc = main(["emulate", str(bad), "--steps", "10", "--out", str(tmp_path / "o")])
    assert rc == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "vth_mnt" in err and "soma" in err
    rc = main(["emulate", str(tmp_path / "missing.toml"), "--steps", "10", "--out", str(tmp_path / "o")])
    assert rc == 2 and "missing.toml" in capsys.readouterr().err
    bad.write_text(EXAMPLE.read_text().replace("decay_v = ", "# decay_v = ", 1))  # a compartment lacks a key
    rc = main(["emulate", str(bad), "--steps", "10", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "bad.toml: compartment '" in err and " needs 'decay_v' (every compartment sets" in err, err
    assert "__init__" not in err and not (tmp_path / "o").exists()


# --- the documentation's examples stay true --------------------------------------------
def test_network_format_doc_example_is_the_example_file():
    import tomllib

    from astrocpg.loihi import network_from_dict

    text = (ROOT / "docs" / "network-format.md").read_text()
    block = text.split("```toml\n", 1)[1].split("```", 1)[0]
    assert network_from_dict(tomllib.loads(block)) == load_network(EXAMPLE)


def test_quoted_dotted_names_load_and_probe(tmp_path):
    p = tmp_path / "dots.toml"
    p.write_text(
        '[compartment."leg.1"]\ndecay_u = 4096\ndecay_v = 4096\nvth_mant = 1\n'
        '[input.go]\nspikes = [2]\n[[synapse]]\npre = "go"\npost = "leg.1"\nweight = 10\n'
    )
    net = load_network(p)
    emu = Emulator(net, probes=["leg.1.spikes"])
    emu.run(4)
    assert emu.probe_data()["leg.1.spikes"][0].tolist() == [0, 0, 1, 0]
    dump_network(net, tmp_path / "again.toml")
    assert load_network(tmp_path / "again.toml") == net


def test_ctrl_c_gives_one_line_and_exit_130(tmp_path):
    """An interrupted run (SIGINT, as Ctrl-C sends) ends with one line and 128 + 2, no
    traceback, and writes no half-finished output."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    p = subprocess.Popen(
        [sys.executable, "-c", "import sys; from astrocpg.cli import main; sys.exit(main(sys.argv[1:]))",
         "emulate", str(EXAMPLE), "--steps", "100000000",
         "--no-plot", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    time.sleep(4)  # imported and stepping (the run takes far longer)
    assert p.poll() is None
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130
    assert err.strip().splitlines() == [
        "astrocpg emulate: interrupted; files already written are kept (sweep, tune and reproduce resume from them)"
    ]
    assert not out.exists()


@pytest.mark.parametrize("probe, why", [("nothere.v", "names no compartment of the network (gate, src, integ, soma)"),
                                        ("soma.zz", "must be NAME.u, NAME.v, NAME.spikes, NAME.flag"),
                                        ("soma", "must be NAME.u"),
                                        ("soma.v", "is named twice: each probe once")])  # two equal columns
def test_emulate_a_bad_probe_is_named_by_its_option(tmp_path, capsys, probe, why):
    out = tmp_path / "never"
    assert main(["emulate", str(EXAMPLE), "--steps", "10", "--probe", "soma.v", "--probe", probe,
                 "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"astrocpg emulate: error: --probe = {probe!r} {why}"), lines
    assert not out.exists()


def test_emulate_an_empty_network_file_is_named(tmp_path, capsys):
    f = tmp_path / "empty.toml"
    f.write_text("")
    out = tmp_path / "never"
    assert main(["emulate", str(f), "--steps", "10", "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"NETWORK = {str(f)!r} has no compartments" in lines[0], lines
    assert not out.exists()
