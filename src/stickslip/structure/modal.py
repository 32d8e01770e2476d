"""Modal model of a motor structure from a frequency analysis (FEM), the hybrid model of §5.1.2.

A :class:`ModalModel` holds the modes of a base-fixed structure (clamped in its screw slots,
Fig.5.9) and what the motor needs of each of them: its frequency, quality factor (modal damping, Q = 5-15 in
§5.1.2.3 and §5.2), participation factors and effective masses (the CEMPF criterion of §5.1.2.1,
Fig.5.10), and the mode-shape values at the ports of Fig.5.9: the two actuator ends d1, d2 and the
contact point D.

From it come

* :func:`cempf` and :func:`select_modes`: cumulative effective mass participation and the modes
  that reach a threshold (95 % in the thesis);
* :meth:`ModalModel.to_state_space`: the retained modes as the shared two-input
  :class:`~stickslip.structure.statespace.StateSpace`;
* :func:`one_input_transfer_function` and :meth:`ModalModel.one_input_state_space`: the thesis'
  form, Eq.5.3-5.10 (voltage, i.e. piezo force, to contact displacement only), kept for comparison.

Modal equations
---------------
With mass-normalised shapes φ_i (φ_iᵀ M φ_i = 1), modal coordinates q_i and u = Σ φ_i q_i::

    q̈_i + (ω_i/Q_i) q̇_i + ω_i² q_i = (φ_i(d1) − φ_i(d2))·F_piezo + φ_i(D)·F_contact

    contact displacement  = Σ φ_i(D) q_i          contact velocity = Σ φ_i(D) q̇_i

φ_i(d1), φ_i(d2) are taken along the actuator (stack) axis, φ_i(D) along the actuation direction.
The piezo force is the actuator's force source, a pair +F at d1 and −F at d2 (it extends the
actuator when positive); the contact force acts on the structure at D along the actuation axis.

Mapping to the thesis (Eq.5.3-5.10): one modal branch of Fig.5.11 is this oscillator with
L_i = 1 (unit modal mass), C_i = 1/ω_i² and R_i = ω_i/Q_i (Table 5.3 analogy with N = 1);
N_i·D_i of Eq.5.5 is (φ_i(d1) − φ_i(d2))·φ_i(D), and with F_piezo = FFEP·V the response of
u_i = φ_i(D) q_i to the voltage is exactly Eq.5.10, H_0,i = FFEP (d1i − d2i) D_i / ω_0,i².

Housing force
-------------
For a base-fixed structure the force the structure applies to the housing along the actuation
axis r is the total external force minus the rate of change of momentum,
``F_housing = rᵀf − rᵀM ü``. The piezo pair cancels in rᵀf (it is internal, wherever its ends are),
the contact force does not, and rᵀM φ_i = Γ_i is the participation factor of mode i::

    F_housing = F_contact − Σ Γ_i q̈_i                                    (casing held rigidly)

Truncation: dropped modes are taken as quasi-static. The static reaction stays exact
(F_housing = F_contact at rest, whatever modes are kept); a dropped mode j only loses its inertia,
Γ_j (φ_j·f) ω²/(ω_j² − ω²), small below its frequency. As in CalculiX and Abaqus, Γ_i uses the mass
of the unconstrained degrees of freedom (the consistent-mass coupling to the clamped nodes vanishes
as the mesh is refined).

With a casing of finite mass M_c (``casing_mass``), free to translate along the actuation axis
(Table 5.1 lists a casing mass), the clamped base moves as a rigid body u_b and the modes are
relative to it::

    q̈_i + (ω_i/Q_i) q̇_i + ω_i² q_i = φ_i·f − Γ_i ü_b        (φ_i·f: the modal forces above)
    (M_c + m_s) ü_b + Σ Γ_i q̈_i = F_contact                    (momentum of casing + structure)

m_s is ``total_mass`` along the actuation axis (mass carried by the unconstrained nodes; the
clamped nodes' mass goes with the casing). Eliminating q̈_i leaves (M_c + m_s − Σ Γ_i²) ü_b on
the left: m_s − Σ Γ_i² is the residual mass of the dropped modes, which move rigidly with the
casing. The contact displacement is then absolute, u_b + Σ φ_i(D) q_i, and the housing force is
the force into the casing, M_c ü_b.

File format (JSON, SI units; documented with examples in ``docs/modal-format.md``)
-----------------------------------------------------------------------------------
::

    {"format": "stickslip-modes", "version": 1,
     "direction": "x",                 # actuation axis: x, y or z
     "actuator_axis": "x",             # axis of the stack (d1, d2 values); default: direction
     "total_mass": {"x": 0.0123, ..},  # unconstrained mass per direction (optional): kg, and
                                       # kg·m² for rx, ry, rz; one number means x, y and z
     "reference_point": [0, 0, 0],     # m, centre of the rotational factors (optional)
     "source": "job.dat",              # where the modes came from
     "ports": {...},                   # node ids / coordinates of d1, d2, D (provenance)
     "modes": [{"number": 1, "frequency": 2434.0, "quality_factor": 10, "modal_mass": 1.0,
                "participation_factor": {"x": .., "y": .., "z": .., "rx": .., "ry": .., "rz": ..},
                "effective_mass": {"x": .., ...},
                "actuator_ends": [d1, d2], "contact": D, "label": "actuation mode #1"}]}

Per mode only ``frequency`` [Hz] is required; numbers may also be strings with units ("2.4 kHz").
``modal_mass`` is the generalised mass φᵀMφ of the shape whose values are stored (1 for
mass-normalised shapes); ``participation_factor`` follows Abaqus, Γ = φᵀMr / modal_mass, and the
effective mass is modal_mass·Γ² [kg, kg·m² for rotations]. Files are checked on load: a missing
frequency, a negative mass, a non-finite number, an effective mass that disagrees with
modal_mass·Γ² or effective masses summing to more than the total mass (shapes not normalised as
claimed) or a ``direction`` no mode participates in are one-line errors naming the file, mode and
field.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..inputs import read_json
from ..outputs import write_text
from ..errors import ConfigError, FileFormatError
from ..units import quantity
from .statespace import StateSpace

TRANSLATIONS = ("x", "y", "z")
ROTATIONS = ("rx", "ry", "rz")
DIRECTIONS = TRANSLATIONS + ROTATIONS
FORMAT = "stickslip-modes"
VERSION = 1
# §5.1.2.3, §5.2, §5.3.1: Q = 10 and 8 (SPA35XS), 8 and 5 (tribometer), 10-15 (SPA30µXS)
DEFAULT_QUALITY_FACTOR = 10.0
DEFAULT_THRESHOLD = 0.95  # §5.1.2.1: "the highest value is kept"
_MASS_UNIT = {**{axis: "kg" for axis in TRANSLATIONS}, **{axis: "kg*m**2" for axis in ROTATIONS}}

# Effective masses are printed with 5-7 digits: agreement with modal_mass·Γ² to 0.5 % is the check.
_NORMALISATION_RTOL = 5e-3


def _frozen(mapping) -> MappingProxyType:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class Mode:
    """One mode of a base-fixed structure (see the module docstring for the fields' meaning)."""

    frequency: float
    quality_factor: float = DEFAULT_QUALITY_FACTOR
    modal_mass: float = 1.0
    participation_factor: MappingProxyType = field(default_factory=lambda: _frozen({}))
    effective_mass: MappingProxyType = field(default_factory=lambda: _frozen({}))
    actuator_ends: tuple[float, float] | None = None
    contact: float | None = None
    number: int = 0
    label: str = ""

    def __post_init__(self):
        object.__setattr__(self, "participation_factor", _frozen(self.participation_factor))
        object.__setattr__(self, "effective_mass", _frozen(self.effective_mass))
        if self.actuator_ends is not None:
            object.__setattr__(self, "actuator_ends", tuple(float(v) for v in self.actuator_ends))

    @property
    def angular_frequency(self) -> float:
        """ω = 2πf [rad/s]."""
        return 2 * math.pi * self.frequency

    def normalised_ports(self) -> tuple[float, float]:
        """Mass-normalised (φ(d1) − φ(d2), φ(D)) of this mode; ConfigError if a port is missing."""
        if self.actuator_ends is None or self.contact is None:
            missing = "actuator_ends" if self.actuator_ends is None else "contact"
            raise ConfigError(f"mode {self.number}: no mode-shape value at the {missing} port")
        scale = 1 / math.sqrt(self.modal_mass)
        return (self.actuator_ends[0] - self.actuator_ends[1]) * scale, self.contact * scale

    def normalised_participation(self, direction: str) -> float:
        """Γ of the mass-normalised shape, φ̂ᵀMr = √modal_mass · Γ."""
        if direction not in self.participation_factor:
            raise ConfigError(f"mode {self.number}: no participation_factor along {direction}")
        return self.participation_factor[direction] * math.sqrt(self.modal_mass)


@dataclass(frozen=True)
class ModalModel:
    """Modes of one structure plus what is known of the whole (see the module docstring)."""

    modes: tuple[Mode, ...]
    direction: str = "x"
    actuator_axis: str | None = None
    total_mass: MappingProxyType | None = None
    reference_point: tuple[float, float, float] | None = None
    ports: MappingProxyType = field(default_factory=lambda: _frozen({}))
    source: str = ""

    def __post_init__(self):
        # Modes built in Python without a number are numbered by position, as in the source table.
        modes = tuple(m if m.number else replace(m, number=index)
                      for index, m in enumerate(self.modes, start=1))
        object.__setattr__(self, "modes", modes)
        object.__setattr__(self, "ports", _frozen(self.ports))
        if isinstance(self.total_mass, numbers.Real):
            object.__setattr__(self, "total_mass", {axis: self.total_mass for axis in TRANSLATIONS})
        if self.total_mass is not None:
            object.__setattr__(self, "total_mass", _frozen(self.total_mass))
        if self.reference_point is not None:
            object.__setattr__(self, "reference_point",
                               tuple(float(v) for v in self.reference_point))
        if self.actuator_axis is None:
            object.__setattr__(self, "actuator_axis", self.direction)
        _validate(self)

    @property
    def frequencies(self) -> np.ndarray:
        """Frequencies of the modes [Hz]."""
        return np.array([mode.frequency for mode in self.modes])

    def with_quality_factors(self, quality_factors) -> "ModalModel":
        """A copy with Q per mode: one number for all, or a mapping mode number -> Q."""
        if isinstance(quality_factors, dict):
            unknown = set(quality_factors) - {mode.number for mode in self.modes}
            if unknown:
                raise ConfigError(f"{self._where()}no mode number {sorted(unknown)[0]}")
            modes = [replace(m, quality_factor=float(quality_factors.get(m.number,
                                                                         m.quality_factor)))
                     for m in self.modes]
        else:
            modes = [replace(m, quality_factor=float(quality_factors)) for m in self.modes]
        return replace(self, modes=tuple(modes))

    def _where(self) -> str:
        return f"{self.source}: " if self.source else ""

    # ------------------------------------------------------------------ state space
    def _modal_matrices(self):
        """Mass-normalised ω, ω/Q, actuator and contact shape values, Γ of every retained mode."""
        omega = np.array([m.angular_frequency for m in self.modes])
        damping = omega / np.array([m.quality_factor for m in self.modes])
        ports = np.array([m.normalised_ports() for m in self.modes])
        participation = np.array([m.normalised_participation(self.direction) for m in self.modes])
        return omega, damping, ports[:, 0], ports[:, 1], participation

    def to_state_space(self, *, casing_mass: float | None = None) -> StateSpace:
        """All modes of this model as the two-input state-space (see the module docstring).

        ``casing_mass=None``: the clamped base is the housing, held rigidly; the housing force is
        the support reaction F_contact − Σ Γ_i q̈_i. ``casing_mass=M_c`` [kg]: the base is a rigid
        casing of that mass, free along the actuation axis; the states gain its displacement and velocity.
        States: q_i (modal displacement) then q̇_i per mode, [casing displacement, velocity].
        """
        omega, damping, actuator, contact, gamma = self._modal_matrices()
        n = len(self.modes)
        # q̈ = G_x x + G_u u − Γ ü_b, with x = [q, q̇(, u_b, u̇_b)] and u = [F_piezo, F_contact]
        extra = 0 if casing_mass is None else 2
        order = 2 * n + extra
        G_x = np.zeros((n, order))
        G_x[:, :n] = -np.diag(omega**2)
        G_x[:, n:2 * n] = -np.diag(damping)
        G_u = np.column_stack([actuator, contact])
        contact_row = np.zeros((1, 2))
        contact_row[0, 1] = 1.0
        if casing_mass is None:
            base_x, base_u = np.zeros((1, order)), np.zeros((1, 2))
        else:
            if not casing_mass > 0:
                raise ConfigError(f"casing_mass: must be > 0, got {casing_mass:g}")
            if self.total_mass is None or self.direction not in self.total_mass:
                raise ConfigError(f"{self._where()}total_mass along {self.direction} is needed "
                                  "for a casing of finite mass")
            # (M_c + m_s − ΓᵀΓ) ü_b = F_contact − Γᵀ(G_x x + G_u u)
            rigid_mass = casing_mass + self.total_mass[self.direction] - gamma @ gamma
            base_x = -(gamma @ G_x)[None, :] / rigid_mass
            base_u = (contact_row - gamma @ G_u) / rigid_mass
        acceleration_x = G_x - np.outer(gamma, base_x)
        acceleration_u = G_u - np.outer(gamma, base_u)

        A = np.zeros((order, order))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n] = acceleration_x
        B = np.zeros((order, 2))
        B[n:2 * n] = acceleration_u
        C = np.zeros((3, order))
        C[0, :n] = contact
        C[1, n:2 * n] = contact
        D = np.zeros((3, 2))
        names = [f"q{m.number}" for m in self.modes] + [f"q{m.number}_rate" for m in self.modes]
        if casing_mass is None:
            # F_housing = F_contact − Γᵀ q̈
            C[2] = -gamma @ acceleration_x
            D[2] = contact_row[0] - gamma @ acceleration_u
        else:
            A[2 * n, 2 * n + 1] = 1.0
            A[2 * n + 1] = base_x[0]
            B[2 * n + 1] = base_u[0]
            C[0, 2 * n] = 1.0
            C[1, 2 * n + 1] = 1.0
            C[2] = casing_mass * base_x[0]
            D[2] = casing_mass * base_u[0]
            names += ["casing_displacement", "casing_velocity"]
        return StateSpace(A, B, C, D, tuple(names))

    def one_input_state_space(self) -> StateSpace:
        """The thesis' form (Fig.5.13), kept for comparison: the contact force does not act on the
        structure, so its column of B and D is zero; the piezo force is the only input."""
        full = self.to_state_space()
        B, D = full.B.copy(), full.D.copy()
        B[:, 1] = 0.0
        D[:, 1] = 0.0
        return replace(full, B=B, D=D)

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict:
        """Content of a modes file (docs/modal-format.md)."""
        data = {"format": FORMAT, "version": VERSION, "direction": self.direction,
                "actuator_axis": self.actuator_axis}
        if self.total_mass is not None:
            data["total_mass"] = dict(self.total_mass)
        if self.reference_point is not None:
            data["reference_point"] = list(self.reference_point)
        data["source"] = self.source
        data["ports"] = _plain(self.ports)
        data["modes"] = [_mode_to_dict(mode) for mode in self.modes]
        return data

    def save(self, path) -> Path:
        """Write the modes file to ``path``."""
        return write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def from_dict(cls, data, source: str = "") -> "ModalModel":
        """A model from the content of a modes file; errors name ``source``."""
        where = f"{source}: " if source else ""
        if not isinstance(data, dict) or not isinstance(data.get("modes"), list):
            raise FileFormatError(f"{where}not a modes file (no \"modes\" list)")
        if data.get("format", FORMAT) != FORMAT:
            raise FileFormatError(f"{where}format is {data['format']!r}, expected {FORMAT!r}")
        if data.get("version", VERSION) != VERSION:
            raise FileFormatError(f"{where}version {data['version']!r} is not supported "
                                  f"(this stickslip reads version {VERSION})")
        modes = tuple(_mode_from_dict(item, index, where)
                      for index, item in enumerate(data["modes"], start=1))
        total_mass = data.get("total_mass")
        if total_mass is not None and not isinstance(total_mass, dict):
            total_mass = {axis: total_mass for axis in TRANSLATIONS}
        reference_point = data.get("reference_point")
        return cls(
            modes=modes,
            direction=_axis(data.get("direction", "x"), f"{where}direction"),
            actuator_axis=_axis(data.get("actuator_axis", data.get("direction", "x")),
                                f"{where}actuator_axis"),
            total_mass=None if total_mass is None else {
                key: quantity(value, _MASS_UNIT[key], f"{where}total_mass.{key}")
                for key, value in _components(total_mass, DIRECTIONS,
                                              f"{where}total_mass").items()},
            reference_point=None if reference_point is None else _point(
                reference_point, f"{where}reference_point"),
            ports=data.get("ports", {}),
            source=str(data.get("source", source)),
        )

    @classmethod
    def load(cls, path) -> "ModalModel":
        """Read a modes file (docs/modal-format.md)."""
        path = Path(path)
        data = read_json(path, "a JSON modes file")
        model = cls.from_dict(data, source=str(path))
        return model if model.source else replace(model, source=str(path))


