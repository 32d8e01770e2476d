"""Heating of the piezo ceramic under a drive (§6.2.4, Fig.6.20): loss power, lumped thermal model.

Loss power, summed over the drive's voltage harmonics V_k (amplitudes) at f_k = k·f:

* dielectric: a capacitance C with loss tangent tan δ under a sine of amplitude V at f dissipates
  ½·ω·C·V²·tan δ = π·f·C·V²·tan δ;
* mechanical, from the modal Q (§5.1.2): mode i of unit modal mass driven at ω by the piezo force
  has the modal amplitude q_i = (φ_i(d1) − φ_i(d2))·F / (ω_i² − ω² + jωω_i/Q_i) and dissipates
  ½·(ω_i/Q_i)·ω²·|q_i|² (viscous modal damping; per cycle 2π/Q_i of its stored energy at
  resonance). A lumped chain dissipates ½·c·ω²·|x_OM|² in the actuator damping c.

Both scale with V², so the steady temperature rise does and the safe duty (below) as 1/V².

Lumped thermal model: one heat capacity C_th [J/K] (shell and ceramic) losing heat to the ambient
through a conductance G [W/K] (convection h·A plus the mount), C_th·dT/dt = P − G·(T − T_amb):
steady rise ΔT = P/G, time constant τ = C_th/G. Against the Curie temperature (190 °C for the
US-SPA ceramic, Fig.6.20) the safe continuous duty is min(1, (T_limit − T_amb)/ΔT): the share of
time the drive may be on, cycled fast against τ, for the mean temperature to stay below T_limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .motor import Motor
from .units import positive

CURIE_TEMPERATURE = 190.0  # [°C] Fig.6.20: the US-SPA ceramic (Nec-Tokin)
# assumption: soft PZT at moderate field, catalogue tan δ 0.01-0.03 (hard PZT 0.002-0.005).
LOSS_TANGENT = 0.02
# assumption: the us-spa geometry's 8.3 g of steel (460 J/(kg·K)) plus about 1 g of ceramic
# (420 J/(kg·K)), rounded.
HEAT_CAPACITY = 4.2  # [J/K]
# assumption: natural convection h ≈ 15 W/(m²·K) on about 10 cm² of shell (0.015 W/K) plus
# conduction through the clamped base into the housing, 60 mm² (us-spa: 10 x 6 mm) at a contact
# conductance of about 2000 W/(m²·K) (bolted steel on aluminium: 1000-5000), 0.12 W/K.
THERMAL_CONDUCTANCE = 0.135  # [W/K]
AMBIENT = 20.0  # [°C] assumption: laboratory
HARMONICS = 32  # voltage harmonics summed for a general signal (two carry an ultrasonic QST)


@dataclass(frozen=True)
class Thermal:
    """The lumped thermal model and the loss tangent (module docstring); SI, temperatures in °C."""

    loss_tangent: float = LOSS_TANGENT
    heat_capacity: float = HEAT_CAPACITY  # [J/K]
    conductance: float = THERMAL_CONDUCTANCE  # [W/K]
    ambient: float = AMBIENT  # [°C]
    limit: float = CURIE_TEMPERATURE  # [°C]

    def __post_init__(self):
        for name in ("loss_tangent", "heat_capacity", "conductance"):
            positive(getattr(self, name), name)
            if not math.isfinite(getattr(self, name)):
                raise ConfigError(f"{name}: must be finite, got {getattr(self, name)!r}")
        if not self.loss_tangent < 1:
            raise ConfigError(f"loss_tangent: expected tan δ < 1, got {self.loss_tangent:g}")
        for name in ("ambient", "limit"):
            value = getattr(self, name)
            if not (math.isfinite(value) and -273.15 < value < 2000):
                raise ConfigError(f"{name}: expected a temperature in °C above -273.15, got "
                                  f"{value!r}")
        if not self.limit > self.ambient:
            raise ConfigError(f"limit: {self.limit:g} °C must be above the ambient "
                              f"{self.ambient:g} °C")

    @property
    def time_constant(self) -> float:
        """τ = C_th/G [s]."""
        return self.heat_capacity / self.conductance


def voltage_harmonics(signal, harmonics: int = HARMONICS) -> tuple[np.ndarray, np.ndarray]:
    """(f_k [Hz], V_k [V]): frequencies and amplitudes of the drive's harmonics (Eq.6.8-6.10)."""
    _, a_n, b_n = signal.fourier(harmonics)
    return np.arange(1, harmonics + 1) / signal.period, np.hypot(a_n, b_n)


