"""astrocpg: the astrocyte-modulated spiking CPG of Polykretis, Tang and Michmizos
(ICONS 2020) on an emulated Loihi 1, driving a MuJoCo hexapod, with a ROS 1 interface.

The front door: the chip (`Network`, `Emulator`, `load_network`), the controller
(`build_cpg`, `CpgController`, `RateSchedule`, `load_params`, `default_params`), the
body (`Hexapod`), the closed loop (`run_walk`), and one function per experiment,
each returning a result whose ``summary`` is the command's summary.json and whose
``save(dir)`` writes the command's files:

>>> import astrocpg
>>> r = astrocpg.gait(40, duration_s=3, seed=5)      # doctest: +SKIP
>>> r.summary["cycle_period_ms"], r.save("results/gait")  # doctest: +SKIP

Names are imported on first use, so ``import astrocpg`` stays light (no MuJoCo, no numba
compile) until a part is needed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .lazy import lazy_exports
from .version import __version__

#: Public name -> the module that defines it.
_HOME = {
    "AstrocpgError": "astrocpg.errors",
    "Network": "astrocpg.loihi",
    "Emulator": "astrocpg.loihi",
    "load_network": "astrocpg.loihi",
    "build_cpg": "astrocpg.cpg.hexapod",
    "CpgController": "astrocpg.cpg.controller",
    "CpgParams": "astrocpg.cpg.params",
    "load_params": "astrocpg.cpg.params",
    "default_params": "astrocpg.cpg.params",
    "RateSchedule": "astrocpg.cpg.schedule",
    "Hexapod": "astrocpg.robot",
    "run_walk": "astrocpg.loop",
    "WalkLog": "astrocpg.loop",
    "emulate": "astrocpg.experiments.emulate",
    "burst": "astrocpg.experiments.burst",
    "gait": "astrocpg.experiments.gait",
    "walk": "astrocpg.experiments.walk",
    "sweep": "astrocpg.experiments.sweep",
    "approach": "astrocpg.experiments.approach",
    "reproduce": "astrocpg.experiments.reproduce",
}

__all__ = sorted(_HOME)

if TYPE_CHECKING:
    from .cpg.controller import CpgController
    from .cpg.hexapod import build_cpg
    from .cpg.params import CpgParams, default_params, load_params
    from .cpg.schedule import RateSchedule
    from .errors import AstrocpgError
    from .experiments.approach import approach
    from .experiments.burst import burst
    from .experiments.emulate import emulate
    from .experiments.gait import gait
    from .experiments.reproduce import reproduce
    from .experiments.sweep import sweep
    from .experiments.walk import walk
    from .loihi import Emulator, Network, load_network
    from .loop import WalkLog, run_walk
    from .robot import Hexapod


__getattr__, __dir__ = lazy_exports(__name__, _HOME, globals())