def one_input_transfer_function(model: ModalModel, frequency, force_factor: float = 1.0):
    """Eq.5.10, H(jω) = Σ_i H_i(jω): contact displacement per piezo force [m/N] (``force_factor``
    = 1) or per volt [m/V] (``force_factor`` = FFEP, the blocked force per volt [N/V]).

    The thesis' one-input form (contact force not acting on the structure), kept for comparison.
    """
    omega = 2 * np.pi * np.atleast_1d(np.asarray(frequency, dtype=float))
    response = np.zeros(omega.shape, dtype=complex)
    for mode in model.modes:
        actuator, contact = mode.normalised_ports()
        natural = mode.angular_frequency
        static = force_factor * actuator * contact / natural**2  # H_0,i, Eq.5.9-5.10
        ratio = 1j * omega / natural
        response += static / (1 + ratio / mode.quality_factor + ratio**2)
    return response


# ---------------------------------------------------------------------- CEMPF (§5.1.2.1)
@dataclass(frozen=True)
class Participation:
    """Effective mass participation of every mode along one direction (Fig.5.10)."""

    direction: str
    numbers: np.ndarray
    frequencies: np.ndarray
    effective_mass: np.ndarray
    reference_mass: float
    normalised_by: str  # "total_mass" or "listed modes"

    @property
    def fraction(self) -> np.ndarray:
        """Each mode's effective mass over the reference mass."""
        return self.effective_mass / self.reference_mass

    @property
    def cumulative(self) -> np.ndarray:
        """CEMPF in mode order (Fig.5.10's line)."""
        return np.cumsum(self.fraction)

    def retained(self, threshold: float = DEFAULT_THRESHOLD) -> tuple[int, ...] | None:
        """Numbers of the fewest modes, largest participation first, whose fractions reach
        ``threshold`` (in frequency order); None when all the modes together stay below it."""
        if not 0 < threshold <= 1:
            raise ConfigError(f"threshold: must be in (0, 1], got {threshold:g}")
        order = np.argsort(-self.fraction, kind="stable")
        reached = np.cumsum(self.fraction[order]) >= threshold * (1 - 1e-12)
        if not reached.any():
            return None
        keep = np.sort(order[: int(np.argmax(reached)) + 1])
        return tuple(int(self.numbers[index]) for index in keep)


