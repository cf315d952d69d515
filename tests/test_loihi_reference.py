"""A tiny, independent pure-Python reference of the Loihi 1 semantics, and its self-tests.

Written from the specification (docs/loihi.md, ../shared/reference/loihi-semantics.md),
deliberately *not* from the emulator's helpers: nothing here imports
``astrocpg.loihi.registers`` or ``astrocpg.loihi.kernel``. Other ``test_loihi_*`` files
import it (``from test_loihi_reference import ...``) to compute expected traces.

Where the specification is silent, the reference encodes the choices documented in
docs/loihi.md (each marked there as a choice):

- the per-step synaptic input is wrapped to 21 bits plus sign before it enters u
  (nengo-loihi's ``q0`` overflow);
- ``u + bias`` is wrapped to 24 bits before it enters v (nengo-loihi's ``u2``);
- a spiking child's v, as seen by its parent's ADD/PASS/BLOCK join, is the value after
  its own reset (0 on a step it spikes); its flag is "it spiked this step";
- a refractory compartment's v is held at 0 and it cannot spike, whatever its join says.
"""

from __future__ import annotations

from dataclasses import dataclass, field


# --- arithmetic, straight from the spec formulas -----------------------------------------
def ref_decay(x: int, d: int) -> int:
    """sign(x) * ((|x| * (4096 - d)) >> 12): truncation toward zero."""
    mag = (abs(x) * (4096 - d)) // 4096
    return mag if x >= 0 else -mag


def ref_wrap(x: int, bits: int) -> int:
    """Two's complement in ``bits`` plus a sign bit, by modular arithmetic."""
    span = 2 ** (bits + 1)
    r = x % span
    return r - span if r >= 2**bits else r


def ref_weight(mant: int, exp: int) -> int:
    """mant * 2**(6+exp); negative exp: floor(mant / 2**-exp) first, then * 64 (lossy)."""
    if exp >= 0:
        return mant * 2 ** (6 + exp)
    return (mant // 2 ** (-exp)) * 64


def ref_bias(mant: int, exp: int) -> int:
    return mant * 2**exp


@dataclass
class RC:
    """One compartment's registers, in the spec's terms."""

    du: int = 4096
    dv: int = 0
    vth: int = 100  # mantissa
    bias: int = 0
    bias_exp: int = 0
    refr: int = 1
    vmin: int = -(2**23 - 1)
    vmax: int = 2**23 - 1
    mode: str = "spike"
    op: str | None = None
    kids: tuple[str, ...] = ()
    gate: str | None = None
    value: str | None = None

    def children(self) -> tuple[str, ...]:
        if self.op in ("pass", "block"):
            return (self.gate, self.value)  # type: ignore[return-value]
        return self.kids if self.op else ()


@dataclass
class RefNet:
    comps: dict[str, RC] = field(default_factory=dict)
    inputs: dict[str, list[int]] = field(default_factory=dict)  # name -> spike steps
    syns: list[tuple[str, str, int, int, int]] = field(default_factory=list)  # pre, post, mant, exp, delay


def ref_order(net: RefNet) -> list[str]:
    """Children before parents (a post-order walk from the roots)."""
    parent = {k: p for p, c in net.comps.items() for k in c.children()}
    out: list[str] = []

    def walk(n: str) -> None:
        for k in net.comps[n].children():
            walk(k)
        out.append(n)

    for n in net.comps:
        if n not in parent:
            walk(n)
    return out


def ref_run(net: RefNet, steps: int) -> dict[str, dict[str, list[int]]]:
    """Run ``steps`` steps (numbered from 1); returns {name: {"u","v","spikes","flag"}: [...]}."""
    order = ref_order(net)
    u = {n: 0 for n in net.comps}
    v = {n: 0 for n in net.comps}
    ref = {n: 0 for n in net.comps}
    pending: dict[int, dict[str, int]] = {}  # step -> post -> summed scaled weight
    out = {n: {"u": [], "v": [], "spikes": [], "flag": []} for n in net.comps}

    def send(pre: str, t: int) -> None:
        for p, post, m, e, d in net.syns:
            if p == pre:
                slot = pending.setdefault(t + 1 + d, {})
                slot[post] = slot.get(post, 0) + ref_weight(m, e)

    for t in range(1, steps + 1):
        for name, st in net.inputs.items():
            if t in st:
                send(name, t)
        arriving = pending.pop(t, {})
        flag: dict[str, bool] = {}
        vout: dict[str, int] = {}
        for n in order:
            c = net.comps[n]
            q = ref_wrap(arriving.get(n, 0), 21)
            u[n] = ref_wrap(ref_decay(u[n], c.du) + q, 23)
            j = 0
            if c.op == "add":
                j = sum(vout[k] for k in c.kids)
            elif c.op == "pass" and flag[c.gate]:
                j = vout[c.value]
            elif c.op == "block" and not flag[c.gate]:
                j = vout[c.value]
            x = ref_decay(v[n], c.dv) + ref_wrap(u[n] + ref_bias(c.bias, c.bias_exp), 23) + j
            x = max(c.vmin, min(c.vmax, x))
            refractory = ref[n] > 0
            if refractory:
                x = 0
            cond = x > c.vth * 64
            if c.op == "or":
                cond = cond or any(flag[k] for k in c.kids)
            elif c.op == "and":
                cond = cond and all(flag[k] for k in c.kids)
            spiked = False
            if c.mode == "spike":
                spiked = cond and not refractory
                if spiked:
                    x = 0
                    ref[n] = c.refr
                ref[n] = max(ref[n] - 1, 0)
                cond = spiked
            v[n] = x
            flag[n] = cond
            vout[n] = x
            if spiked:
                send(n, t)
            o = out[n]
            o["u"].append(u[n])
            o["v"].append(v[n])
            o["spikes"].append(int(spiked))
            o["flag"].append(int(cond))
    return out


# --- self-tests: the reference reproduces numbers worked out on paper ----------------------
def test_ref_decay_by_hand():
    assert ref_decay(-64, 1000) == -48  # 64 * 3096 / 4096 = 48.375 -> toward zero
    assert ref_decay(64, 1000) == 48
    assert ref_decay(-1, 1) == 0
    assert ref_decay(-4096, 0) == -4096
    assert ref_decay(12345, 4096) == 0


def test_ref_wrap_by_hand():
    assert ref_wrap(2**23, 23) == -(2**23)
    assert ref_wrap(2**23 - 1, 23) == 2**23 - 1
    assert ref_wrap(-(2**23) - 1, 23) == 2**23 - 1
    assert ref_wrap(2**21 + 5, 21) == -(2**21) + 5


def test_ref_weight_by_hand():
    assert ref_weight(3, 2) == 768
    assert ref_weight(3, -1) == 64
    assert ref_weight(-3, -1) == -128  # floor(-1.5) = -2
    assert ref_weight(1, -1) == 0
    assert ref_weight(-1, -8) == -64


def test_ref_single_compartment_by_hand():
    net = RefNet(comps={"a": RC(du=4096, dv=0, vth=10)}, inputs={"i": [1]}, syns=[("i", "a", 10, 0, 0)])
    r = ref_run(net, 3)["a"]
    assert r["u"] == [0, 640, 0]
    assert r["v"] == [0, 640, 640]
    assert r["spikes"] == [0, 0, 0]
