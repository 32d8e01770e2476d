"""Checks of the SPA35XS preset (Table 5.1's lumped/LuGre motor) against §5.1.1, Fig.2.10 and
Fig.2.15: Fig.5.6's drive (x² + one pattern of dead time at 2 kHz), what the motor can reach, the
shape of Fig.2.10's speed map, and its hanging-mode load and power curves.

Fig.2.10 (§2.2.3.2) gives a shape, two numbers: a threshold ≈ 30 V, speed linear in voltage below
the first resonance (≈ 500 Hz on the measured motor; 2.3 kHz on Table 5.1's chain, Fig.5.7), a
strong rise at the resonance, a fall beyond. The threshold of a line is where the line through the
speeds above it meets zero; the map's own threshold (5 % of the largest speed) lies higher on a
line by 0.05·(150 V − 30 V) = 6 V, and its check is in ``validation/thesis_motors.py``.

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

from ..compile import free_oscillation, linear_part, stuck_modes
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


REACH_VOLTAGE = 150.0  # [V] Fig.2.12's full voltage (Fig.5.6's drive runs just above threshold)
REACH_STEP = 250.0  # [Hz] the frequencies tried, up to the first resonance


@check("s5.1.1-spa35xs-reachable-speed",
       quantity="SPA35XS largest speed below its first resonance (the 2.3 kHz free oscillation): "
                "x² with and without one pattern of dead time (Fig.5.6's family), 150 V, every "
                "250 Hz the amplifier follows",
       source="thesis §5.1.1 (\"30 mm/s can be reached\"); §2.2.3.2 footnote 4: nominal speed "
              "is \"a speed obtained below the resonance frequencies\"",
       reference=30e-3, unit="mm/s", rel_tol=0.30)
def _():
    from ..compile import check_amplifier
    from ..errors import AmplifierLimitError

    motor = load_preset("SPA35XS")
    resonance = free_oscillation(motor, linear_part(motor))
    driven = []
    for name in ("x2", "x2-delay"):
        for frequency in np.arange(REACH_STEP, resonance, REACH_STEP):
            candidate = motor.with_drive(make_signal(name, frequency=float(frequency),
                                                     amplitude=REACH_VOLTAGE))
            try:
                check_amplifier(candidate)
            except AmplifierLimitError:
                continue
            driven.append((name, float(frequency), candidate))
    speeds = [s.mean_speed for s in steady_speeds([m for *_, m in driven])]
    best = int(np.argmax(speeds))
    name, frequency, _ = driven[best]
    return Measured(speeds[best], detail=f"{name} at {frequency:g} Hz, of {len(driven)} drives "
                                         f"up to {resonance:.0f} Hz")


FIG_2_10_VOLTAGES = (60.0, 90.0, 120.0)  # [V], the linear range at 300 Hz (Fig.2.10's blue area)
FIG_2_10_FREQUENCY = 300.0  # [Hz], below Fig.2.10's first resonance
SHAPE_VOLTAGE = 100.0  # [V], a mid-range voltage for the speed-against-frequency shape


def _x2_speeds(pairs, dead_time=None) -> list[float]:
    """Steady speeds [m/s] of the preset under x² at (frequency, voltage) pairs."""
    motor = load_preset("SPA35XS")
    return [s.mean_speed for s in steady_speeds([motor.with_drive(make_signal(
        "x2", frequency=f, amplitude=v, dead_time=dead_time)) for f, v in pairs])]


def _line_zero(frequency: float, voltages, dead_time=None) -> float:
    """Voltage [V] where the line through the speeds at ``voltages`` meets zero (Fig.2.10's
    threshold of a linear rise)."""
    speeds = _x2_speeds([(frequency, v) for v in voltages], dead_time)
    slope, intercept = np.polyfit(voltages, speeds, 1)
    return float(-intercept / slope)


@check("fig2.10-spa35xs-threshold", quantity="SPA35XS voltage threshold, x² 2 kHz + dead time",
       source="thesis Fig.2.10", reference=30.0, unit="V", rel_tol=0.50)
def _():
    return _line_zero(2000.0, [30.0, 40.0, 50.0], dead_time=0.5e-3)  # Fig.5.6's drive


@check("fig2.10-spa35xs-line-threshold-300hz",
       quantity="SPA35XS x² 300 Hz: zero of the line through the speeds at 60, 90, 120 V",
       source="thesis Fig.2.10 (threshold ≈ 30 V, linear rise below ≈ 500 Hz)", reference=30.0,
       unit="V", rel_tol=0.20)
def _():
    return _line_zero(FIG_2_10_FREQUENCY, FIG_2_10_VOLTAGES)


@cache
def _frequency_shape() -> tuple[float, float, float, float]:
    """(first stuck mode [Hz], speeds [m/s] at 300 Hz, at that mode and at 1.3 × it), x² 100 V."""
    motor = load_preset("SPA35XS")
    resonance = float(stuck_modes(motor, linear_part(motor))[0][0])
    low, peak, beyond = _x2_speeds([(FIG_2_10_FREQUENCY, SHAPE_VOLTAGE),
                                    (resonance, SHAPE_VOLTAGE), (1.3 * resonance, SHAPE_VOLTAGE)])
    return resonance, low, peak, beyond


@check("fig2.10-spa35xs-resonance-rise",
       quantity="SPA35XS x² 100 V: step at the first stuck mode over the step at 300 Hz",
       source="thesis Fig.2.10 (§2.2.3.2: \"speed drastically increases\" at the first "
       "resonance; the text gives no factor)", reference=2.0, unit="", rel_tol=0.5)
def _():
    # step = speed / frequency: below the resonance it is the same at every frequency (Eq.1.12)
    resonance, low, peak, _ = _frequency_shape()
    return (peak / resonance) / (low / FIG_2_10_FREQUENCY)


@check("fig2.10-spa35xs-fall-beyond-resonance",
       quantity="SPA35XS x² 100 V: speed at 1.3 × the first stuck mode over the speed at it",
       source="thesis Fig.2.10 (§2.2.3.2: speed decreases when the frequency is too high; no "
       "number)", reference=0.5, unit="", abs_tol=0.45)
def _():
    _, _, peak, beyond = _frequency_shape()
    return beyond / peak


@check("fig2.12-spa35xs-asymmetry",
       quantity="SPA35XS (as shipped) speed asymmetry (|v+| - |v-|)/mean at 150 V, x² + dead "
       "time 2 kHz", source="thesis Fig.2.12 (10-15 %, §2.2.3.3); attributed to the actuator "
       "(contraction_force_ratio, validation/asymmetry.py)", reference=0.125, unit="%",
       abs_tol=0.025)
def _():
    from .asymmetry import fig_2_12_motor, speed_asymmetry

    return speed_asymmetry(fig_2_12_motor(symmetric=False))[2]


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
          rel_tol=0.10, quick=False,
          departure="the load curve bulges above the line (1.14 forward, 1.13 backward) with "
                    "the damped casing (Q = 2) that makes Fig.2.10's speed linear in voltage; "
                    "the power maximum still lies at F_b/2. A stick-slip load curve need not "
                    "be a line: the exact Coulomb solution of the same drive on a rigid "
                    "structure (experiments/coulomb_drive.py) holds its speed to 0.9 F_b, a "
                    "power maximum of 3.3 v0·F_b/4 at 0.93 F_b (F_b 1.44 N = 0.72 μs·F_N, the "
                    "model's 0.71 N)")(
              lambda d=_direction: _curves()[d].max_power
              / (_curves()[d].no_load_speed * _curves()[d].blocked_force / 4))