def cempf(model: ModalModel, direction: str | None = None) -> Participation:
    """Effective mass participation of the modes along ``direction`` (default: actuation axis).

    Fractions are of ``total_mass`` along that direction when the model knows it, else of the sum
    over the listed modes (then the last mode always reaches 100 %: say so to users).
    """
    direction = _axis(direction or model.direction, "direction", DIRECTIONS)
    where = model._where()
    masses = []
    for mode in model.modes:
        if direction not in mode.effective_mass:
            raise ConfigError(f"{where}mode {mode.number} has no effective_mass along {direction}")
        masses.append(mode.effective_mass[direction])
    masses = np.array(masses)
    if not masses.sum() > 0:
        raise ConfigError(f"{where}no mode participates along {direction} "
                          "(every effective mass is zero)")
    if model.total_mass is not None and direction in model.total_mass:
        reference, kind = model.total_mass[direction], "total_mass"
    else:
        reference, kind = float(masses.sum()), "listed modes"
    return Participation(direction, np.array([m.number for m in model.modes]),
                         model.frequencies, masses, float(reference), kind)


def select_modes(model: ModalModel, threshold: float = DEFAULT_THRESHOLD,
                 direction: str | None = None) -> ModalModel:
    """The modes whose cumulative effective mass participation reaches ``threshold`` (§5.1.2.1)."""
    table = cempf(model, direction)
    numbers = table.retained(threshold)
    if numbers is None:
        raise ConfigError(
            f"{model._where()}the {len(model.modes)} modes up to {model.frequencies.max():.6g} Hz "
            f"carry {table.cumulative[-1]:.1%} of the {table.direction} {table.normalised_by}, "
            f"below the {threshold:.0%} threshold: compute more modes")
    return replace(model, modes=tuple(m for m in model.modes if m.number in numbers))


