"""astrocpg's Loihi 1 emulator against public bit-accurate models of one compartment.

The oracles run in their own virtual environments (scripts/setup_oracles.sh), driven
by the runner scripts in tests/oracles/ over JSON on stdin/stdout:

- nengo-loihi 1.1.0's EmulatorInterface (.venv-oracles/nengo): the reference that
  astrocpg follows (refractory periods, 24-bit u wrap, 21-bit input accumulator,
  u + bias wrap). Never skipped: a missing venv is a failure.
- Lava 0.10.0's PyLifModelBitAcc / PyDenseModelBitAcc (.venv-oracles/lava, needs
  Python 3.10): compared on the cases it can express (no refractory period, fixed
  voltage limits), up to the first step at which a documented difference between the
  peers applies. Skipped, loudly, only if no Python 3.10 exists.

Every comparison is integer equality of u, v and spikes at every step; a failure
names the case (its parameters), the step and both values. See docs/validation.md.
"""

from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.oracle

REPO = Path(__file__).resolve().parents[1]
ORACLES = REPO / ".venv-oracles"
RUNNERS = Path(__file__).resolve().parent / "oracles"
NENGO_PY = ORACLES / "nengo" / "bin" / "python"
LAVA_PY = ORACLES / "lava" / "bin" / "python"
SETUP = "bash scripts/setup_oracles.sh"

V_LIMIT = 2**23 - 1
U_HALF = 2**23
Q_HALF = 2**21

N_CASES = 600  # randomized single-compartment parameter sets for nengo-loihi
N_LAVA_CASES = 500  # Lava-expressible ones
STEPS = 1200
SEED = 20200


# --------------------------------------------------------------------------- helpers
def weight_int(mant: int, exp: int) -> int:
    if exp >= 0:
        return mant << (6 + exp)
    return (mant >> (-exp)) << 6


def python310_available() -> str | None:
    cands = [os.environ.get("PYTHON310", ""), "python3.10"]
    cands += sorted(glob.glob(os.path.expanduser("~/.pyenv/versions/3.10*/bin/python")))
    cands += ["/usr/local/bin/python3.10", "/usr/bin/python3.10"]
    for c in cands:
        if not c:
            continue
        exe = shutil.which(c) or (c if os.path.exists(c) else None)
        if not exe:
            continue
        try:
            out = subprocess.run(
                [exe, "-c", "import sys; print('%d.%d' % sys.version_info[:2])"],
                capture_output=True, text=True, timeout=30,
            )
        except (OSError, subprocess.TimeoutExpired):
            continue
        if out.returncode == 0 and out.stdout.strip() == "3.10":
            return exe
    return None


def require_nengo() -> Path:
    if not NENGO_PY.exists():
        pytest.fail(
            f"the nengo-loihi oracle venv is missing ({NENGO_PY.relative_to(REPO)}); "
            f"run `{SETUP}` (or `make oracles`) from the repository root",
            pytrace=False,
        )
    return NENGO_PY


def require_lava() -> Path:
    if LAVA_PY.exists():
        return LAVA_PY
    if python310_available() is None:
        pytest.skip(
            "!!! LAVA ORACLE NOT RUN: no Python 3.10 interpreter on this machine "
            "(lava-nc 0.10.0 requires Python >=3.10,<3.11). Install one (e.g. pyenv) "
            f"and run `{SETUP}`. !!!"
        )
    pytest.fail(
        f"Python 3.10 exists but the Lava oracle venv is missing "
        f"({LAVA_PY.relative_to(REPO)}); run `{SETUP}`",
        pytrace=False,
    )


def run_oracle(python: Path, runner: str, cases: list[dict], **opts) -> list[dict]:
    payload = json.dumps({"cases": cases, **opts})
    proc = subprocess.run(
        [str(python), str(RUNNERS / runner)],
        input=payload, capture_output=True, text=True, timeout=1800,
    )
    if proc.returncode != 0:
        raise AssertionError(
            f"{runner} failed (exit {proc.returncode}):\n{proc.stderr[-4000:]}"
        )
    out = json.loads(proc.stdout)
    assert len(out["results"]) == len(cases)
    return out["results"]


