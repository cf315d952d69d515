"""A stroke that grows with the drive: the stroke-gain neuron SG and the decoder that reads it.

Set 1.2's strokes are the same at every input rate: each phase's 16 coxa spikes fill the
decoder's range, and the servos' command filter passes less of a faster cycle, so the
speed rises far less than the cycle frequency. A set with a ``[stroke]`` section adds one
compartment, SG, to the tripod network: its u is a slow (~1 s) filter of the sensory
input, its v an integrate-and-fire soma whose negative bias is a floor, so SG fires at a
rate that grows with the input rate above that floor and is silent below it. The decoder
reads SG's rate (spikes per step over the last ``window_ticks``) and scales each joint's
range of eq. 4, and with it the step of one spike, by ``1 + gain * rate``: the same
spikes command a longer stroke (and, with ``tibia_gain``, a higher lift) when the drive
is stronger. Without the section the network and the decoder are set 1.2's, spike for spike.
"""

from __future__ import annotations

import numba
import numpy as np

from ..anatomy import JOINTS
from ..loihi import Network
from .decoder import JointDecoder
from .params import CpgParams, StrokeParams

#: The stroke-gain compartment's name in the network.
SG = "SG"


def add_stroke(net: Network, p: StrokeParams, sensory: str) -> None:
    """SG and its synapse from the sensory input ``sensory``."""
    net.add_compartment(SG, threshold="spike", **p.sg.as_kwargs())
    net.add_synapse(sensory, [SG], p.w_sg, exp=p.exp_sg)


class StrokeDecoder(JointDecoder):
    """Eq. 4 with each joint's range scaled by 1 + gain * (SG's spikes per step over the window).

    ``sg_count`` is SG's count of the tick, set by the controller before each update."""

    def __init__(self, params: CpgParams) -> None:
        if params.stroke is None:
            raise ValueError("StrokeDecoder needs a set with a [stroke] section")
        super().__init__(params)
        s = params.stroke
        self.gain = np.array([s.tibia_gain if j.endswith("tibia") else s.coxa_gain for j in JOINTS])
        self.window = np.zeros(s.window_ticks, np.int64)
        self.steps = s.window_ticks * params.t_epoch
        self.reset()

    def reset(self) -> None:
        super().reset()
        self.scale = np.ones(len(JOINTS))
        if hasattr(self, "window"):  # (JointDecoder's __init__ resets before the window exists)
            self.window[:] = 0
            self._k = 0
            self._sum = 0
            self.sg_count = 0

    def sg_rate(self) -> float:
        """SG's spikes per step over the last window (after the tick's count is in)."""
        return self._sum / self.steps

    def _push(self) -> None:
        k = self._k
        self._sum += self.sg_count - int(self.window[k])
        self.window[k] = self.sg_count
        self._k = (k + 1) % self.window.shape[0]
        self.scale = 1.0 + self.gain * self.sg_rate()

    def update(self, counts: np.ndarray) -> np.ndarray:
        counts = np.asarray(counts)
        if counts.shape != (self._n_motors,):
            raise ValueError(f"counts must have shape ({self._n_motors},), got shape {counts.shape}")
        self._push()
        return _integrate_scaled(self.theta, counts.astype(np.int64), self._flex, self._ext, self.dtheta,
                                 self.lo, self.hi, self.scale)

    def targets(self, counts: np.ndarray) -> np.ndarray:
        return self.update(counts).copy()


@numba.njit(cache=True)
def _integrate_scaled(theta, counts, flex, ext, dtheta, lo, hi, scale):  # pragma: no cover - compiled
    """theta <- clip(theta + (flexor - extensor spikes) * dtheta * s, lo * s, hi * s), in place."""
    for j in range(theta.shape[0]):
        s = scale[j]
        x = theta[j] + (counts[flex[j]] - counts[ext[j]]) * dtheta[j] * s
        a = lo[j] * s
        b = hi[j] * s
        theta[j] = a if x < a else (b if x > b else x)
    return theta