def plot_cempf(model: ModalModel, direction: str | None = None,
               threshold: float = DEFAULT_THRESHOLD, path=None):
    """Fig.5.10: participation per mode (retained modes green), CEMPF line and threshold."""
    from ..plotting import _pyplot, finish

    plt = _pyplot()
    table = cempf(model, direction)
    retained = set(table.retained(threshold) or ())
    figure, axes = plt.subplots(figsize=(7, 4))
    positions = np.arange(len(table.numbers))
    colours = ["tab:green" if n in retained else "0.6" for n in table.numbers]
    axes.bar(positions, 100 * table.fraction, color=colours, label="effective mass participation")
    axes.plot(positions, 100 * table.cumulative, "o-", color="tab:blue", label="CEMPF")
    axes.axhline(100 * threshold, color="tab:red", linestyle="--",
                 label=f"threshold {threshold:.0%}")
    axes.set_xticks(positions, [f"#{n}\n{f:.4g} Hz" for n, f in
                                zip(table.numbers, table.frequencies)], fontsize=7)
    axes.set_ylabel(f"% of {table.normalised_by} along {table.direction}")
    axes.set_ylim(0, 105)
    axes.legend(loc="upper left", fontsize=8)
    axes.set_title(f"Cumulative effective mass participation ({table.direction})")
    return finish(figure, path, dpi=150)


