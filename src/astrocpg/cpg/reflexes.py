"""Reflexes as circuits of Loihi compartments, added to the CPG's network (docs/senses.md).

Every reflex is made of compartments, synapses and dendritic joins on the chip; the host
only sets the sense inputs' rates (cpg/senses.py) and decodes spike counts (eq. 4):

- **elevator** (per leg): ``LW`` (lift window, a pass compartment that F_T opens and the
  first E_T shuts), ``SW`` (stumble window, a leaky copy of F_T arriving
  ``stumble_delay`` steps later, so lift-off's own load is not a stumble), ``ST``
  (stumble: an AND(SW) relay of the foot's load and tracking-error spikes: a swing foot
  that meets something; with ``w_unload_window`` (set 1.6) AND(SW, UW), where ``UL``
  fires once the foot's load input has been silent a few steps while the lift window is
  open (AND over ``LU``, a copy of LW) and ``UW``, a leaky latch, holds that for some
  300 ms: only a foot that has let go in this swing can stumble), ``MEM`` (a slow
  integrator of the leg's stumbles and of those of the legs in front of it on its side), ``EL`` (the reflex lift neuron: PASS(gate=LW,
  value=MEM) integrate-and-fire, so while the leg swings it fires at a rate set by MEM;
  ST also excites it directly: the stumbling foot lifts at once) and ``ER`` (a tonic
  release neuron). The decoder integrates EL - ER into an extra tibia lift, 0 to
  ``lift_max_rad``: while a leg swings on ground that has made it stumble, EL outpaces
  ER and the foot goes up further; on flat ground MEM stays low and ER holds it at 0.
  With ``w_touchdown_release`` (set 1.7, `add_touchdown_release`) a landed foot's load also
  drives ER, so the extra lift is gone soon after the foot is down, not only at ER's tonic rate.
  The coxa and tibia error inputs reach ST with ``w_err_stumble`` unless
  ``w_err_stumble_coxa`` / ``w_err_stumble_tibia`` (set 1.10) give a joint its own weight: a
  tibia error above the floor is, on the ground measured, the servo's lag behind the
  elevator's own lift, so at full weight the lift held itself on through an incline. With
  ``w_onset_stumble`` (`add_load_onset`, not in a shipped set) ST reads the load's rise, not
  its level, so a lift-off still loaded inside the stumble window is no stumble. With
  ``w_incline_stumble`` (set 1.11, `add_incline_gate`) a nose-up pitch that lasts (an uphill
  slope, not a riser) holds every ST below threshold, and with ``w_incline_posture`` the
  posture's nose-up relays too.
- **load** (per leg): ``U`` fires every step while the foot carries no load (its load
  spikes hold it down) and vetoes the F_T spikes of the leg's neighbours (the
  ipsilateral ones and the opposite leg: rule 1 of the walking insects): a leg does not
  lift while a leg that must carry the body in its place is unloaded.
- **handover gate** (with ``w_handover_hold`` > 0, not in a shipped set; built with the elevator
  or the load reflex, which read the feet's load): the same rule as a held gate on the tibia's
  motor path instead of a veto. Per leg ``HA`` holds the F_T spikes, ``HT = BLOCK(gate=HG,
  value=HA)`` passes them on while every supporter is loaded (``HG``'s flag: a fast unload
  detector ``UQ`` of a supporter fired), and the decoder reads HT as the tibia's flexor: a
  lift stays pending until the supporters bear load (`add_handover_gate`).
- **posture** (per leg): ``PF`` / ``PX`` relay the roll (and, at a pitch gain above 0,
  the pitch) inputs of their sign onto one tibia: the legs on the low side extend, those on the high side flex; the
  decoder integrates PF - PX into a tibia offset within +-``posture_max_rad`` (integral
  control: the offset grows while the body is tilted beyond the deadband). With
  ``w_posture_return`` (set 1.5) each leg also has ``PI`` / ``PN``, a copy of its offset
  and its negative, and ``QX`` / ``QF`` (ADD joins over them) that fire at a rate
  proportional to the offset and undo it through ``PX`` / ``PF``: the offset decays back
  to 0 once the body is level, so a brief tilt (a leg rearing up on a riser) leaves no
  lasting lean.
- **heading**: ``HL`` and ``HR`` are perfect integrators of the yaw events (each,
  T_epoch spikes, is ``yaw_event_rad`` of turn) with opposite signs: HL is the heading
  error (+ = turned left), HR its negative; ``TR`` / ``TL`` (ADD joins over them,
  integrate-and-fire, clamped at 0) fire at a rate proportional to the error
  beyond a deadband (their negative bias) and veto one side's coxa spikes, as a turn
  command does. In the multi-gait network a commanded turn or backward walking blocks
  the yaw events from the integrators (BLOCK joins) and silences TL / TR meanwhile.
  With ``stroke_max_rad`` > 0, sustained steering also lengthens the lagging side's coxa strokes (`add_stroke_extension`):
  the veto alone can only slow the leading side. With ``fault_hz_per_rad`` > 0 (set 1.8) a
  fault gate lets it act only once a coxa of that side has failed (an error that outlasts
  the stroke's hold), and the other steer neuron discharges it. With ``w_stumble_reset``
  (set 1.9) a stumble of a leg (its ST) empties that leg's error counter, so a leg held by
  the ground, which stumbles, is not taken for a failed coxa (`add_fault_stumble_reset`).
"""

from __future__ import annotations

import numpy as np

