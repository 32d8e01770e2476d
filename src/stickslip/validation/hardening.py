"""Checks of the boundary for user mistakes: the resource guards size a run exactly."""

from __future__ import annotations

from . import check

_SOURCE = "closed form: periods × Σ ceil(segment/h) over one period (compile.time_grid)"


def _planned_minus_allocated(preset: str, periods: int, step: float | None) -> float:
    """Steps the guard plans (before allocating) minus the steps of the compiled grid."""
    from ..compile import (automatic_step, compile_motor, input_corners, linear_part,
                           planned_steps)
    from ..config import load_preset

    motor = load_preset(preset)
    h = automatic_step(motor, linear_part(motor)) if step is None else step
    planned = planned_steps(motor.drive, periods, h, input_corners(motor))
    return planned - compile_motor(motor, periods, step).grid.step_set.size


@check("guard-planned-steps-spa35xs", quantity="planned minus allocated time steps, SPA35XS "
       "20 periods, automatic step", source=_SOURCE, reference=0.0, unit="steps", abs_tol=0.0)
def _():
    return _planned_minus_allocated("SPA35XS", 20, None)


@check("guard-planned-steps-tribometer-step", quantity="planned minus allocated time steps, "
       "SPA-tribometer 3 periods at a given 0.37 µs step", source=_SOURCE, reference=0.0,
       unit="steps", abs_tol=0.0)
def _():
    return _planned_minus_allocated("SPA-tribometer", 3, 0.37e-6)
