"""A modal model as a motor's structure: the hybrid FEM-lumped model of §5.1.2 in the simulator.

``ModalStructure(model, coupling, casing_mass, retained)`` gives the motor what a lumped chain
gives it, :meth:`~ModalStructure.state_space`, so compile, kernel and every experiment run on the
retained modes unchanged. Two couplings of the contact to the structure:

* ``"two-way"`` (default; beyond the thesis): the friction force acts back on every mode through
  its shape value at the contact point, φ_i(D)·F_contact in the modal equations of
  :mod:`stickslip.structure.modal`. The moving mass's inertia and the friction force load the
  actuator, as the lumped chain of Eq.5.1 has them.
* ``"one-input"``: the thesis' hybrid model (Fig.5.13, Eq.5.3-5.10): the structure is a transfer
  function from the piezo force alone; the friction force only moves the moving mass. This is
  assumption #1 of §5.3.1, sound while the actuator's force dwarfs the friction force, and wrong
  for a soft actuator (SPA30µXS, Fig.5.21 against Fig.5.22). It also keeps the stuck moving
  mass's inertia off the modes (the thesis adds the moving mass to its FEM model as a fictive
  mass, §5.2), so the free oscillations after a slip are those of the bare structure.

:func:`lumped_modal_model` writes a lumped chain (Eq.5.1) as a :class:`ModalModel`, the exact
modal form of the chain when its damping is stiffness-proportional: the bridge that lets the two
couplings be held against the full-order lumped model (§5.3.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError, unknown_name
from .lumped import LumpedStructure
from .modal import ModalModel, Mode, select_modes
from .statespace import StateSpace

COUPLINGS = ("two-way", "one-input")


@dataclass(frozen=True)
class ModalStructure:
    """Retained modes of ``model`` as a motor structure.

    ``retained``: None keeps every mode of ``model``; a number in (0, 1] keeps the fewest modes
    whose cumulative effective mass participation along the actuation axis reaches it (CEMPF,
    §5.1.2.1, 0.95 in the thesis). ``casing_mass`` [kg]: None holds the clamped base rigidly (the
    housing); a mass makes it a casing free along the actuation axis (two-way coupling only: the
    thesis' one-input form is a base-fixed transfer function). Missing port values and every
    other inconsistency are reported when the structure is built, not when it is simulated.
    """

    model: ModalModel
    coupling: str = "two-way"
    casing_mass: float | None = None
    retained: float | None = None
    retained_model: ModalModel = field(init=False, repr=False, compare=False)
    _system: StateSpace = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.coupling not in COUPLINGS:
            raise unknown_name("coupling", self.coupling, COUPLINGS)
        if self.coupling == "one-input" and self.casing_mass is not None:
            raise ConfigError("coupling one-input is the thesis' base-fixed transfer function "
                              "(Fig.5.13): a casing_mass needs coupling two-way")
        modes = self.model if self.retained is None else select_modes(self.model, self.retained)
        system = (modes.one_input_state_space() if self.coupling == "one-input"
                  else modes.to_state_space(casing_mass=self.casing_mass))
        object.__setattr__(self, "retained_model", modes)
        object.__setattr__(self, "_system", system)

    def state_space(self, actuator_stiffness: float, actuator_damping: float) -> StateSpace:
        """The retained modes as the shared state-space (:meth:`ModalModel.to_state_space`).

        The arguments are not used: the FEM model includes the actuator (its stiffness is in
        every ω_i, its losses in every Q_i), and the piezo force k·δ_free(V) enters each mode
        through the actuator-end shape values, (φ_i(d1) − φ_i(d2))·F_piezo (Eq.5.3-5.10). They are
        taken so that a motor calls every structure alike.
        """
        return self._system

    def __reduce__(self):
        # The model's read-only tables do not pickle; its file form does (sweeps on processes).
        return _from_file_form, (self.model.to_dict(), self.coupling, self.casing_mass,
                                 self.retained)


def load_modal_structure(path, coupling: str = "two-way", casing_mass: float | None = None,
                         retained: float | None = None) -> ModalStructure:
    """The modes file ``path`` (:meth:`ModalModel.load`) as a motor structure; every error,
    a mode without a contact value included, is one line naming the file."""
    model = ModalModel.load(path)
    try:
        return ModalStructure(model, coupling, casing_mass, retained)
    except ConfigError as error:
        raise type(error)(f"{path}: {error}") from None


def _from_file_form(data: dict, coupling: str, casing_mass, retained) -> ModalStructure:
    return ModalStructure(ModalModel.from_dict(data), coupling, casing_mass, retained)


def lumped_modal_model(structure: LumpedStructure, actuator_stiffness: float,
                       actuator_damping: float) -> ModalModel:
    """The modes of the lumped chain of Eq.5.1 (casing on ground stiffness, or rigid) as a
    base-fixed :class:`ModalModel`: ground is the clamped base, the actuator spans casing (d2)
    and oscillating mass (d1), the contact point is the oscillating mass.

    Mass-normalised shapes from K φ = ω² M φ (M = diag(m_c, m_o), K = [[K_g + k, −k], [−k, k]]);
    modal damping ω_i/Q_i = φ_iᵀ C φ_i, the diagonal of the damping in modal coordinates. The
    modal model is exact when that matrix is diagonal, i.e. for stiffness-proportional damping,
    c/k = C_g/K_g; otherwise the off-diagonal terms are dropped, the classical modal-damping
    assumption of §5.1.2 (small for well-separated modes).
    """
    k, c = actuator_stiffness, actuator_damping
    m_o = structure.oscillating_mass
    if structure.rigid_casing:
        mass, stiffness, damping = (np.array([[m_o]]), np.array([[k]]), np.array([[c]]))
        casing = None
    else:
        m_c, k_g, c_g = structure.casing_mass, structure.ground_stiffness, structure.ground_damping
        mass = np.diag([m_c, m_o])
        stiffness = np.array([[k_g + k, -k], [-k, k]])
        damping = np.array([[c_g + c, -c], [-c, c]])
        casing = 0
    import scipy.linalg  # here: a lumped motor's command line needs no scipy to start

    squared, shapes = scipy.linalg.eigh(stiffness, mass)  # columns with φᵀ M φ = 1
    rigid = np.ones(mass.shape[0])
    modes = []
    for number, (omega_squared, shape) in enumerate(zip(squared, shapes.T), start=1):
        omega = math.sqrt(omega_squared)
        modal_damping = float(shape @ damping @ shape)
        if not modal_damping > 0:
            raise ConfigError(f"lumped chain mode {number} at {omega / (2 * math.pi):.4g} Hz is "
                              "undamped; give the actuator (or ground) a damping > 0")
        gamma = float(shape @ mass @ rigid)
        modes.append(Mode(
            frequency=omega / (2 * math.pi), quality_factor=omega / modal_damping,
            participation_factor={"x": gamma}, effective_mass={"x": gamma**2},
            actuator_ends=(float(shape[-1]), 0.0 if casing is None else float(shape[casing])),
            contact=float(shape[-1]), number=number, label="lumped chain mode"))
    return ModalModel(modes=tuple(modes), direction="x", total_mass=float(mass.trace()),
                      source="lumped chain (Eq.5.1)")