from ..anatomy import JOINTS, LEGS, MOTOR_NEURONS, OPPOSITE
from ..loihi import Emulator, Join, Network
from .params import REGISTER_DEFAULTS, Registers, SensesParams
from .senses import (COXA_ERR_INPUTS, INCLINE_INPUT, BodyReading, SensesConfig, fault_gate_on, incline_gate_on,
                     input_names, rear_guard_input_on, sense_seed)

#: The legs on the same side, front to hind.
SIDE_ORDER: dict[str, tuple[str, ...]] = {"L": ("LF", "LM", "LH"), "R": ("RF", "RM", "RH")}


def ipsilateral_neighbours(leg: str) -> tuple[str, ...]:
    order = SIDE_ORDER[leg[0]]
    i = order.index(leg)
    return tuple(order[j] for j in (i - 1, i + 1) if 0 <= j < len(order))


def behind(leg: str) -> tuple[str, ...]:
    """The legs behind ``leg`` on its side (its stumble spreads to them)."""
    order = SIDE_ORDER[leg[0]]
    return order[order.index(leg) + 1:]


def supporters(leg: str) -> tuple[str, ...]:
    """The legs whose lift ``leg``'s unload vetoes: its ipsilateral neighbours and the opposite leg."""
    return (*ipsilateral_neighbours(leg), OPPOSITE[leg])


#: Outputs the decoder reads per leg, each a (raise, lower) pair of compartments.
def reflex_outputs(config: SensesConfig) -> list[str]:
    out: list[str] = []
    for leg in LEGS:
        if "elevator" in config:
            out += [f"EL_{leg}", f"ER_{leg}", f"RD_{leg}", f"RU_{leg}"]
        if "posture" in config:
            out += [f"PF_{leg}", f"PX_{leg}"]
    return out


