"""Checks of the SPA35XS preset (Table 5.1's lumped/LuGre motor) against §5.1.1 and Fig.2.10:
Fig.5.6's drive (x² + one pattern of dead time at 2 kHz) and what the motor can reach."""

from __future__ import annotations

import numpy as np

from ..compile import free_oscillation, linear_part
from ..config import load_preset
from ..experiments.batch import steady_speeds
from ..signals import make_signal
from . import check


@check("fig5.6-spa35xs-speed", quantity="SPA35XS speed under Fig.5.6's drive",
       source="thesis Fig.5.6 (§5.1.1)", reference=1.4e-3, unit="mm/s", rel_tol=0.10)
def _():
    return steady_speeds([load_preset("SPA35XS")])[0].mean_speed


@check("fig5.6-spa35xs-free-oscillation", quantity="SPA35XS free-oscillation frequency",
       source="thesis Fig.5.6 (§5.1.1)", reference=2400.0, unit="Hz", rel_tol=0.05)
def _():
    motor = load_preset("SPA35XS")
    return free_oscillation(motor, linear_part(motor))


@check("s5.1.1-spa35xs-reachable-speed",
       quantity="SPA35XS speed x² + one pattern of dead time, 4 kHz, 150 V",
       source="thesis §5.1.1 (\"30 mm/s can be reached\")", reference=30e-3, unit="mm/s",
       rel_tol=0.30, departure="the thesis names a speed that can be reached, a lower bound: "
       "the model's drive exceeds it by a third (40 mm/s)")
def _():
    motor = load_preset("SPA35XS")
    drive = make_signal("x2-delay", frequency=4000.0, amplitude=150.0)
    return steady_speeds([motor.with_drive(drive)])[0].mean_speed


@check("fig2.10-spa35xs-threshold", quantity="SPA35XS voltage threshold, x² 2 kHz + dead time",
       source="thesis Fig.2.10", reference=30.0, unit="V", rel_tol=0.50)
def _():
    # the zero of the line through the speeds at 30-50 V (speed linear in voltage, Fig.2.10)
    motor = load_preset("SPA35XS")
    voltages = np.array([30.0, 40.0, 50.0])
    speeds = [s.mean_speed for s in steady_speeds([motor.with_drive(make_signal(
        "x2", frequency=2000.0, amplitude=v, dead_time=0.5e-3)) for v in voltages])]
    slope, intercept = np.polyfit(voltages, speeds, 1)
    return float(-intercept / slope)
