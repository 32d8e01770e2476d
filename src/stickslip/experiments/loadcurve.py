"""Load and power curves of a motor, and its load capacity in the three force modes (§2.2.4).

Hanging mode (Fig.2.13 a, Fig.6.12; Hunstig et al. 2014): the moving mass starts from rest at the
free end of a soft spring and runs into it until it stalls. The speed of each period (from the
moving-mass position at the period boundaries) against the period-mean spring force k·|x| is the
load curve (Fig.2.15, Fig.6.13): the no-load speed at zero force (the free run's, as the bench
reads it before the moving mass meets the spring), the blocked force where the speed reaches
zero, and the mechanical power P = F·v in between. The result does not depend on
the spring as long as it is soft: k times the travel of the moving mass within one period must be
small against the thrust (:func:`default_spring_stiffness`, :func:`spring_independence`).

Carrying (Fig.2.13 b: a constant force, or a payload's weight at a mounting angle) and kicking
(Fig.2.13 c: dry guidance friction) give each a largest load the motor still moves:
:func:`load_capacity`.

``direction`` +1 selects the motor's drive as given, -1 its reverse (``signal.reversed()``).
Forces and speeds are magnitudes along the way that drive travels (``LoadCurve.direction``, +1
or -1 on the axis); ``thrust`` and ``velocity`` are the signed values on the axis.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import metrics
from ..compile import automatic_step, input_corners, linear_part, time_grid
from ..errors import ConfigError, SimulationError, unknown_name
from ..motor import STANDARD_GRAVITY, Load, Motor
from ..simulate import DEFAULT_PERIODS, simulate

# Default spring: k times the travel within one period is this share of μs·F_N.
STEP_FORCE_SHARE = 0.005
PILOT_STEP_SHARE = 0.05  # the same for the stiffer spring of the run-length estimate
PILOT_MARGIN = 1.3  # on the blocked force that stiffer spring gives (it stalls early)
STALL_SPEED_SHARE = 0.02  # a run lasts until the speed has fallen to this share of v0
LOW_FORCE_SHARE = 0.15  # the curve needs two periods below this share of the blocked force
BLOCKED_FIT_SHARE = 0.2  # points below this share of the no-load speed fit the blocked force
SAMPLES_PER_PERIOD = 64  # stored samples per drive period on long runs
CAPACITY_POINTS = 9  # loads of the coarse capacity sweep
CAPACITY_ITERATIONS = 8  # bisection halvings of the bracket it finds
MOVING_SHARE = 1e-3  # a loaded motor moves when faster than this share of its unloaded speed
LOAD_MODES = ("carrying", "gravity", "kicking")


@dataclass(frozen=True)
class LoadCurve:
    """Load curve of one drive (magnitudes, SI): force [N], speed [m/s], power [W].

    ``direction`` is the way the moving mass travels on the axis (+1 or -1).
    """

    direction: int
    force: np.ndarray
    speed: np.ndarray
    power: np.ndarray
    no_load_speed: float
    blocked_force: float
    max_power: float
    spring_stiffness: float
    periods: int = 0  # drive periods simulated against the spring

    @property
    def thrust(self) -> np.ndarray:
        """Signed force the motor exerts on its load along the axis [N]."""
        return self.direction * self.force

    @property
    def velocity(self) -> np.ndarray:
        """Signed velocity of the moving mass along the axis [m/s]."""
        return self.direction * self.speed

    @property
    def max_power_force(self) -> float:
        """Force at the maximum of the power curve [N]."""
        return float(self.force[np.argmax(self.power)])

    def to_dict(self) -> dict:
        """Plain JSON content of the load curve (SI)."""
        return {
            "direction": self.direction,
            "no_load_speed": self.no_load_speed,
            "blocked_force": self.blocked_force,
            "max_power": self.max_power,
            "max_power_force": self.max_power_force,
            "spring_stiffness": self.spring_stiffness,
            "periods": self.periods,
            "signed_no_load_speed": self.direction * self.no_load_speed,
            "signed_blocked_force": self.direction * self.blocked_force,
            "force": self.force,
            "speed": self.speed,
            "power": self.power,
        }


def directed(motor: Motor, direction: int) -> Motor:
    """The motor with its drive as given (``direction`` +1) or reversed (-1)."""
    if direction not in (1, -1):
        raise ConfigError(f"direction: must be +1 or -1, got {direction!r}")
    return motor if direction == 1 else motor.with_drive(motor.drive.reversed())


def with_load(motor: Motor, **slider_changes) -> Motor:
    """A copy of ``motor`` with slider fields replaced (``load=``, ``mass=``, ...)."""
    return motor.replace(slider=dataclasses.replace(motor.slider, **slider_changes))


def blocked_force_bound(motor: Motor) -> float:
    """Upper bound of any thrust: the static friction μs·F_N of the drive contact [N]."""
    return motor.contact.friction.static_coefficient * motor.contact.normal_force


def stroke(motor: Motor) -> float:
    """Quasi-static stroke of the actuator at the drive amplitude [m] (Eq.1.6)."""
    return motor.actuator.free_stroke * motor.drive.amplitude / motor.actuator.max_voltage


def output_stride(motor: Motor, samples_per_period: int = SAMPLES_PER_PERIOD) -> int:
    """``output_every`` keeping at least ``samples_per_period`` samples per period, with every
    period boundary a stored sample (so the step sizes need no interpolation)."""
    part = linear_part(motor)
    grid = time_grid(motor.drive, 1, automatic_step(motor, part), input_corners(motor))
    steps = grid.steps_per_period
    return max(d for d in range(1, steps + 1)
               if steps % d == 0 and steps // d >= min(samples_per_period, steps))


@dataclass(frozen=True)
class Unloaded:
    """The plain no-load run of a drive: which way it travels, how fast, after which period."""

    motor: Motor  # with the drive chosen
    travel: int  # +1 or -1 along the axis
    speed: float  # [m/s], magnitude
    transient: int  # first steady period

    @property
    def excursion(self) -> float:
        """Travel of the moving mass within one period [m]: the larger of the no-load step and
        the actuator's stroke."""
        return max(self.speed * self.motor.drive.period, stroke(self.motor))