def run_astrocpg(cases: list[dict]) -> list[dict]:
    """All cases side by side in ONE astrocpg network: one compartment per case."""
    from astrocpg.loihi import Emulator, Network

    net = Network()
    probes = []
    for i, c in enumerate(cases):
        name = f"c{i}"
        net.add_compartment(
            name, decay_u=c["decay_u"], decay_v=c["decay_v"], vth_mant=c["vth_mant"],
            bias_mant=c["bias_mant"], bias_exp=c["bias_exp"], refractory=c["refractory"],
            vmin=c["vmin"], vmax=c["vmax"],
        )
        for j, inp in enumerate(c["inputs"]):
            src = f"c{i}_in{j}"
            net.add_input(src, spikes=[t for t in inp["spikes"] if t <= c["steps"]])
            net.add_synapse(src, name, weight=inp["weight"], exp=inp["exp"])
        probes += [f"{name}.u", f"{name}.v", f"{name}.spikes"]
    emu = Emulator(net, batch=1, probes=probes)
    steps = max(c["steps"] for c in cases)
    emu.run(steps)
    data = emu.probe_data()
    out = []
    for i, c in enumerate(cases):
        s = c["steps"]
        out.append({k: data[f"c{i}.{k}"][0, :s].astype(np.int64) for k in ("u", "v", "spikes")})
    return out


def first_mismatch(case: dict, ours: dict, theirs: dict, upto: int | None = None):
    """(step, field, ours, theirs) of the first disagreement, or None."""
    s = case["steps"] if upto is None else upto
    a = {k: np.asarray(ours[k][:s], dtype=np.int64) for k in ("u", "v", "spikes")}
    b = {k: np.asarray(theirs[k][:s], dtype=np.int64) for k in ("u", "v", "spikes")}
    best = None
    for k in ("u", "v", "spikes"):
        bad = np.nonzero(a[k] != b[k])[0]
        if bad.size and (best is None or bad[0] < best[0]):
            best = (int(bad[0]), k)
    if best is None:
        return None
    t, k = best
    return t + 1, k, int(a[k][t]), int(b[k][t])


def mismatch_report(label: str, case_id: str, case: dict, ours: dict, theirs: dict, hit) -> str:
    step, field, x, y = hit
    lo, hi = max(0, step - 4), min(case["steps"], step + 2)
    short = {k: v for k, v in case.items() if k != "inputs"}
    inputs = [
        {"weight": i["weight"], "exp": i["exp"], "n_spikes": len(i["spikes"]),
         "spikes_near": [t for t in i["spikes"] if lo - 2 <= t <= hi]}
        for i in case["inputs"]
    ]
    lines = [
        f"{label}: case {case_id} differs first at step {step} in {field}: "
        f"astrocpg {x}, oracle {y}",
        f"  registers: {json.dumps(short)}",
        f"  inputs: {json.dumps(inputs)}",
        f"  steps {lo + 1}..{hi}:",
    ]
    for k in ("u", "v", "spikes"):
        lines.append(f"    {k:6s} astrocpg {list(map(int, ours[k][lo:hi]))}")
        lines.append(f"    {'':6s} oracle   {list(map(int, theirs[k][lo:hi]))}")
    lines.append(f"  full case: {json.dumps(case)}")
    return "\n".join(lines)


def compare_all(label: str, cases, ours, theirs, upto=None) -> None:
    failures = []
    for i, (c, a, b) in enumerate(zip(cases, ours, theirs)):
        hit = first_mismatch(c, a, b, None if upto is None else upto[i])
        if hit is not None:
            failures.append(mismatch_report(label, str(c.get("id", i)), c, a, b, hit))
    if failures:
        head = f"{len(failures)} of {len(cases)} cases differ; the first ones:\n"
        pytest.fail(head + "\n\n".join(failures[:3]), pytrace=False)


