"""Lumped chain of an SPA (Eq.5.1, Fig.5.5): ground — casing — actuator — oscillating mass.

    M_c ẍ_c = -K_g x_c - C_g ẋ_c + k (x_o - x_c) + c (ẋ_o - ẋ_c) - F_p
    M_o ẍ_o = -k (x_o - x_c) - c (ẋ_o - ẋ_c) + F_p + F_contact

F_p = k·δ_free(V) is the piezo force source; the contact point is the oscillating mass; the force
into the housing is K_g x_c + C_g ẋ_c. With ``ground_stiffness = inf`` the casing is rigid and
the force into the housing is the actuator's, k x_o + c ẋ_o - F_p.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..limits import in_physical_range
from ..units import non_negative, positive
from .statespace import StateSpace


@dataclass(frozen=True)
class LumpedStructure:
    """The lumped chain of Fig.5.5: oscillating mass on the actuator, casing on a ground spring."""

    oscillating_mass: float  # [kg]
    casing_mass: float = 0.0  # [kg]
    ground_stiffness: float = math.inf  # [N/m], K_ground of Fig.5.5
    ground_damping: float = 0.0  # [N s/m]

    def __post_init__(self):
        positive(self.oscillating_mass, "structure.oscillating_mass")
        positive(self.ground_stiffness, "structure.ground_stiffness")
        non_negative(self.ground_damping, "structure.ground_damping")
        if self.rigid_casing:
            non_negative(self.casing_mass, "structure.casing_mass")
        else:
            positive(self.casing_mass, "structure.casing_mass")
            in_physical_range(self.casing_mass, "structure.casing_mass", "mass")
        in_physical_range(self.oscillating_mass, "structure.oscillating_mass", "mass")
        in_physical_range(self.ground_stiffness, "structure.ground_stiffness", "stiffness",
                          allow_infinite=True)
        in_physical_range(self.ground_damping, "structure.ground_damping", "damping")

    @property
    def rigid_casing(self) -> bool:
        """True when the casing is fixed to the ground (infinite ground stiffness)."""
        return math.isinf(self.ground_stiffness)

    def state_space(self, actuator_stiffness: float, actuator_damping: float) -> StateSpace:
        """The chain's :class:`StateSpace` for the actuator's stiffness and damping (Eq.5.1)."""
        k, c = actuator_stiffness, actuator_damping
        m_o = self.oscillating_mass
        if self.rigid_casing:
            A = np.array([[0.0, 1.0], [-k / m_o, -c / m_o]])
            B = np.array([[0.0, 0.0], [1.0 / m_o, 1.0 / m_o]])
            C = np.array([[1.0, 0.0], [0.0, 1.0], [k, c]])
            D = np.array([[0.0, 0.0], [0.0, 0.0], [-1.0, 0.0]])
            return StateSpace(A, B, C, D, ("oscillating_displacement", "oscillating_velocity"))
        m_c, k_g, c_g = self.casing_mass, self.ground_stiffness, self.ground_damping
        # states: x_c, x_o, v_c, v_o
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2] = [-(k_g + k) / m_c, k / m_c, -(c_g + c) / m_c, c / m_c]
        A[3] = [k / m_o, -k / m_o, c / m_o, -c / m_o]
        B = np.array([[0.0, 0.0], [0.0, 0.0], [-1.0 / m_c, 0.0], [1.0 / m_o, 1.0 / m_o]])
        C = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [k_g, 0.0, c_g, 0.0]])
        D = np.zeros((3, 2))
        names = ("casing_displacement", "oscillating_displacement", "casing_velocity",
                 "oscillating_velocity")
        return StateSpace(A, B, C, D, names)