def add_reflexes(net: Network, p: SensesParams, config: SensesConfig, seed: int, *, coxa_delay: int,
                 turn_inputs: tuple[str, ...] = (), command_gate: Registers | None = None, w_gate: int = 0) -> None:
    """Add the sense inputs and the circuits of ``config``'s reflexes to ``net`` (which holds
    the 24 motor neurons). ``turn_inputs``: the network's command inputs that clear the
    heading hold (turn left, turn right, backward), if it has them, with the registers and
    weight of the network's command gates (``gaits.gate``, ``gaits.w_gate``)."""
    if not config.on:
        return
    names = input_names(p, config)
    for name in names:
        net.add_input(name, rate_hz=0.0, seed=sense_seed(seed, name))  # (cerr inputs: their own seeds too)

    def syn(pre: str, posts: list[str], w: int, exp: int = 0, delay: int = 0) -> None:
        net.add_synapse(pre, posts, w, exp=exp, delay=delay)

    # the tibia's lift as the decoder applies it: F_T, or with the handover gate its held copy HT
    lift = {leg: f"F_T_{leg}" for leg in LEGS}
    if handover_gate_on(p, config):
        held_lift = add_handover_gate(net, p)
        if p.handover_held_windows:
            lift = held_lift
    if "elevator" in config:
        for leg in LEGS:
            lw, sw, st, mem, el, er = (f"{k}_{leg}" for k in ("LW", "SW", "ST", "MEM", "EL", "ER"))
            net.add_compartment(lw, threshold="pass", **p.swing_window.as_kwargs())
            net.add_compartment(sw, threshold="pass", **p.stumble_window.as_kwargs())
            gates: tuple[str, ...] = (sw,)
            if p.w_unload_window:
                # the unload gate: a stumble counts only once the foot has let go in this swing
                # (UL fires while the load input is silent, UW holds it ~300 ms), so a
                # lift-off that still carries load inside the stumble window is not one
                # only while the leg's lift window is open (LU, a copy of LW, is UL's AND dendrite):
                # a foot lightly loaded in stance, or still in the air after E_T, opens nothing
                lu, ul, uw = f"LU_{leg}", f"UL_{leg}", f"UW_{leg}"
                net.add_compartment(lu, threshold="pass", **p.swing_window.as_kwargs())
                net.add_compartment(ul, threshold="spike", join=Join("and", dendrites=(lu,)), **p.unload.as_kwargs())
                net.add_compartment(uw, threshold="pass", **p.unload_window.as_kwargs())
                syn(lift[leg], [lu], p.w_lift_window)
                syn(f"E_T_{leg}", [lu], p.w_lift_window_shut, 7)
                syn(f"load_{leg}", [ul], p.w_load_unload)
                syn(ul, [uw], p.w_unload_window)
                gates = (sw, uw)
            net.add_compartment(st, threshold="spike", join=Join("and", dendrites=gates), **p.stumble.as_kwargs())
            net.add_compartment(mem, threshold="pass", **p.memory.as_kwargs())
            net.add_compartment(el, threshold="spike", join=Join("pass", gate=lw, value=mem), **p.elevator.as_kwargs())
            net.add_compartment(er, threshold="spike", **p.release.as_kwargs())
            syn(lift[leg], [lw], p.w_lift_window)
            syn(f"E_T_{leg}", [lw], p.w_lift_window_shut, 7)
            syn(lift[leg], [sw], p.w_stumble_window, 0, p.stumble_delay)
            syn(f"load_{leg}", [st], p.w_load_stumble)
            if p.w_onset_stumble:
                syn(add_load_onset(net, p, leg), [st], p.w_onset_stumble)
            w_coxa, w_tibia = p.err_stumble_weights()
            syn(f"err_{leg}_coxa", [st], w_coxa)
            syn(f"err_{leg}_tibia", [st], w_tibia)
            syn(st, [mem], p.w_memory)
            if behind(leg):
                syn(st, [f"MEM_{b}" for b in behind(leg)], p.w_spread)
            syn(st, [el], p.w_stumble_lift, 2)
            if p.w_touchdown_release:
                add_touchdown_release(net, p, leg, lift=lift[leg])
            # the stance side: the same memory (a copy, MR) makes the leg stand taller while
            # it does not swing (RD = BLOCK(gate=LS, value=MR), LS a copy of LW); RU releases
            ls, mr, rd, ru = (f"{k}_{leg}" for k in ("LS", "MR", "RD", "RU"))
            net.add_compartment(ls, threshold="pass", **p.swing_window.as_kwargs())
            net.add_compartment(mr, threshold="pass", **p.memory.as_kwargs())
            net.add_compartment(rd, threshold="spike", join=Join("block", gate=ls, value=mr), **p.ride.as_kwargs())
            net.add_compartment(ru, threshold="spike", **p.release.as_kwargs())
            syn(lift[leg], [ls], p.w_lift_window)
            syn(f"E_T_{leg}", [ls], p.w_lift_window_shut, 7)
            syn(st, [mr], p.w_memory)
            if behind(leg):
                syn(st, [f"MR_{b}" for b in behind(leg)], p.w_spread)
    if "load" in config:
        for leg in LEGS:
            u = f"U_{leg}"
            net.add_compartment(u, threshold="spike", **p.unloaded.as_kwargs())
            syn(f"load_{leg}", [u], p.w_load_unloaded)
        for leg in LEGS:
            syn(f"U_{leg}", [f"F_T_{s}" for s in supporters(leg)], p.w_support_veto)
    if "posture" in config:
        for leg in LEGS:
            for k in ("PF", "PX"):
                net.add_compartment(f"{k}_{leg}", threshold="spike", **p.posture.as_kwargs())
        # roll > 0: the left side is up -> flex the left tibias, extend the right ones;
        # pitch > 0: the nose is down -> extend the front tibias, flex the hind ones.
        left = [leg for leg in LEGS if leg[0] == "L"]
        right = [leg for leg in LEGS if leg[0] == "R"]
        front = [leg for leg in LEGS if leg[1] == "F"]
        hind = [leg for leg in LEGS if leg[1] == "H"]
        for name, flex, ext in (("roll_pos", left, right), ("roll_neg", right, left),
                                ("pitch_pos", hind, front), ("pitch_neg", front, hind)):
            if name not in names:
                continue
            syn(name, [f"PF_{leg}" for leg in flex] + [f"PX_{leg}" for leg in ext], p.w_posture)
        if p.w_posture_return:
            # the return: PI holds the leg's offset as the decoder does (each PF spike +1,
            # each PX spike -1, clipped where the decoder clips), PN its negative; QX / QF
            # fire at a rate proportional to a flexed / extended offset and undo it through
            # PX / PF, so the offset decays to 0 (time constant: posture_return's vth_mant
            # steps) unless the tilt keeps it up: a transient tilt leaves no lasting offset
            span = p.posture_tolerance << 6
            held = Registers(**{**REGISTER_DEFAULTS, "decay_u": 4096, "decay_v": 0, "vmin": -span, "vmax": span})
            for leg in LEGS:
                pf, px, pi, pn, qf, qx = (f"{k}_{leg}" for k in ("PF", "PX", "PI", "PN", "QF", "QX"))
                net.add_compartment(pi, threshold="pass", **held.as_kwargs())
                net.add_compartment(pn, threshold="pass", **held.as_kwargs())
                net.add_compartment(qx, threshold="spike", join=Join("add", dendrites=(pi,)), **p.posture_return.as_kwargs())
                net.add_compartment(qf, threshold="spike", join=Join("add", dendrites=(pn,)), **p.posture_return.as_kwargs())
                syn(pf, [pi], 1)
                syn(pf, [pn], -1)
                syn(px, [pi], -1)
                syn(px, [pn], 1)
                syn(qx, [px], p.w_posture_return)
                syn(qf, [pf], p.w_posture_return)
    if incline_gate_on(p, config):
        add_incline_gate(net, p)
    if rear_guard_on(p, config):
        add_rear_guard(net, p)
    if "heading" in config:
        if turn_inputs:
            # a commanded turn (or backward walking) is not drift: while its inputs run, the
            # yaw events are blocked from the integrators (BLOCK joins over relays YL / YR,
            # gated by CL / CR, leaky integrators of the command inputs), so the heading
            # held afterwards is the one the body has when the command ends
            for side in ("L", "R"):
                net.add_compartment(f"Y{side}", threshold="pass", decay_u=4096, decay_v=4096, vth_mant=0)
                assert command_gate is not None, "turn inputs come with the network's command gate"
                net.add_compartment(f"C{side}", threshold="pass", **command_gate.as_kwargs())
                net.add_compartment(f"H{side}", threshold="pass", join=Join("block", gate=f"C{side}", value=f"Y{side}"),
                                    **p.heading.as_kwargs())
                for t in turn_inputs:
                    syn(t, [f"C{side}"], w_gate)
            into = {"HL": "YL", "HR": "YR"}
        else:
            net.add_compartment("HL", threshold="pass", **p.heading.as_kwargs())
            net.add_compartment("HR", threshold="pass", **p.heading.as_kwargs())
            into = {"HL": "HL", "HR": "HR"}
        # TR steers clockwise (vetoes the right side's strokes) against a heading turned left
        net.add_compartment("TR", threshold="spike", join=Join("add", dendrites=("HL",)), **p.steer.as_kwargs())
        net.add_compartment("TL", threshold="spike", join=Join("add", dendrites=("HR",)), **p.steer.as_kwargs())
        syn("yaw_left", [into["HL"]], p.w_heading)
        syn("yaw_left", [into["HR"]], -p.w_heading)
        syn("yaw_right", [into["HR"]], p.w_heading)
        syn("yaw_right", [into["HL"]], -p.w_heading)
        for steer, sidechar in (("TR", "R"), ("TL", "L")):
            posts = [f"{m}_{leg}" for leg in LEGS if leg[0] == sidechar for m in ("F_C", "E_C")]
            syn(steer, posts, p.w_steer_veto, 0, coxa_delay)
        for t in turn_inputs:  # and no steering of its own meanwhile
            syn(t, ["TL", "TR"], -255, 7)
        if p.stroke_max_rad > 0.0:
            add_stroke_extension(net, p, fault_gate=fault_gate_on(p, config))


