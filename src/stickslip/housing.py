"""A radiating housing: force into the mounting -> housing vibration -> sound pressure (§6.1-6.2).

The thesis' account of SPA noise (§6.1.2, §6.2.3): the vibration goes through the solid links to
the housing (Fig.6.4-6.5: 92 dBA with a fixed actuator against 82 through the friction interface),
each stick-slip transition is a hammer blow into the adjacent structure (Fig.6.8), and QST is
louder than x² only where its harmonics meet the housing's resonances, whose modal landscape a
shock hammer measures (Fig.6.10). :class:`RadiatingHousing` turns that into a transfer from the
force ``F`` the motor puts into its mounting to the RMS sound pressure at the reference distance:

- **Surface velocity.** The housing moves as a rigid body of ``mass`` M (mobility
  ``1/(jωM)``) plus its modes, each a modal mass m_i at ``frequency`` f_i with quality Q_i
  (driving-point mobility ``jω/(m_i(ω_i² − ω² + jωω_i/Q_i))``): ``v = Y(ω)·F``.
- **Radiation efficiency** σ of a compact body of equivalent radius a (surface S = 4πa²), the
  text-book closed forms (Fahy & Gardonio, *Sound and Structural Vibration*, 2nd ed., §3.4;
  Cremer & Heckl): the rigid body radiates as an oscillating sphere (dipole),
  ``σ_d = (ka)⁴/(4 + (ka)⁴)``; a mode radiates through the net volume velocity of its shell
  (breathing sphere, monopole), ``σ_m = (ka)²/(1 + (ka)²)``, k = ω/c, or, by its ``order``,
  as a dipole or a quadrupole (:func:`multipole_efficiency`: plate modes below coincidence
  radiate by their parity). All tend to 1 above ka ≈ 1 (a = 2 cm: 2.7 kHz) and fall steeply
  below it, (ka)^(2n+2): a small housing radiates a low-frequency line poorly.
- **Pressure.** Radiated power ``W = ρ0·c·S·σ·v²``, heard in the far field at r as
  ``p² = ρ0·c·W/(4π r²)``; the rigid body and each mode add in power (the cross-terms of distinct
  radiators average out over directions):
  ``|H| = (ρ0 c a / r)·sqrt(σ_d |Y_rigid|² + Σ σ_m |Y_i|²)``  [Pa/N].

At ka ≪ 1 without modes it is the compact dipole of :class:`stickslip.noise.RigidHousing`
(pressure ∝ dF/dt, +6 dB per octave), to which it adds the modes and the roll-off of σ.
A housing file (TOML, :func:`stickslip.noise.load_housing`) holds ``mass``, ``radius`` and
``[[mode]]`` tables with ``frequency``, ``quality``, ``modal_mass`` and an optional ``order``
(default 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .units import bounded

AIR_DENSITY = 1.204  # ρ0 [kg/m³], air at 20 °C and 101.325 kPa
SPEED_OF_SOUND = 343.2  # c [m/s], air at 20 °C
REFERENCE_DISTANCE = 0.3  # [m] §6.1.1: every level of the thesis is measured at 30 cm
# assumption: a housing is lighter than 100 kg and between 1 mm and 1 m in size; outside, it is
# no housing of a miniature motor and the compact-body radiation law means nothing.
MASS_RANGE = (1e-6, 100.0)  # [kg]
RADIUS_RANGE = (1e-3, 1.0)  # [m]
# assumption: a housing mode between 1 Hz and 1 MHz with a Q of 0.5 (overdamped) to 1e5 (a
# crystal); beyond, the mobility overflows and no shock hammer would show the mode.
MODE_FREQUENCY_RANGE = (1.0, 1e6)  # [Hz]
QUALITY_RANGE = (0.5, 1e5)


MULTIPOLES = {0: "monopole", 1: "dipole", 2: "quadrupole"}


def multipole_efficiency(ka, order: int):
    """Radiation efficiency of a sphere vibrating in its spherical harmonic of ``order`` n,
    ``(ka)^(2n+2)/(C_n + (ka)^(2n+2))`` with ``C_n = ((2n−1)!!·(n+1))²`` (1, 4, 81): the exact
    low-frequency limit of each order, → 1 for a large body. n = 0 (pulsating sphere) and n = 1
    (oscillating sphere) are the text-book closed forms (Fahy & Gardonio §3.4); n = 2 joins its
    exact limit (ka)⁶/81 to 1, an interpolation (assumption). Plate modes below coincidence
    radiate in these orders by their parity (Wallace 1972): odd-odd as monopoles, odd-even as
    dipoles, even-even as quadrupoles."""
    if order not in MULTIPOLES:
        raise ConfigError(f"radiation order: must be one of 0 (monopole), 1 (dipole), "
                          f"2 (quadrupole), got {order!r}")
    power = 2 * order + 2
    constant = (math.prod(range(1, 2 * order, 2)) * (order + 1)) ** 2
    scaled = np.asarray(ka, dtype=float) ** power
    return scaled / (constant + scaled)


def dipole_efficiency(ka):
    """Radiation efficiency of a rigid sphere oscillating along an axis, (ka)⁴/(4 + (ka)⁴)."""
    return multipole_efficiency(ka, 1)


def monopole_efficiency(ka):
    """Radiation efficiency of a pulsating (breathing) sphere, (ka)²/(1 + (ka)²)."""
    return multipole_efficiency(ka, 0)


@dataclass(frozen=True)
class RadiatingMode:
    """One housing mode: natural ``frequency`` [Hz], ``quality`` Q, ``modal_mass`` [kg] at the
    mounting point (a light modal mass is a mode the mounting force excites strongly) and the
    multipole ``order`` it radiates in (0 monopole, 1 dipole, 2 quadrupole,
    :func:`multipole_efficiency`)."""

    frequency: float
    quality: float
    modal_mass: float
    order: int = 0

    def __post_init__(self):
        bounded(self.frequency, "housing mode frequency", *MODE_FREQUENCY_RANGE, "Hz")
        bounded(self.quality, "housing mode quality", *QUALITY_RANGE)
        bounded(self.modal_mass, "housing mode modal_mass", *MASS_RANGE, "kg")
        if isinstance(self.order, bool) or self.order not in MULTIPOLES:
            raise ConfigError(f"housing mode order: must be 0 (monopole), 1 (dipole) or 2 "
                              f"(quadrupole), got {self.order!r}")

    def mobility(self, omega: np.ndarray) -> np.ndarray:
        """Driving-point mobility v/F [m/(N·s)] of the mode at angular frequency ``omega``."""
        wi = 2 * math.pi * self.frequency
        return 1j * omega / (self.modal_mass * (wi**2 - omega**2 + 1j * omega * wi / self.quality))


@dataclass(frozen=True)
class RadiatingHousing:
    """Rigid body of ``mass`` [kg] and equivalent ``radius`` [m] with ``modes`` (module
    docstring); ``gain`` is |p/F| [Pa/N] at ``distance`` [m] in the free far field."""

    mass: float
    radius: float
    modes: tuple[RadiatingMode, ...] = ()
    distance: float = REFERENCE_DISTANCE
    source: str = ""
    name = "radiating"

    def __post_init__(self):
        bounded(self.mass, "housing mass", *MASS_RANGE, "kg")
        bounded(self.radius, "housing radius", *RADIUS_RANGE, "m")
        bounded(self.distance, "housing distance", 1e-3, 1e4, "m")
        modes = tuple(self.modes)
        for mode in modes:
            if not isinstance(mode, RadiatingMode):
                raise ConfigError(f"housing modes: expected RadiatingMode, got "
                                  f"{type(mode).__name__}")
        object.__setattr__(self, "modes", modes)

    def velocity_terms(self, frequency) -> tuple[np.ndarray, list[np.ndarray]]:
        """|Y_rigid| and each mode's |Y_i| [m/(N·s)] at ``frequency`` [Hz]."""
        omega = 2 * math.pi * np.asarray(frequency, dtype=float)
        rigid = 1.0 / (omega * self.mass)
        return rigid, [np.abs(mode.mobility(omega)) for mode in self.modes]

    def gain(self, frequency) -> np.ndarray:
        """Housing gain |H(f)| = |p/F| [Pa/N] at ``frequency`` [Hz]."""
        f = np.asarray(frequency, dtype=float)
        ka = 2 * math.pi * f * self.radius / SPEED_OF_SOUND
        rigid, modes = self.velocity_terms(f)
        power = dipole_efficiency(ka) * rigid**2
        for mode, mobility in zip(self.modes, modes):
            power = power + multipole_efficiency(ka, mode.order) * mobility**2
        scale = AIR_DENSITY * SPEED_OF_SOUND * self.radius / self.distance
        return scale * np.sqrt(power)

    def to_toml(self) -> str:
        """The housing as a housing file (``stickslip.noise.load_housing`` reads it back)."""
        lines = [f"# {self.source}" if self.source else "# radiating housing",
                 f'mass = "{self.mass:.6g} kg"', f'radius = "{self.radius:.6g} m"']
        for mode in self.modes:
            lines += ["", "[[mode]]", f'frequency = "{mode.frequency:.6g} Hz"',
                      f"quality = {mode.quality:.6g}", f'modal_mass = "{mode.modal_mass:.6g} kg"',
                      f"order = {mode.order}  # {MULTIPOLES[mode.order]}"]
        return "\n".join(lines) + "\n"


