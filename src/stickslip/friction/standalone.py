"""Friction laws on their own, to check them against the literature.

* :func:`prescribed_motion`: the force for a prescribed relative velocity history;
* :func:`block_on_spring`: a block on a fixed surface pulled through a spring whose far end moves
  at constant velocity — the classical stick-slip oscillator, run by the motor kernel itself.
"""

from __future__ import annotations

import numpy as np

from ..compile import LinearPart, discretise
from ..errors import SimulationError
from ..kernel.integrator import integrate
from ..units import positive
from . import FrictionLaw
from .laws import COULOMB, bristle_force


def prescribed_motion(law: FrictionLaw, time, velocity, normal_force: float):
    """Friction force and state for a prescribed relative velocity ``velocity(time)``.

    Bristle laws advance z with the exponential update of the kernel (exact for a constant
    velocity); Coulomb returns μd·F_N·sgn(v) (0 where v = 0, the set-valued stick).
    Returns (force, z) arrays.
    """
    time = np.asarray(time, dtype=float)
    velocity = np.broadcast_to(np.asarray(velocity, dtype=float), time.shape)
    positive(normal_force, "normal_force")
    if law.law_id == COULOMB:
        return law.dynamic_coefficient * normal_force * np.sign(velocity), np.zeros_like(time)
    p = law.packed()
    force = np.zeros_like(time)
    z = np.zeros_like(time)
    for k in range(1, time.size):
        z[k], force[k], _, _ = bristle_force(law.law_id, p, normal_force, time[k] - time[k - 1],
                                          z[k - 1], velocity[k - 1], velocity[k])
    return force, z


def block_on_spring(law: FrictionLaw, mass: float, stiffness: float, pull_velocity: float,
                    normal_force: float, duration: float, step: float):
    """Block of ``mass`` on a fixed surface, pulled by a spring whose end moves at ``pull_velocity``.

    m ẍ = k (v_p t - x) - F(ẋ). Returns (time, position, velocity, friction force).
    """
    for value, name in ((mass, "mass"), (stiffness, "stiffness"), (normal_force, "normal_force"),
                        (duration, "duration"), (step, "step")):
        positive(value, name)
    A = np.array([[0.0, 1.0], [-stiffness / mass, 0.0]])
    part = LinearPart(
        A=A, B_piezo=np.array([0.0, 1.0 / mass]), B_contact=np.array([[0.0], [-1.0 / mass]]),
        b_constant=np.zeros(2), C_relative=np.array([[0.0, 1.0]]),
        C_relative_position=np.array([[1.0, 0.0]]), C_out=np.zeros((3, 2)),
        D_piezo=np.zeros(3), D_contact=np.zeros(3), state_names=("position", "velocity"),
        law_ids=np.array([law.law_id]), law_params=law.packed()[None, :],
        normal_force=np.array([normal_force]), normal_source=np.array([-1]),
        initial_state=np.zeros(2))
    steps = int(np.ceil(duration / step))
    time = np.arange(steps + 1) * (duration / steps)
    matrices = [m[None] for m in discretise(part, duration / steps)]
    pulling_force = stiffness * pull_velocity * time  # k·v_p·t enters like the piezo force
    x, force, _, status, failed, _ = integrate(
        np.zeros(steps, dtype=np.int64), np.array([duration / steps]), *matrices,
        part.C_relative, part.C_relative_position, pulling_force, part.initial_state,
        part.law_ids, part.law_params, part.normal_force, part.normal_source)
    if status:
        raise SimulationError(f"block on spring: integration failed at t = {time[failed]:.6g} s")
    return time, x[:, 0], x[:, 1], force[:, 0]