def dielectric_loss(capacitance: float, frequencies, amplitudes, loss_tangent: float) -> float:
    """Σ π·f_k·C·V_k²·tan δ [W]."""
    f, v = np.asarray(frequencies, float), np.asarray(amplitudes, float)
    return float(np.sum(math.pi * f * capacitance * v**2 * loss_tangent))


def mechanical_loss(motor: Motor, frequencies, amplitudes) -> float:
    """Power dissipated in the structure's damping [W] by the voltage harmonics (module
    docstring): the modal Q of a modal structure, the actuator damping of a lumped chain."""
    force = motor.actuator.force_factor * np.asarray(amplitudes, float)  # [N] per harmonic
    omega = 2 * math.pi * np.asarray(frequencies, float)
    retained = getattr(motor.structure, "retained_model", None)
    if retained is not None:
        total = 0.0
        for mode in retained.modes:
            actuator, _ = mode.normalised_ports()
            w_i, q_i = mode.angular_frequency, mode.quality_factor
            q = actuator * force / (w_i**2 - omega**2 + 1j * omega * w_i / q_i)
            total += float(np.sum(0.5 * (w_i / q_i) * omega**2 * np.abs(q) ** 2))
        return total
    from .experiments.frf import frequency_response

    velocity = frequency_response(motor, frequencies, "oscillating_velocity") * np.asarray(
        amplitudes, float)
    return float(np.sum(0.5 * motor.actuator.damping * np.abs(velocity) ** 2))


@dataclass(frozen=True)
class Heating:
    """Loss powers [W], steady temperature [°C] and safe duty of a drive (:func:`heating`)."""

    dielectric: float
    mechanical: float
    thermal: Thermal
    voltage: float  # [V] the drive's amplitude

    @property
    def power(self) -> float:
        """Total loss power [W]."""
        return self.dielectric + self.mechanical

    @property
    def rise(self) -> float:
        """Steady temperature rise in continuous operation, P/G [K]."""
        return self.power / self.thermal.conductance

    @property
    def steady_temperature(self) -> float:
        """Steady temperature in continuous operation [°C]."""
        return self.thermal.ambient + self.rise

    @property
    def safe_duty(self) -> float:
        """Largest share of time on keeping the mean temperature below the limit (≤ 1)."""
        return min(1.0, (self.thermal.limit - self.thermal.ambient) / self.rise)

    @property
    def continuous_voltage(self) -> float:
        """Highest drive amplitude [V] for continuous operation below the limit (P ∝ V²)."""
        return self.voltage * math.sqrt((self.thermal.limit - self.thermal.ambient) / self.rise)

    def to_dict(self) -> dict:
        """Plain values for reports (SI; temperatures in °C)."""
        return {"dielectric_loss": self.dielectric, "mechanical_loss": self.mechanical,
                "power": self.power, "temperature_rise": self.rise,
                "steady_temperature": self.steady_temperature, "limit": self.thermal.limit,
                "below_limit": self.steady_temperature < self.thermal.limit,
                "safe_duty": self.safe_duty, "continuous_voltage": self.continuous_voltage,
                "time_constant": self.thermal.time_constant, "loss_tangent":
                self.thermal.loss_tangent, "conductance": self.thermal.conductance,
                "heat_capacity": self.thermal.heat_capacity, "ambient": self.thermal.ambient}


def heating(motor: Motor, thermal: Thermal | None = None, harmonics: int = HARMONICS) -> Heating:
    """Loss power and temperature of ``motor`` under its drive (module docstring)."""
    thermal = thermal or Thermal()
    frequencies, amplitudes = voltage_harmonics(motor.drive, harmonics)
    return Heating(dielectric_loss(motor.actuator.capacitance, frequencies, amplitudes,
                                   thermal.loss_tangent),
                   mechanical_loss(motor, frequencies, amplitudes), thermal,
                   motor.drive.amplitude)


def temperature_history(heating_result: Heating, times, duty: float = 1.0) -> np.ndarray:
    """Mean temperature [°C] at ``times`` [s] from ambient, the drive on a share ``duty`` of
    the time (cycled fast against τ): T = T_amb + duty·ΔT·(1 − exp(−t/τ))."""
    if not 0 < duty <= 1:
        raise ConfigError(f"duty: expected a share in (0, 1], got {duty!r}")
    t = np.asarray(times, float)
    thermal = heating_result.thermal
    return thermal.ambient + duty * heating_result.rise * (1 - np.exp(-t / thermal.time_constant))
