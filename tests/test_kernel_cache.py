"""The batch kernel really runs in parallel, also when loaded from numba's disk cache.

The serial and the parallel kernel were compiled from one function. numba files its
cache by function name and keys an entry by signature, so once the serial kernel was
cached, a new process loaded that same serial code for the parallel kernel: batches
ran on one core, with identical results (no other test could see it). Here one fresh
process fills an empty cache with the serial kernel, a second one loads from it and
steps a batch; it must have started numba's thread pool, and both must agree.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

SCRIPT = """
import sys
import numba
import numpy as np
from astrocpg.loihi import Emulator, Network

net = Network()
net.add_compartment("a", decay_u=410, decay_v=205, vth_mant=10, bias_mant=300)
net.add_compartment("b", decay_u=410, decay_v=205, vth_mant=10)
net.add_input("drive", rate_hz=40.0, seed=3)
net.add_synapse("drive", "a", 200)
net.add_synapse("a", "b", 200)
emu = Emulator(net, batch=int(sys.argv[1]), parallel=sys.argv[2] == "parallel")
emu.run(2000)
try:
    layer = numba.threading_layer()
except ValueError:  # "Threading layer is not initialized": no parallel region ran
    layer = "none"
print(layer, emu.total_counts.sum())
"""


def _run(cache: Path, batch: int, mode: str) -> list[str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(batch), mode],
        env=env, capture_output=True, text=True, timeout=600, check=True,
    )
    return out.stdout.split()


def test_parallel_kernel_is_parallel_after_the_serial_one_was_cached(tmp_path: Path) -> None:
    layer_serial, total_serial = _run(tmp_path, 16, "serial")
    assert layer_serial == "none"  # the serial kernel starts no threads
    assert any(tmp_path.rglob("*.nbi")), "the serial kernel was not cached"
    layer, total = _run(tmp_path, 16, "parallel")
    assert layer != "none", "the parallel kernel loaded from the cache started no thread pool"
    assert total == total_serial
