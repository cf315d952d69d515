"""The neuronal-astrocytic CPG: bursting neuron, joint decoder, hexapod network, parameters."""

from ..anatomy import JOINTS, LEGS, MOTOR_NEURONS, TRIPLETS
from .bursting import BurstingNeuron, add_bursting_neuron
from .hexapod import build_cpg
from .params import CpgParams, default_params, load_params

__all__ = [
    "BurstingNeuron",
    "CpgParams",
    "JOINTS",
    "LEGS",
    "MOTOR_NEURONS",
    "TRIPLETS",
    "add_bursting_neuron",
    "build_cpg",
    "default_params",
    "load_params",
]