# ---------------------------------------------------------------------- validation and I/O
def _validate(model: ModalModel) -> None:
    where = model._where()
    _axis(model.direction, f"{where}direction")
    _axis(model.actuator_axis, f"{where}actuator_axis")
    if not model.modes:
        raise ConfigError(f"{where}no modes")
    numbers = [mode.number for mode in model.modes]
    if len(set(numbers)) != len(numbers):
        raise ConfigError(f"{where}mode numbers repeat: {numbers}")
    for key, value in (model.total_mass or {}).items():
        _axis(key, f"{where}total_mass key", DIRECTIONS)
        _finite(value, f"{where}total_mass.{key}", positive=True)
    for mode in model.modes:
        _validate_mode(mode, f"{where}mode {mode.number}")
    along = [mode.effective_mass.get(model.direction) for mode in model.modes]
    if None not in along and not sum(along) > 0:
        raise ConfigError(f"{where}no mode participates along the actuation direction "
                          f"{model.direction} (every effective mass is zero)")
    for direction, reference in (model.total_mass or {}).items():
        total = sum(m.effective_mass.get(direction, 0.0) for m in model.modes)
        if total > reference * (1 + _NORMALISATION_RTOL):
            raise ConfigError(
                f"{where}the {direction} effective masses sum to {total:.6g}, more than "
                f"total_mass.{direction} {reference:.6g}: the modes are not mass-normalised")


