"""What the reflex circuits cost and how fast they act, measured on the chip they run on.

Apart from `reflexes` (which builds the circuits into a network) because measuring them
builds whole controllers, and the controllers build the reflexes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..anatomy import JOINTS, LEGS, MOTOR_NEURONS
from ..errors import AstrocpgError
from .controller import CpgController
from .gaits import GaitController, cores_needed
from .params import CpgParams, SensesParams
from .senses import SensesConfig, fault_gate_on, input_names, sense_seed


def _first_spike(trace: np.ndarray, after: int) -> int | None:
    """The step (numbered from 1) of the first spike at or after step ``after``."""
    idx = np.flatnonzero(trace[after - 1:])
    return int(idx[0]) + after if idx.size else None


def reflex_latencies(params: CpgParams | None = None, seed: int = 1, rate_hz: float = 35.0) -> dict[str, dict[str, Any]]:
    """Each reflex's latency on the chip, from a sensed event to its motor neuron's spike and to
    the servo target that spike changes, in steps (1 ms) and ticks (10 ms).

    The events are fed as the host feeds them (input rates set for a tick): a stumble of the
    left front foot (6 N, 80 ms into its swing), a tilt of 0.2 rad to the left, a turn of
    the body beyond the heading deadband, an unloaded foot; with the stroke extension's fault
    gate (set 1.8), a coxa (LM's) stuck 0.35 rad from its command while the hold steers
    (its SL relay's first spike; the target: the left legs' first extra stroke). ``sense_to_spike_steps``: from
    the step of the input's first spike to the motor neuron's first spike; ``to_target_ms``:
    from the start of the tick whose inputs carry the event to the end of the tick in
    which the target changed (the host reads the counts and sets the servo target then).
    """
    from ..loihi.kernel import poisson_train_reference
    from .params import default_params

    p = params or default_params()
    sp = _senses_of(p)
    t_epoch = p.t_epoch
    out: dict[str, dict[str, Any]] = {}
    zeros6, zeros12 = np.zeros(6), np.zeros(12)

    def controller(reflex: str, probes: tuple[str, ...]) -> CpgController:
        return CpgController(p, seed=seed, senses=reflex, probes=probes)

    def first_input_spike(ctl: CpgController, name: str, rate: float, step0: int) -> int:
        s = sense_seed(seed, name)
        steps = np.arange(step0, step0 + 200, dtype=np.uint64)
        hit = np.flatnonzero(poisson_train_reference(s, rate, steps))
        return int(steps[hit[0]])

    def record(name: str, ctl: CpgController, stim_tick: int, in_name: str, rate: float, motor: str,
               changed_tick: int | None) -> None:
        step0 = stim_tick * t_epoch + 1
        s_in = first_input_spike(ctl, in_name, rate, step0)
        tr = ctl.emulator.probe_data()[f"{motor}.spikes"][0]
        s_out = _first_spike(tr, s_in)
        out[name] = {
            "event_input": in_name, "motor_neuron": motor,
            "sense_to_spike_steps": float(s_out - s_in) if s_out is not None else float("nan"),
            "to_target_ms": float(((changed_tick + 1) * t_epoch - (step0 - 1)) * p.timing.step_ms)
            if changed_tick is not None else float("nan"),
        }

    # elevator: LF stumbles 80 ms after its lift began (the load arrives in the stumble window)
    ctl = controller("elevator", ("EL_LF.spikes",))
    li = LEGS.index("LF")
    swing = zeros6 + 3.0  # every foot carries ~3 N but LF, whose swings meet nothing
    swing[li] = 0.0
    lift_tick = None
    for k in range(2000):
        ctl.feel_signals(swing, zeros12, 0.0, 0.0, 0.0)
        c = ctl.step_counts(rate_hz)
        ctl.decode(c)
        if lift_tick is None and k > 200 and c[MOTOR_NEURONS.index("F_T_LF")] > 0:
            lift_tick = k  # the lift of a swing has begun
        if lift_tick is not None and k == lift_tick + 7:
            break
    if lift_tick is None:
        raise AstrocpgError(param="rate_hz", value=rate_hz, reason="does not make the CPG walk (no lift)")
    stumble = swing.copy()
    stumble[li] = 6.0
    stim = k + 1
    changed = None
    for k in range(stim, stim + 20):
        ctl.feel_signals(stumble, zeros12, 0.0, 0.0, 0.0)
        ctl.decode(ctl.step_counts(rate_hz))
        if changed is None and ctl.link is not None and ctl.link.decoder.lift[li] > 0:
            changed = k
    rate = min(sp.max_hz, sp.load_hz_per_n * (6.0 - sp.load_floor_n))
    record("elevator", ctl, stim, "load_LF", rate, "EL_LF", changed)

    # posture: the body rolls 0.2 rad (left side up) while standing
    ctl = controller("posture", ("PF_LF.spikes",))
    for k in range(50):
        ctl.decode(ctl.step_counts(5.0))
    changed = None
    for k in range(50, 70):
        ctl.feel_signals(zeros6 + 3.0, zeros12, 0.2, 0.0, 0.0)
        ctl.decode(ctl.step_counts(5.0))
        if changed is None and ctl.link is not None and ctl.link.decoder.posture_offset[li] > 0:
            changed = k
    rate = min(sp.max_hz, sp.tilt_hz_per_rad * (0.2 - sp.tilt_deadband_rad))
    record("posture", ctl, 50, "roll_pos", rate, "PF_LF", changed)

    # heading: the body turns left at 0.25 rad/s (one event a tick) until the steer neuron fires
    ctl = controller("heading", ("TR.spikes",))
    for k in range(50):
        ctl.decode(ctl.step_counts(5.0))
    ticks = []
    for k in range(50, 150):
        ctl.feel_signals(zeros6 + 3.0, zeros12, 0.0, 0.0, sp.yaw_event_rad / (t_epoch * p.timing.step_ms / 1000.0))
        ctl.step_counts(5.0)
        if ctl.link is not None and ctl.link.rates[0] > 0:
            ticks.append(k)
    tr = ctl.emulator.probe_data()["TR.spikes"][0]
    s_out = _first_spike(tr, 50 * t_epoch + 1)
    # the event that crossed the deadband: the last one sent before the steer neuron fired
    before = [t for t in ticks if (t + 1) * t_epoch < (s_out or 0)]
    ev_tick = before[-1] if before else ticks[0]
    out["heading"] = {
        "event_input": "yaw_left", "motor_neuron": "TR",
        "turn_before_steering_rad": float(len(before) * sp.yaw_event_rad),
        "sense_to_spike_steps": float((s_out or 0) - (ev_tick * t_epoch + 1)) if s_out is not None else float("nan"),
        "to_target_ms": float("nan"),  # the steer neuron vetoes coxa spikes: no target of its own
    }

    # load: LM's foot loses its load; its U vetoes LF's lift (LM supports LF)
    ctl = controller("load", ("U_LM.spikes",))
    for k in range(50):
        ctl.feel_signals(zeros6 + 3.0, zeros12, 0.0, 0.0, 0.0)
        ctl.step_counts(5.0)
    f = zeros6 + 3.0
    f[LEGS.index("LM")] = 0.0
    for k in range(50, 200):
        ctl.feel_signals(f, zeros12, 0.0, 0.0, 0.0)
        ctl.step_counts(5.0)
    tr = ctl.emulator.probe_data()["U_LM.spikes"][0]
    s_out = _first_spike(tr, 50 * t_epoch + 1)
    out["load"] = {
        "event_input": "load_LM (to 0)", "motor_neuron": "U_LM",
        "sense_to_spike_steps": float(s_out - (50 * t_epoch + 1)) if s_out is not None else float("nan"),
        "to_target_ms": float("nan"),  # U vetoes its neighbours' F_T spikes
    }
    if fault_gate_on(sp, SensesConfig.parse("heading")):
        # the fault gate: the heading turned left and held there (TR steers all along), then LM's
        # coxa stops following its command (0.35 rad off, a stuck servo)
        ctl = controller("heading", ("SL.spikes",))
        yaw = sp.yaw_event_rad / (t_epoch * p.timing.step_ms / 1000.0)
        for k in range(100):
            ctl.feel_signals(zeros6, zeros12, 0.0, 0.0, yaw if k < 40 else 0.0)
            ctl.decode(ctl.step_counts(rate_hz))
        err = zeros12.copy()
        err[JOINTS.index("LM_coxa")] = 0.35
        left = np.array([leg[0] == "L" for leg in LEGS])
        changed = None
        for k in range(100, 400):
            ctl.feel_signals(zeros6, err, 0.0, 0.0, 0.0)
            ctl.decode(ctl.step_counts(rate_hz))
            d = ctl.link.decoder if ctl.link is not None else None
            if changed is None and d is not None and (d.stroke_fwd[left] + d.stroke_back[left]).max() > 0:
                changed = k
        rate = min(sp.max_hz, sp.fault_hz_per_rad * (0.35 - sp.fault_floor_rad))
        record("fault gate", ctl, 100, "cerr_LM", rate, "SL", changed)
    for v in out.values():
        steps = v["sense_to_spike_steps"]
        v["sense_to_spike_ms"] = steps * p.timing.step_ms if isinstance(steps, float) else steps
    return out


def _senses_of(p: CpgParams) -> SensesParams:
    from .senses import senses_params

    return senses_params(p)


def network_size(params: CpgParams | None = None, senses: "SensesConfig | str | None" = "on",
                 gaits: bool = False) -> dict[str, int]:
    """Compartments, compartment-level synapses, sense inputs and Loihi 1 cores of the CPG
    (the paper's tripod, or the multi-gait network) built with ``senses``."""
    ctl = (GaitController if gaits else CpgController)(params, senses=senses)
    net = ctl.emulator.net.network
    cfg = SensesConfig.parse(senses)
    return {"compartments": net.n_compartments, "synapses": sum(len(s.post) for s in net.synapses),
            "sense_inputs": len(input_names(_senses_of(ctl.params), cfg)) if cfg.on else 0,
            "loihi1_cores": cores_needed(net.n_compartments)}
