"""Backlash and end stops on the driven side of the contact (thesis §7.3.2, Fig.7.7).

A rigid mechanism is its equivalent slider (:mod:`stickslip.mechanisms`). Two non-smooth parts
of the driven side are not: the **backlash** of a gear (a dead band between the contact's
carriage and the payload) and the **end stops** of a limited stroke (the force M-SPA's 6 mm).
Both are the unilateral spring-dashpot of the standalone friction block's stops
(:class:`stickslip.friction.standalone.EndStop`, law ``END_STOP``: F = max(0, k·δ + c·δ̇)
while the penetration δ > 0), appended to the compiled motor's linear part by
:func:`extend_part` after every other contact:

* a constant state ``one`` (1 at all times) places the stops and the gap's faces;
* backlash (a :class:`~stickslip.mechanisms.Gear` with ``backlash`` > 0): the payload gets its
  own states ``payload_displacement``/``payload_velocity`` in the contact's coordinate
  (p = N·q_out), mass m_out/N², the output load F_out/N, damping c_out/N² and a dry friction
  (the gear's losses and the output guidance, levels /N); the carriage (the motor's slider,
  m_in) drives it through two faces, δ± = ±(x - p) - g/2 with g = N·backlash, so a reversal
  loses g in the contact's coordinate, the backlash at the output;
* end stops (``end_stops``, in the mechanism's coordinate q = scale·u): on the payload with
  backlash, else on the slider; a stop at q_s of stiffness k_q (N/m, N·m/rad for a rotary body)
  is, at the contact, at q_s/scale with stiffness k_q·scale² (the same elastic energy).

The stops' damping follows from a coefficient of restitution through
:func:`stickslip.friction.standalone.stop_damping`; a stop only takes energy (c >= 0).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import ConfigError
from ..friction.laws import END_STOP, N_PARAMETERS, NORMAL_CONTACT
from ..friction.standalone import EndStop, end_stops, stop_damping
from ..units import non_negative, positive

ONE = "one"
PAYLOAD = ("payload_displacement", "payload_velocity")
# The default stops and gap faces (assumption: a steel-on-steel stop of the stage's class, stiff
# against the contact's 1e6-1e7 N/m hinges; restitution of a damped stop).
DEFAULT_STOP_STIFFNESS = 1e8  # [N/m] at the mechanism's coordinate
DEFAULT_RESTITUTION = 0.5


def stops_from(coordinate_mass: float, lower, upper, stiffness: float = DEFAULT_STOP_STIFFNESS,
               restitution: float = DEFAULT_RESTITUTION, what: str = "mechanism.end_stops"
               ) -> tuple[EndStop, ...]:
    """End stops at ``lower``/``upper`` of the mechanism's coordinate (the body starts at 0,
    between them), damped to ``restitution`` on a body of ``coordinate_mass`` (in that
    coordinate: kg or kg·m²) — :func:`stickslip.friction.standalone.end_stops`."""
    for value, side, sign in ((lower, "lower", -1), (upper, "upper", 1)):
        if value is not None and not (math.isfinite(value) and sign * value > 0):
            raise ConfigError(f"{what}: the {side} stop must be {'below' if sign < 0 else 'above'}"
                              f" the start position 0, got {value!r}")
    positive(stiffness, f"{what} stiffness")
    try:
        return end_stops(coordinate_mass, lower, upper, stiffness=stiffness,
                         restitution=restitution)
    except ConfigError as error:
        raise ConfigError(f"{what}: {error}") from None


def stroke_stops(stroke: float) -> tuple[float, float]:
    """A ``stroke`` centred on the start position: stops at ∓stroke/2."""
    stroke = positive(stroke, "mechanism.stroke")
    return -stroke / 2, stroke / 2


def checked_stops(stops, what: str = "mechanism.end_stops") -> tuple[EndStop, ...]:
    """``stops`` as a tuple of :class:`EndStop` (at most one per side, the start 0 between)."""
    stops = tuple(stops or ())
    if any(not isinstance(s, EndStop) for s in stops):
        raise ConfigError(f"{what}: expected EndStop values (mechanisms.transmission.stops_from)")
    senses = [s.sense for s in stops]
    if len(set(senses)) != len(senses):
        raise ConfigError(f"{what}: at most one stop on each side")
    for stop in stops:
        if not stop.sense * stop.position > 0:
            raise ConfigError(f"{what}: the stop at {stop.position:g} lies on the wrong side of "
                              "the start position 0")
    return stops


def checked_backlash(value, what: str = "mechanism.backlash") -> float:
    """A backlash [m at the output] >= 0 and finite."""
    value = non_negative(value, what)
    if not math.isfinite(value):
        raise ConfigError(f"{what}: must be finite, got {value!r}")
    return value


def _backlash(mechanism) -> float:
    return getattr(mechanism, "backlash", 0.0) or 0.0


def has_driven_side(motor) -> bool:
    """True when the motor's mechanism has backlash or end stops (extra states and contacts)."""
    mechanism = getattr(motor, "mechanism", None)
    return mechanism is not None and (_backlash(mechanism) > 0
                                      or bool(getattr(mechanism, "end_stops", ())))


