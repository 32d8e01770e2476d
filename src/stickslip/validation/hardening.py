"""Checks of the boundary for user mistakes: the resource guards size a run exactly."""

from __future__ import annotations

from . import check


@check("guard-planned-steps-spa35xs", quantity="planned minus allocated time steps, SPA35XS "
       "20 periods (resource guard before allocation)",
       source="closed form: periods × Σ ceil(segment/h) over one period (compile.time_grid)",
       reference=0.0, unit="steps", abs_tol=0.0)
def _():
    from ..compile import automatic_step, compile_motor, linear_part, planned_steps
    from ..config import load_preset
    from ..piezo import slew_corners

    motor = load_preset("SPA35XS")
    h = automatic_step(motor, linear_part(motor))
    corners = slew_corners(motor.drive, motor.amplifier, motor.actuator.capacitance)
    planned = planned_steps(motor.drive, 20, h, corners)
    return planned - compile_motor(motor, 20).grid.step_set.size


@check("guard-planned-steps-tribometer-step", quantity="planned minus allocated time steps, "
       "SPA-tribometer 3 periods at a given 0.37 µs step",
       source="closed form: periods × Σ ceil(segment/h) over one period (compile.time_grid)",
       reference=0.0, unit="steps", abs_tol=0.0)
def _():
    from ..compile import compile_motor, planned_steps
    from ..config import load_preset
    from ..piezo import slew_corners

    motor = load_preset("SPA-tribometer")
    corners = slew_corners(motor.drive, motor.amplifier, motor.actuator.capacitance)
    planned = planned_steps(motor.drive, 3, 0.37e-6, corners)
    return planned - compile_motor(motor, 3, 0.37e-6).grid.step_set.size