def add_touchdown_release(net: Network, p: SensesParams, leg: str, *, lift: str | None = None) -> None:
    """The elevator's release at touchdown, for one leg (set 1.7).

    ER, the tonic release, takes the full extra lift (0.7 rad) back in some 160 ms, and only
    starts on it once the lift window has shut; with the servo's lag (kp 8, a 0.15 s actuator)
    a swing with the full extra lift left the tibia flexed well into the stance, so the torso
    rode low and caught a riser with its front edge (steps:40), and on an incline every swing
    meets the rising ground, so every stance began flexed (slope:20). Here the foot's own
    landing releases it: ``LD`` is a leaky copy of its load spikes (arriving
    ``touchdown_delay`` steps late), ``LT`` a copy of the lift window LW (a compartment is the
    dendrite of one parent only), and ``TD = BLOCK(gate=LT, value=LD)`` integrates the load
    while the leg does not swing and fires at a rate set by it; each TD spike drives ER
    (``w_touchdown_release``), one release spike more. A swing foot that stumbles (the lift
    window open) is blocked from it, so the elevator's lift on a riser is untouched. ``lift``:
    the compartment that opens LT (the leg's F_T, or the handover gate's HT)."""
    lt, ld, td, er = f"LT_{leg}", f"LD_{leg}", f"TD_{leg}", f"ER_{leg}"
    net.add_compartment(lt, threshold="pass", **p.swing_window.as_kwargs())
    net.add_compartment(ld, threshold="pass", **p.touchdown_load.as_kwargs())
    net.add_compartment(td, threshold="spike", join=Join("block", gate=lt, value=ld), **p.touchdown.as_kwargs())
    net.add_synapse(lift or f"F_T_{leg}", [lt], p.w_lift_window)
    net.add_synapse(f"E_T_{leg}", [lt], p.w_lift_window_shut, exp=7)
    net.add_synapse(f"load_{leg}", [ld], p.w_touchdown_load, delay=p.touchdown_delay)
    net.add_synapse(td, [er], p.w_touchdown_release)


def add_incline_gate(net: Network, p: SensesParams) -> None:
    """The incline gate (set 1.11): ground that rises steadily is neither a stumble nor a tilt.

    On an uphill slope every swing foot meets the rising ground early and the tibia's servo
    lags behind the elevator's own lift, so the error inputs read every swing as a stumble,
    the memory fills and each swing takes the full extra lift (slope:20 slower than with
    senses off); the posture's pitch branch levels the body nose down with the front tibias
    flexed and the hind ones extended, which slows the climb too; and without that levelling
    the body pitches up further, the lifting feet stay loaded past the stumble window's
    opening and the load input alone fills the memory. A riser is met briefly, an incline
    lasts: on slope:20 the body pitches up 0.24-0.40 rad the whole walk, on steps:40 beyond
    0.2 rad 30-49 % of the time, at most 1.8 s at a time. ``IC`` (one for the body) integrates the ``incline_up``
    input (a spike every step while the pitch is beyond ``incline_deadband_rad``) with a leak
    of ~2 s, so its v is the share of the last seconds spent pitched up; its flag is a
    lasting incline, and ``IK = AND(IC)`` fires every step while it is up. IK's spikes hold
    every ``ST_<leg>`` below threshold (``w_incline_stumble``: no stumble, so the memory
    decays) and the posture's nose-up relays, ``PF`` of the front legs and ``PX`` of the hind
    legs (``w_incline_posture``: the offset already built returns through the other two).
    IK is silent while the flag is down, so a walk whose flag never rises is the one without
    the gate, spike for spike."""
    net.add_compartment("IC", threshold="pass", **p.incline.as_kwargs())
    net.add_compartment("IK", threshold="spike", join=Join("and", dendrites=("IC",)), **p.incline_flag.as_kwargs())
    net.add_synapse(INCLINE_INPUT, ["IC"], p.w_incline)
    if p.w_incline_stumble and all(f"ST_{leg}" in net.compartments for leg in LEGS):
        net.add_synapse("IK", [f"ST_{leg}" for leg in LEGS], p.w_incline_stumble)
    if p.w_incline_posture and all(f"PF_{leg}" in net.compartments for leg in LEGS):
        net.add_synapse("IK", [f"PF_{leg}" for leg in LEGS if leg[1] == "F"]
                        + [f"PX_{leg}" for leg in LEGS if leg[1] == "H"], p.w_incline_posture)


