"""Checks of the SPA35XS preset (Table 5.1's lumped/LuGre motor) against §5.1.1, Fig.2.10 and
Fig.2.15: Fig.5.6's drive (x² + one pattern of dead time at 2 kHz), what the motor can reach, and
its hanging-mode load and power curves.

Fig.2.15 prints no number: the text (§2.2.4) gives the method -- the moving mass runs against a
spring, "results independent of the spring stiffness as long as it is sufficiently low" (Hunstig
et al. 2014) -- and the curves' form (load in black, power P = F·v in red, both directions,
Fig.6.12). What is checked is that: the blocked force's spread over a spring halved and doubled,
and the power curve of a line v = v0·(1 - F/F_b), whose maximum is v0·F_b/4 at F_b/2. The curves
are taken at Fig.2.12's full 150 V (the preset's own drive, just above the threshold, is Fig.5.6's).
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np

from ..compile import free_oscillation, linear_part
from ..config import load_preset
from ..experiments.batch import steady_speeds
from ..experiments.loadcurve import load_curves, spring_independence
from ..signals import make_signal
from . import Measured, check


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


def _full_voltage():
    motor = load_preset("SPA35XS")
    return motor.with_drive(dataclasses.replace(motor.drive, amplitude=150.0))  # Fig.2.12


@cache
def _curves():
    return load_curves(_full_voltage())


def _plot_curves(ax):
    for direction, curve in sorted(_curves().items(), reverse=True):
        style = "-" if direction > 0 else "--"
        ax.plot(curve.thrust, curve.velocity * 1e3, style, color="black")
        ax.plot(curve.thrust, curve.power * 1e3 * 10, style, color="tab:red")
    ax.set_xlabel("force [N]")
    ax.set_ylabel("speed [mm/s] (black), power ×10 [mW] (red)")
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.axvline(0.0, color="0.6", linewidth=0.8)


@check("fig2.15-spa35xs-spring-independence",
       quantity="SPA35XS blocked force, spread over the spring halved and doubled (x² 150 V)",
       source="thesis §2.2.4 / Fig.2.15 (hanging mode independent of a soft spring, Hunstig "
       "et al. 2014)", reference=0.0, unit="", abs_tol=0.05, quick=False)
def _():
    stiffness = _curves()[1].spring_stiffness
    study = spring_independence(_full_voltage(), [stiffness / 2, stiffness, 2 * stiffness])
    return study["blocked_force_spread"]


for _direction, _label in ((1, "forward"), (-1, "backward")):
    check(f"fig2.15-spa35xs-power-peak-force-{_label}",
          quantity=f"SPA35XS force at the power maximum over the blocked force, {_label} "
          "(x² 150 V)", source="Fig.2.15 (P = F·v of a line: maximum at F_b/2)",
          reference=0.5, unit="", rel_tol=0.15, quick=False)(
              lambda d=_direction: Measured(_curves()[d].max_power_force
                                            / _curves()[d].blocked_force, _plot_curves))
    check(f"fig2.15-spa35xs-power-maximum-{_label}",
          quantity=f"SPA35XS power maximum over v0·F_b/4, {_label} (x² 150 V)",
          source="Fig.2.15 (P = F·v of a line: v0·F_b/4)", reference=1.0, unit="",
          rel_tol=0.10, quick=False)(
              lambda d=_direction: _curves()[d].max_power
              / (_curves()[d].no_load_speed * _curves()[d].blocked_force / 4))
