"""Which body's motion the microphone hears: SPA-noise's Fig.6.13 levels from two sources.

    python scripts/noise_source.py

The noise model (stickslip.noise) filters the force the motor puts into its mounting, the
preset's mount spring ``ground_stiffness``. SPA-noise's fitted ``casing_mass`` (6 g) is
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

from stickslip.config import load_preset
from stickslip.experiments.batch import steady_speeds
from stickslip.signals import make_signal
from stickslip.validation.presets_chapter6 import AMPLITUDE, FIG_6_13, FREQUENCY, source_levels


def main() -> None:
    preset = load_preset("SPA-noise")
    print("amplifier  source  x2 / QST-2f / QST-3f [dBA]   speeds [mm/s]")
    for current in (preset.amplifier.current_limit, 1.0, 3.0):
        motor = preset.replace(amplifier=dataclasses.replace(preset.amplifier,
                                                             current_limit=current))
        speeds = [s.mean_speed * 1e3 for s in steady_speeds([motor.with_drive(make_signal(
            name, frequency=FREQUENCY, amplitude=AMPLITUDE)) for name in FIG_6_13])]
        for source, values in source_levels(motor).items():
            print(f"{current:6.3g} A  {source:6s}  " + " / ".join(f"{values[n]:.1f}"
                  for n in FIG_6_13) + "   " + " / ".join(f"{s:.2f}" for s in speeds))


if __name__ == "__main__":
    main()