def _validate_mode(mode: Mode, where: str) -> None:
    _finite(mode.frequency, f"{where}: frequency", non_negative=True)
    _finite(mode.quality_factor, f"{where}: quality_factor", positive=True)
    _finite(mode.modal_mass, f"{where}: modal_mass", positive=True)
    for key, value in mode.participation_factor.items():
        _axis(key, f"{where}: participation_factor key", DIRECTIONS)
        _finite(value, f"{where}: participation_factor.{key}")
    largest = max(mode.effective_mass.values(), default=0.0)
    for key, value in mode.effective_mass.items():
        _axis(key, f"{where}: effective_mass key", DIRECTIONS)
        _finite(value, f"{where}: effective_mass.{key}", non_negative=True)
        if key in mode.participation_factor:
            expected = mode.modal_mass * mode.participation_factor[key] ** 2
            if not math.isclose(value, expected, rel_tol=_NORMALISATION_RTOL,
                                abs_tol=1e-6 * largest):
                raise ConfigError(
                    f"{where}: effective_mass.{key} = {value:.6g} but modal_mass·"
                    f"participation_factor² = {expected:.6g}: the mode shape is not normalised "
                    f"to its modal_mass ({mode.modal_mass:g})")
    for value in (mode.actuator_ends or ()):
        _finite(value, f"{where}: actuator_ends")
    if mode.contact is not None:
        _finite(mode.contact, f"{where}: contact")