# ------------------------------------------------------------------ case generation
def _train(rng: np.random.Generator, steps: int, rate: float, burst: bool) -> list[int]:
    if burst:  # a few dense bursts
        x = np.zeros(steps + 1, dtype=bool)
        for _ in range(int(rng.integers(1, 6))):
            t0 = int(rng.integers(1, steps))
            x[t0 : t0 + int(rng.integers(3, 40))] = True
        x &= rng.random(steps + 1) < 0.8
    else:
        x = rng.random(steps + 1) < rate
    x[0] = False
    return [int(t) for t in np.nonzero(x[: steps + 1])[0]]


def random_case(rng: np.random.Generator, steps: int, lava: bool = False) -> dict:
    """One random single-compartment parameter set and its input spike trains."""
    kind = rng.choice(["generic", "wrap", "clip", "extreme", "refractory", "bias"],
                      p=[0.3, 0.2, 0.15, 0.15, 0.1, 0.1])

    def decay(slow: bool = False) -> int:
        r = rng.random()
        if slow:
            return int(rng.integers(0, 24))
        if r < 0.15:
            return 0
        if r < 0.3:
            return 4096
        if r < 0.6:
            return int(rng.integers(0, 200))
        return int(rng.integers(0, 4097))

    du, dv = decay(kind == "wrap"), decay()
    if kind == "extreme":
        du, dv = int(rng.choice([0, 4096])), int(rng.choice([0, 4096]))
    vth = int(min(2**17 - 1, int(2 ** rng.uniform(0, 17.0)) - 1))
    bias_mant, bias_exp = 0, 0
    if kind == "bias" or rng.random() < 0.35:
        bias_mant = int(rng.integers(-(2**12), 2**12))
        bias_exp = int(rng.integers(0, 8))
    refractory = 1
    if kind == "refractory" or rng.random() < 0.3:
        refractory = int(rng.integers(1, 11))
    vmin, vmax = -V_LIMIT, V_LIMIT
    if kind == "clip" or rng.random() < 0.15:
        if rng.random() < 0.7:  # values the chip's vmin/vmax exponents can express
            vmin = -(2 ** int(rng.integers(0, 24)) - 1)
            vmax = 2 ** (9 + 2 * int(rng.integers(0, 7))) - 1
        else:
            vmin = -int(rng.integers(0, 2**20))
            vmax = int(rng.integers(0, 2**20))
        if kind == "clip" and rng.random() < 0.5:
            vth = 2**17 - 1  # never reaches threshold: v sits on its limits
    n_in = int(rng.integers(1, 4))
    inputs = []
    for j in range(n_in):
        if kind == "wrap":
            sign = 1 if (j == 0 or rng.random() < 0.7) else -1
            w = sign * int(rng.integers(100, 256))
            e = int(rng.integers(5, 8))
            rate = float(rng.uniform(0.1, 0.6))
        else:
            w = int(rng.integers(-255, 256))
            e = int(rng.integers(-8, 8)) if rng.random() < 0.25 else int(rng.integers(0, 8))
            rate = float(10 ** rng.uniform(-2.5, -0.3))
        inputs.append({"spikes": _train(rng, steps, rate, burst=rng.random() < 0.15),
                       "weight": w, "exp": e})
    case = {"kind": str(kind), "decay_u": du, "decay_v": dv, "vth_mant": vth,
            "bias_mant": bias_mant, "bias_exp": bias_exp, "refractory": refractory,
            "vmin": vmin, "vmax": vmax, "steps": steps, "inputs": inputs}
    if lava:  # what Lava's LIF can express (see tests/oracles/lava_runner.py)
        case["refractory"] = 1
        case["vmin"], case["vmax"] = -V_LIMIT, V_LIMIT
        case["decay_u"] = max(1, case["decay_u"])
        case["decay_v"] = min(4095, case["decay_v"])
        if kind == "wrap":  # one big input: u wraps without overflowing the accumulator
            case["inputs"] = case["inputs"][:1]
            case["bias_mant"] = 0
    return case


