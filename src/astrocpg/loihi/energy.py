"""*Estimates* of the chip's dynamic energy from counted operations, by two published models.

Neither is a measurement: the paper "did not measure the power consumption", and an
emulator cannot. Both models price the operations the emulator counted (docs/energy.md):

* ``davies2018``: per-operation energies of Loihi 1 reported by Davies et al. (IEEE Micro
  2018): a synaptic spike operation 23.6 pJ (their minimum), a compartment update 81 pJ
  when active (it spiked) and 52 pJ when inactive.
* ``sanafe2025``: the Loihi architecture description of SANA-FE (Boyle et al., IEEE TCAD
  44(8), 2025, doi:10.1109/TCAD.2025.3537971; its ``arch/loihi.yaml``): 51.2 pJ to access a
  compartment every step, 21.6 pJ more when it updates, 69.3 pJ more when it spikes,
  33.6 pJ per sparse synapse processed, 111 pJ per spike message sent out of a core; mesh
  hops cost 3.0 pJ (east-west) and 4.2 pJ (north-south), none here (one core).

Counted: one synaptic operation per synapse a compartment spike reaches, one spike per
compartment spike, one message per spike of a compartment that has synapses, and one
compartment access (Davies: one update) per compartment per step. Left out by both:
input spikes from the host (and their synaptic operations), the host and the SNIP,
static (leakage) power, and chip-to-host I/O. SANA-FE updates a compartment only on a
step where its potential is non-zero, it receives input or has a bias; the emulator does
not record that per step, so every compartment is counted as updated on every step (an
upper bound: at most 21.6 pJ per compartment-step too much).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .emulator import Emulator

# Davies et al. 2018 (Table 1 of their IEEE Micro paper).
SYNOP_PJ = 23.6
UPDATE_ACTIVE_PJ = 81.0
UPDATE_INACTIVE_PJ = 52.0

# SANA-FE (Boyle et al., IEEE TCAD 2025), arch/loihi.yaml.
SANAFE_ACCESS_PJ = 51.2
SANAFE_UPDATE_PJ = 21.6
SANAFE_SPIKE_OUT_PJ = 69.3
SANAFE_SYNAPSE_PJ = 33.6  # loihi_sparse_synapse (dense: 35.5, conv: 24.0)
SANAFE_MESSAGE_OUT_PJ = 111.0
SANAFE_HOP_EW_PJ = 3.0
SANAFE_HOP_NS_PJ = 4.2

#: Each model: its label and what it leaves out (shown beside every figure it gives).
MODELS: dict[str, dict[str, str]] = {
    "davies2018": {
        "label": "estimate from counted operations (Davies et al. 2018 per-op energies); not a measurement",
        "source": "M. Davies et al., Loihi: a neuromorphic manycore processor with on-chip learning, "
                  "IEEE Micro 38(1), 2018",
        "leaves_out": "input spikes from the host, spike routing between cores, the host and the SNIP, "
                      "static power, chip I/O",
    },
    "sanafe2025": {
        "label": "estimate from counted operations (SANA-FE's Loihi model, Boyle et al. 2025); not a measurement",
        "source": "J. A. Boyle et al., SANA-FE: Simulating Advanced Neuromorphic Architectures for Fast "
                  "Exploration, IEEE TCAD 44(8):3165-3178, 2025 (arch/loihi.yaml)",
        "leaves_out": "input spikes from the host, mesh hops (one core), the host and the SNIP, static power, "
                      "chip I/O; every compartment counted as updated on every step (an upper bound)",
    },
}


def operation_counts(emu: Emulator, copy: int = 0) -> dict[str, int]:
    """The operations one batch copy performed since its last reset."""
    c = emu.net
    counts = emu.total_counts[copy]
    fanout = np.diff(c.syn_ptr[: c.n + 1])
    return {
        "steps": int(emu.t),
        "compartments": int(c.n),
        "compartment_updates": int(emu.t) * int(c.n),
        "compartment_spikes": int(counts.sum()),
        "synaptic_ops": int((counts * fanout).sum()),
        "spike_messages": int(counts[fanout > 0].sum()),
    }


def model_energies_pj(ops: dict[str, int]) -> dict[str, float]:
    """Energy (pJ) of counted operations under each model."""
    updates, spikes, synops = ops["compartment_updates"], ops["compartment_spikes"], ops["synaptic_ops"]
    davies = synops * SYNOP_PJ + spikes * UPDATE_ACTIVE_PJ + (updates - spikes) * UPDATE_INACTIVE_PJ
    sanafe = (updates * (SANAFE_ACCESS_PJ + SANAFE_UPDATE_PJ) + spikes * SANAFE_SPIKE_OUT_PJ
              + synops * SANAFE_SYNAPSE_PJ + ops["spike_messages"] * SANAFE_MESSAGE_OUT_PJ)
    return {"davies2018": float(davies), "sanafe2025": float(sanafe)}


def energy_estimate(emu: Emulator, copy: int = 0) -> dict[str, Any]:
    """Counted operations of one batch copy since its last reset, and their energy by each model.

    The top-level ``energy_uJ`` / ``mean_power_uW`` are Davies et al.'s (as before);
    ``models`` holds both models side by side, each with its label and what it leaves out.
    """
    ops = operation_counts(emu, copy)
    seconds = ops["steps"] * 1e-3
    models: dict[str, dict[str, Any]] = {}
    for name, pj in model_energies_pj(ops).items():
        models[name] = {
            **MODELS[name],
            "energy_uJ": pj * 1e-6,
            "mean_power_uW": (pj * 1e-6) / seconds if seconds else 0.0,
        }
    return {
        "label": MODELS["davies2018"]["label"],
        **ops,
        "energy_uJ": models["davies2018"]["energy_uJ"],
        "mean_power_uW": models["davies2018"]["mean_power_uW"],
        "models": models,
    }


def walk_energy(estimate: dict[str, Any], duration_s: float, distance_m: float) -> dict[str, dict[str, Any]]:
    """Per model: energy per second (= mean power) and per metre walked (None when the robot
    walked less than 1 cm: a cost per metre of standing still means nothing)."""
    out: dict[str, dict[str, Any]] = {}
    for name, m in estimate.get("models", {}).items():
        uj = float(m["energy_uJ"])
        out[name] = {
            "label": m["label"],
            "leaves_out": m["leaves_out"],
            "energy_uJ": uj,
            "uJ_per_s": uj / duration_s if duration_s > 0 else None,
            "uJ_per_m": uj / distance_m if distance_m >= 0.01 else None,
        }
    return out
