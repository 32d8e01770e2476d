"""Blocked force of a kinematic x² drive under Coulomb friction, in closed form (§2.2.4).

The reference the load curves of :mod:`.loadcurve` are held against: the contact surface
follows the actuator's free stroke exactly (a rigid actuator on a rigid casing), x_s = S·V/ΔV,
with V(t) the x² pattern (Eq.6.5, with a dead time Eq.6.7) as a current-limited amplifier
applies it: a linear drop at I_lim/C from ΔV until it meets the command (the rising parabola
ΔV·(t/a)², or 0 V in a dead time), then the command. The moving mass m, pressed by F_N, meets
Coulomb friction (μs to stick, μd sliding, Eq.1.12) and a constant load F against its travel.
On each piece of the period the surface acceleration is constant (0 on the ramp and at rest,
2S/a² on the parabola of duration a), so in each friction state the relative velocity
v_r = v_m − v_s is linear in time and every switch (re-stick, break-away) is the root of a
linear equation: the periodic step is exact, and the blocked force is the load whose periodic
step is zero (bisection on [0, μs·F_N]).

At stall the period-mean friction equals the load (momentum over a periodic orbit), so a drive
whose moving mass slides ahead of the surface during the drop (friction −μd·F_N) and behind it
after (+μd·F_N) stalls below μd·F_N; the ratio of :func:`blocked_force` to μs·F_N tells how far
the drop's duration and the slip back after it keep the blocked force from the static bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError
from ..motor import Motor
from ..piezo import slew_windows
from ..signals import ParabolicSignal

STALL_ITERATIONS = 60  # bisection halvings of [0, μs·F_N]
PERIODIC_PERIODS = 200  # most periods to reach the periodic state (a re-stick ends it in one)
PERIODIC_TOLERANCE = 1e-12  # change of the step per period, share of S, that counts as periodic
# A drop shorter than this share of the period is an instant one: the ramp's slope S/t_d would
# overflow, and what the mass slides in it is of order S·t_d/T.
INSTANT_DROP_SHARE = 1e-9


@dataclass(frozen=True)
class KinematicDrive:
    """A rigid x² drive and its moving mass (SI): ``stroke`` S [m], ``period`` T [s],
    ``drop_time`` [s] (0: an instant drop), ``mass`` [kg], ``normal_force`` [N], the Coulomb
    coefficients, a ``dead_time`` at 0 V after each parabola [s] (Eq.6.7) and the
    ``reverse_normal_force`` [N] while the mass slides behind the surface (None: F_N; the
    direction-dependent preload of §2.2.3.3, ``Contact.reverse_normal_force``)."""

    stroke: float
    period: float
    drop_time: float
    mass: float
    normal_force: float
    static_coefficient: float
    dynamic_coefficient: float
    dead_time: float = 0.0
    reverse_normal_force: float | None = None

    def __post_init__(self):
        reverse = self.reverse_normal_force
        if reverse is not None and not (reverse > 0 and math.isfinite(reverse)):
            raise ConfigError(f"reverse_normal_force: must be finite and > 0, got "
                              f"{self.reverse_normal_force!r}")
        for name in ("stroke", "period", "mass", "normal_force", "static_coefficient",
                     "dynamic_coefficient"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ConfigError(f"{name}: must be finite and > 0, got {value!r}")
        if not 0 <= self.dead_time < self.period:
            raise ConfigError(f"dead_time: must be in [0, period), got {self.dead_time!r}")
        # The ramp meets the parabola within the period, or 0 V within the dead time.
        longest, name = ((self.dead_time, "dead_time") if self.dead_time
                         else (self.period, "period"))
        if not 0 <= self.drop_time <= longest or self.drop_time == self.period:
            raise ConfigError(f"drop_time: must be in [0, {name}], got {self.drop_time!r}")
        if self.dynamic_coefficient > self.static_coefficient:
            raise ConfigError("dynamic_coefficient: must not exceed static_coefficient")

    @property
    def static_bound(self) -> float:
        """μs·F_N [N]."""
        return self.static_coefficient * self.normal_force

    def normal(self, sense: int) -> float:
        """Preload [N] while the mass slides ahead of the surface (``sense`` +1) or behind (-1),
        or would slide so when it breaks away."""
        if sense < 0 and self.reverse_normal_force is not None:
            return self.reverse_normal_force
        return self.normal_force

    @property
    def instant_drop(self) -> bool:
        """True when the drop counts as instant (INSTANT_DROP_SHARE)."""
        return self.drop_time <= INSTANT_DROP_SHARE * self.period

    @property
    def rise_time(self) -> float:
        """Duration of the parabola, the pattern 1/f [s]."""
        return self.period - self.dead_time

    def pieces(self) -> list[tuple[float, float, float]]:
        """(duration [s], surface velocity at its start [m/s], surface acceleration [m/s²]) of
        each piece of the period, which starts at the top of the drop: the ramp down (none for
        an instant drop), the dead time's rest at 0 V, the parabola x_s = S·(t/a)² over the
        pattern a."""
        S, a = self.stroke, self.rise_time
        t_d = 0.0 if self.instant_drop else self.drop_time
        if self.dead_time:  # the ramp reaches 0 V within the dead time
            pieces = [(t_d, -S / t_d, 0.0)] if t_d else []
            if self.dead_time > t_d:
                pieces.append((self.dead_time - t_d, 0.0, 0.0))
            return pieces + [(a, 0.0, 2 * S / a**2)]
        rise = (a - t_d, 2 * S * t_d / a**2, 2 * S / a**2)
        if t_d == 0:
            return [rise]
        # The ramp runs from S down to the parabola's S·(t_d/a)² in t_d.
        return [(t_d, S * ((t_d / a) ** 2 - 1) / t_d, 0.0), rise]


def kinematic_drive(motor: Motor) -> KinematicDrive:
    """The rigid-drive reduction of ``motor``: its x² drive (with or without dead time, as
    given), the stroke of the actuator at the drive amplitude (Eq.1.6), the amplifier's falling
    ramp (slew window at the drop), the moving mass, preload and the Coulomb coefficients of
    its friction law."""
    from .loadcurve import stroke

    drive = motor.drive
    if not isinstance(drive, ParabolicSignal) or drive.direction != 1:
        raise ConfigError(f"drive: the closed form is for the x² signal as given (direction "
                          f"+1); got {drive.name!r}")
    ramps = [w for w in slew_windows(drive, motor.amplifier, motor.actuator.capacitance)
             if w.sign < 0]
    drop_time = ramps[0].end - ramps[0].start if ramps else 0.0
    friction = motor.contact.friction
    return KinematicDrive(stroke(motor), drive.period, float(drop_time), motor.slider.mass,
                          motor.contact.normal_force, friction.static_coefficient,
                          friction.dynamic_coefficient, drive.dead_time,
                          motor.contact.reverse_normal_force)


def _slip_sign(required: float, drive: KinematicDrive) -> int:
    """0 if the friction force ``required`` to move with the surface (forward > 0) is within
    μs times the preload of the sense it would slide in, else that sense (+1: ahead)."""
    sense = 1 if required < 0 else -1
    if abs(required) <= drive.static_coefficient * drive.normal(sense):
        return 0
    return sense


def period_step(drive: KinematicDrive, load: float, velocity: float) -> tuple[float, float]:
    """One period from the top of the drop under ``load`` [N] against the travel: (step of the
    moving mass [m], its velocity at the end [m/s]) from its ``velocity`` [m/s] at the start.

    The surface velocity jumps where the pieces meet, the mass's does not: each piece starts
    with v_r = v_m − v_s; in it the relative acceleration is constant per friction state.
    """
    m, mu_d = drive.mass, drive.dynamic_coefficient
    step = drive.stroke if drive.instant_drop else 0.0  # an instant drop: x_s jumps by −S
    for duration, v_surface, a_surface in drive.pieces():
        relative, left = velocity - v_surface, duration
        while left > 0:
            if relative == 0.0:
                sign = _slip_sign(m * a_surface + load, drive)
                if sign == 0:  # sticks to the end of the piece
                    break
            else:
                sign = 1 if relative > 0 else -1
            a_relative = (-sign * mu_d * drive.normal(sign) - load) / m - a_surface  # Eq.1.12
            time_to_stick = -relative / a_relative if relative * a_relative < 0 else math.inf
            tau = min(left, time_to_stick)
            step += relative * tau + 0.5 * a_relative * tau**2
            relative = 0.0 if tau == time_to_stick else relative + a_relative * tau
            left -= tau
        velocity = v_surface + a_surface * duration + relative
    return step, velocity


def periodic_step(drive: KinematicDrive, load: float) -> float:
    """Step per period [m] of the periodic state under ``load`` [N], from the mass moving with
    the surface at the end of the rise (2S/a)."""
    velocity, previous = 2 * drive.stroke / drive.rise_time, math.nan
    for _ in range(PERIODIC_PERIODS):
        step, velocity = period_step(drive, load, velocity)
        if abs(step - previous) <= PERIODIC_TOLERANCE * drive.stroke:
            break
        previous = step
    return step


def no_load_speed(drive: KinematicDrive) -> float:
    """Periodic speed at zero load [m/s]."""
    return periodic_step(drive, 0.0) / drive.period


def blocked_force(drive: KinematicDrive) -> float:
    """Load [N] whose periodic step is zero, by bisection on [0, μs·F_N] (the larger preload
    of both senses)."""
    low, high = 0.0, drive.static_coefficient * max(drive.normal(1), drive.normal(-1))
    if periodic_step(drive, low) <= 0:
        return 0.0
    for _ in range(STALL_ITERATIONS):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if periodic_step(drive, middle) > 0 else (low, middle)
    return 0.5 * (low + high)