def make_cases(n: int, steps: int, seed: int, lava: bool = False) -> list[dict]:
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        c = random_case(rng, steps, lava=lava)
        c["id"] = f"{'lava' if lava else 'nengo'}-{seed}-{i}"
        cases.append(c)
    return cases


# ------------------------------------------------------------ hand-computed traces
V = V_LIMIT


def hand_cases() -> list[tuple[str, dict, dict]]:
    """(name, case, expected) with the expectation computed by hand from the spec."""
    base = dict(decay_u=4096, decay_v=4096, vth_mant=2**17 - 1, bias_mant=0, bias_exp=0,
                refractory=1, vmin=-V, vmax=V)
    out = []

    # timing: a spike at step 3 reaches u at step 4, and is forgotten at step 5
    c = dict(base, steps=6, inputs=[{"spikes": [3], "weight": 1, "exp": 0}])
    out.append(("timing", c, dict(u=[0, 0, 0, 64, 0, 0], v=[0, 0, 0, 64, 0, 0], spikes=[0] * 6)))

    # current decay by half, truncating; voltage without leak integrates
    c = dict(base, decay_u=2048, decay_v=0, steps=6, inputs=[{"spikes": [1], "weight": 100, "exp": 0}])
    u = [0, 6400, 3200, 1600, 800, 400]
    out.append(("decay_u_half", c, dict(u=u, v=list(np.cumsum(u)), spikes=[0] * 6)))

    # negative current truncates toward zero: -6400 * 3096 / 4096 = -4837.5 -> -4837
    c = dict(base, decay_u=1000, steps=3, inputs=[{"spikes": [1], "weight": -100, "exp": 0}])
    out.append(("decay_negative", c, dict(u=[0, -6400, -4837], v=[0, -6400, -4837], spikes=[0] * 3)))

    # bias ramps v, spike when v > vth (strict), reset to 0, no hold with R = 1
    c = dict(base, decay_v=0, vth_mant=4, bias_mant=100, steps=7, inputs=[])
    out.append(("bias_spike", c, dict(u=[0] * 7, v=[100, 200, 0, 100, 200, 0, 100],
                                      spikes=[0, 0, 1, 0, 0, 1, 0])))
    # strictness: v == vth does not spike
    c = dict(base, decay_v=0, vth_mant=4, bias_mant=128, steps=3, inputs=[])
    out.append(("strict_threshold", c, dict(u=[0] * 3, v=[128, 256, 0], spikes=[0, 0, 1])))
    # bias with exponent: 3 << 5 = 96
    c = dict(base, decay_v=0, bias_mant=3, bias_exp=5, steps=3, inputs=[])
    out.append(("bias_exp", c, dict(u=[0] * 3, v=[96, 192, 288], spikes=[0] * 3)))
    # negative bias with exponent: -3 << 5 = -96
    c = dict(base, decay_v=0, bias_mant=-3, bias_exp=5, steps=3, inputs=[])
    out.append(("bias_negative", c, dict(u=[0] * 3, v=[-96, -192, -288], spikes=[0] * 3)))

    # u wraps in 24 bits with the slowest decay Lava can express (decay_u = 1):
    # u = floor(u * 4095 / 4096) + 2088960 per step; 10439700 - 2**24 = -6337516
    c = dict(base, decay_u=1, steps=6, inputs=[{"spikes": [1, 2, 3, 4, 5], "weight": 255, "exp": 7}])
    u = [0, 2088960, 4177410, 6265350, 8352780, -6337516]
    out.append(("u_wrap_decay1", c, dict(u=u, v=u, spikes=[0] * 6)))

    # negative exponent: two-part shift (255 >> 3) << 6 = 1984
    c = dict(base, steps=2, inputs=[{"spikes": [1], "weight": 255, "exp": -3}])
    out.append(("weight_exp_negative", c, dict(u=[0, 1984], v=[0, 1984], spikes=[0, 0])))
    c = dict(base, steps=2, inputs=[{"spikes": [1], "weight": -255, "exp": -3}])
    out.append(("weight_exp_negative_neg", c, dict(u=[0, -2048], v=[0, -2048], spikes=[0, 0])))

    # two inputs in one step add: 20*64 + (-5)*128
    c = dict(base, steps=3, inputs=[{"spikes": [2], "weight": 20, "exp": 0},
                                    {"spikes": [2], "weight": -5, "exp": 1}])
    out.append(("two_inputs", c, dict(u=[0, 0, 640], v=[0, 0, 640], spikes=[0] * 3)))
    return out


