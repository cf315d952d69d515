"""An *estimate* of the chip's dynamic energy from counted operations.

Per-operation energies of Loihi 1 reported by Davies et al. (IEEE Micro 2018):
a synaptic spike operation 23.6 pJ (their minimum), a neuron (compartment) update
81 pJ when active and 52 pJ when inactive. Counted here: one synaptic operation per
synapse a compartment spike reaches, one active update per compartment that spiked
in a step, one inactive update otherwise. Input spikes come from the host and are
not counted; neither are routing hops, static power or the host. It is an estimate,
and every result says so.
"""

from __future__ import annotations

import numpy as np

from .emulator import Emulator

SYNOP_PJ = 23.6
UPDATE_ACTIVE_PJ = 81.0
UPDATE_INACTIVE_PJ = 52.0


def energy_estimate(emu: Emulator, copy: int = 0) -> dict[str, float | int | str]:
    """Counted operations of one batch copy since its last reset, and their energy."""
    c = emu.net
    counts = emu.total_counts[copy]
    fanout = np.diff(c.syn_ptr[: c.n + 1])
    synops = int((counts * fanout).sum())
    spikes = int(counts.sum())
    updates = int(emu.t) * c.n
    pj = synops * SYNOP_PJ + spikes * UPDATE_ACTIVE_PJ + (updates - spikes) * UPDATE_INACTIVE_PJ
    return {
        "label": "estimate from counted operations (Davies et al. 2018 per-op energies); not a measurement",
        "steps": int(emu.t),
        "compartment_updates": updates,
        "compartment_spikes": spikes,
        "synaptic_ops": synops,
        "energy_uJ": pj * 1e-6,
        "mean_power_uW": (pj * 1e-6) / (emu.t * 1e-3) if emu.t else 0.0,
    }
