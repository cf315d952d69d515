"""The hexapod's names: legs, joints, triplets and motor neurons, in one place.

The controller (`astrocpg.cpg`) and the body (`astrocpg.robot`) both import this
leaf module and never each other, so an order or a name is defined exactly once.
Every per-leg array in the project is in `LEGS` order; every per-joint array in
`JOINTS` order; every per-motor-neuron array in `MOTOR_NEURONS` order.
"""

from __future__ import annotations

#: Legs: left/right, front/middle/hind.
LEGS: tuple[str, ...] = ("LF", "LM", "LH", "RF", "RM", "RH")
#: The leg on the other side at the same position.
OPPOSITE: dict[str, str] = {"LF": "RF", "LM": "RM", "LH": "RH", "RF": "LF", "RM": "LM", "RH": "LH"}
#: Joints per leg, proximal first: the coxa swings the leg forward/back, the tibia lifts the foot.
LEG_JOINTS: tuple[str, ...] = ("coxa", "tibia")
#: The 12 servos, per leg coxa then tibia.
JOINTS: tuple[str, ...] = tuple(f"{leg}_{j}" for leg in LEGS for j in LEG_JOINTS)
#: The paper's two tripods, keyed by the half-centre bursting neuron that paces them.
TRIPLETS: dict[str, tuple[str, ...]] = {"BN_R": ("RF", "RH", "LM"), "BN_L": ("LF", "LH", "RM")}
#: The half-centre of each leg's tripod.
TRIPLET_OF: dict[str, str] = {leg: bn for bn, legs in TRIPLETS.items() for leg in legs}
#: Motor neurons of a leg: coxa flexor/extensor (forward/back), tibia flexor/extensor (lift/lower).
MOTOR_KINDS: tuple[str, ...] = ("F_C", "E_C", "F_T", "E_T")
#: The 24 motor neurons, per leg F_C, E_C, F_T, E_T (the order of every spike-count array).
MOTOR_NEURONS: tuple[str, ...] = tuple(f"{m}_{leg}" for leg in LEGS for m in MOTOR_KINDS)
#: Per-foot names in the MJCF (site, geom and sensor prefixes).
FEET: tuple[str, ...] = tuple(f"{leg}_foot" for leg in LEGS)


def side(leg: str) -> int:
    """+1 for a left leg, -1 for a right one (the y axis points left)."""
    return 1 if leg.startswith("L") else -1