def hand_cases_nengo_only() -> list[tuple[str, dict, dict]]:
    """Behaviour Lava does not model (refractory) or models differently (overflows)."""
    base = dict(decay_u=4096, decay_v=4096, vth_mant=2**17 - 1, bias_mant=0, bias_exp=0,
                refractory=1, vmin=-V, vmax=V)
    out = []
    # refractory R = 3: v held at 0 for 2 steps after the spike
    c = dict(base, decay_v=0, vth_mant=4, bias_mant=100, refractory=3, steps=9, inputs=[])
    out.append(("refractory", c, dict(u=[0] * 9, v=[100, 200, 0, 0, 0, 100, 200, 0, 0],
                                      spikes=[0, 0, 1, 0, 0, 0, 0, 1, 0])))
    # the input accumulator wraps in 21 bits + sign: 2 * 2088960 = 4177920 -> -16384
    c = dict(base, steps=3, inputs=[{"spikes": [1], "weight": 255, "exp": 7},
                                    {"spikes": [1], "weight": 255, "exp": 7}])
    out.append(("q_wrap", c, dict(u=[0, -16384, 0], v=[0, -16384, 0], spikes=[0] * 3)))
    # u + bias wraps too: 8355840 + (4095 << 7) = 8880000 -> -7897216
    c = dict(base, decay_u=0, bias_mant=4095, bias_exp=7, steps=5,
             inputs=[{"spikes": [1, 2, 3, 4], "weight": 255, "exp": 7}])
    b = 4095 << 7
    u = [0, 2088960, 4177920, 6266880, 8355840]
    out.append(("u_plus_bias_wrap", c, dict(u=u, v=[b, 2088960 + b, 4177920 + b, 6266880 + b, -7897216],
                                            spikes=[0] * 5)))
    # v clipped at vmax and vmin
    c = dict(base, decay_v=0, bias_mant=200, vmax=511, steps=4, inputs=[])
    out.append(("clip_vmax", c, dict(u=[0] * 4, v=[200, 400, 511, 511], spikes=[0] * 4)))
    c = dict(base, decay_v=0, bias_mant=-200, vmin=-255, steps=3, inputs=[])
    out.append(("clip_vmin", c, dict(u=[0] * 3, v=[-200, -255, -255], spikes=[0] * 3)))

    # u wraps in 24 bits: 5 * (255 << 13) = 10444800 -> 10444800 - 2**24 = -6332416
    c = dict(base, decay_u=0, steps=6, inputs=[{"spikes": [1, 2, 3, 4, 5], "weight": 255, "exp": 7}])
    u = [0, 2088960, 4177920, 6266880, 8355840, -6332416]
    out.append(("u_wrap", c, dict(u=u, v=u, spikes=[0] * 6)))

    # effective current decay 0 (nengo-loihi register -1)
    c = dict(base, decay_u=0, steps=4, inputs=[{"spikes": [1], "weight": 7, "exp": 0}])
    out.append(("decay_u_zero", c, dict(u=[0, 448, 448, 448], v=[0, 448, 448, 448], spikes=[0] * 4)))
    return out