#: The legs the rear guard acts on: those that catch a body tipping back.
REAR_GUARD_LEGS: tuple[str, ...] = tuple(leg for leg in LEGS if leg[1] == "H")


def rear_guard_on(p: SensesParams, config: SensesConfig) -> bool:
    """Whether the network has the elevator's rear guard: ``w_rear_guard`` set and the elevator
    (whose EL / ER it acts on); it reads its own input, ``rear``."""
    return rear_guard_input_on(p, config)


def add_rear_guard(net: Network, p: SensesParams) -> None:
    """The elevator's rear guard (set 1.12): no extra lift of the hind legs while the body rears.

    On steps the torso straddles each riser nose up (some 0.2 rad: the middle feet on the upper
    tread, the hind feet below, the front feet often hanging above the tread), so a tripod in
    stance carries the body on a middle and a hind foot. When the other tripod lifts with the
    elevator's full extra lift, the body tips back about those two feet, and the swinging hind
    foot, up to 1.05 rad flexed, is too high to catch it before the pitch passes 60 degrees
    (docs/senses.md). The hind foot's own height bounds how far the body can tip before that foot
    touches down: with the CPG's lift alone it touches down early. ``RG``, one for the body, takes
    the ``rear`` input (nose-up pitch beyond ``rear_guard_floor_rad``, rate coded at
    ``rear_guard_hz_per_rad``) into a slow current and spikes every step while it lasts (``rear_guard``: some 180 ms after each input spike); each
    RG spike blocks the hind legs' EL for a step (``w_rear_guard_block``, exponent 7: neither the
    memory nor a stumble lifts them) and drives their ER (``w_rear_guard``), which releases the
    extra lift at one spike a step: the hind feet come down with the CPG's own lift. Needs the
    elevator; nothing else reads RG or the rear input."""
    net.add_compartment("RG", threshold="spike", **p.rear_guard.as_kwargs())
    net.add_synapse("rear", ["RG"], p.w_rear_guard_input)
    net.add_synapse("RG", [f"ER_{leg}" for leg in REAR_GUARD_LEGS], p.w_rear_guard)
    if p.w_rear_guard_block:
        net.add_synapse("RG", [f"EL_{leg}" for leg in REAR_GUARD_LEGS], p.w_rear_guard_block, exp=7)


def handover_gate_on(p: SensesParams, config: SensesConfig) -> bool:
    """Whether the network has the handover gate: ``w_handover_hold`` set and a reflex that
    reads the feet's load (the elevator or the load reflex)."""
    return p.w_handover_hold != 0 and ("elevator" in config or "load" in config)


def add_handover_gate(net: Network, p: SensesParams) -> dict[str, str]:
    """The handover gate (not in a shipped set): a leg's tibia lift stays pending while one of
    its supporters is unloaded, and goes out once they all bear load (rule 1 of the walking
    insects, as a held gate on the tibia's motor path rather than a veto).

    Per leg ``UQ`` fires every step once the foot's load input has been silent a few steps
    (a fast unload detector); each UQ spike sets, for a step, the flag of ``HG`` of every leg
    that the foot supports (its ipsilateral neighbours and the opposite leg; HG is a pass
    compartment: one step's input, so the flag is up while a supporter is unloaded). ``HA``
    integrates the leg's F_T spikes (a perfect integrator held at 0 and above) and the first
    E_T spike of its lowering empties it, dropping a lift that never went out. ``HT =
    BLOCK(gate=HG, value=HA)`` fires while HG's flag is down and HA holds at least one
    spike's worth (its threshold one below ``w_handover_hold``), and each of its spikes takes
    one back from HA: with every supporter loaded HT repeats F_T one step late, spike for
    spike, and while one is unloaded the lift spikes wait in HA and go out, one a step, once
    it has loaded. The decoder reads HT as the leg's tibia flexor. With ``handover_prelift`` = k
    the first k lift spikes of a swing never wait: ``HK`` counts HT's spikes since the leg's
    last E_T, and its AND over HG sets the gate's flag only once k have gone out (the tibia
    starts up while the foot, through the servo's lag, is still down). With
    ``handover_held_windows`` the elevator's windows open on HT, not on F_T (a stumble window
    opened by a lift still pending reads the foot's own stance load as a stumble; but see
    docs/senses.md: on steps the held windows fell more). Returns the lift compartment of
    each leg (HT)."""
    w = p.w_handover_hold  # (check_senses: HT's vth_mant is w - 1)
    k = p.handover_prelift
    for leg in LEGS:
        uq, hg, ha, ht = (f"{k}_{leg}" for k in ("UQ", "HG", "HA", "HT"))
        net.add_compartment(uq, threshold="spike", **p.handover_unload.as_kwargs())
        net.add_compartment(hg, threshold="pass", **p.handover_gate.as_kwargs())
        net.add_compartment(ha, threshold="pass", **p.handover_hold.as_kwargs())
        gate = hg
        if k:
            # the prelift: HK counts the swing's lift spikes gone out (HT's, emptied by E_T) and
            # AND(HG) sets its flag only from the k-th on: the first k never wait
            gate = f"HK_{leg}"
            net.add_compartment(gate, threshold="pass", join=Join("and", dendrites=(hg,)), decay_u=4096, decay_v=0,
                                vth_mant=k - 1, vmin=0, vmax=64 * 64)
            net.add_synapse(ht, [gate], 1)
            net.add_synapse(f"E_T_{leg}", [gate], -255, exp=7)
        net.add_compartment(ht, threshold="spike", join=Join("block", gate=gate, value=ha), **p.handover_release.as_kwargs())
        net.add_synapse(f"load_{leg}", [uq], p.w_handover_load)
        net.add_synapse(f"F_T_{leg}", [ha], w)
        net.add_synapse(f"E_T_{leg}", [ha], p.w_handover_drop, exp=7)
        net.add_synapse(ht, [ha], -w)
    for leg in LEGS:  # a foot's unload holds the lifts of the legs it supports
        net.add_synapse(f"UQ_{leg}", [f"HG_{s}" for s in supporters(leg)], p.w_handover_gate)
    return {leg: f"HT_{leg}" for leg in LEGS}