def within_stroke(motor):
    """``motor`` without its mechanism's end stops: the motor between them, whose periodic
    regime (a steady speed) the steady-state solver looks for; unchanged without stops."""
    mechanism = getattr(motor, "mechanism", None)
    if mechanism is None or not getattr(mechanism, "end_stops", ()):
        return motor
    return motor.replace(mechanism=dataclasses.replace(mechanism, end_stops=()))


def _contact(n, law_params, stiffness, damping):
    vector = np.zeros(N_PARAMETERS)
    vector[:2] = stiffness, damping
    law_params.append(vector)
    return np.zeros(n), np.zeros(n), np.zeros(n)


def extend_part(motor, part):
    """``part`` (compile.LinearPart of ``motor``) with the driven side's backlash and end stops
    (see the module); unchanged without them. The new contacts come after every other one."""
    from ..compile import _GUIDANCE

    if not has_driven_side(motor):
        return part
    mechanism = motor.mechanism
    scale = mechanism.coordinate.scale
    n0 = part.A.shape[0]
    backlash = _backlash(mechanism)
    names = tuple(part.state_names) + (ONE,) + (PAYLOAD if backlash else ())
    n = len(names)
    one = n0

    def padded(a, rows, cols=None):
        out = np.zeros((rows, a.shape[1] if cols is None else cols) if a.ndim == 2 else rows)
        if a.ndim == 2:
            out[:a.shape[0], :a.shape[1]] = a
        else:
            out[:a.size] = a
        return out

    A = padded(part.A, n, n)
    b_constant = padded(part.b_constant, n)
    B_piezo = padded(part.B_piezo, n)  # (n,) or (n, motors)
    columns = [padded(c, n) for c in part.B_contact.T]
    velocity_rows = [padded(r, n) for r in part.C_relative]
    position_rows = [padded(r, n) for r in part.C_relative_position]
    law_ids, law_params = list(part.law_ids), [p.copy() for p in part.law_params]
    normals, sources = list(part.normal_force), list(part.normal_source)
    initial = padded(part.initial_state, n)
    initial[one] = 1.0
    x = names.index("moving_displacement")
    v = x + 1
    carriage = motor.slider.mass

    def add(column, velocity_row, position_row, law, normal):
        columns.append(column)
        velocity_rows.append(velocity_row)
        position_rows.append(position_row)
        law_ids.append(law)
        normals.append(normal)
        sources.append(-1)

    body, body_v, body_mass = x, v, carriage
    if backlash:
        # The payload in the contact's coordinate p = N·q_out (Gear docstring).
        N = mechanism.ratio
        p, vp = n0 + 1, n0 + 2
        M = mechanism.payload_mass / N**2
        A[p, vp] = 1.0
        A[vp, vp] = -mechanism.output_guidance.damping / N**2 / M
        load = mechanism.output_load() / N
        b_constant[vp] = load / M
        friction = mechanism.loss_friction() + mechanism.output_guidance.friction_force / N
        if friction > 0:
            column, vrow, xrow = _contact(n, law_params, 0.0, 0.0)
            law_params[-1] = _GUIDANCE.packed()
            column[vp], vrow[vp], xrow[p] = -1.0 / M, 1.0, 1.0
            add(column, vrow, xrow, _GUIDANCE.law_id, friction)
        gap = N * backlash
        reduced = carriage * M / (carriage + M)
        k = mechanism.backlash_stiffness / N**2
        c = stop_damping(mechanism.backlash_restitution, k, reduced)
        for sense in (1.0, -1.0):  # δ± = ±(x - p) - g/2: the carriage's forward/backward face
            column, vrow, xrow = _contact(n, law_params, k, c)
            column[v], column[vp] = -sense / carriage, sense / M
            vrow[v], vrow[vp] = sense, -sense
            xrow[x], xrow[p], xrow[one] = sense, -sense, -gap / 2
            add(column, vrow, xrow, END_STOP, 0.0)
        # At rest the payload leans on the face its load pushes it against (centred without one).
        initial[p] = initial[x] - math.copysign(gap / 2, load) if load else initial[x]
        body, body_v, body_mass = p, vp, M
    for stop in mechanism.end_stops:
        # δ = sense·(w - u_s) with u_s = q_s/scale; k_u = k_q·scale², c_u = c_q·scale².
        column, vrow, xrow = _contact(n, law_params, stop.stiffness * scale**2,
                                      stop.damping * scale**2)
        column[body_v] = -stop.sense / body_mass
        vrow[body_v] = stop.sense
        xrow[body], xrow[one] = stop.sense, -stop.sense * stop.position / scale
        add(column, vrow, xrow, END_STOP, 0.0)
    C_out = padded(part.C_out, part.C_out.shape[0], n)
    B_external = None if part.B_external is None else padded(part.B_external, n)
    return dataclasses.replace(
        part, A=A, B_piezo=B_piezo, B_contact=np.column_stack(columns), b_constant=b_constant,
        C_relative=np.array(velocity_rows), C_relative_position=np.array(position_rows),
        C_out=C_out, state_names=names, law_ids=np.array(law_ids, dtype=np.int64),
        law_params=np.array(law_params), normal_force=np.array(normals, dtype=float),
        normal_source=np.array(sources, dtype=np.int64), initial_state=initial,
        B_external=B_external)