def _check_hand(label: str, cases, results) -> None:
    errors = []
    for (name, c, exp), got in zip(cases, results):
        for k in ("u", "v", "spikes"):
            g = [int(x) for x in got[k]]
            e = [int(x) for x in exp[k]]
            if g != e:
                errors.append(f"{label} {name}: {k} = {g}, expected {e}")
    assert not errors, "\n".join(errors)


# ---------------------------------------------------------------- fixtures (cached)
@pytest.fixture(scope="module")
def nengo_random():
    py = require_nengo()
    cases = make_cases(N_CASES, STEPS, SEED)
    return cases, run_oracle(py, "nengo_runner.py", cases)


@pytest.fixture(scope="module")
def lava_random():
    py = require_lava()
    cases = make_cases(N_LAVA_CASES, STEPS, SEED + 1, lava=True)
    return cases, run_oracle(py, "lava_runner.py", cases)


# ------------------------------------------------------ the oracles, on their own
def test_nengo_oracle_hand_computed():
    py = require_nengo()
    hc = hand_cases() + hand_cases_nengo_only()
    _check_hand("nengo-loihi", hc, run_oracle(py, "nengo_runner.py", [c for _, c, _ in hc]))


def test_lava_oracle_hand_computed():
    py = require_lava()
    hc = hand_cases()
    for mode in ("direct", "runtime"):
        cases = [c for _, c, _ in hc]
        _check_hand(f"lava ({mode})", hc, run_oracle(py, "lava_runner.py", cases, mode=mode))


def test_lava_oracle_wrap_edge_and_overflows_differ_as_documented():
    """The peers' documented differences are real (so the docs stay true)."""
    lava, nengo = require_lava(), require_nengo()
    base = dict(decay_u=1, decay_v=4095, vth_mant=2**17 - 1, bias_mant=0, bias_exp=0,
                refractory=1, vmin=-V, vmax=V)
    # u lands exactly on 2**23 at step 6 (found by search): decay_u = 24, four spikes
    # of 206 << 13, then one of 212 << 13. nengo-loihi (and astrocpg) wrap it to
    # -2**23, Lava keeps +2**23.
    edge = dict(base, decay_u=24, steps=8, inputs=[
        {"spikes": [1, 2, 3, 4], "weight": 206, "exp": 7},
        {"spikes": [5], "weight": 212, "exp": 7}])
    qwrap = dict(base, steps=3, inputs=[{"spikes": [1], "weight": 255, "exp": 7},
                                        {"spikes": [1], "weight": 255, "exp": 7}])
    la = run_oracle(lava, "lava_runner.py", [edge, qwrap])
    ne = run_oracle(nengo, "nengo_runner.py", [edge, qwrap])
    # accumulator: nengo-loihi wraps q at 21 bits, Lava does not
    assert ne[1]["u"][1] == -16384 and la[1]["u"][1] == 2 * 2088960
    # the wrap edge: identical up to step 5, then -2**23 against +2**23
    assert ne[0]["u"][:5] == la[0]["u"][:5]
    assert ne[0]["u"][5] == -U_HALF and la[0]["u"][5] == U_HALF, (ne[0]["u"], la[0]["u"])


def test_lava_direct_equals_lava_runtime():
    """The fast vectorized driving of Lava's models equals Lava's own runtime."""
    py = require_lava()
    cases = make_cases(8, 300, SEED + 7, lava=True)
    a = run_oracle(py, "lava_runner.py", cases, mode="direct")
    b = run_oracle(py, "lava_runner.py", cases, mode="runtime")
    for c, x, y in zip(cases, a, b):
        for k in ("u", "v", "spikes"):
            assert x[k] == y[k], f"lava direct vs runtime differ in {k} on {json.dumps(c)}"


