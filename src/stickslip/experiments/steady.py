"""Periodic steady state by shooting: Newton on the one-pattern map.

The motor driven by a periodic voltage settles onto a periodic orbit: the state at the start of
a pattern comes back after one pattern, but for the moving mass' position, which advances by
the step size. That state is small (the structure's and the slider's velocities and
displacements, each contact's force and friction state z), so instead of simulating the
transient until it has died out (five decay times of the slowest stuck mode, and more for
0.1 %), the fixed point y* = P(y*) of the one-pattern map P is solved for by Newton's method:

    (J - I)·Δy = -(P(y) - y),   J = ∂P/∂y  (finite differences, one one-pattern run per unknown)

The map is piecewise smooth (stick and slip switch inside the pattern), and Newton converges
from a state near the orbit: a few patterns from rest, or a neighbouring operating point's
orbit (``start=``; its Jacobian too, ``jacobian=``, which then costs no run at all: a
speed map walks along its voltages this way). The orbit found is accepted only if it attracts
(spectral radius of J below 1): an unstable period-1 orbit is not what the motor runs on, and the
caller falls back to brute force. Each one-pattern run reuses one compiled pattern (the grid,
voltages and matrices of a periodic drive do not change from pattern to pattern).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..compile import CompiledMotor, RunState, compile_motor, stuck_poles
from ..errors import ConfigError, SimulationError
from ..friction.laws import END_STOP, NORMAL_CONTACT
from ..motor import Motor
from ..simulate import run_compiled
from ..streaming import continued
from ..threads import one_blas_thread

WARM_UP_PERIODS = 2  # patterns from rest before Newton starts
STATE_TOLERANCE = 1e-9  # residual |P(y) - y| per unknown, relative to its scale over a pattern
MAX_NEWTON = 12
FINITE_DIFFERENCE = 1e-6  # perturbation relative to each unknown's scale


@dataclass
class PeriodicOrbit:
    """The periodic steady state of one motor and drive.

    ``step_size`` [m] per pattern and ``mean_speed`` [m/s] on the orbit; ``start``: the state at
    the start of a pattern on it (``simulate(motor, start=orbit.start)`` runs on it, no
    transient); ``patterns``: the one-pattern runs it cost, warm-up included; ``converged``:
    Newton met the tolerance on an attracting orbit; ``spectral_radius``: of the map's
    Jacobian (below 1: small deviations die out, by this factor per pattern)."""

    step_size: float
    mean_speed: float
    start: RunState
    patterns: int
    converged: bool
    spectral_radius: float
    residual: float
    jacobian: np.ndarray = field(repr=False)  # ∂P/∂y at the orbit (Broyden-updated)
    scales: np.ndarray = field(repr=False)  # each unknown's scale (pass both to a neighbour)


class OneCycleMap:
    """The one-pattern map y -> P(y) of a motor (see the module), on one compiled pattern."""

    def __init__(self, motor: Motor, start: RunState, step: float | None = None,
                 template: CompiledMotor | None = None):
        self.motor = motor
        self.step = step
        if template is None or template.grid.step_set.size != template.grid.steps_per_period \
                or template.start is None or template.start.voltage != start.voltage:
            template = compile_motor(motor, 1, step, start)
        self.template: CompiledMotor = template
        part = self.template.part
        self.per = self.template.grid.steps_per_period
        self.moving = part.state_names.index("moving_displacement")
        n, nc = part.A.shape[0], part.law_ids.size
        translation = not part.A[:, self.moving].any() and not any(
            law in (END_STOP, NORMAL_CONTACT) and part.C_relative_position[j, self.moving]
            for j, law in enumerate(part.law_ids))
        # Unknowns: the linear state (less the moving mass' position where the motor does not
        # depend on it), each contact's force (its first-order hold) and friction state z.
        self.linear = np.array([i for i in range(n) if not (translation and i == self.moving)])
        self.size = self.linear.size + 2 * nc
        self.nc = nc
        self.runs = 0

    def unknowns(self, state: RunState) -> np.ndarray:
        """The unknowns y of ``state``: linear state (see above), contact forces, z."""
        forces = state.contacts[0]
        return np.concatenate([np.asarray(state.state)[self.linear], forces[0], forces[3]])

    def state(self, y: np.ndarray, base: RunState) -> RunState:
        """``base`` with the unknowns ``y`` put in (the force history of the guess is kept)."""
        x = np.array(base.state, dtype=float)
        x[self.linear] = y[:self.linear.size]
        forces = np.array(base.contacts[0], dtype=float)
        nl = self.linear.size
        forces[0] = y[nl:nl + self.nc]
        forces[3] = y[nl + self.nc:]
        return RunState(base.time, x, (forces, np.array(base.contacts[1])), base.voltage,
                        base.state_names)

    def run(self, start: RunState, patterns: int = 1, output_every: int | None = None):
        """Run ``patterns`` patterns from ``start``: (samples of x, final RunState)."""
        if patterns == 1 and start.voltage == self.template.start.voltage:
            compiled = continued(self.template, start)
        else:
            compiled = compile_motor(self.motor, patterns, self.step, start)
        self.runs += patterns
        x, _, _, (forces, stuck, x_end) = run_compiled(
            compiled, output_every or self.per, final_state=True)
        end = RunState(start.time + float(compiled.grid.time[-1]), x_end, (forces, stuck),
                       float(compiled.voltage[-1]), start.state_names)
        return x, end

    def __call__(self, y: np.ndarray, base: RunState) -> tuple[np.ndarray, RunState, float]:
        """(P(y), the state after the pattern, the moving mass' advance over it)."""
        start = self.state(y, base)
        _, end = self.run(start)
        return self.unknowns(end), end, float(end.state[self.moving] - start.state[self.moving])


def _from_rest(motor: Motor, step, start: RunState | None):
    """A state near the orbit: WARM_UP_PERIODS patterns from rest (or from ``start``), with
    the scale of each unknown over the last of them."""
    compiled = compile_motor(motor, WARM_UP_PERIODS, step, start)
    x, force, z, (forces, stuck, x_end) = run_compiled(compiled, 1, final_state=True)
    offset = 0.0 if start is None else start.time
    state = RunState(offset + float(compiled.grid.time[-1]), x_end, (forces, stuck),
                     float(compiled.voltage[-1]), tuple(compiled.part.state_names))
    per = compiled.grid.steps_per_period
    last = slice(x.shape[0] - per - 1, None)
    scales = np.concatenate([np.abs(x[last]).max(axis=0), np.abs(force[last]).max(axis=0),
                             np.abs(z[last]).max(axis=0)])
    return state, scales


def _run_on(motor: Motor, step, start: RunState) -> tuple[CompiledMotor, RunState]:
    """One pattern from ``start``: (its compiled pattern, the state at its end)."""
    compiled = compile_motor(motor, 1, step, start)
    _, _, _, (forces, stuck, x_end) = run_compiled(compiled, compiled.grid.step_set.size,
                                                   final_state=True)
    return compiled, RunState(start.time + float(compiled.grid.time[-1]), x_end,
                              (forces, stuck), float(compiled.voltage[-1]),
                              tuple(compiled.part.state_names))


def periodic_orbit(motor: Motor, start: RunState | None = None, *, step: float | None = None,
                   jacobian: np.ndarray | None = None, scales: np.ndarray | None = None,
                   tolerance: float = STATE_TOLERANCE) -> PeriodicOrbit:
    """The periodic steady state of ``motor`` by Newton shooting (see the module).

    ``start``: a state near the orbit (a neighbouring operating point's ``orbit.start``), None:
    WARM_UP_PERIODS patterns from rest; ``jacobian``: that neighbour's ``orbit.jacobian`` to
    start Newton with (None: finite differences); ``scales``: the scale of each unknown (the
    neighbour's ``orbit.scales``, None: from the warm-up). A mechanism's end stops are left
    out: the periodic regime is the one within the stroke (mechanisms.transmission)."""
    from ..mechanisms.transmission import within_stroke

    if not isinstance(motor, Motor):
        raise ConfigError(f"motor: expected a Motor, got {type(motor).__name__}")
    motor = within_stroke(motor)
    with one_blas_thread():
        return _shoot(motor, start, step, jacobian, scales, tolerance)


def _shoot(motor, start, step, jacobian, scales, tolerance) -> PeriodicOrbit:
    compiled = None
    if start is None or scales is None:
        base, all_scales = _from_rest(motor, step, start)
        warm = WARM_UP_PERIODS
    else:
        # One pattern from the neighbour's state: it ends on this drive's periodic voltage
        # (the amplifier's output at a pattern start), where the one-pattern map starts.
        compiled, base = _run_on(motor, step, start)
        all_scales, warm = scales, 1
    # The pattern just run is the map's pattern too when it started on the periodic voltage.
    cycle = OneCycleMap(motor, base, step, compiled if warm == 1 else None)
    cycle.runs += warm
    n = len(base.state)
    keep = np.concatenate([cycle.linear, n + np.arange(2 * cycle.nc)])
    scale = np.asarray(all_scales, dtype=float)
    if scale.size == n + 2 * cycle.nc:
        scale = scale[keep]
    scale = np.maximum(scale, 1e-12 * max(float(scale.max(initial=0.0)), 1e-300))
    scale[scale == 0] = 1.0
    y = cycle.unknowns(base)
    image, _, advance = cycle(y, base)
    residual = (image - y) / scale
    fresh = jacobian is None
    J = _finite_differences(cycle, y, base, image, scale) if fresh else np.array(jacobian)
    converged = False
    for _ in range(MAX_NEWTON):
        if np.max(np.abs(residual)) <= tolerance:
            converged = True
            break
        # In scaled unknowns u = y/scale: (J_s - I)·Δu = -r.
        Js = J * scale[None, :] / scale[:, None]
        try:
            du = np.linalg.solve(Js - np.eye(y.size), -residual)
        except np.linalg.LinAlgError:
            break
        y_next = y + du * scale
        image_next, _, advance_next = cycle(y_next, base)
        residual_next = (image_next - y_next) / scale
        if np.max(np.abs(residual_next)) > np.max(np.abs(residual)) and not fresh:
            # The neighbour's Jacobian does not hold here: a fresh one from this point.
            J = _finite_differences(cycle, y, base, image, scale)
            fresh = True
            continue
        # Broyden's update of J from the secant (y, P(y)) -> (y_next, P(y_next)).
        dy, dP = y_next - y, image_next - image
        J = J + np.outer(dP - J @ dy, dy) / max(float(dy @ dy), 1e-300)
        y, image, advance, residual = y_next, image_next, advance_next, residual_next
    Js = J * scale[None, :] / scale[:, None]
    radius = float(np.max(np.abs(np.linalg.eigvals(Js)))) if np.all(np.isfinite(Js)) else math.inf
    orbit_start = cycle.state(y, base)
    full_scale = np.ones(n + 2 * cycle.nc)
    full_scale[keep] = scale
    return PeriodicOrbit(advance, advance / motor.drive.period, orbit_start, cycle.runs,
                         converged and radius < 1.0, radius, float(np.max(np.abs(residual))), J,
                         full_scale)


def _finite_differences(cycle: OneCycleMap, y, base, image, scale) -> np.ndarray:
    """∂P/∂y, one one-pattern run per unknown (forward differences)."""
    J = np.empty((y.size, y.size))
    for i in range(y.size):
        h = FINITE_DIFFERENCE * scale[i]
        shifted = y.copy()
        shifted[i] += h
        J[:, i] = (cycle(shifted, base)[0] - image) / h
    return J


def brute_force_step(motor: Motor, periods: int, step: float | None = None) -> float:
    """The step per pattern after ``periods`` patterns from rest (the reference: the last one)."""
    if periods < 2:
        raise ConfigError(f"periods must be >= 2, got {periods}")
    from ..simulate import simulate

    result = simulate(motor, periods, step, record="none")
    displacement = result.dataset["pattern_displacement"].values
    if not np.all(np.isfinite(displacement)):
        raise SimulationError(f"{motor.name}: the brute-force run is not finite")
    return float(displacement[-1] - displacement[-2])


def steady_walk(motors: list[Motor], tolerance: float = STATE_TOLERANCE) -> list:
    """Steady speed of each motor (:class:`stickslip.experiments.batch.SteadySpeed`) by
    shooting, each starting from the previous motor's orbit and Jacobian: give the motors in
    the order of a walk along one drive setting (a speed map's voltages). A motor whose orbit
    does not converge, or does not attract, is run by brute force (the batch kernel)."""
    from .batch import SteadySpeed, steady_speeds
    from ..errors import AmplifierLimitError, StickslipError

    results: list = [None] * len(motors)
    previous = None
    for index, motor in enumerate(motors):
        orbit = None
        try:
            if previous is not None:
                try:
                    orbit = periodic_orbit(motor, previous.start, jacobian=previous.jacobian,
                                           scales=previous.scales, tolerance=tolerance)
                except AmplifierLimitError:
                    raise
                except StickslipError:  # another state layout, or the neighbour too far
                    orbit = None
            if orbit is None or not orbit.converged:
                orbit = periodic_orbit(motor, tolerance=tolerance)
        except AmplifierLimitError:
            results[index] = SteadySpeed(math.nan, math.nan, False, 0, "amplifier")
            previous = None
            continue
        except StickslipError:
            orbit = None
        previous = orbit if orbit is not None and orbit.converged else None
        if previous is not None:
            results[index] = SteadySpeed(orbit.mean_speed, orbit.step_size, True,
                                         orbit.patterns, "ok")
    rest = [i for i, r in enumerate(results) if r is None]
    for i, result in zip(rest, steady_speeds([motors[i] for i in rest]) if rest else []):
        results[i] = result
    return results



# Continuation along a speed map's voltages (the map's default): each point runs on from its
# neighbours' periodic states carried to its own voltage (extrapolated linearly from the two
# before it, or scaled from one), one pattern at a time, until the step per pattern has
# converged. The deviation from the orbit dies out like the slowest stuck mode
# (ρ = exp(-T/τ) per pattern), or slower where the patterns say so (near the threshold the
# friction state z of a contact that barely slips relaxes slower than any stuck mode: two
# changes of the step are watched, or one with the contraction the neighbour's two showed):
# with the last change Δ of the step, what is left is e = Δ·ρ/(1 - ρ) (geometric series).
# Profile of one SPA35XS map point (a row of 40-100 voltages, loaded 2-core machine): brute
# force 7-8 patterns from rest at 1-3 kHz; continuation with scaled starts 5.4 patterns at
# 3 kHz, with extrapolated ones 3-4 (2.6 at 300 Hz, 4.3 at 2.8 kHz where the neighbour's
# contraction lets one change of the step do); the set-up left, one compile_motor of a
# pattern per voltage, is about as long as the patterns. Nearly all of it depends on the
# voltage (the slew windows and the step they bound, the pivot crossings, the grid, voltage
# table and discretisations); what does not is shared: the amplifier check's peak slope per
# shape, the linear part and its stuck poles per motor (compile.stuck_poles), the stuck decay
# per column. Over a 100 x 100 map its compile_motor came down from 2.0 to 1.3 ms a point
# (CPU time on the loaded 2-core machine; the slew-window ends by regula falsi, one period of
# pivot samples, one batched exponential, the stuck poles kept), the patterns ≈ 1.2-1.5 ms
# (2-2.8 of them; 6000-14000 steps each at 100 Hz, 500-1100 at 3 kHz).
CONTINUATION_TOLERANCE = 1e-4  # e (and |Δ|/10) per step, relative to the step (or its floor)
STEP_FLOOR = 1e-3  # a step counts at least this fraction of the actuator's stroke at the voltage
MAX_CONTINUATION = 60  # patterns a point may take before it is reported not steady
MEASURE_UNSTEADY = 3  # patterns averaged where the step never settles (a period-2 orbit, chaos)


def _stuck_decay(motor: Motor) -> float:
    """ρ: the factor per pattern by which the slowest stuck mode decays (0 without one)."""
    poles = stuck_poles(motor)
    decaying = -poles.real[poles.real < 0]
    return math.exp(-decaying.min() * motor.drive.period) if decaying.size else 0.0


def scaled_start(state: RunState, rest: np.ndarray, ratio: float, law_ids) -> RunState:
    """``state`` with its deviation from ``rest`` (the linear state at rest), its friction forces
    and states z multiplied by ``ratio`` (a neighbour's orbit carried to a voltage ``ratio``
    times its own: exact for the linear part while stuck); a normal contact's force is kept."""
    x = rest + (np.asarray(state.state, dtype=float) - rest) * ratio
    forces = np.array(state.contacts[0], dtype=float)
    friction = np.array([law not in (NORMAL_CONTACT, END_STOP) for law in law_ids])
    forces[:, friction] *= ratio
    return RunState(0.0, x, (forces, np.array(state.contacts[1])), state.voltage * ratio,
                    state.state_names)


def extrapolated_start(older: RunState, newer: RunState, weight: float) -> RunState:
    """The orbit's start at the next voltage from those at the two before it, linear in the
    voltage: ``newer + weight·(newer - older)``, ``weight`` = ΔV_next/ΔV_last (exact where the
    orbit is affine in the voltage, as the step is above the threshold, Fig.2.10)."""
    def line(a, b):
        return np.asarray(b, dtype=float) + weight * (np.asarray(b, dtype=float)
                                                      - np.asarray(a, dtype=float))

    return RunState(0.0, line(older.state, newer.state),
                    (line(older.contacts[0], newer.contacts[0]), np.array(newer.contacts[1])),
                    float(line(older.voltage, newer.voltage)), newer.state_names)


def _continue_point(motor: Motor, start: RunState | None, decay: float,
                    tolerance: float, prior: float | None = None) -> tuple:
    """Patterns from ``start`` (None: rest) until the step per pattern has converged:
    (SteadySpeed, the state at the end, the contraction per pattern seen). ``prior``: the
    contraction the neighbour showed (then one change of the step may do)."""
    from .batch import SteadySpeed

    compiled = compile_motor(motor, 1, None, start)
    template = compiled if start is not None else None
    moving = compiled.part.state_names.index("moving_displacement")
    actuator = motor.actuator
    floor = STEP_FLOOR * actuator.free_stroke * motor.drive.amplitude / actuator.max_voltage
    names = tuple(compiled.part.state_names)
    steps: list[float] = []
    state = start
    seen = None
    while True:
        # Its start and end only (a pattern from rest has more steps: the first slew's corner).
        x, _, _, (forces, stuck, x_end) = run_compiled(compiled, compiled.grid.step_set.size,
                                                       final_state=True)
        voltage = float(compiled.voltage[-1])
        state = RunState(0.0, x_end, (forces, stuck), voltage, names)
        steps.append(float(x[-1, moving] - x[0, moving]))
        if len(steps) >= 3 or (len(steps) == 2 and prior is not None):
            # Two changes: the contraction they show as well as ρ's (one: the neighbour's).
            change = abs(steps[-1] - steps[-2])
            rho = decay if prior is None else max(decay, prior)
            if len(steps) >= 3 and steps[-2] != steps[-3]:
                seen = change / abs(steps[-2] - steps[-3])
                rho = max(decay, seen)
            scale = tolerance * max(abs(steps[-1]), floor)
            left = change * rho / (1.0 - rho) if rho < 1.0 else math.inf
            # The change itself small too: near the threshold the deviation dies out slower
            # than the stuck modes (creep), whatever ρ says.
            if left <= scale and change <= 10.0 * scale:
                steady = SteadySpeed(steps[-1] / motor.drive.period, steps[-1], True,
                                     len(steps), "ok")
                return steady, state, (seen if len(steps) >= 3 else prior)
        if len(steps) >= MAX_CONTINUATION:
            mean = float(np.mean(steps[-MEASURE_UNSTEADY:]))
            unsteady = SteadySpeed(mean / motor.drive.period, mean, False, len(steps), "ok")
            return unsteady, state, None
        # The next pattern starts on the drive's periodic voltage: one compiled pattern serves
        # every pattern from there (streaming.continued).
        if template is None or template.start.voltage != voltage:
            template = compile_motor(motor, 1, None, state)
        compiled = continued(template, state)


def steady_continuation(motors: list[Motor], tolerance: float = CONTINUATION_TOLERANCE) -> list:
    """Steady speed of each motor (:class:`stickslip.experiments.batch.SteadySpeed`), each
    run on from the previous motors' periodic states carried to its voltage (see
    :data:`CONTINUATION_TOLERANCE`; ``SteadySpeed.periods``: the patterns it took): give the
    motors in the order of a walk along the voltages of one frequency and direction (a speed
    map's column); a motor of another frequency, direction or motor starts from rest. A motor
    the kernel fails on is run by brute force."""
    from .batch import SteadySpeed, steady_speeds
    from ..compile import linear_part
    from ..errors import AmplifierLimitError, StickslipError

    if not isinstance(tolerance, (int, float)) or not 0 < tolerance < 0.1:
        raise ConfigError(f"tolerance must be in (0, 0.1), got {tolerance!r}")
    results: list = [None] * len(motors)
    walked: list = []  # (motor, its orbit's start) of the points of this row so far
    contraction = None  # what the last point's step showed per pattern
    last, decay = None, 0.0  # the motor before and its stuck decay (the same along a column)
    with one_blas_thread():
        for index, motor in enumerate(motors):
            same = last is not None and _same_column(last, motor)
            if not same:
                walked = []
                decay = _stuck_decay(motor)
            last = motor
            start = None
            if len(walked) >= 2 and walked[-2][0].drive.amplitude != walked[-1][0].drive.amplitude:
                # two neighbours: the orbit's start extrapolated linearly in the voltage
                (a, older), (b, newer) = walked[-2:]
                weight = ((motor.drive.amplitude - b.drive.amplitude)
                          / (b.drive.amplitude - a.drive.amplitude))
                start = extrapolated_start(older, newer, weight)
            elif walked:  # one: its start scaled to this voltage
                part = linear_part(motor)
                ratio = motor.drive.amplitude / walked[-1][0].drive.amplitude
                start = scaled_start(walked[-1][1], part.initial_state, ratio, part.law_ids)
            try:
                result, end, seen = _continue_point(motor, start, decay, tolerance,
                                                    contraction if walked else None)
            except AmplifierLimitError:
                results[index] = SteadySpeed(math.nan, math.nan, False, 0, "amplifier")
                walked = []
                continue
            except StickslipError:
                walked = []
                continue
            results[index] = result
            walked = walked[-1:] + [(motor, end)] if result.steady else []
            contraction = seen
    rest = [i for i, r in enumerate(results) if r is None]
    for i, result in zip(rest, steady_speeds([motors[i] for i in rest]) if rest else []):
        results[i] = result
    return results


def _same_column(a: Motor, b: Motor) -> bool:
    """Whether ``b`` is ``a`` at another drive amplitude only (a neighbour on a map column)."""
    if a.drive.amplitude <= 0 or b.drive.amplitude <= 0:
        return False
    first, second = a.drive.to_dict(), b.drive.to_dict()
    first.pop("amplitude"), second.pop("amplitude")
    try:
        return first == second and a.replace(drive=b.drive) == b
    except (TypeError, ValueError):  # a structure holding arrays compares no truth value
        return False
