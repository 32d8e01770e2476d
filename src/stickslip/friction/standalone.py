"""Friction laws on their own, to check them against the literature and other modelling tools.

* :func:`prescribed_motion`: the force for a prescribed relative velocity history;
* :func:`sliding_block`: a block of mass m on a fixed surface through a friction law, driven by an
  external force (a function of time, a stickslip Signal read in newtons, a time/force table or
  its CSV file) and/or pulled through a spring whose far end moves at constant velocity, between
  optional end stops — run by the motor kernel itself (exact linear propagation, implicit
  contact forces). Simscape's "Translational Friction" and Modelica's
  ``Translational.Examples.Friction`` are such blocks;
* :func:`block_on_spring`: the classical stick-slip oscillator (the spring pull alone).

Step control: a step longer than the law's own time scale with the block stuck (the presliding
oscillation sqrt(m/σ0) of a bristle law, the stops' contact time, the Stribeck slope's
m·v_s/(Fs - Fc)) makes the implicit force solve non-physical: a linear-in-time force over a step
that spans many bristle oscillations, and a Stribeck slip equation with several roots. The step
is then refined automatically (outputs stay on the requested step) with a
:class:`StepRefinedWarning`, and every returned friction force is checked against the law's own
bound (:meth:`FrictionLaw.force_bound`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..compile import STEPS_PER_CONTACT_TIME, LinearPart, discretise
from ..errors import ConfigError, FileFormatError, SimulationError, StickslipError
from ..kernel.integrator import integrate
from ..tabular import header_cell, read_rows
from ..units import non_negative, positive, quantity
from . import FrictionLaw
from .laws import COULOMB, END_STOP, N_PARAMETERS, bristle_force

# Restitution of the unilateral spring-dashpot stop at critical damping: exp(-2).
_LOWEST_RESTITUTION = math.exp(-2.0)
# Most kernel steps one run may take (a refined step beyond it is refused).
_MAX_SUBSTEPS = 10_000_000


class StepRefinedWarning(UserWarning):
    """The requested step was too coarse for the friction law or the stops and was refined."""


def prescribed_motion(law: FrictionLaw, time, velocity, normal_force: float):
    """Friction force and state for a prescribed relative velocity ``velocity(time)``.

    Bristle laws advance z with the exponential update of the kernel (exact for a constant
    velocity); Coulomb returns g(v)·sgn(v) + σ2·v (0 where v = 0, the set-valued stick).
    Returns (force, z) arrays.
    """
    time = np.asarray(time, dtype=float)
    velocity = np.broadcast_to(np.asarray(velocity, dtype=float), time.shape)
    positive(normal_force, "normal_force")
    if law.law_id == COULOMB:
        return law.steady_state_force(velocity, normal_force), np.zeros_like(time)
    p = law.packed()
    force = np.zeros_like(time)
    z = np.zeros_like(time)
    for k in range(1, time.size):
        z[k], force[k], _, _ = bristle_force(law.law_id, p, normal_force, time[k] - time[k - 1],
                                          z[k - 1], velocity[k - 1], velocity[k])
    return force, z


# -- external forces ----------------------------------------------------------------------------

def read_force_table(path) -> tuple[np.ndarray, np.ndarray]:
    """(time [s], force [N]) from a CSV file with a header ``time[unit],force[unit]``."""
    try:
        source, rows = read_rows(path, "a header 'time[s],force[N]'")
    except StickslipError:
        raise
    except ValueError as error:  # e.g. a NUL in the name
        raise FileFormatError(f"{str(path)!r}: not a usable file name ({error})") from None
    (line, header), data = rows[0], rows[1:]
    names = [header_cell(cell) for cell in header]
    if len(names) != 2 or any(n is None for n in names) or [n[0] for n in names] != ["time",
                                                                                     "force"]:
        raise FileFormatError(f"{source}:{line}: expected the header 'time[s],force[N]'")
    factors = [quantity(f"1 {unit}" if unit else 1.0, si, f"{source}: column {name}")
               for (name, unit), si in zip(names, ("s", "N"))]
    values = np.empty((len(data), 2))
    for row, (number, cells) in enumerate(data):
        if len(cells) != 2:
            raise FileFormatError(f"{source}:{number}: expected 2 values, got {len(cells)}")
        try:
            values[row] = [float(cell) for cell in cells]
        except ValueError:
            raise FileFormatError(f"{source}:{number}: not a number in {cells!r}") from None
    if not np.all(np.isfinite(values)):
        raise FileFormatError(f"{source}: a value is not finite")
    return values[:, 0] * factors[0], values[:, 1] * factors[1]


def external_force(source):
    """t -> F(t) [N] from a function of time, a Signal (its values taken in newtons), a
    ``(time, force)`` table (linear between points, held beyond its ends) or a CSV file path."""
    if source is None:
        return lambda t: np.zeros_like(np.asarray(t, dtype=float))
    if isinstance(source, (str, Path)):
        return external_force(read_force_table(source))
    if hasattr(source, "voltage") and hasattr(source, "period"):  # a stickslip Signal
        return lambda t: np.asarray(source.voltage(t), dtype=float)
    if callable(source):
        def evaluate(t):
            value = np.broadcast_to(np.asarray(source(t), dtype=float), np.shape(t))
            if not np.all(np.isfinite(value)):
                raise ConfigError("external force: the function returned a non-finite value")
            return value
        return evaluate
    try:
        time, force = (np.asarray(column, dtype=float) for column in source)
    except (TypeError, ValueError):
        raise ConfigError("external force: give a function, a Signal, a (time, force) table "
                          "or a CSV file") from None
    if time.ndim != 1 or time.shape != force.shape or time.size < 2:
        raise ConfigError("external force: the table needs two equal columns of >= 2 values")
    if not (np.all(np.isfinite(time)) and np.all(np.isfinite(force))):
        raise ConfigError("external force: the table has a non-finite value")
    if np.any(np.diff(time) <= 0):
        raise ConfigError("external force: the table's times must increase strictly")
    return lambda t: np.interp(t, time, force)


# -- end stops ----------------------------------------------------------------------------------

def stop_damping(restitution: float, stiffness: float, mass: float) -> float:
    """Damping c of a unilateral spring-dashpot stop, F = max(0, k·δ + c·δ̇), whose coefficient
    of restitution on a free mass is ``restitution``.

    With ζ = c/(2·sqrt(k·m)) < 1 the contact ends when the force (not the penetration) returns
    to zero, at ω_d·t = φ = atan2(2ζ·sqrt(1-ζ²), 2ζ² - 1), and e = exp(-ζ·φ/sqrt(1-ζ²))
    (Schwager & Pöschel 2007); e decreases from 1 (ζ = 0) to exp(-2) (ζ → 1).
    """
    if not _LOWEST_RESTITUTION < restitution <= 1.0:
        raise ConfigError(f"stop restitution: must be in ({_LOWEST_RESTITUTION:.3f}, 1], "
                          f"got {restitution:g}")
    if restitution == 1.0:
        return 0.0
    from scipy.optimize import brentq
    zeta = brentq(lambda z: stop_restitution(z) - restitution, 0.0, 1.0 - 1e-12, xtol=1e-15)
    return 2.0 * zeta * math.sqrt(stiffness * mass)


def stop_restitution(zeta: float) -> float:
    """Coefficient of restitution of the unilateral spring-dashpot at damping ratio ζ < 1."""
    root = math.sqrt(1.0 - zeta * zeta)
    phase = math.atan2(2.0 * zeta * root, 2.0 * zeta * zeta - 1.0)
    return math.exp(-zeta * phase / root)


@dataclass(frozen=True)
class EndStop:
    """A stop at ``position`` [m] that the block meets moving in ``sense`` (+1: a stop ahead,
    met while x rises; -1: behind), through a stiff unilateral contact (``stiffness`` [N/m],
    ``damping`` [N s/m])."""

    position: float
    sense: int
    stiffness: float
    damping: float = 0.0

    def __post_init__(self):
        if not math.isfinite(self.position):
            raise ConfigError(f"end stop position: must be finite, got {self.position!r}")
        if self.sense not in (1, -1):
            raise ConfigError(f"end stop sense: must be +1 or -1, got {self.sense!r}")
        positive(self.stiffness, "end stop stiffness")
        non_negative(self.damping, "end stop damping")


def end_stops(mass: float, lower: float | None = None, upper: float | None = None, *,
              stiffness: float = 1e7, restitution: float | None = None,
              damping: float = 0.0) -> tuple[EndStop, ...]:
    """Stops at ``lower`` and/or ``upper`` [m]: a stiff contact, its damping given directly or
    set by a coefficient of ``restitution`` (:func:`stop_damping`)."""
    if lower is not None and upper is not None and not lower < upper:
        raise ConfigError(f"end stops: lower ({lower:g} m) must be below upper ({upper:g} m)")
    if restitution is not None:
        damping = stop_damping(restitution, positive(stiffness, "end stop stiffness"),
                               positive(mass, "mass"))
    stops = []
    for position, sense in ((lower, -1), (upper, 1)):
        if position is not None:
            stops.append(EndStop(float(position), sense, stiffness, damping))
    return tuple(stops)


# -- the block ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class BlockRun:
    """A run of :func:`sliding_block` on the requested time grid."""

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    friction: np.ndarray  # [N], acting as -friction on the block
    external: np.ndarray  # [N], the applied force (spring pull included)
    stop_force: np.ndarray  # [N], the stops' total force on the block
    substeps: int  # kernel steps per requested step (1: the step was fine enough)


def largest_stable_step(law: FrictionLaw, mass: float, normal_force: float,
                        spring_stiffness: float = 0.0, stops=()) -> float:
    """Longest step for which the implicit contact solve stays physical [s].

    The fastest eigenvalue of the block with the friction contact stuck on its presliding
    spring (σ0, σ1 + σ2), the pulling spring and the stops closed, resolved as the motor's
    automatic step is (compile.STEPS_PER_CONTACT_TIME); with a Stribeck curve the step also
    keeps Coulomb's |gain·dg/dv| = h·|dg/dv|/m below 1/2, so the slip equation has one root.
    """
    p = law.parameters
    stiffness = spring_stiffness + p.get("sigma0", 0.0) + sum(s.stiffness for s in stops)
    damping = p.get("sigma1", 0.0) + law.viscous + sum(s.damping for s in stops)
    A = np.array([[0.0, 1.0], [-stiffness / mass, -damping / mass]])
    fastest = float(np.max(np.abs(np.linalg.eigvals(A))))
    limit = STEPS_PER_CONTACT_TIME / fastest if fastest > 0 else math.inf
    # A bristle law's Stribeck curve enters through the bristle rate, smoothly; Coulomb's
    # enters the slip equation directly.
    slope = law.stribeck_slope(normal_force) if law.law_id == COULOMB else 0.0
    if slope > 0:
        limit = min(limit, 0.5 * mass / slope)
    return limit


def sliding_block(law: FrictionLaw, mass: float, normal_force: float, duration: float,
                  step: float, *, force=None, spring_stiffness: float = 0.0,
                  pull_velocity: float = 0.0, stops=(), initial_position: float = 0.0,
                  initial_velocity: float = 0.0, refine: bool = True) -> BlockRun:
    """A block of ``mass`` on a fixed surface through ``law`` at ``normal_force``:

        m ẍ = F_ext(t) + k·(v_p·t - x) - F(ẋ) - Σ F_stop

    ``force`` is the external force (see :func:`external_force`), ``spring_stiffness`` and
    ``pull_velocity`` the pulling spring, ``stops`` from :func:`end_stops`. A ``step`` too
    coarse for the law (:func:`largest_stable_step`) is refined (``refine=False``: a
    ConfigError instead). Returns a :class:`BlockRun` on the grid of ``step``.
    """
    for value, name in ((mass, "mass"), (normal_force, "normal_force"), (duration, "duration"),
                        (step, "step")):
        positive(value, name)
    non_negative(spring_stiffness, "spring_stiffness")
    for value, name in ((pull_velocity, "pull_velocity"), (initial_position, "initial_position"),
                        (initial_velocity, "initial_velocity")):
        if not math.isfinite(value):
            raise ConfigError(f"{name}: must be finite, got {value!r}")
    if step > duration:
        raise ConfigError(f"step ({step:g} s) is longer than the duration ({duration:g} s)")
    stops = tuple(stops)
    if any(not isinstance(s, EndStop) for s in stops):
        raise ConfigError("stops: give EndStop values (stickslip.friction.standalone.end_stops)")
    for stop in stops:
        if stop.sense * (initial_position - stop.position) > 0:
            raise ConfigError(f"initial_position {initial_position:g} m lies beyond the end "
                              f"stop at {stop.position:g} m")
    applied = external_force(force)
    requested = int(math.ceil(duration / step - 1e-9))
    limit = largest_stable_step(law, mass, normal_force, spring_stiffness, stops)
    h_requested = duration / requested
    substeps = max(1, int(math.ceil(h_requested / limit - 1e-9)))
    if substeps > 1:
        if not refine:
            raise ConfigError(f"step {h_requested:.3g} s is too coarse for this friction law "
                              f"and block (at most {limit:.3g} s)")
        if requested * substeps > _MAX_SUBSTEPS:
            raise ConfigError(f"step: the law needs steps of {limit:.3g} s, "
                              f"{requested * substeps:.3g} steps over {duration:g} s")
        warnings.warn(f"step {h_requested:.3g} s is too coarse for this friction law and block "
                      f"(at most {limit:.3g} s): refined {substeps}×", StepRefinedWarning,
                      stacklevel=2)
    steps = requested * substeps
    h = duration / steps
    part = _block_part(law, mass, normal_force, spring_stiffness, stops, initial_position,
                       initial_velocity)
    time = np.arange(steps + 1) * h
    drive = applied(time) + spring_stiffness * pull_velocity * time
    matrices = [m[None] for m in discretise(part, h)]
    x, contact, _, status, failed = integrate(
        np.zeros(steps, dtype=np.int64), np.array([h]), *matrices, part.C_relative,
        part.C_relative_position, drive, part.initial_state, part.law_ids, part.law_params,
        part.normal_force, part.normal_source, stride=substeps)
    if status:
        raise SimulationError(f"sliding block: integration failed at t = {time[failed]:.6g} s")
    out = slice(None, None, substeps)
    velocity = x[:, 1]
    friction = contact[:, 0]
    bound = law.force_bound(velocity, normal_force)
    excess = np.abs(friction) - bound * (1 + 1e-6) - 1e-9 * normal_force
    if np.any(excess > 0):
        k = int(np.argmax(excess))
        raise SimulationError(f"sliding block: friction {friction[k]:.4g} N exceeds the law's "
                              f"bound {bound[k]:.4g} N at t = {time[out][k]:.6g} s")
    stop_force = np.zeros_like(friction)
    for j, stop in enumerate(stops, start=1):
        stop_force -= stop.sense * contact[:, j]  # a stop pushes back against its sense
    external = drive[out] - spring_stiffness * x[:, 0]
    return BlockRun(time[out], x[:, 0], velocity, friction, external, stop_force, substeps)


def _block_part(law, mass, normal_force, spring_stiffness, stops, initial_position,
                initial_velocity) -> LinearPart:
    """States [x, v, 1] (the constant state places the stops); contacts: friction, then stops."""
    A = np.zeros((3, 3))
    A[0, 1] = 1.0
    A[1, 0] = -spring_stiffness / mass
    columns = [np.array([0.0, -1.0 / mass, 0.0])]
    velocity_rows = [np.array([0.0, 1.0, 0.0])]
    position_rows = [np.array([1.0, 0.0, 0.0])]
    law_ids, params, normals = [law.law_id], [law.packed()], [normal_force]
    for stop in stops:
        # Penetration δ = sense·(x - position) >= 0; the stop pushes back with -sense·F.
        columns.append(np.array([0.0, -stop.sense / mass, 0.0]))
        velocity_rows.append(np.array([0.0, float(stop.sense), 0.0]))
        position_rows.append(np.array([float(stop.sense), 0.0, -stop.sense * stop.position]))
        vector = np.zeros(N_PARAMETERS)
        vector[:2] = stop.stiffness, stop.damping
        law_ids.append(END_STOP)
        params.append(vector)
        normals.append(0.0)
    count = len(law_ids)
    return LinearPart(
        A=A, B_piezo=np.array([0.0, 1.0 / mass, 0.0]), B_contact=np.column_stack(columns),
        b_constant=np.zeros(3), C_relative=np.array(velocity_rows),
        C_relative_position=np.array(position_rows), C_out=np.zeros((3, 3)),
        D_piezo=np.zeros(3), D_contact=np.zeros(3), state_names=("position", "velocity", "one"),
        law_ids=np.array(law_ids, dtype=np.int64), law_params=np.array(params),
        normal_force=np.array(normals, dtype=float), normal_source=np.full(count, -1),
        initial_state=np.array([initial_position, initial_velocity, 1.0]))


def block_on_spring(law: FrictionLaw, mass: float, stiffness: float, pull_velocity: float,
                    normal_force: float, duration: float, step: float):
    """Block of ``mass`` on a fixed surface, pulled by a spring whose end moves at ``pull_velocity``.

    m ẍ = k (v_p t - x) - F(ẋ). Returns (time, position, velocity, friction force).
    """
    positive(stiffness, "stiffness")
    run = sliding_block(law, mass, normal_force, duration, step, spring_stiffness=stiffness,
                        pull_velocity=pull_velocity)
    return run.time, run.position, run.velocity, run.friction