def unloaded_run(motor: Motor, direction: int) -> Unloaded:
    """Simulate the drive chosen by ``direction`` without load (DEFAULT_PERIODS from rest)."""
    driven = directed(motor, direction)
    dataset = simulate(driven, DEFAULT_PERIODS).dataset
    velocity = metrics.mean_speed(dataset)
    if abs(velocity) * driven.drive.period <= MOVING_SHARE * stroke(driven):
        raise SimulationError(f"{motor.name}: the drive {direction:+d} does not move the motor "
                              f"at no load (mean speed {velocity:.3g} m/s)")
    start = metrics.steady_state_start(metrics.step_sizes(dataset))
    return Unloaded(driven, int(np.sign(velocity)), abs(velocity),
                    DEFAULT_PERIODS // 4 if start is None else start)


def default_spring_stiffness(unloaded: Unloaded) -> float:
    """A spring soft enough for the load curve not to depend on it [N/m].

    Within a period the spring force swings by k times the excursion of the moving mass, and
    the speed answers to that swing, not only to its mean: keep k·excursion a small share
    (STEP_FORCE_SHARE) of the thrust bound μs·F_N.
    """
    return STEP_FORCE_SHARE * blocked_force_bound(unloaded.motor) / unloaded.excursion


def periods_to_stall(unloaded: Unloaded, blocked_force: float, stiffness: float) -> int:
    """Periods for the speed to fall to STALL_SPEED_SHARE of the no-load speed on a linear load
    curve, where the position approaches F_b/k as exp(-t/τ) with τ = F_b/(k·v0)."""
    time_constant = blocked_force / (stiffness * unloaded.speed)
    return unloaded.transient + math.ceil(
        math.log(1 / STALL_SPEED_SHARE) * time_constant / unloaded.motor.drive.period)


def load_curve(motor: Motor, direction: int = 1, spring_stiffness: float | None = None,
               periods: int | None = None) -> LoadCurve:
    """Load and power curve of the drive as given (``direction`` +1) or reversed (-1), by the
    hanging-mode spring test (Fig.6.12); the spring replaces any load of the slider.

    ``spring_stiffness`` [N/m] None: :func:`default_spring_stiffness`. ``periods`` None: long
    enough to stall, from the no-load speed and the blocked force that a run against a stiffer
    spring estimates (:func:`expected_blocked_force`).
    """
    unloaded = unloaded_run(motor, direction)
    k = default_spring_stiffness(unloaded) if spring_stiffness is None else spring_stiffness
    if not k > 0:
        raise ConfigError(f"spring stiffness: must be > 0, got {k:g}")
    if periods is None:
        periods = periods_to_stall(unloaded, expected_blocked_force(unloaded, k), k)
    if periods <= unloaded.transient + 1:
        raise ConfigError(f"periods: must be > {unloaded.transient + 1}, got {periods}")
    force, speed = spring_run(unloaded, k, periods)
    blocked = blocked_force(unloaded, force, speed, k)
    return _curve(unloaded, force, speed, blocked, k, periods)


def expected_blocked_force(unloaded: Unloaded, stiffness: float) -> float:
    """Blocked force to size a run against ``stiffness`` [N]: PILOT_MARGIN times that of a short
    run against a spring stiff enough that μs·F_N bounds its length, capped at μs·F_N.

    The stiffer spring stalls the motor early (by k times the excursion within a period),
    which the margin covers.
    """
    bound = blocked_force_bound(unloaded.motor)
    pilot = PILOT_STEP_SHARE * bound / unloaded.excursion
    if stiffness >= pilot:
        return bound
    force, speed = spring_run(unloaded, pilot, periods_to_stall(unloaded, bound, pilot))
    estimate = PILOT_MARGIN * blocked_force(unloaded, force, speed, pilot)
    # A pilot that found no positive blocked force (a slow, erratic motor) sizes by the bound.
    return min(bound, estimate) if estimate > 0 else bound


def spring_run(unloaded: Unloaded, stiffness: float, periods: int
               ) -> tuple[np.ndarray, np.ndarray]:
    """(force [N], speed [m/s]) of each period after the transient, the moving mass running
    from rest into a spring whose free end is the start position (Fig.6.12)."""
    spring = with_load(unloaded.motor, load=Load("spring", stiffness=stiffness, position=0.0))
    dataset = simulate(spring, periods, output_every=output_stride(spring)).dataset
    travel = unloaded.travel
    speed = travel * np.diff(metrics.period_samples(dataset)) / spring.drive.period
    # The period-mean spring force (what a load cell reads): at the period boundaries the
    # moving mass rests behind its excursion within the period.
    force = stiffness * travel * period_means(dataset["moving_displacement"].values, periods)
    return force[unloaded.transient:], speed[unloaded.transient:]


def period_means(samples: np.ndarray, periods: int) -> np.ndarray:
    """Time average over each period of a series stored with the period boundaries as samples
    (as :func:`output_stride` gives), by the trapezoidal rule."""
    per_period = (samples.size - 1) // periods
    inner = samples[:-1].reshape(periods, per_period)
    ends = np.append(inner[1:, 0], samples[-1])
    return (inner.sum(axis=1) - 0.5 * inner[:, 0] + 0.5 * ends) / per_period


def blocked_force(unloaded: Unloaded, force: np.ndarray, speed: np.ndarray,
                  stiffness: float) -> float:
    """Force at zero speed [N]: line through the periods slower than BLOCKED_FIT_SHARE of the
    no-load speed (the run must have got there)."""
    slow = BLOCKED_FIT_SHARE * unloaded.speed
    tail = speed <= slow
    if speed[-1] > slow or np.count_nonzero(tail) < 2:
        raise SimulationError(
            f"{unloaded.motor.name}: the moving mass did not stall against the "
            f"{stiffness:.3g} N/m spring in {speed.size} periods (last speed "
            f"{speed[-1]:.3g} m/s); give more periods")
    return _intercept(speed[tail], force[tail])


def _curve(unloaded: Unloaded, force, speed, blocked, k, periods) -> LoadCurve:
    """The periods from the spring's first push to the stall, closed by the no-load and blocked
    end points (a drive that starts with a jump ahead, as the reversed x², ends its transient
    on the far side of the spring's free end, where the spring pulls)."""
    stalled = np.nonzero(speed <= STALL_SPEED_SHARE * unloaded.speed)[0]
    end = stalled[0] if stalled.size else speed.size
    start = int(np.argmax(force[:end] > 0))
    force, speed = force[start:end], speed[start:end]
    if np.count_nonzero(force <= LOW_FORCE_SHARE * blocked) < 2:
        raise SimulationError(
            f"{unloaded.motor.name}: the {k:.3g} N/m spring is too stiff to resolve the load "
            f"curve near zero force; give a softer spring")
    # The no-load speed is the free run's, as the bench reads it "as long as the moving mass is
    # not in contact with spring" (Fig.6.12). A line through the first loaded periods would
    # extrapolate a curve that bends at small loads: QST-2f on SPA-noise runs at 1.11 mm/s
    # free and at 0.85 mm/s from 5 % of its blocked force on, a line through 0-15 % gave 0.91.
    no_load = unloaded.speed
    force = np.concatenate([[0.0], force, [blocked]])
    speed = np.concatenate([[no_load], speed, [0.0]])
    power = force * speed  # P = F·v (Fig.2.15, red)
    return LoadCurve(unloaded.travel, force, speed, power, no_load, blocked, float(power.max()),
                     float(k), int(periods))


def _intercept(x, y) -> float:
    """y at x = 0 of the least-squares line through (x, y)."""
    return float(np.polyfit(x, y, 1)[1])


def load_curves(motor: Motor, **options) -> dict[int, LoadCurve]:
    """Load curves of the drive as given (key +1) and reversed (key -1); options as
    :func:`load_curve`."""
    return {direction: load_curve(motor, direction, **options) for direction in (1, -1)}


def spring_independence(motor: Motor, stiffnesses, direction: int = 1) -> dict:
    """Blocked force and no-load speed against the spring stiffness (Hunstig et al. 2014).

    Returns arrays ``spring_stiffness``, ``blocked_force``, ``no_load_speed`` and their relative
    spreads (max - min) / mean.
    """
    curves = [load_curve(motor, direction, spring_stiffness=k) for k in stiffnesses]
    blocked = np.array([c.blocked_force for c in curves])
    no_load = np.array([c.no_load_speed for c in curves])
    return {
        "spring_stiffness": np.asarray(stiffnesses, dtype=float),
        "blocked_force": blocked,
        "no_load_speed": no_load,
        "blocked_force_spread": float(np.ptp(blocked) / np.mean(blocked)),
        "no_load_speed_spread": float(np.ptp(no_load) / np.mean(no_load)),
    }


def load_capacity(motor: Motor, mode: str = "carrying", direction: int = 1, loads=None,
                  angle: float = math.pi / 2, periods: int = DEFAULT_PERIODS) -> dict:
    """Largest load the drive as given (``direction`` +1) or reversed (-1) still moves against
    (Fig.2.13 b, c); the load opposes the way that drive travels at no load.

    * ``carrying``: a constant force [N];
    * ``gravity``: a payload [kg] riding on the moving mass (its inertia and weight), the motor
      mounted at ``angle`` from horizontal (π/2: lifting vertically);
    * ``kicking``: dry guidance friction [N] (``Slider.guidance_friction``).

    The motor moves when its mean speed exceeds MOVING_SHARE of the no-load speed. ``loads``
    None: CAPACITY_POINTS from 0 to the load whose force is μs·F_N; the capacity is then found
    by bisection between the last load moved and the first one not. Returns ``loads``,
    ``speeds`` (along the travel ``direction``), ``capacity`` (N or kg, see ``unit``) and
    ``capacity_force``, the force against the motion at the capacity [N] (for ``gravity`` the
    weight of moving mass and payload along the axis).
    """
    if mode not in LOAD_MODES:
        raise unknown_name("load mode", mode, LOAD_MODES)
    along = math.sin(angle)
    if mode == "gravity" and not along > 0:
        raise ConfigError(f"angle: sin(angle) must be > 0 for the weight to load the motor, "
                          f"got {along:g}")
    unloaded = unloaded_run(motor, direction)
    travel, slider_mass = unloaded.travel, motor.slider.mass

    def loaded(load: float) -> Motor:
        if mode == "carrying":
            return with_load(unloaded.motor, load=Load("constant", force=-travel * load))
        if mode == "gravity":
            return with_load(unloaded.motor, mass=slider_mass + load,
                             load=Load("gravity", angle=travel * angle))
        return with_load(unloaded.motor, guidance_friction=load)

    def speed(load: float) -> float:
        return travel * metrics.mean_speed(simulate(loaded(load), periods).dataset)

    if loads is None:
        bound = blocked_force_bound(motor)
        top = bound / (STANDARD_GRAVITY * along) if mode == "gravity" else bound
        loads = np.linspace(0.0, top, CAPACITY_POINTS)
    loads = np.asarray(loads, dtype=float)
    if loads.ndim != 1 or loads.size < 2 or np.any(np.diff(loads) <= 0) or loads[0] < 0:
        raise ConfigError("loads: give at least two increasing values >= 0")
    speeds = np.array([speed(load) for load in loads])
    threshold = MOVING_SHARE * unloaded.speed
    moves = speeds > threshold
    if moves.all():
        capacity = float(loads[-1])
    elif not moves[0]:
        capacity = 0.0
    else:
        first_stuck = int(np.argmax(~moves))
        low, high = loads[first_stuck - 1], loads[first_stuck]
        for _ in range(CAPACITY_ITERATIONS):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if speed(middle) > threshold else (low, middle)
        capacity = float(low)
    force = (slider_mass + capacity) * STANDARD_GRAVITY * along if mode == "gravity" else capacity
    return {"mode": mode, "direction": travel, "unit": "kg" if mode == "gravity" else "N",
            "loads": loads, "speeds": speeds, "capacity": capacity, "capacity_force": force}


def plot_load_curves(curves: dict, path=None, coordinate=None):
    """Load (black) and power (red) curves of both directions, Fig.2.15 look: thrust and speed
    signed along the axis, so the backward curve lies in the third quadrant. ``coordinate``
    (:func:`stickslip.mechanisms.coordinate_of` the motor): a mechanism's own force and speed
    (N·m and mrad/s of a rotary body, the output side after a gear); None: N and mm/s."""
    from ..mechanisms import LINEAR
    from ..plotting import _pyplot, finish

    coordinate = LINEAR if coordinate is None else coordinate
    plt = _pyplot()
    figure, speed_axis = plt.subplots(figsize=(7, 4.5))
    power_axis = speed_axis.twinx()
    for direction, curve in sorted(curves.items(), reverse=True):
        style = "-" if direction > 0 else "--"
        label = "forward" if direction > 0 else "backward"
        thrust = curve.thrust * coordinate.force_factor
        speed_axis.plot(thrust, curve.velocity * coordinate.speed_factor, style, color="black",
                        label=f"speed, {label}")
        power_axis.plot(thrust, curve.power * 1e3, style, color="tab:red",
                        label=f"power, {label}")
    speed_axis.axhline(0.0, color="0.6", linewidth=0.8)
    speed_axis.axvline(0.0, color="0.6", linewidth=0.8)
    speed_axis.set_xlabel(coordinate.force_label())
    speed_axis.set_ylabel(coordinate.speed_label())
    power_axis.set_ylabel("mechanical power [mW]", color="tab:red")
    power_axis.tick_params(axis="y", colors="tab:red")
    speed_axis.grid(alpha=0.3)
    lines = speed_axis.get_legend_handles_labels()
    more = power_axis.get_legend_handles_labels()
    speed_axis.legend(lines[0] + more[0], lines[1] + more[1], loc="upper left", fontsize=8)
    stiffness = next(iter(curves.values())).spring_stiffness
    speed_axis.set_title(f"load and power curves against a {stiffness:.3g} N/m spring")
    return finish(figure, path)
