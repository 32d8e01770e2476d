"""A speed map point's set-up against closed forms: the amplifier's slew windows, whose ends
every point's time grid and voltage table are built on (``piezo._crossing``)."""

from __future__ import annotations

import math

from ..config import load_preset
from ..experiments.speedmap import drive_at
from ..piezo import Amplifier, slew_windows
from ..signals import signal_from_dict
from . import Measured, check

FREQUENCIES = (100.0, 700.0, 1500.0, 3000.0)  # [Hz] the span of Fig.2.10's map
VOLTAGES = (10.0, 43.34, 90.0, 150.0)  # [V] Table 5.1's SPA35XS drive span, and its preset


def _worst_end(drives, amplifier, capacitance, closed_form) -> Measured:
    """Largest |slew window's end − ``closed_form(drive, window, rate)``| per period over
    ``drives``, each with one slewed edge."""
    worst = 0.0
    for drive in drives:
        (window,) = slew_windows(drive, amplifier, capacitance)
        rate = amplifier.slew_rate(capacitance, window.sign)
        worst = max(worst, abs(window.end - closed_form(drive, window, rate)) / drive.period)
    return Measured(worst, detail=f"{len(drives)} drives, slew rate {rate:.3g} V/s")


@check("map-slew-window-ends-dead-time", quantity="SPA35XS x² with dead time, both directions, "
       "100-3000 Hz, 10-150 V: largest |slewed edge's end − (start + C·|ΔV|/I_lim)| per period",
       source="closed form: the amplifier ramps at I_lim/C onto the dead time's constant "
              "command (footnote to Eq.1.11, Eq.6.7)",
       reference=0.0, unit="", abs_tol=1e-14)
def _():
    motor = load_preset("SPA35XS")
    drives = [drive_at(motor, f, v, d).drive for f in FREQUENCIES for v in VOLTAGES
              for d in (1, -1)]

    def onto_the_dead_time(drive, window, rate):
        target = float(drive.voltage(window.start + 0.5 * drive.dead_time))
        return window.start + abs(target - window.level) / rate

    return _worst_end(drives, motor.amplifier, motor.actuator.capacitance, onto_the_dead_time)


@check("map-slew-window-ends-parabola", quantity="x² without dead time, 100-3000 Hz, 10-150 V, "
       "1 A into 0.3 µF: largest |ramp's end − 2ΔV/(r + √(r² + 4ΔV²/a²))| per period",
       source="closed form: the drop ramps at r = I_lim/C onto the next rise ΔV·(t/a)² "
              "(Eq.6.5)",
       reference=0.0, unit="", abs_tol=1e-14)
def _():
    drives = [signal_from_dict({"type": "x2", "frequency": f, "amplitude": v, "dead_time": 0.0,
                                "direction": 1}) for f in FREQUENCIES for v in VOLTAGES]

    def onto_the_next_rise(drive, window, rate):  # the drop at t = 0 (the pattern's start)
        v, a = drive.amplitude, drive.pattern_duration
        return window.start + 2 * v / (rate + math.sqrt(rate**2 + 4 * v**2 / a**2))

    return _worst_end(drives, Amplifier(current_limit=1.0),
                      load_preset("SPA35XS").actuator.capacitance, onto_the_next_rise)
