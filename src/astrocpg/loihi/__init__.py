"""A bit-accurate emulator of Loihi 1 compartments, multi-compartment neurons included.

Describe (`Network`), compile (`compile_network`), emulate (`Emulator`); the TOML
format is in `toml_io`. The specification is docs/loihi.md.
"""

from .compile import CompiledNetwork, compile_network
from .emulator import Emulator
from .network import Compartment, Input, Join, Network, Synapse
from .registers import NetworkError
from .toml_io import dump_network, load_network, network_from_dict, network_to_dict

__all__ = [
    "Compartment",
    "CompiledNetwork",
    "Emulator",
    "Input",
    "Join",
    "Network",
    "NetworkError",
    "Synapse",
    "compile_network",
    "dump_network",
    "load_network",
    "network_from_dict",
    "network_to_dict",
]
