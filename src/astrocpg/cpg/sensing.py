"""The target sensor: distance and bearing to a target, rate-coded into the CPG's inputs.

The paper's discussion proposes it: "the representation of the distance from a
desirable target using the input frequency (rate encoding)". The sensor is given a
(distance, bearing) and produces the descending command that the CPG's Poisson inputs
carry (``commands.Command``: sensory drive rate and turn), so its spikes reach the network
through the very inputs that the gait commands use; the emulator draws them, seeded.

Distance -> sensory drive rate (Hz)::

    d <  stop_m           noise_hz                      (5 Hz: the astrocyte stops the CPG)
    stop_m <= d < far_m   walk_hz + (far_hz - walk_hz) * (d - stop_m) / (far_m - stop_m)
    d >= far_m            far_hz

The drive jumps from the noise level to ``walk_hz`` at ``stop_m``, not a ramp down to
5 Hz, because the astrocyte is the switch: between 5 and ~20 Hz its membrane stays under
threshold most of the time, so a ramp through that band would stall the robot short of
the target instead of stopping it there (docs/cpg.md: 20 Hz pauses, 5 Hz rejected).

Bearing b (rad, + = target to the left, counter-clockwise) -> turn in -1..1::

    |b| <= deadband_rad    0
    otherwise              sign(b) * min(turn_max, (|b| - deadband_rad) / (full_rad - deadband_rad))

A target behind (|b| near pi) turns at ``turn_max``; inside ``stop_m`` the turn is 0
(the CPG is silent there anyway). The sensor knows nothing of the body: the loop or
the experiment measures position and heading and calls ``distance_bearing``.
"""

from __future__ import annotations

import math

from ..errors import AstrocpgError
from .commands import Command
from .params import CpgParams, SensingParams


def check_sensing(p: SensingParams) -> SensingParams:
    """The mapping's cross-field rules (each field's own range is the parameter set's)."""
    for name in ("noise_hz", "walk_hz", "far_hz", "stop_m", "far_m", "deadband_rad", "full_rad", "turn_max"):
        v = getattr(p, name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise AstrocpgError(param=f"sensing.{name}", value=v, reason="must be a finite number >= 0")
    if not p.noise_hz <= p.walk_hz <= p.far_hz <= 1000.0:
        raise AstrocpgError(param="sensing.walk_hz", value=p.walk_hz,
                            reason="needs noise_hz <= walk_hz <= far_hz <= 1000")
    if not p.stop_m < p.far_m:
        raise AstrocpgError(param="sensing.far_m", value=p.far_m, reason="must be more than stop_m")
    if not p.deadband_rad < p.full_rad <= math.pi:
        raise AstrocpgError(param="sensing.full_rad", value=p.full_rad, reason="needs deadband_rad < full_rad <= pi")
    if p.turn_max > 1.0:
        raise AstrocpgError(param="sensing.turn_max", value=p.turn_max, reason="must be in 0..1")
    return p


#: The mapping used when a parameter set has no [sensing] section (set 1.2): set 1.3's values.
DEFAULT_SENSING = check_sensing(SensingParams(
    noise_hz=5.0,  # the sensory noise level: the astrocyte keeps the CPG silent
    walk_hz=25.0,  # the lowest rate at which the CPG walks without pauses (docs/cpg.md)
    far_hz=40.0,
    stop_m=0.10,
    far_m=0.60,
    deadband_rad=0.05,
    full_rad=0.60,
    turn_max=1.0,
))


def distance_bearing(x: float, y: float, heading_rad: float, target_x: float,
                     target_y: float) -> tuple[float, float]:
    """Distance (m) from (x, y) to the target and its bearing (rad, -pi..pi, + = to the left)."""
    dx, dy = target_x - x, target_y - y
    b = math.atan2(dy, dx) - heading_rad
    b = (b + math.pi) % (2.0 * math.pi) - math.pi
    return math.hypot(dx, dy), b


class TargetSensor:
    """Maps (distance, bearing) to the CPG's command: drive rate and turn."""

    def __init__(self, params: SensingParams | None = None) -> None:
        self.params = DEFAULT_SENSING if params is None else check_sensing(params)

    def drive_hz(self, distance_m: float) -> float:
        """The sensory drive rate (Hz) for a target ``distance_m`` away."""
        p = self.params
        if not math.isfinite(distance_m) or distance_m < 0:
            raise AstrocpgError(param="distance_m", value=distance_m, reason="must be a finite distance >= 0")
        if distance_m < p.stop_m:
            return p.noise_hz
        s = min(1.0, (distance_m - p.stop_m) / (p.far_m - p.stop_m))
        return p.walk_hz + (p.far_hz - p.walk_hz) * s

    def turn(self, bearing_rad: float, distance_m: float = math.inf) -> float:
        """The turn command (-1..1, + = counter-clockwise) for a target at ``bearing_rad``."""
        p = self.params
        if not math.isfinite(bearing_rad):
            raise AstrocpgError(param="bearing_rad", value=bearing_rad, reason="must be finite")
        b = (bearing_rad + math.pi) % (2.0 * math.pi) - math.pi
        if distance_m < p.stop_m or abs(b) <= p.deadband_rad:
            return 0.0
        mag = min(p.turn_max, (abs(b) - p.deadband_rad) / (p.full_rad - p.deadband_rad))
        return math.copysign(mag, b)

    def command(self, distance_m: float, bearing_rad: float, gait: str = "tripod", t_s: float = 0.0) -> Command:
        """The descending command for the CPG's inputs (forward walking) from ``t_s`` on."""
        return Command(t_s=t_s, rate_hz=self.drive_hz(distance_m), gait=gait,
                       turn=self.turn(bearing_rad, distance_m), direction="forward")

    def command_to(self, x: float, y: float, heading_rad: float, target_x: float, target_y: float,
                   gait: str = "tripod", t_s: float = 0.0) -> Command:
        """The command for a body at (x, y) with ``heading_rad`` and a target at (target_x, target_y)
        (one call for a ROS node holding the latest pose and goal)."""
        d, b = distance_bearing(x, y, heading_rad, target_x, target_y)
        return self.command(d, b, gait, t_s)


def sensing_params(params: CpgParams | None) -> SensingParams:
    """A parameter set's [sensing] section, or the defaults (1.3's values) for a set without one."""
    sp = None if params is None else params.sensing
    return DEFAULT_SENSING if sp is None else check_sensing(sp)