def add_load_onset(net: Network, p: SensesParams, leg: str) -> str:
    """The elevator's load onset for one leg (tried beside set 1.10, off in every shipped set):
    a stumble is load that rises.

    The stumble window opens ``stumble_delay`` steps into the lift, but the servo's lag
    leaves a lifting foot loaded for 70-140 ms (on an uphill slope, 5-9 N on the middle and
    hind feet past the window's opening), so the load input alone read every lift-off there
    as a stumble, the memory filled and every swing took the extra lift (slope:20 slower
    than with senses off); on flat ground the same lag made seed 6's one false stumble. A
    lift-off's load falls; a foot that meets a riser or a bump loads from nothing. ``OD``
    holds in u a fast trace of the foot's load spikes (``onset.decay_u``, ~16 steps) and
    gets through its ADD join the v of ``LN``, the negative of a slow trace (``onset_slow``,
    ~64 steps); with decay_v 4096 its v is their difference each step, 0 on average under a
    steady load (weights in the ratio of the decays), below 0 while it falls, and above
    ``onset.vth_mant`` only while it rises: OD's spikes drive ST (``w_onset_stumble``) in the
    load input's place. Returns OD's name."""
    od, ln = f"OD_{leg}", f"LN_{leg}"
    net.add_compartment(ln, threshold="pass", **p.onset_slow.as_kwargs())
    net.add_compartment(od, threshold="spike", join=Join("add", dendrites=(ln,)), **p.onset.as_kwargs())
    net.add_synapse(f"load_{leg}", [od], p.w_onset_fast)
    net.add_synapse(f"load_{leg}", [ln], p.w_onset_slow)
    return od


def add_stroke_extension(net: Network, p: SensesParams, *, fault_gate: bool = False) -> None:
    """The heading hold's second arm: the lagging side's legs take longer coxa strokes.

    The veto alone holds a heading by shortening the other side's strokes, so a robot
    whose middle leg is stuck (it pivots on it every other step) keeps only half its
    speed. Here the steer neuron's spikes (TR: the heading has turned left, the left side
    lags) also charge, per leg of the lagging side, ``VF`` and ``VE`` (leaky integrators:
    how hard the hold has been steering). ``GF`` / ``GE`` open for one step after each of
    the leg's own F_C / E_C spikes; ``XF = PASS(gate=GF, value=VF)`` (and ``XE``) add VF
    at each such step and fire when it crosses threshold: a share VF / vth of one extra
    spike per coxa spike, in the stroke's own direction, so the extra stroke is graded by
    the steering and symmetric fore and aft. The decoder integrates XF - XE into an extra
    coxa angle within +-``stroke_max_rad``.

    With ``fault_gate`` (``fault_hz_per_rad`` > 0) the extension acts only once a coxa servo
    has failed: rough ground, a bank or a slope also keep the hold steering one way, and
    there the longer strokes made the robot fall. A coxa's error alone does not tell a
    failed servo (a healthy one lags as far behind the stroke's fast phase), but how long
    it lasts does: after each stroke the command holds still, a healthy servo catches up
    within some 100 ms while a stuck one's error stays. Per coxa ``SE`` counts its cerr
    spikes (the error above ``fault_floor_rad``) and its negative bias empties it while they
    stop, so it fires only when the error has lasted a whole hold; ``FL`` / ``FR`` (leaky, a
    few s) integrate the SE spikes of their side's coxae and their flag opens ``SL = AND(FL)``
    and ``SR = AND(FR)``, the relays through which TR / TL charge that side's VF / VE. A
    failed coxa makes its own side lag, so only that side's strokes grow: with both sides
    open, a strong extension rocked the heading from one side to the other.
    ``w_fault_hind`` (0 in set 1.8) weighs the hind coxae's SE spikes: for a stuck hind coxa
    the veto alone keeps 0.64 of the progress, and the extension rocked the heading past
    15 degrees there.
    ``w_stroke_damp`` lets the other steer neuron discharge VF / VE (TL those of the left
    legs): a stuck leg rocks the heading a few degrees each step, and its swings past the
    deadband on the lagging side kept the extension charged while the heading was already
    past the command on the other (it settled there: the overshoot)."""
    def syn(pre: str, posts: list[str], w: int, exp: int = 0) -> None:
        net.add_synapse(pre, posts, w, exp=exp)

    drive = {"TR": "TR", "TL": "TL"}
    if fault_gate:
        for leg in LEGS:
            net.add_compartment(f"SE_{leg}", threshold="spike", **p.sustain.as_kwargs())
            syn(f"cerr_{leg}", [f"SE_{leg}"], p.w_sustain)
        for steer, fm, relay in (("TR", "FL", "SL"), ("TL", "FR", "SR")):
            net.add_compartment(fm, threshold="pass", **p.fault_memory.as_kwargs())
            net.add_compartment(relay, threshold="spike", join=Join("and", dendrites=(fm,)), **p.fault_relay.as_kwargs())
            syn(steer, [relay], p.w_fault_relay)
            drive[steer] = relay
        for leg in LEGS:  # a failed coxa opens its own side's extension only (that side lags)
            w = p.w_fault_hind if leg[1] == "H" else p.w_fault
            if w:
                syn(f"SE_{leg}", [f"F{leg[0]}"], w)
        assert all(n in net.inputs for n in COXA_ERR_INPUTS), "the fault gate reads the cerr inputs"
        if p.w_stumble_reset:
            add_fault_stumble_reset(net, p)

    for steer, sidechar in (("TR", "L"), ("TL", "R")):
        legs = [leg for leg in LEGS if leg[0] == sidechar]
        for leg in legs:
            for d, motor in (("F", "F_C"), ("E", "E_C")):
                g, v, x = f"G{d}_{leg}", f"V{d}_{leg}", f"X{d}_{leg}"
                net.add_compartment(g, threshold="pass", **p.stroke_window.as_kwargs())
                net.add_compartment(v, threshold="pass", **p.boost.as_kwargs())
                net.add_compartment(x, threshold="spike", join=Join("pass", gate=g, value=v), **p.stroke.as_kwargs())
                syn(f"{motor}_{leg}", [g], p.w_stroke_window)
        syn(drive[steer], [f"V{d}_{leg}" for leg in legs for d in ("F", "E")], p.w_boost)
        if p.w_stroke_damp:
            # TR charges the left legs' extension; TL, steering back the other way, discharges it
            back = "TL" if steer == "TR" else "TR"
            syn(back, [f"V{d}_{leg}" for leg in legs for d in ("F", "E")], p.w_stroke_damp)