def stop_contacts(motor) -> list[int]:
    """Senses (+1 upper, -1 lower) of the end stops, in the order :func:`extend_part` appends
    them (the last contacts of the part)."""
    mechanism = getattr(motor, "mechanism", None)
    return [] if mechanism is None else [s.sense for s in getattr(mechanism, "end_stops", ())]


def normal_contact_index(part) -> int | None:
    """Index of the contact-separation normal contact in ``part``, or None."""
    found = np.flatnonzero(np.asarray(part.law_ids) == NORMAL_CONTACT)
    return int(found[0]) if found.size else None


def dataset_variables(motor, part, x, force) -> dict:
    """Variables of the driven side for the run's Dataset: the payload (in the mechanism's
    coordinate) with backlash, and ``end_stop_force`` (the stops' force on the driven body, in
    the contact's coordinate [N]; < 0 from the upper stop)."""
    if not has_driven_side(motor):
        return {}
    variables = {}
    names = list(part.state_names)
    if PAYLOAD[0] in names:
        scale = motor.mechanism.coordinate.scale
        i = names.index(PAYLOAD[0])
        variables["payload_displacement"] = (x[:, i] * scale, "m", "payload (output side)")
        variables["payload_velocity"] = (x[:, i + 1] * scale, "m/s", "payload velocity")
    senses = stop_contacts(motor)
    if senses:
        stops = force[:, force.shape[1] - len(senses):]
        variables["end_stop_force"] = (-(stops * np.array(senses, dtype=float)).sum(axis=1),
                                       "N", "end stops' force on the driven body (contact side)")
    return variables


def end_stop_keys(motor, dataset) -> dict:
    """``at_end_stop``: "upper", "lower" or "none" — the stop pressed over the run's last drive
    period; ``end_stop_reached``: whether a stop was touched at all. None without stops."""
    if "end_stop_force" not in dataset:
        return {}
    force = dataset["end_stop_force"].values
    time = dataset["time"].values
    last = time >= time[-1] - float(dataset.attrs["period"])
    tail = force[last]
    where = "none"
    if np.any(tail < 0):
        where = "upper"
    elif np.any(tail > 0):
        where = "lower"
    return {"at_end_stop": where, "end_stop_reached": bool(np.any(force != 0))}


__all__ = ["DEFAULT_RESTITUTION", "DEFAULT_STOP_STIFFNESS", "checked_backlash", "checked_stops",
           "dataset_variables", "end_stop_keys", "extend_part", "has_driven_side",
           "normal_contact_index", "stop_contacts", "stops_from", "stroke_stops",
           "within_stroke"]
