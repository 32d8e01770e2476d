"""Hertz contact of the SPA friction pin on its pad (§3.2.1.2, Table 3.2, Appendix A).

Two geometries: the tribometer's cylinder-on-flat line contact (R30 x 10 mm pin, Fig.3.19) and the
sphere-on-flat point contact of Appendix A (300 mm radius). Both bodies are elastic:
1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 (Hertz, 1882; Johnson, Contact Mechanics, 1985).

The tangential stiffness of the stuck contact (Mindlin, 1949) is the physical counterpart of the
LuGre bristle stiffness sigma_0 (Eq.5.2): see :func:`bristle_stiffness_estimate`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..errors import ConfigError
from ..units import positive
from .materials import Material

GEOMETRIES = ("cylinder", "sphere")


@dataclass(frozen=True)
class HertzContact:
    """Elastic contact of a pin on a flat pad under a normal force (SI units)."""

    geometry: str
    radius: float
    length: float | None  # cylinder length along its axis; None for a sphere
    normal_force: float
    effective_modulus: float  # E*
    effective_shear_modulus: float  # G*, Mindlin
    half_width: float  # b (cylinder) or contact radius a (sphere)
    max_pressure: float
    mean_pressure: float
    approach: float  # mutual approach of distant points of the two bodies, delta
    normal_stiffness: float  # dF/d(delta)
    tangential_stiffness: float  # dQ/d(tangential displacement) at full stick

    @property
    def contact_width(self) -> float:
        """Full width 2b of the line contact, or diameter 2a of the circular contact."""
        return 2.0 * self.half_width

    def as_dict(self) -> dict:
        """The contact's fields and its contact width, SI."""
        return {**asdict(self), "contact_width": self.contact_width}


def effective_modulus(body1: Material, body2: Material) -> float:
    """Contact modulus E*: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2."""
    compliance = sum((1.0 - b.poisson_ratio**2) / b.youngs_modulus for b in (body1, body2))
    return 1.0 / compliance


def effective_shear_modulus(body1: Material, body2: Material) -> float:
    """Tangential contact modulus G*: 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2 (Mindlin, 1949)."""
    compliance = sum((2.0 - b.poisson_ratio) / b.shear_modulus for b in (body1, body2))
    return 1.0 / compliance


def cylinder_on_flat(
    radius: float, length: float, normal_force: float, body1: Material, body2: Material
) -> HertzContact:
    """Line contact of a cylinder (radius R, length L along its axis) on a flat under force F."""
    positive(radius, "radius")
    positive(length, "length")
    positive(normal_force, "normal_force")
    e_star = effective_modulus(body1, body2)
    g_star = effective_shear_modulus(body1, body2)
    half_width = math.sqrt(4.0 * normal_force * radius / (math.pi * length * e_star))
    max_pressure = 2.0 * normal_force / (math.pi * half_width * length)
    # A 2-D contact has no approach without a reference length: take the cylinder's length L
    # (finite cylinder on a half-space, Johnson 1985; Popov, Contact Mechanics and Friction, 2010):
    # delta = F/(pi E* L) (ln(4 pi E* L^3 / (F R)) - 1) = 2F/(pi E* L) (ln(4L/b) - 1/2).
    log_term = math.log(4.0 * length / half_width)
    approach = 2.0 * normal_force / (math.pi * e_star * length) * (log_term - 0.5)
    # d(delta)/dF with b ~ sqrt(F): 2/(pi E* L) (ln(4L/b) - 1).
    normal_stiffness = math.pi * e_star * length / (2.0 * (log_term - 1.0))
    # Per-length estimate: Mindlin's ratio k_t/k_n = 4 G*/E* of the circular contact (geometry
    # independent in the method of dimensionality reduction, Popov 2010) applied to k_n.
    tangential_stiffness = 4.0 * g_star / e_star * normal_stiffness
    return HertzContact(
        geometry="cylinder",
        radius=radius,
        length=length,
        normal_force=normal_force,
        effective_modulus=e_star,
        effective_shear_modulus=g_star,
        half_width=half_width,
        max_pressure=max_pressure,
        mean_pressure=normal_force / (2.0 * half_width * length),  # = pi p0 / 4
        approach=approach,
        normal_stiffness=normal_stiffness,
        tangential_stiffness=tangential_stiffness,
    )


def sphere_on_flat(
    radius: float, normal_force: float, body1: Material, body2: Material
) -> HertzContact:
    """Point contact of a sphere (radius R) on a flat under force F (Appendix A's pin)."""
    positive(radius, "radius")
    positive(normal_force, "normal_force")
    e_star = effective_modulus(body1, body2)
    g_star = effective_shear_modulus(body1, body2)
    contact_radius = (3.0 * normal_force * radius / (4.0 * e_star)) ** (1.0 / 3.0)
    area = math.pi * contact_radius**2
    return HertzContact(
        geometry="sphere",
        radius=radius,
        length=None,
        normal_force=normal_force,
        effective_modulus=e_star,
        effective_shear_modulus=g_star,
        half_width=contact_radius,
        max_pressure=3.0 * normal_force / (2.0 * area),
        mean_pressure=normal_force / area,
        approach=contact_radius**2 / radius,
        normal_stiffness=2.0 * contact_radius * e_star,
        tangential_stiffness=8.0 * contact_radius * g_star,  # Mindlin, full stick
    )


def hertz_contact(
    geometry: str,
    radius: float,
    normal_force: float,
    body1: Material,
    body2: Material,
    length: float | None = None,
) -> HertzContact:
    """Dispatch on ``geometry`` ("cylinder" needs ``length``; "sphere" takes none)."""
    if geometry == "cylinder":
        if length is None:
            raise ConfigError("length: required for a cylinder-on-flat contact")
        return cylinder_on_flat(radius, length, normal_force, body1, body2)
    if geometry == "sphere":
        if length is not None:
            raise ConfigError("length: a sphere-on-flat contact has no length")
        return sphere_on_flat(radius, normal_force, body1, body2)
    raise ConfigError(f"geometry: expected one of {', '.join(GEOMETRIES)}, got {geometry!r}")


def bristle_stiffness_estimate(contact: HertzContact) -> float:
    """A physically based LuGre sigma_0 [N/m]: the contact's tangential stiffness at full stick.

    In LuGre (Eq.5.2) sigma_0 is the slope of the friction force against pre-sliding displacement
    at rest, F_t = sigma_0 z for small z; for an elastic contact that slope is Mindlin's stuck
    tangential stiffness. For the tribometer's R30 x 10 mm composite/Ti-6Al-4V pin at 5 N this is
    about 3e7 N/m, the order of Table 5.1's sigma_0 = 8e7 N/m for the SPA35XS.
    """
    return contact.tangential_stiffness