def add_fault_stumble_reset(net: Network, p: SensesParams) -> None:
    """The fault gate's test of the ground (set 1.9): a stumble empties the leg's error counter.

    SE alone cannot tell a failed coxa from a leg that the ground holds: a swing foot
    pressed against a riser keeps its coxa behind the command as long as a stuck servo
    does, so on steps 1.8's gate opened and the longer strokes made the robot fall. The
    difference is the stumble. A leg held by a riser is a swing leg whose foot meets
    something, which is what the elevator's ``ST_<leg>`` detects (load or a held-back joint
    inside the stumble window), and it stumbles while its error builds; a stuck servo's
    leg swings free and its error has no stumble beside it. Each ST spike resets SE of
    its own leg (``w_stumble_reset``, exponent 7: v to its floor of 0), so SE fires only for
    an error that has lasted its 160 steps with no stumble of that leg in them. Host
    replays of SE over recorded walks (docs/senses.md): an SE spike with an ST spike of
    its leg in the 100 ms before it came on steps:40 and almost never after a stuck coxa.

    Needs the elevator (ST); a network without it keeps 1.8's gate."""
    if not all(f"ST_{leg}" in net.compartments for leg in LEGS):
        return
    for leg in LEGS:
        net.add_synapse(f"ST_{leg}", [f"SE_{leg}"], p.w_stumble_reset, exp=7)


class SenseLink:
    """The host's side of the senses for one controller: encode a reading into the sense
    inputs' rates for the next tick (the SNIP's write), keep the tick's full spike counts
    (its read) and add the reflex channels to the decoded targets."""

    def __init__(self, emulator: Emulator, p: SensesParams, config: SensesConfig, tick_s: float = 0.01) -> None:
        from .senses import SenseEncoder

        self.emulator = emulator
        self.config = config
        self.encoder = SenseEncoder(p, config, tick_s)
        self.decoder = ReflexDecoder(p, config, emulator.names)
        self.counts = np.zeros(len(emulator.names), dtype=np.int64)
        self._cols = emulator.input_columns(self.encoder.names)
        self.rates = np.zeros(len(self.encoder.names))
        # with the handover gate the tibia flexors' counts the decoder reads are the held HT's
        self._held: np.ndarray | None = None
        if all(f"HT_{leg}" in emulator.names for leg in LEGS):
            idx = {n: i for i, n in enumerate(emulator.names)}
            self._held = np.array([idx[f"HT_{leg}"] for leg in LEGS], dtype=np.intp)
            self._lift_pos = np.array([MOTOR_NEURONS.index(f"F_T_{leg}") for leg in LEGS], dtype=np.intp)

    def feel_signals(self, foot_forces_n: np.ndarray, tracking_error_rad: np.ndarray, roll_rad: float,
                     pitch_rad: float, yaw_rate_rad_s: float) -> np.ndarray:
        """As `feel`, from the signals themselves (recorded or made up)."""
        return self.set_rates(self.encoder.rates(foot_forces_n, tracking_error_rad, roll_rad, pitch_rad,
                                                 yaw_rate_rad_s))

    def feel(self, reading: BodyReading) -> np.ndarray:
        """Set the sense inputs from a body reading (robot ``Measurement``) for the next tick."""
        return self.set_rates(self.encoder.rates_for(reading))

    def set_rates(self, rates: np.ndarray) -> np.ndarray:
        """Set the sense inputs' rates (Hz, ``encoder.names`` order) from the next step on."""
        self.emulator.set_rates_at(self._cols, rates)
        self.rates = np.asarray(rates, dtype=float)
        return self.rates

    def reset(self) -> None:
        self.decoder.reset()
        self.encoder.reset()
        self.counts[:] = 0
        self.set_rates(np.zeros(len(self.encoder.names)))

    def add_to(self, targets: np.ndarray) -> np.ndarray:
        return self.decoder.update(self.counts, targets)

    def decoded_motor(self, motor_counts: np.ndarray) -> np.ndarray:
        """The motor counts the joint decoder reads: ``motor_counts`` itself, or with the
        handover gate a copy whose tibia flexors (F_T) are their held lift's (HT) counts."""
        if self._held is None:
            return motor_counts
        c = motor_counts.copy()
        c[self._lift_pos] = self.counts[self._held]
        return c


