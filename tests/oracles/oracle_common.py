"""Shared by the oracle runners (executed by the oracle venvs' Pythons, not the project's).

Case format (JSON, one dict per case; all integers):

    decay_u     effective current decay 0..4096 (4096 forgets everything)
    decay_v     effective voltage decay 0..4096
    vth_mant    threshold mantissa; the compartment spikes when v > vth_mant << 6
    bias_mant   bias mantissa (13-bit signed), bias = bias_mant << bias_exp
    bias_exp    0..7
    refractory  R >= 1: v is held at 0 for R - 1 steps after a spike
    vmin, vmax  voltage limits
    steps       number of steps to simulate (steps are numbered from 1)
    inputs      list of {"spikes": [step, ...], "weight": mantissa, "exp": exponent}

A spike of an input at step k reaches u at step k + 1.

Result (one dict per case): {"u": [...], "v": [...], "spikes": [0/1, ...]} per step,
plus "events": counters that the runner could observe (overflows, ...).

Only the Python standard library and numpy here: both oracle venvs import this.
"""
from __future__ import annotations

import json
import sys

# Each synapse adds its weight mantissa, shifted by 6 + exp, to the current. For a
# negative exponent the chip shifts in two parts: first right by -exp (losing low
# bits, floor), then left by 6. nengo-loihi's `discretize_weights(lossy_shift=True)`
# and Lava's `PyDenseModelBitAcc` (a_accum >> -weight_exp, then << 6 in the LIF)
# agree on this.
def weight_int(mant: int, exp: int) -> int:
    if exp >= 0:
        return mant << (6 + exp)
    return (mant >> (-exp)) << 6


def read_cases() -> list[dict]:
    data = json.load(sys.stdin)
    if isinstance(data, dict):  # {"cases": [...], options...}
        return data["cases"], {k: v for k, v in data.items() if k != "cases"}
    return data, {}


def write_results(results: list[dict], **extra) -> None:
    out = {"results": results}
    out.update(extra)
    json.dump(out, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")
    sys.stdout.flush()
