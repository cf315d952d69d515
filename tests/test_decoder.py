"""The decoder, the paper's eq. 4: each FMN spike +dtheta, each EMN spike -dtheta, clipped."""

from __future__ import annotations

import numpy as np
import pytest

from astrocpg.cpg.decoder import JointDecoder
from astrocpg.cpg.hexapod import JOINTS, MOTOR_NEURONS
from astrocpg.cpg.params import default_params

P = default_params()
COXA = P.decoder.coxa_range
TIBIA = P.decoder.tibia_range
D_COXA = (COXA[1] - COXA[0]) / P.decoder.coxa_tolerance
D_TIBIA = (TIBIA[1] - TIBIA[0]) / P.decoder.tibia_tolerance


def counts(**spikes: int) -> np.ndarray:
    c = np.zeros(len(MOTOR_NEURONS), np.int32)
    for name, n in spikes.items():
        c[MOTOR_NEURONS.index(name)] = n
    return c


def reference(theta: list[float], c: np.ndarray) -> list[float]:
    """Eq. 4 written out joint by joint, in plain Python floats."""
    out = []
    for j, name in enumerate(JOINTS):
        leg, kind = name.split("_")
        m = "C" if kind == "coxa" else "T"
        lo, hi = COXA if kind == "coxa" else TIBIA
        step = D_COXA if kind == "coxa" else D_TIBIA
        net = int(c[MOTOR_NEURONS.index(f"F_{m}_{leg}")]) - int(c[MOTOR_NEURONS.index(f"E_{m}_{leg}")])
        out.append(min(max(theta[j] + net * step, lo), hi))
    return out


def test_starts_standing() -> None:
    d = JointDecoder(P)
    for j, name in enumerate(JOINTS):
        assert d.theta[j] == (TIBIA[0] if name.endswith("tibia") else 0.0)


def test_one_spike_moves_one_joint_by_dtheta() -> None:
    d = JointDecoder(P)
    q = d.update(counts(F_C_LF=1)).copy()
    assert q[JOINTS.index("LF_coxa")] == pytest.approx(D_COXA)
    assert np.count_nonzero(q - JointDecoder(P).theta) == 1
    q = d.update(counts(E_C_LF=3))
    assert q[JOINTS.index("LF_coxa")] == pytest.approx(-2 * D_COXA)
    q = d.update(counts(F_T_RM=2, E_T_RM=1))
    assert q[JOINTS.index("RM_tibia")] == pytest.approx(TIBIA[0] + D_TIBIA)


def test_clipped_to_the_range() -> None:
    d = JointDecoder(P)
    q = d.update(counts(F_C_RH=1000, F_T_LM=1000)).copy()
    assert q[JOINTS.index("RH_coxa")] == COXA[1]
    assert q[JOINTS.index("LM_tibia")] == TIBIA[1]
    q = d.update(counts(E_C_RH=1000, E_T_LM=1000))
    assert q[JOINTS.index("RH_coxa")] == COXA[0]
    assert q[JOINTS.index("LM_tibia")] == TIBIA[0]


def test_equals_the_plain_reference_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    d = JointDecoder(P)
    theta = d.theta.tolist()
    for _ in range(2000):
        c = rng.integers(0, 4, len(MOTOR_NEURONS)).astype(np.int32)
        theta = reference(theta, c)
        assert d.update(c).tolist() == theta


def test_bad_counts_shape_is_an_error_naming_it() -> None:
    with pytest.raises(ValueError, match=r"counts must have shape \(24,\)"):
        JointDecoder(P).update(np.zeros(12, np.int32))
