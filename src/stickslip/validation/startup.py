"""Checks of the numpy-only refinements a run's set-up uses since it imports no optimiser
(lazy imports, issue 11): the peak slope of a signal (amplifier check) and the end of a slew
window (applied voltage), each against its closed form."""

from __future__ import annotations

import math

from . import check

SINE_FREQUENCY = 2000.0  # [Hz] the SPA35XS preset's drive frequency
AMPLITUDE = 150.0  # [V] ΔV of the thesis' drives (Fig.2.12)


@check("startup-sine-peak-slope", quantity="peak |dV/dt| of the 150 V sine at 2 kHz "
       "(V = ΔV/2·(1 − cos 2πft): π·ΔV·f)", source="closed form", reference=math.pi
       * AMPLITUDE * SINE_FREQUENCY, unit="V/s", rel_tol=1e-12)
def _():
    from ..signals import make_signal

    return make_signal("sine", frequency=SINE_FREQUENCY, amplitude=AMPLITUDE).peak_slope()


def _spa35xs_load_time() -> float:
    """t_load = C·ΔV/I_lim of SPA35XS (footnote to Eq.1.11)."""
    from ..config import load_preset

    motor = load_preset("SPA35XS")
    return motor.actuator.capacitance * AMPLITUDE / motor.amplifier.current_limit


@check("startup-slew-window-load-time", quantity="SPA35XS slew window of the 150 V x²-delay "
       "edge at 2 kHz (the ramp at I_lim/C meets the dead time's level)",
       source="footnote to Eq.1.11: t_load = C·ΔV/I_lim", reference=_spa35xs_load_time(),
       unit="µs", rel_tol=1e-9)
def _():
    from ..config import load_preset
    from ..piezo import slew_windows
    from ..signals import make_signal

    motor = load_preset("SPA35XS")
    drive = make_signal("x2-delay", frequency=SINE_FREQUENCY, amplitude=AMPLITUDE,
                        dead_time=5e-4)
    (window,) = slew_windows(drive, motor.amplifier, motor.actuator.capacitance)
    return window.end - window.start