# ------------------------------------------------------------ coverage (no vacuity)
def coverage(cases, results) -> dict:
    cov = dict(cases=len(cases), steps=0, spikes=0, spiking_cases=0, refractory_spiking=0,
               u_wrap_cases=0, q_wrap_cases=0, u2_wrap_cases=0, vmax_clip_steps=0,
               vmin_clip_steps=0, clip_cases=0, neg_weight_cases=0, neg_exp_cases=0,
               du0=0, du4096=0, dv0=0, dv4096=0, bias_exp_cases=0)
    for c, r in zip(cases, results):
        u, v, s = (np.asarray(r[k], dtype=np.int64) for k in ("u", "v", "spikes"))
        cov["steps"] += len(u)
        cov["spikes"] += int(s.sum())
        cov["spiking_cases"] += int(s.sum() > 0)
        cov["refractory_spiking"] += int(s.sum() > 1 and c["refractory"] > 1)
        ev = r.get("events", {})
        cov["u_wrap_cases"] += int(ev.get("overflow_current", 0) > 0 or _u_wrapped(c, u))
        cov["q_wrap_cases"] += int(ev.get("overflow_q0", 0) > 0)
        cov["u2_wrap_cases"] += int(ev.get("overflow_u2", 0) > 0)
        hi = int(((v == c["vmax"]) & (c["vmax"] < V_LIMIT)).sum())
        lo = int(((v == c["vmin"]) & (c["vmin"] < 0) & (c["vmin"] > -V_LIMIT)).sum())
        cov["vmax_clip_steps"] += hi
        cov["vmin_clip_steps"] += lo
        cov["clip_cases"] += int(hi + lo > 0)
        cov["neg_weight_cases"] += int(any(i["weight"] < 0 and i["spikes"] for i in c["inputs"]))
        cov["neg_exp_cases"] += int(any(i["exp"] < 0 and i["spikes"] for i in c["inputs"]))
        cov["du0"] += int(c["decay_u"] == 0)
        cov["du4096"] += int(c["decay_u"] == 4096)
        cov["dv0"] += int(c["decay_v"] == 0)
        cov["dv4096"] += int(c["decay_v"] == 4096)
        cov["bias_exp_cases"] += int(c["bias_mant"] != 0 and c["bias_exp"] > 0)
    return cov


def _u_wrapped(c: dict, u: np.ndarray) -> bool:
    """For a runner without overflow counters: u jumped by more than any input can explain."""
    du = np.abs(np.diff(u))
    return bool((du > 2**23).any())


def test_nengo_random_cases_cover_the_edges(nengo_random):
    cases, results = nengo_random
    cov = coverage(cases, results)
    print("nengo-loihi coverage:", cov)
    assert len(cases) >= 500 and all(c["steps"] >= 1000 for c in cases)
    assert cov["u_wrap_cases"] >= 50, cov
    assert cov["q_wrap_cases"] >= 10, cov
    assert cov["u2_wrap_cases"] >= 1, cov
    assert cov["clip_cases"] >= 40 and cov["vmax_clip_steps"] >= 1000 and cov["vmin_clip_steps"] >= 1000, cov
    assert cov["spiking_cases"] >= 150 and cov["refractory_spiking"] >= 30, cov
    assert cov["neg_weight_cases"] >= 200 and cov["neg_exp_cases"] >= 50, cov
    for k in ("du0", "du4096", "dv0", "dv4096"):
        assert cov[k] >= 30, (k, cov)
    assert cov["bias_exp_cases"] >= 100, cov


def test_lava_random_cases_cover_the_edges(lava_random):
    cases, results = lava_random
    cov = coverage(cases, results)
    print("lava coverage:", cov)
    assert len(cases) >= 500 and all(c["steps"] >= 1000 for c in cases)
    assert cov["u_wrap_cases"] >= 30, cov
    assert cov["spiking_cases"] >= 150, cov
    assert cov["neg_weight_cases"] >= 200 and cov["neg_exp_cases"] >= 50, cov


# ---------------------------------------------------------- astrocpg vs the oracles
def test_astrocpg_hand_computed():
    hc = hand_cases() + hand_cases_nengo_only()
    _check_hand("astrocpg", hc, run_astrocpg([c for _, c, _ in hc]))