def _finite(value, name, positive=False, non_negative=False) -> float:
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
        raise ConfigError(f"{name} must be a finite number, got {value!r}")
    if positive and not value > 0:
        raise ConfigError(f"{name} must be > 0, got {value:g}")
    if non_negative and value < 0:
        raise ConfigError(f"{name} must be >= 0, got {value:g}")
    return float(value)


def _axis(value, name, allowed=TRANSLATIONS) -> str:
    if value not in allowed:
        raise ConfigError(f"{name}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def _point(value, name) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(f"{name}: expected [x, y, z], got {value!r}")
    return tuple(quantity(v, "m", name) for v in value)


def _components(value, allowed, name) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(f"{name}: expected a table of {', '.join(allowed)}, got {value!r}")
    for key in value:
        _axis(key, f"{name} key", allowed)
    return value


def _mode_from_dict(item, index: int, where: str) -> Mode:
    label = f"{where}mode {item.get('number', index) if isinstance(item, dict) else index}"
    if not isinstance(item, dict):
        raise FileFormatError(f"{label}: expected a table, got {item!r}")
    if "frequency" not in item:
        raise ConfigError(f"{label}: missing frequency")
    number = item.get("number", index)
    if not isinstance(number, int) or isinstance(number, bool):
        raise ConfigError(f"{label}: number must be an integer, got {number!r}")
    modal_mass = quantity(item.get("modal_mass", 1.0), "kg", f"{label}: modal_mass")
    participation = {k: _finite(v, f"{label}: participation_factor.{k}")
                     for k, v in _components(item.get("participation_factor", {}), DIRECTIONS,
                                             f"{label}: participation_factor").items()}
    effective = {k: quantity(v, _MASS_UNIT[k],
                             f"{label}: effective_mass.{k}")
                 for k, v in _components(item.get("effective_mass", {}), DIRECTIONS,
                                         f"{label}: effective_mass").items()}
    for key, gamma in participation.items():  # derivable, so filled in: Γ² m
        effective.setdefault(key, modal_mass * gamma**2)
    ends = item.get("actuator_ends")
    if ends is not None and (not isinstance(ends, (list, tuple)) or len(ends) != 2):
        raise ConfigError(f"{label}: actuator_ends must be [d1, d2], got {ends!r}")
    contact = item.get("contact")
    return Mode(
        frequency=quantity(item["frequency"], "Hz", f"{label}: frequency"),
        quality_factor=_finite(item.get("quality_factor", DEFAULT_QUALITY_FACTOR),
                               f"{label}: quality_factor"),
        modal_mass=modal_mass,
        participation_factor=participation,
        effective_mass=effective,
        actuator_ends=None if ends is None else tuple(
            _finite(v, f"{label}: actuator_ends") for v in ends),
        contact=None if contact is None else _finite(contact, f"{label}: contact"),
        number=number,
        label=str(item.get("label", "")),
    )


def _mode_to_dict(mode: Mode) -> dict:
    data = {"number": mode.number, "frequency": mode.frequency,
            "quality_factor": mode.quality_factor, "modal_mass": mode.modal_mass}
    if mode.participation_factor:
        data["participation_factor"] = dict(mode.participation_factor)
    if mode.effective_mass:
        data["effective_mass"] = dict(mode.effective_mass)
    if mode.actuator_ends is not None:
        data["actuator_ends"] = list(mode.actuator_ends)
    if mode.contact is not None:
        data["contact"] = mode.contact
    if mode.label:
        data["label"] = mode.label
    return data


def _plain(value):
    if isinstance(value, (dict, MappingProxyType)):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
