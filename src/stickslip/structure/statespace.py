"""The one linear form every structure compiles to.

``dx/dt = A x + B u``, ``y = C x + D u`` with

* inputs ``u = [piezo_force, contact_force]``: the actuator's force source ``k·δ_free(V)`` [N],
  applied as an equal and opposite pair at its two ends, and the force the contact applies to the
  structure at the contact point, positive along the actuation axis [N];
* outputs ``y = [contact_displacement, contact_velocity, housing_force]``: displacement [m] and
  velocity [m/s] of the structure at the contact point along the actuation axis, and the force
  transmitted into the housing (ground) [N].

A lumped chain (Eq.5.1, Fig.5.5) and a modal model from FEM (Eq.5.3-5.10) both produce this, so
the simulator and every experiment run on either unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

INPUTS = ("piezo_force", "contact_force")
OUTPUTS = ("contact_displacement", "contact_velocity", "housing_force")


@dataclass(frozen=True)
class StateSpace:
    """A structure's linear model with the inputs and outputs of the module docstring."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]

    def __post_init__(self):
        n = self.A.shape[0]
        if self.A.shape != (n, n) or self.B.shape != (n, len(INPUTS)):
            raise ValueError(f"state-space shapes A{self.A.shape} B{self.B.shape} do not match")
        if self.C.shape != (len(OUTPUTS), n) or self.D.shape != (len(OUTPUTS), len(INPUTS)):
            raise ValueError(f"state-space shapes C{self.C.shape} D{self.D.shape} do not match")
        if len(self.state_names) != n:
            raise ValueError("one state name per state is needed")

    @property
    def order(self) -> int:
        """Number of states."""
        return self.A.shape[0]

    def frequency_response(self, frequency) -> np.ndarray:
        """Complex response ``G(j2πf)`` of shape (len(frequency), outputs, inputs)."""
        omega = 2 * np.pi * np.atleast_1d(np.asarray(frequency, dtype=float))
        identity = np.eye(self.order)
        response = np.empty((omega.size, len(OUTPUTS), len(INPUTS)), dtype=complex)
        for index, w in enumerate(omega):
            response[index] = self.C @ np.linalg.solve(1j * w * identity - self.A, self.B) + self.D
        return response

    def natural_frequencies(self) -> np.ndarray:
        """Undamped-equivalent frequencies |λ|/2π [Hz] of the oscillatory poles, ascending."""
        poles = np.linalg.eigvals(self.A)
        oscillatory = poles[poles.imag > 0]
        return np.sort(np.abs(oscillatory) / (2 * np.pi))
