"""Adaptive reference solver (scipy ``solve_ivp``) for the same motor model.

The kernel's accuracy is proved against this path in the tests: the linear part and the bristle
friction ODE are integrated together by LSODA or Radau at tight tolerance with a numba-compiled
right-hand side, restarting at every signal breakpoint. Slow (milliseconds per drive period),
exact up to its tolerance. Coulomb friction has no ODE form and is not supported here.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.integrate import solve_ivp

from .compile import LinearPart, drive_voltage, input_corners, linear_part, time_grid
from .errors import ConfigError
from .friction import laws
from .friction.laws import COULOMB, bristle_rhs
from .kernel.cache import drop_stale_cache
from .motor import Motor

drop_stale_cache(__file__, laws.__file__)

# Reference voltage table: this many samples per drive period (amplifier slew resolved finely).
TABLE_SAMPLES_PER_PERIOD = 20000


@njit(cache=True)
def _rhs(t, y, A, B_piezo, B_contact, b_constant, C_relative, law_ids, params, normal_force,
         table_time, table_force):
    n = A.shape[0]
    nc = law_ids.size
    x = y[:n]
    dy = np.empty_like(y)
    piezo = np.interp(t, table_time, table_force)
    dx = A @ x + B_piezo * piezo + b_constant
    for j in range(nc):
        v = np.dot(C_relative[j], x)
        z_dot, force = bristle_rhs(law_ids[j], params[j], normal_force[j], y[n + j], v)
        dy[n + j] = z_dot
        dx += B_contact[:, j] * force
    dy[:n] = dx
    return dy


def reference_problem(motor: Motor, periods: int):
    """The reference's ODE: (arguments of the right-hand side ``_rhs`` after (t, y), segment
    edges (signal breakpoints, where the integration restarts), state at rest, linear part)."""
    part: LinearPart = linear_part(motor)
    if np.any(part.law_ids == COULOMB):
        raise ConfigError("the adaptive reference needs a bristle friction law (not coulomb)")
    if part.B_external is not None:
        raise ConfigError("the adaptive reference does not model a time-varying slider load")
    if motor.contact.active_separation is not None:
        raise ConfigError("the adaptive reference does not model contact separation")
    table = time_grid(motor.drive, periods, motor.drive.period / TABLE_SAMPLES_PER_PERIOD,
                      input_corners(motor))  # the kinks are table points: the slewed edge is exact
    _, voltage = drive_voltage(motor, table)
    force = motor.actuator.piezo_force(voltage, motor.drive.amplitude)
    args = (part.A, part.B_piezo, part.B_contact, part.b_constant, part.C_relative,
            part.law_ids, part.law_params, part.normal_force, table.time, force)
    period = motor.drive.period
    breaks = np.unique(np.concatenate([[0.0, period], np.asarray(motor.drive.breakpoints())]))
    breaks = breaks[(breaks >= 0) & (breaks <= period)]
    edges = np.unique(np.concatenate([k * period + breaks for k in range(periods)]
                                     + [[periods * period]]))
    edges = edges[np.concatenate([[True], np.diff(edges) > 1e-9 * period])]  # no empty segment
    return args, edges, np.zeros(part.A.shape[0] + part.law_ids.size), part


def reference_solution(motor: Motor, periods: int, method: str = "LSODA", rtol: float = 1e-9,
                       atol: float = 1e-13, samples_per_period: int = 400):
    """Integrate adaptively; returns (time, state, part) with state rows [x..., z...]."""
    args, edges, y, part = reference_problem(motor, periods)
    period = motor.drive.period
    times, states = [np.zeros(1)], [y[None, :]]
    for t0, t1 in zip(edges[:-1], edges[1:]):
        count = max(2, int(round((t1 - t0) / period * samples_per_period)) + 1)
        t_eval = np.linspace(t0, t1, count)
        solution = solve_ivp(_rhs, (t0, t1), y, method=method, t_eval=t_eval, rtol=rtol,
                             atol=atol, args=args)
        if not solution.success:
            raise ConfigError(f"reference solver failed at t = {t0:.6g} s: {solution.message}")
        y = solution.y[:, -1]
        times.append(solution.t[1:])
        states.append(solution.y[:, 1:].T)
    return np.concatenate(times), np.concatenate(states), part


def moving_displacement(motor: Motor, periods: int, **options):
    """(time, moving-mass displacement) of the reference solution."""
    time, state, part = reference_solution(motor, periods, **options)
    return time, state[:, part.state_names.index("moving_displacement")]