def largest_level_difference(louder, quieter, dynamic_range: float = 100.0) -> float:
    """Largest level difference [dB] between two line spectra (RMS per line, on the same lines)
    that any linear filter can make, a housing and a frequency weighting included:
    ``Σ g²a² / Σ g²b² <= max_k (a_k/b_k)²`` whatever the gains g. Lines more than
    ``dynamic_range`` dB below the loudest of ``louder`` are left out (numerical floor)."""
    a = np.asarray(louder, dtype=float)
    b = np.asarray(quieter, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or not a.size or not (a.max() > 0):
        raise ConfigError("line spectra: two 1-D spectra on the same lines, the first not silent")
    shown = a >= a.max() * 10 ** (-dynamic_range / 20)
    with np.errstate(divide="ignore"):
        return float(20 * np.log10(np.max(a[shown] / b[shown])))


def _shipped_folder():
    from importlib import resources

    return resources.files("stickslip") / "data"


def preset_housing_names() -> list[str]:
    """Names of the shipped housings (``data/housing-<name>.toml``)."""
    return sorted(entry.name[len("housing-"):-len(".toml")] for entry in _shipped_folder().iterdir()
                  if entry.name.startswith("housing-") and entry.name.endswith(".toml"))


def shipped_housing_file(name: str) -> str:
    """The file of the shipped housing ``name`` (one of :func:`preset_housing_names`)."""
    return str(_shipped_folder() / f"housing-{name}.toml")


def preset_housing(name: str) -> RadiatingHousing:
    """The shipped housing of preset ``name`` (``data/housing-<name>.toml``): ``SPA-noise``, the
    housing of Fig.6.5/6.10, and ``SPA-noise-bench``, the Fig.6.12 bench of Fig.6.13."""
    from .errors import unknown_name
    from .noise import read_housing_modes

    names = preset_housing_names()
    if name not in names:
        raise unknown_name("preset housing", name, names)
    return read_housing_modes(shipped_housing_file(name))
