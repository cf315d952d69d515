"""Faults injected into a live emulator: a compartment that never spikes again.

`silence(emu, name)` acts on the emulator's compiled arrays between two runs (the
kernel reads ``emu.net.cparams`` afresh at every call): the compartment's threshold
is raised above any voltage the chip can hold, and an OR join that would let a
dendrite's flag fire it is cut. It keeps integrating its inputs (a dead soma still
has a membrane) but never fires, so its synapses deliver nothing and its spike
count stays 0. The network description (``emu.net.network``) is left unchanged; a
shared `CompiledNetwork` is copied, never modified.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .compile import C_MODE, C_OP, C_VTH, MODE_SPIKE, OP_CODES, OP_NONE
from .emulator import Emulator
from .registers import V_LIMIT, NetworkError

#: A threshold no voltage reaches (v is clipped to 24 bits, at most V_LIMIT).
NEVER = np.int64(V_LIMIT + 1)


def spiking_compartments(emu: Emulator) -> tuple[str, ...]:
    """The names of the compartments that can spike (``threshold = "spike"``)."""
    mode = emu.net.cparams[:, C_MODE]
    return tuple(n for n, m in zip(emu.names, mode) if m == MODE_SPIKE)


def silence(emu: Emulator, name: str) -> None:
    """From the next step on, compartment ``name`` never spikes (in every batch copy)."""
    if not isinstance(name, str) or name not in emu.names:
        raise NetworkError(f"silence: target = {name!r} is no compartment of the network")
    i = emu.names.index(name)
    cp = emu.net.cparams.copy()
    if cp[i, C_MODE] != MODE_SPIKE:
        raise NetworkError(f"silence: target = {name!r} is a pass compartment (it never spikes anyway)")
    cp[i, C_VTH] = NEVER
    if cp[i, C_OP] == OP_CODES["or"]:
        cp[i, C_OP] = OP_NONE
    emu.net = dataclasses.replace(emu.net, cparams=cp)


def is_silenced(emu: Emulator, name: str) -> bool:
    return bool(emu.net.cparams[emu.names.index(name), C_VTH] == NEVER)


def pass_flags(emu: Emulator, idx: "list[int] | np.ndarray") -> np.ndarray:
    """The flags (v > vth) of compartments ``idx`` of copy 0 after the last step."""
    ii = np.asarray(idx, dtype=np.int64)
    return emu.v[0, ii] > emu.net.cparams[ii, C_VTH]
