"""Which body's motion the microphone hears: SPA-noise's Fig.6.13 levels from two sources.

    python scripts/noise_source.py

The noise model (stickslip.noise) filters the force the motor puts into its mounting, the
preset's mount spring ``ground_stiffness``. SPA-noise's fitted ``casing_mass`` (5.48 g) is
Table 5.1's 1 g casing *plus the housing's effective mass at the mount*, so its casing DOF
carries the housing, and the mount spring is the housing's support. Then the radiating
surface moves with the casing, and the force that accelerates it is m_c·a_c, not the mount
force, which the mount's resonance (1.1 kHz) isolates above it. This script compares the two
sources through the compact rigid dipole (``noise.RigidHousing``, pressure ∝ dF/dt), x²
calibrated to 80 dBA at 800 Hz (Fig.6.13: QST-2f 61, QST-3f 64 dBA), for the fitted amplifier
and faster ones (a faster x² drop puts more of x²'s power above 2 kHz). It prints the levels
and the no-load speeds (Fig.6.13: 7.5 / 1.5 / 7.5 mm/s).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from stickslip import acoustics
from stickslip.config import load_preset
from stickslip.experiments.batch import settling_periods, steady_speeds
from stickslip.noise import RigidHousing
from stickslip.signals import make_signal
from stickslip.simulate import simulate

SIGNALS = ("x2", "qst2", "qst3")
FREQUENCY, AMPLITUDE, RECORD = 800.0, 150.0, 40  # Fig.6.9; Fig.2.12; periods recorded


def levels(motor) -> dict[str, dict[str, float]]:
    """A-weighted levels [dBA] of each signal, x² calibrated to 80 dBA, per source."""
    raw: dict[str, dict[str, float]] = {"mount": {}, "casing": {}}
    for name in SIGNALS:
        driven = motor.with_drive(make_signal(name, frequency=FREQUENCY, amplitude=AMPLITUDE))
        settle = settling_periods(driven)
        dataset = simulate(driven, periods=settle + RECORD).dataset
        period = float(dataset.attrs["period"])
        per_period = math.ceil(period / float(dataset.attrs["step"]))
        uniform = settle * period + np.arange(RECORD * per_period) * (period / per_period)
        rate = per_period / period
        time = dataset["time"].values
        for source, variable in (("mount", "housing_force"), ("casing", "casing_displacement")):
            frequencies, lines = acoustics.spectrum(
                np.interp(uniform, time, dataset[variable].values), rate)
            if source == "casing":  # m_c·a_c: the force that accelerates the casing DOF
                lines = lines * motor.structure.casing_mass * (2 * np.pi * frequencies) ** 2
            audible = (frequencies >= 20.0) & (frequencies < 20e3)
            raw[source][name] = acoustics.weighted_level(
                frequencies[audible], lines[audible] * RigidHousing().gain(frequencies[audible]))
    return {source: {name: 80.0 - values["x2"] + values[name] for name in SIGNALS}
            for source, values in raw.items()}


def main() -> None:
    preset = load_preset("SPA-noise")
    print("amplifier  source  x2 / QST-2f / QST-3f [dBA]   speeds [mm/s]")
    for current in (preset.amplifier.current_limit, 1.0, 3.0):
        motor = preset.replace(amplifier=dataclasses.replace(preset.amplifier,
                                                             current_limit=current))
        speeds = [s.mean_speed * 1e3 for s in steady_speeds([motor.with_drive(make_signal(
            name, frequency=FREQUENCY, amplitude=AMPLITUDE)) for name in SIGNALS])]
        for source, values in levels(motor).items():
            print(f"{current:6.3g} A  {source:6s}  " + " / ".join(f"{values[n]:.1f}"
                  for n in SIGNALS) + "   " + " / ".join(f"{s:.2f}" for s in speeds))


if __name__ == "__main__":
    main()
