"""The radiating housing (stickslip.housing) against closed forms: the oscillating sphere's
far-field pressure, the compact dipole's +6 dB per octave of the rigid-housing noise model, the
radiation efficiencies' limits and a housing mode's resonance."""

from __future__ import annotations

import math

import numpy as np

from ..housing import (AIR_DENSITY, REFERENCE_DISTANCE, SPEED_OF_SOUND, RadiatingHousing,
                       RadiatingMode, dipole_efficiency, monopole_efficiency)
from . import check

_RADIUS, _MASS = 0.002, 0.05  # [m], [kg] a compact housing: ka = 0.037 at 1 kHz


def _sphere_ratio() -> float:
    """Housing gain at 500 Hz over p = ρ0·c·k²a³·U/(2r), U = F/(ωM) (Fahy & Gardonio §3.4)."""
    omega = 2 * math.pi * 500.0
    k = omega / SPEED_OF_SOUND
    sphere = AIR_DENSITY * SPEED_OF_SOUND * k**2 * _RADIUS**3 / (
        2 * REFERENCE_DISTANCE * omega * _MASS)
    return float(RadiatingHousing(_MASS, _RADIUS).gain(500.0)) / sphere


def _octave_slope() -> float:
    gain = RadiatingHousing(_MASS, _RADIUS).gain(np.array([250.0, 500.0]))
    return float(20 * math.log10(gain[1] / gain[0]))


def _mode_peak_ratio() -> float:
    """|Y| at the mode's frequency over Q/(m·ω_i)."""
    mode = RadiatingMode(frequency=3000.0, quality=20.0, modal_mass=0.01)
    omega = 2 * math.pi * 3000.0
    return float(abs(mode.mobility(np.array(omega)))) / (20.0 / (0.01 * omega))


def _half_power_bandwidth() -> float:
    mode = RadiatingMode(frequency=3000.0, quality=20.0, modal_mass=0.01)
    f = np.linspace(2800.0, 3200.0, 40001)
    magnitude = np.abs(mode.mobility(2 * math.pi * f))
    band = f[magnitude >= magnitude.max() / math.sqrt(2)]
    return float(band[-1] - band[0])


check("housing-oscillating-sphere", quantity="compact rigid housing's pressure over the "
      "oscillating sphere's ρ0·c·k²a³·U/(2r), ka = 0.018", source="Fahy & Gardonio, Sound and "
      "Structural Vibration, §3.4", reference=1.0, unit="", rel_tol=1e-3)(_sphere_ratio)
check("housing-rigid-dipole-slope", quantity="compact rigid housing's gain per octave "
      "(the rigid-housing noise model's pressure ∝ dF/dt)", source="Curle's compact dipole "
      "(noise.RigidHousing)", reference=20 * math.log10(2.0), unit="dB", abs_tol=0.01)(
          _octave_slope)
check("housing-dipole-efficiency-ka1", quantity="oscillating sphere's radiation efficiency at "
      "ka = 1", source="Fahy & Gardonio §3.4: (ka)⁴/(4 + (ka)⁴)", reference=0.2, unit="",
      abs_tol=1e-12)(lambda: float(dipole_efficiency(1.0)))
check("housing-monopole-efficiency-ka1", quantity="pulsating sphere's radiation efficiency at "
      "ka = 1", source="Fahy & Gardonio §3.4: (ka)²/(1 + (ka)²)", reference=0.5, unit="",
      abs_tol=1e-12)(lambda: float(monopole_efficiency(1.0)))
check("housing-mode-peak", quantity="housing mode's mobility at resonance over Q/(m·ω_i)",
      source="single-degree-of-freedom resonance", reference=1.0, unit="", rel_tol=1e-9)(
          _mode_peak_ratio)
check("housing-mode-bandwidth", quantity="housing mode's half-power bandwidth, 3 kHz, Q 20",
      source="f_i/Q of a lightly damped resonance", reference=150.0, unit="Hz", rel_tol=0.01)(
          _half_power_bandwidth)