class ReflexDecoder:
    """Eq. 4 for the reflex channels: per leg an extra tibia lift (EL - ER spikes, 0 to
    ``lift_max_rad``), a stance extension (RU - RD, -``ride_max_rad`` to 0) and a posture offset (PF - PX, +-``posture_max_rad``), added to the
    CPG's own tibia targets; and the heading's extra coxa strokes, forward (XF - E_C spikes) and back
    (XE - F_C), each 0 to ``stroke_max_rad``, added to the coxa targets."""

    def __init__(self, p: SensesParams, config: SensesConfig, names: tuple[str, ...]) -> None:
        self.config = config
        idx = {n: i for i, n in enumerate(names)}
        self.tibia = np.array([JOINTS.index(f"{leg}_tibia") for leg in LEGS], dtype=np.intp)
        self.coxa = np.array([JOINTS.index(f"{leg}_coxa") for leg in LEGS], dtype=np.intp)
        self.elevator = "elevator" in config
        self.posture = "posture" in config
        self.strokes = "heading" in config and p.stroke_max_rad > 0.0
        if self.strokes:
            self._xf, self._xe, self._fc, self._ec = (np.array([idx[f"{k}_{leg}"] for leg in LEGS], dtype=np.intp)
                                                      for k in ("XF", "XE", "F_C", "E_C"))
        self.stroke_max = p.stroke_max_rad
        self.stroke_step = p.stroke_max_rad / p.stroke_tolerance
        if self.elevator:
            self._el = np.array([idx[f"EL_{leg}"] for leg in LEGS], dtype=np.intp)
            self._er = np.array([idx[f"ER_{leg}"] for leg in LEGS], dtype=np.intp)
            self._rd = np.array([idx[f"RD_{leg}"] for leg in LEGS], dtype=np.intp)
            self._ru = np.array([idx[f"RU_{leg}"] for leg in LEGS], dtype=np.intp)
        if self.posture:
            self._pf = np.array([idx[f"PF_{leg}"] for leg in LEGS], dtype=np.intp)
            self._px = np.array([idx[f"PX_{leg}"] for leg in LEGS], dtype=np.intp)
        self.lift_max = p.lift_max_rad
        self.lift_step = p.lift_max_rad / p.lift_tolerance
        self.ride_max = p.ride_max_rad
        self.ride_step = p.ride_max_rad / p.ride_tolerance
        self.post_max = p.posture_max_rad
        self.post_step = p.posture_max_rad / p.posture_tolerance
        self.reset()

    def reset(self) -> None:
        self.lift = np.zeros(len(LEGS))
        self.ride = np.zeros(len(LEGS))
        self.posture_offset = np.zeros(len(LEGS))
        self.stroke_fwd = np.zeros(len(LEGS))
        self.stroke_back = np.zeros(len(LEGS))

    def update(self, counts: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Add this tick's reflex channels (from the full count vector) to ``targets`` in place."""
        if self.elevator:
            d = (counts[self._el] - counts[self._er]) * self.lift_step
            np.clip(self.lift + d, 0.0, self.lift_max, out=self.lift)
            d = (counts[self._ru] - counts[self._rd]) * self.ride_step
            np.clip(self.ride + d, -self.ride_max, 0.0, out=self.ride)
            targets[self.tibia] += self.lift + self.ride
        if self.posture:
            d = (counts[self._pf] - counts[self._px]) * self.post_step
            np.clip(self.posture_offset + d, -self.post_max, self.post_max, out=self.posture_offset)
            targets[self.tibia] += self.posture_offset
        if self.strokes:
            # each extra is raised by its X spikes and released by the leg's own strokes the other way
            d = (counts[self._xf] - counts[self._ec]) * self.stroke_step
            np.clip(self.stroke_fwd + d, 0.0, self.stroke_max, out=self.stroke_fwd)
            d = (counts[self._xe] - counts[self._fc]) * self.stroke_step
            np.clip(self.stroke_back + d, 0.0, self.stroke_max, out=self.stroke_back)
            targets[self.coxa] += self.stroke_fwd - self.stroke_back
        return targets


def add_danger(net: Network, p: SensesParams, seed: int, *, coxa_delay: int, w_gate: int = 4) -> None:
    """The danger loop's two inputs: an obstacle on the left vetoes the right side's coxa
    spikes (a clockwise turn, away from it) and the other way round, as a turn command does;
    they also clear the heading hold if it is there (an avoidance is not drift)."""
    from .senses import DANGER_INPUTS, danger_seed

    for name in DANGER_INPUTS:
        net.add_input(name, rate_hz=0.0, seed=danger_seed(seed, name))
    for name, sidechar in (("danger_left", "R"), ("danger_right", "L")):
        posts = [f"{m}_{leg}" for leg in LEGS if leg[0] == sidechar for m in ("F_C", "E_C")]
        net.add_synapse(name, posts, p.w_steer_veto, exp=0, delay=coxa_delay)
        if "HL" in net.compartments:
            net.add_synapse(name, ["TL", "TR"], -255, exp=7)
            for c in ("CL", "CR"):
                if c in net.compartments:
                    net.add_synapse(name, [c], w_gate)