def test_astrocpg_equals_nengo_loihi(nengo_random):
    cases, theirs = nengo_random
    ours = run_astrocpg(cases)
    compare_all("astrocpg vs nengo-loihi", cases, ours, theirs)


def lava_comparable_steps(case: dict, ours: dict) -> int:
    """Steps up to (excluding) the first at which a documented peer difference applies.

    astrocpg follows nengo-loihi; Lava differs (docs/validation.md) where
    (a) the step's summed synaptic input leaves 21 bits + sign (astrocpg wraps it),
    (b) u lands exactly on -2**23 (Lava's wrap range is (-2**23, 2**23]),
    (c) u + bias leaves 24 bits (astrocpg wraps it; Lava adds without wrapping).
    """
    s = case["steps"]
    q = np.zeros(s + 2, dtype=np.int64)
    for inp in case["inputs"]:
        w = weight_int(inp["weight"], inp["exp"])
        for t in inp["spikes"]:
            if t + 1 <= s:
                q[t + 1] += w
    bad = np.nonzero((q < -Q_HALF) | (q >= Q_HALF))[0]
    first = int(bad[0]) if bad.size else s + 1  # step number
    u = np.asarray(ours["u"], dtype=np.int64)
    b = case["bias_mant"] << case["bias_exp"] if case["bias_mant"] >= 0 else -((-case["bias_mant"]) << case["bias_exp"])
    edge = np.nonzero((u == -U_HALF) | (u + b < -U_HALF) | (u + b >= U_HALF))[0]
    if edge.size:
        first = min(first, int(edge[0]) + 1)
    return first - 1


def test_astrocpg_equals_lava(lava_random):
    cases, theirs = lava_random
    ours = run_astrocpg(cases)
    upto = [lava_comparable_steps(c, o) for c, o in zip(cases, ours)]
    total, compared = sum(c["steps"] for c in cases), sum(upto)
    print(f"lava: compared {compared} of {total} steps "
          f"({sum(u == c['steps'] for u, c in zip(upto, cases))} cases in full)")
    assert compared >= 0.9 * total, (compared, total)
    compare_all("astrocpg vs lava", cases, ours, theirs, upto=upto)


def test_astrocpg_batch_mode_equals_nengo_loihi():
    """Batch copies with per-copy input trains, parallel kernel, against nengo-loihi."""
    from astrocpg.loihi import Emulator, Network

    py = require_nengo()
    rng = np.random.default_rng(SEED + 3)
    B, steps = 24, 1000
    params = [random_case(rng, steps) for _ in range(12)]
    flat_cases, batches = [], []
    for p in params:
        net = Network()
        net.add_compartment("c", **{k: p[k] for k in ("decay_u", "decay_v", "vth_mant", "bias_mant",
                                                        "bias_exp", "refractory", "vmin", "vmax")})
        per_copy = {}
        for j, inp in enumerate(p["inputs"]):
            net.add_input(f"in{j}", spikes=[])
            net.add_synapse(f"in{j}", "c", weight=inp["weight"], exp=inp["exp"])
            per_copy[f"in{j}"] = [_train(rng, steps, float(10 ** rng.uniform(-2, -0.4)), False)
                                  for _ in range(B)]
        emu = Emulator(net, batch=B, probes=["c.u", "c.v", "c.spikes"], spikes=per_copy)
        emu.run(steps)
        d = emu.probe_data()
        for b in range(B):
            c = dict(p, inputs=[dict(inp, spikes=per_copy[f"in{j}"][b]) for j, inp in enumerate(p["inputs"])])
            c["id"] = f"batch-{len(batches)}-{b}"
            flat_cases.append(c)
        batches.append(d)
    theirs = run_oracle(py, "nengo_runner.py", flat_cases)
    ours = []
    for d in batches:
        for b in range(B):
            ours.append({k: d[f"c.{k}"][b] for k in ("u", "v", "spikes")})
    compare_all("astrocpg (batch) vs nengo-loihi", flat_cases, ours, theirs)
