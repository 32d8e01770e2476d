"""The driven side's non-smooth parts and the offset's stiffness (§7.3.2, Fig.7.7, Fig.3.5).

Gear backlash (a reversal loses the backlash at the output; zero backlash is the rigid gear),
end stops (a stop returns the payload at its coefficient of restitution, the law of the
standalone block's stops) and the thrust-axis offset's bending compliance in series with the
hinge in the run (Fig.3.5's FEM stiffness from Eq.3.5's at the fitted offset).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..config import load_preset
from . import check

RATIO = 10.0
BACKLASH = 20e-6  # [m] at the output


def _gear_motor(backlash: float, **changes):
    """MSPA-force's module on a horizontal gear of ratio 10, the payload on its own rolling
    guidance (0.1 on 25 N) so that it stays where the carriage leaves it."""
    from ..mechanisms import Guidance

    motor = load_preset("MSPA-force")
    gear = dataclasses.replace(motor.mechanism, ratio=RATIO, vertical=False, input_mass=0.05,
                               output_guidance=Guidance("rolling", 0.1, 25.0), backlash=backlash,
                               backlash_stiffness=1e9, **changes)
    return motor.replace(mechanism=gear, slider=gear.driven_slider())


@functools.lru_cache(maxsize=None)
def _reversal() -> tuple[float, float]:
    """(carriage travel through the ratio, payload travel) of 8 periods backwards after 8
    forwards [m at the output]."""
    from ..simulate import simulate

    motor = _gear_motor(BACKLASH)
    ahead = simulate(motor, 8)
    back = simulate(motor.with_drive(motor.drive.reversed()), 8, start=ahead.final_state)
    carriage = back.dataset["moving_displacement"].values
    payload = back.dataset["payload_displacement"].values
    return abs(carriage[-1] - carriage[0]) / RATIO, abs(payload[-1] - payload[0])


@check("gear-backlash-lost-motion", quantity="gear with 20 µm backlash: lost motion of a "
       "reversal at the output (carriage travel / N - payload travel)",
       source="closed form: the carriage crosses the gap before it drives the payload",
       reference=BACKLASH, unit="µm", rel_tol=0.01)
def _():
    carriage, payload = _reversal()
    return carriage - payload


@check("gear-zero-backlash-rigid", quantity="gear with backlash 0 against the rigid reduction "
       "(the equivalent slider alone): largest |Δu| / max |u|",
       source="closed form: no gap, the gear's equivalent slider (m_in + m_out/N²)",
       reference=0.0, unit="", abs_tol=1e-9)
def _():
    from ..simulate import simulate

    motor = _gear_motor(0.0)
    geared = simulate(motor, 4).dataset["moving_displacement"].values
    plain = simulate(motor.replace(mechanism=None), 4).dataset["moving_displacement"].values
    return float(np.max(np.abs(geared - plain)) / np.max(np.abs(plain)))


@check("end-stop-restitution", quantity="payload thrown at the output's upper stop "
       "(restitution 0.5): speed after the impact over the speed before",
       source="closed form: the unilateral spring-dashpot's coefficient of restitution "
              "(friction.standalone.stop_restitution)", reference=0.5, unit="", rel_tol=0.02)
def _():
    from ..compile import RunState, linear_part
    from ..kernel.integrator import initial_contact_state
    from ..mechanisms import Guidance
    from ..mechanisms.transmission import stops_from
    from ..piezo import Amplifier
    from ..simulate import simulate

    free = _gear_motor(1e-3).mechanism
    stops = stops_from(free.payload_mass, None, 0.2e-3, stiffness=1e7, restitution=0.5)
    motor = _gear_motor(1e-3, end_stops=stops)
    motor = motor.replace(mechanism=dataclasses.replace(motor.mechanism,
                                                        output_guidance=Guidance()))
    motor = motor.replace(slider=motor.mechanism.driven_slider(), amplifier=Amplifier())
    motor = motor.with_drive(dataclasses.replace(motor.drive, amplitude=1e-3))
    part = linear_part(motor)
    state = part.initial_state.copy()
    v0 = 0.1  # [m/s] at the output
    state[part.state_names.index("payload_velocity")] = v0 * RATIO
    start = RunState(0.0, state, initial_contact_state(part.law_ids.size), 0.0,
                     part.state_names)
    data = simulate(motor, 2, start=start).dataset
    pressed = np.flatnonzero(data["end_stop_force"].values < 0)
    return float(-data["payload_velocity"].values[pressed[-1] + 1] / v0)


@check("thrust-offset-hinge-stiffness", quantity="hinge actuation stiffness in the run with "
       "the friction force at the tribometer's offset (Eq.3.3 K_αM, offset fitted to Fig.3.5: "
       "0.44 mm) from Eq.3.5's 1.3e7 N/m", source="§3.1.1.3, Fig.3.5 (FEM): 3.7e6 N/m",
       reference=3.7e6, unit="N/m", rel_tol=0.05)
def _():
    from ..compile import linear_part
    from ..design.mechanics import bending_stiffness
    from ..mechanisms import tribometer_offset
    from ..motor import ThrustOffset

    motor = load_preset("MSPA-force")  # a 1.3e7 N/m hinge and a 10 g casing
    bending = bending_stiffness(10e-3, 200e-6, 2e-3)
    contact = dataclasses.replace(motor.contact, thrust_offset=ThrustOffset(
        tribometer_offset(bending), 10e-3, bending_stiffness=bending))
    part = linear_part(motor.replace(contact=contact))
    # The casing's acceleration: -(K_ground + k_actuator)/M_casing per unit of its displacement.
    row, column = (part.state_names.index(n) for n in ("casing_velocity", "casing_displacement"))
    return float(-part.A[row, column] * motor.structure.casing_mass - motor.actuator.stiffness)


__all__: list[str] = []
