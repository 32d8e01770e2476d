"""A speed map point's set-up against closed forms: the amplifier's slew windows, whose ends
every point's time grid and voltage table are built on (``piezo._crossing``)."""

from __future__ import annotations

import math

import numpy as np

from ..config import load_preset
from ..experiments.speedmap import drive_at
from ..piezo import Amplifier, slew_windows
from ..signals import signal_from_dict
from . import Measured, check

FREQUENCIES = (100.0, 700.0, 1500.0, 3000.0)  # [Hz] the span of Fig.2.10's map
VOLTAGES = (10.0, 43.34, 90.0, 150.0)  # [V] Table 5.1's SPA35XS drive span, and its preset


@check("map-slew-window-ends-dead-time", quantity="SPA35XS x² with dead time, both directions, "
       "100-3000 Hz, 10-150 V: largest |slewed edge's end − (start + C·|ΔV|/I_lim)| per period",
       source="closed form: the amplifier ramps at I_lim/C onto the dead time's constant "
              "command (footnote to Eq.1.11, Eq.6.7)",
       reference=0.0, unit="", abs_tol=1e-14)
def _():
    motor = load_preset("SPA35XS")
    capacitance = motor.actuator.capacitance
    worst = 0.0
    for frequency in FREQUENCIES:
        for voltage in VOLTAGES:
            for direction in (1, -1):
                point = drive_at(motor, frequency, voltage, direction)
                (window,) = slew_windows(point.drive, point.amplifier, capacitance)
                target = float(point.drive.voltage(window.start + 0.5 * point.drive.dead_time))
                rate = point.amplifier.slew_rate(capacitance, window.sign)
                closed = window.start + abs(target - window.level) / rate
                worst = max(worst, abs(window.end - closed) / point.drive.period)
    return Measured(worst, detail=f"{len(FREQUENCIES) * len(VOLTAGES) * 2} drives")


@check("map-slew-window-ends-parabola", quantity="x² without dead time, 100-3000 Hz, 10-150 V, "
       "1 A into 0.3 µF: largest |ramp's end − 2ΔV/(r + √(r² + 4ΔV²/a²))| per period",
       source="closed form: the drop ramps at r = I_lim/C onto the next rise ΔV·(t/a)² "
              "(Eq.6.5)",
       reference=0.0, unit="", abs_tol=1e-14)
def _():
    capacitance = load_preset("SPA35XS").actuator.capacitance
    amplifier = Amplifier(current_limit=1.0)
    rate = amplifier.slew_rate(capacitance, -1.0)
    worst = 0.0
    for frequency in FREQUENCIES:
        for voltage in VOLTAGES:
            drive = signal_from_dict({"type": "x2", "frequency": frequency,
                                      "amplitude": voltage, "dead_time": 0.0, "direction": 1})
            (window,) = slew_windows(drive, amplifier, capacitance)
            a = drive.pattern_duration
            closed = 2 * voltage / (rate + math.sqrt(rate**2 + 4 * voltage**2 / a**2))
            end = window.end - window.start if window.end > window.start else window.end
            worst = max(worst, abs(end - closed) / drive.period)
    return Measured(worst, detail=f"{len(FREQUENCIES) * len(VOLTAGES)} drives, "
                                  f"{np.float64(rate):.3g} V/s")
