"""Mechanical helpers of the tribometer design (§3.1.1.2): flexure hinge, springs, dovetail.

Circular-notch flexure hinge of thickness ``e`` at the neck, notch radius ``r``, width ``b``
(Henein, 2001; Fig.3.4 a), in a material of Young's modulus ``E`` and fatigue limit σ_lim:

* Eq.3.1: r/e > 5 (smooth notch, limited stress concentration);
* Eq.3.2: M_lim = b·e²·(σ_lim/S)/6 (safety factor S = 2);
* Eq.3.3: K_αM = 2·E·b·e^2.5/(9π·√r) [N·m/rad];
* Eq.3.4: α_lim = M_lim/K_αM = 3π·(σ_lim/S)·√r/(4·E·√e);
* Eq.3.5: K_T-C ≈ 0.353·E·b·√(e/r) [N/m].

Where the printed numbers of §3.1.1.2 do not follow from these equations and the printed inputs,
the equations are kept and the tests document each difference (``tests/test_design_mechanics``):
Eq.3.4's printed constant (5.9e-2 °) is 2.5× below 3π·(σ_lim/S)/(4E) of Ti-6Al-4V (0.147 °),
and Eq.3.5's 1.3e7 N/m is 10× below 0.353·E·b·√(e/r) with E = 110 GPa (the printed
E = 1.1e9 N/m² is a typo: it gives 1.2e6 N/m, below the APA60S it must exceed).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from ..motor import STANDARD_GRAVITY
from ..units import positive

NOTCH_RATIO_MIN = 5.0  # Eq.3.1
SAFETY_FACTOR = 2.0  # §3.1.1.2 ("a safety coefficient S of 2")
TI6AL4V_FATIGUE_LIMIT = 240e6  # [Pa] §3.1.1.2 (Wöhler curve of Ti-6Al-4V)
TI6AL4V_YOUNGS_MODULUS = 110e9  # [Pa] assumption: handbook value; §3.1.1.2 prints 1.1e9 (typo)
AIR_BEARING_THRUST = 30.0  # [N] Fig.3.7 (from the bearing load curve, Fig.3.6 b)


def notch_ratio_ok(radius: float, thickness: float) -> bool:
    """Eq.3.1: r/e > 5."""
    return positive(radius, "radius") / positive(thickness, "thickness") > NOTCH_RATIO_MIN


def limit_moment(width: float, thickness: float, fatigue_limit: float = TI6AL4V_FATIGUE_LIMIT,
                 safety: float = SAFETY_FACTOR) -> float:
    """Eq.3.2: M_lim = b·e²·(σ_lim/S)/6 [N·m]."""
    return (positive(width, "width") * positive(thickness, "thickness") ** 2
            * positive(fatigue_limit, "fatigue_limit") / positive(safety, "safety") / 6.0)


def bending_stiffness(width: float, thickness: float, radius: float,
                      youngs_modulus: float = TI6AL4V_YOUNGS_MODULUS) -> float:
    """Eq.3.3: K_αM = 2·E·b·e^2.5/(9π·√r) [N·m/rad]."""
    return (2.0 * positive(youngs_modulus, "youngs_modulus") * positive(width, "width")
            * positive(thickness, "thickness") ** 2.5
            / (9.0 * math.pi * math.sqrt(positive(radius, "radius"))))


def angular_stroke(thickness: float, radius: float, fatigue_limit: float = TI6AL4V_FATIGUE_LIMIT,
                   youngs_modulus: float = TI6AL4V_YOUNGS_MODULUS,
                   safety: float = SAFETY_FACTOR) -> float:
    """Eq.3.4: α_lim = M_lim/K_αM = 3π·(σ_lim/S)·√r/(4·E·√e) [rad] (independent of b)."""
    return (3.0 * math.pi * positive(fatigue_limit, "fatigue_limit") / positive(safety, "safety")
            * math.sqrt(positive(radius, "radius"))
            / (4.0 * positive(youngs_modulus, "youngs_modulus")
               * math.sqrt(positive(thickness, "thickness"))))


def tension_stiffness(width: float, thickness: float, radius: float,
                      youngs_modulus: float = TI6AL4V_YOUNGS_MODULUS) -> float:
    """Eq.3.5: K_T-C ≈ 0.353·E·b·√(e/r) [N/m], force along the hinge's centroid axis."""
    return (0.353 * positive(youngs_modulus, "youngs_modulus") * positive(width, "width")
            * math.sqrt(positive(thickness, "thickness") / positive(radius, "radius")))


def wear_angle(wear: float, arm: float) -> float:
    """Hinge rotation [rad] when the pin at ``arm`` from the hinge wears by ``wear`` (§3.1.1.2:
    100 µm at 45 mm, 0.13 °)."""
    return math.atan2(positive(wear, "wear"), positive(arm, "arm"))


def vertical_stiffness(bending: float, arm: float) -> float:
    """Stiffness [N/m] of the hinge seen at the contact, ``arm`` [m] from it: K_αM/L²."""
    return positive(bending, "bending_stiffness") / positive(arm, "arm") ** 2


def series_stiffness(*stiffnesses: float) -> float:
    """Springs in series (footnote 2 of §3.1.1.2): 1/k_eq = Σ 1/k_i (an infinite one is rigid)."""
    if not stiffnesses:
        raise ConfigError("series_stiffness: give at least one stiffness")
    compliance = sum(1.0 / positive(k, "stiffness") for k in stiffnesses)
    if compliance == 0.0:
        return math.inf
    return 1.0 / compliance


def preload_spring_ok(spring: float, hinge_vertical: float, normal_force: float, wear: float,
                      max_force_change: float = 0.1) -> tuple[bool, float]:
    """The preload spring choice of §3.1.1.2 (v): stiffer than the hinge's vertical stiffness
    (1.0 kN/m, so that the spring, not the hinge's bending, holds the normal force when the
    pin wears) yet soft enough that ``wear`` [m] changes F_N by at most ``max_force_change``
    (relative). Returns (acceptable, relative change of F_N over the wear)."""
    positive(spring, "spring")
    positive(hinge_vertical, "hinge_vertical")
    change = spring * positive(wear, "wear") / positive(normal_force, "normal_force")
    return spring > hinge_vertical and change <= max_force_change, change


def dovetail_angle(normal_force: float, moving_mass: float,
                   bearing_thrust: float = AIR_BEARING_THRUST) -> float:
    """Eq.3.6: 2·F·cos α + F_0 = F, F_0 = normal force + weight of the MM, F the air-bearing
    thrust: α = arccos((F − F_0)/(2F)) [rad] (Fig.3.7: 5 N, 36 g, 30 N → 65°)."""
    load = positive(normal_force, "normal_force") + positive(moving_mass, "moving_mass") * (
        STANDARD_GRAVITY)
    thrust = positive(bearing_thrust, "bearing_thrust")
    if load >= thrust:
        raise ConfigError(f"dovetail: the bearing thrust {thrust:g} N does not exceed the load "
                          f"{load:.3g} N (normal force + weight of the moving mass)")
    return math.acos((thrust - load) / (2.0 * thrust))
