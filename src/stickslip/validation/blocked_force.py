"""The hanging-mode blocked force against a closed form (experiments/coulomb_drive.py).

The SPA-noise motor and SPA-tribometer (its x² with a dead time) reduced to a kinematic drive
(rigid casing, an actuator 1000 times stiffer and critically damped, Coulomb friction with Table
5.1's coefficients, no guidance drag): their load curves (experiments/loadcurve.py, the Fig.6.12
spring test) must meet the exact Coulomb solution of the same x² drive with the same slew-limited
drop. The closed form itself is held against its own limits: an instant drop stalls at
μs·F_N − 2mS/T² (the rise's inertia), and its no-load step is S + v1²/(2(μd·F_N/m + 2S/T²))
with v1 = 2S/T.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache

from ..config import load_preset
from ..experiments import coulomb_drive
from ..experiments.loadcurve import load_curve, spring_independence
from ..friction import FrictionLaw
from ..identify.paths import with_values
from ..signals import make_signal
from . import check

STIFFER = 1000.0  # actuator stiffness factor of the kinematic reduction
RIGID_TOLERANCE = 0.03  # the reduction's residual compliance: 17 % at x10, 3.8 % x100, 1.3 % x1000


def spa_noise_x2():
    """SPA-noise driven by x² at 800 Hz, 150 V (Fig.6.9, Fig.6.13)."""
    return load_preset("SPA-noise").with_drive(
        make_signal("x2", frequency=800.0, amplitude=150.0))


def kinematic_motor(motor, stiffer: float = STIFFER):
    """``motor`` (a lumped chain) with a rigid casing, its actuator ``stiffer`` times stiffer and critically
    damped on the oscillating mass, Coulomb friction of the same coefficients, no guidance drag:
    the surface follows the free stroke, as :mod:`..experiments.coulomb_drive` assumes."""
    friction = motor.contact.friction
    coulomb = FrictionLaw.create("coulomb", static_coefficient=friction.static_coefficient,
                                 dynamic_coefficient=friction.dynamic_coefficient)
    motor = motor.replace(
        contact=dataclasses.replace(motor.contact, friction=coulomb),
        structure=dataclasses.replace(motor.structure, ground_stiffness=math.inf,
                                      casing_mass=0.0))
    stiffness = stiffer * motor.actuator.stiffness
    values = {"actuator.stiffness": stiffness,
              "actuator.damping": 2 * math.sqrt(stiffness * motor.structure.oscillating_mass)}
    if motor.slider.guidance_damping:  # (a mechanism's slider is set through its mechanism)
        values["slider.guidance_damping"] = 0.0
    return with_values(motor, values)


@cache
def _kinematic_curve():
    return load_curve(kinematic_motor(spa_noise_x2()), 1)


# The closed form's drive: the preset's stroke, period, slewed drop, mass, preload, μs, μd.
DRIVE = coulomb_drive.kinematic_drive(spa_noise_x2())
INSTANT = dataclasses.replace(DRIVE, drop_time=0.0)


@check("blocked-force-coulomb-instant-drop",
       quantity="kinematic x² drive, instant drop: blocked force (SPA-noise m, F_N, S, μ)",
       source="closed form μs·F_N − 2mS/T² (the mass sticks through the rise until the load "
              "and the rise's inertia reach μs·F_N)",
       reference=INSTANT.static_bound - 2 * INSTANT.mass * INSTANT.stroke / INSTANT.period**2,
       unit="N", rel_tol=1e-6)
def _():
    return coulomb_drive.blocked_force(INSTANT)


def _instant_no_load(d):
    v1, a_rise = 2 * d.stroke / d.period, 2 * d.stroke / d.period**2
    slide = d.dynamic_coefficient * d.normal_force / d.mass
    return (d.stroke + v1**2 / (2 * (slide + a_rise))) / d.period


@check("blocked-force-coulomb-instant-drop-speed",
       quantity="kinematic x² drive, instant drop: no-load speed",
       source="closed form (S + v1²/(2(μd·F_N/m + 2S/T²)))/T, v1 = 2S/T",
       reference=_instant_no_load(INSTANT),
       unit="mm/s", rel_tol=1e-9)
def _():
    return coulomb_drive.no_load_speed(INSTANT)


@check("blocked-force-rigid-limit-x2",
       quantity="SPA-noise reduced to a kinematic drive (Coulomb, rigid casing, actuator x1000): "
                f"load-curve blocked force, x² 800 Hz 150 V, {DRIVE.drop_time * 1e6:.0f} µs "
                "slewed drop",
       source="closed form of experiments/coulomb_drive.py (exact Coulomb stick-slip of the "
              "same drive)",
       reference=coulomb_drive.blocked_force(DRIVE),
       unit="N", rel_tol=RIGID_TOLERANCE)
def _():
    return _kinematic_curve().blocked_force


@check("blocked-force-rigid-limit-x2-speed",
       quantity="SPA-noise reduced to a kinematic drive: load-curve no-load speed, x² 800 Hz",
       source="closed form of experiments/coulomb_drive.py",
       reference=coulomb_drive.no_load_speed(DRIVE),
       unit="mm/s", rel_tol=RIGID_TOLERANCE)
def _():
    return _kinematic_curve().no_load_speed


@cache
def _fast_amplifier():
    """The kinematic reduction with a 1.1 A amplifier: a 41 µs drop; it stalls at 2.66 N, just
    below μd·F_N = 2.85 N (above it, any slip back behind the surface runs away under the load:
    the model's reduction, whose stiff actuator still rings after the ramp, then stalls near
    μd·F_N where the closed form's exact kinematics reach μs·F_N − 2mS/T²)."""
    return with_values(kinematic_motor(spa_noise_x2()), {"amplifier.current_limit": 1.1})


@check("blocked-force-rigid-limit-x2-fast-drop",
       quantity="SPA-noise kinematic reduction with a 1.1 A amplifier (41 µs drop): load-curve "
                "blocked force, x² 800 Hz 150 V",
       source="closed form of experiments/coulomb_drive.py",
       reference=coulomb_drive.blocked_force(coulomb_drive.kinematic_drive(_fast_amplifier())),
       unit="N", rel_tol=RIGID_TOLERANCE)
def _():
    return load_curve(_fast_amplifier(), 1).blocked_force


REVERSE_FACTOR = 1.15  # a preload 15 % higher while the mass slides behind the surface


@cache
def _reverse_preload():
    motor = spa_noise_x2()
    contact = dataclasses.replace(motor.contact,
                                  reverse_normal_force=REVERSE_FACTOR * motor.contact.normal_force)
    return kinematic_motor(motor.replace(contact=contact))


@check("blocked-force-rigid-limit-x2-reverse-preload",
       quantity="SPA-noise kinematic reduction with a direction-dependent preload (x1.15 "
                "sliding behind): load-curve blocked force, x² 800 Hz 150 V",
       source="closed form of experiments/coulomb_drive.py (the slip back after the drop "
              "decides the stall: +15 % preload there, +15 % force)",
       reference=coulomb_drive.blocked_force(coulomb_drive.kinematic_drive(_reverse_preload())),
       unit="N", rel_tol=RIGID_TOLERANCE)
def _():
    return load_curve(_reverse_preload(), 1).blocked_force


@cache
def _tribometer():
    return load_preset("SPA-tribometer")


@check("blocked-force-rigid-limit-tribometer",
       quantity="SPA-tribometer reduced to a kinematic drive: load-curve blocked force, its x² "
                "with dead time (Eq.6.7), 180 µs slewed drop, 36 g moving mass",
       source="closed form of experiments/coulomb_drive.py (drop, rest at 0 V, parabola)",
       reference=coulomb_drive.blocked_force(coulomb_drive.kinematic_drive(_tribometer())),
       unit="N", rel_tol=RIGID_TOLERANCE)
def _():
    return load_curve(kinematic_motor(_tribometer()), 1).blocked_force


@check("blocked-force-spa-noise-spring-independence",
       quantity="SPA-noise blocked force, spread over its default spring x0.1, x0.3, x1 "
                "(x² 800 Hz 150 V): the default spring within the soft-spring limit",
       source="thesis §2.2.4 (hanging mode independent of a spring as long as it is "
              "sufficiently low, Hunstig et al. 2014)",
       reference=0.0, unit="", abs_tol=0.05, quick=False)
def _():
    # A spring stiffer than the default stalls the motor early (1.139 N at x3 against 1.198 N
    # at the default and 1.225 N at x0.1): "sufficiently low" is the softer side.
    stiffness = load_curve(spa_noise_x2(), 1).spring_stiffness
    study = spring_independence(spa_noise_x2(), [0.1 * stiffness, 0.3 * stiffness, stiffness])
    return study["blocked_force_spread"]
