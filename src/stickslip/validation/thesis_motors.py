"""The thesis' motors: speeds, modes and thresholds the thesis measured or simulated
(Fig.5.6–5.7, Fig.6.6–6.7, Fig.2.10; the tribometer's Fig.3.8, Table 3.1 and Table 5.4 are in
``validation/tribometer.py``, Fig.6.13's speeds, forces and levels on SPA-noise in
``validation/presets_chapter6.py``).

References are the thesis' numbers. Where today's presets miss them the check keeps the thesis'
value and tolerance and states the measured cause as ``departure``.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..config import load_preset
from ..signals import make_signal
from ..simulate import simulate
from . import Measured, check

PERIODS = 20


# -- Fig.5.6 and Fig.5.7: SPA35XS ---------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _spa35xs_default():
    return simulate(load_preset("SPA35XS"), periods=PERIODS)


@check("fig5.6-free-oscillation", quantity="SPA35XS free oscillation of the oscillating mass",
       source="thesis Fig.5.6 (≈ 2400 Hz, measure and simulation)", reference=2400.0, unit="Hz",
       rel_tol=0.05)
def _():
    result = _spa35xs_default()

    def plot(ax):
        dataset = result.dataset
        keep = dataset["time"].values >= dataset["time"].values[-1] - 3 * dataset.attrs["period"]
        t_ms = dataset["time"].values[keep] * 1e3
        ax.plot(t_ms, dataset["oscillating_displacement"].values[keep] * 1e6, label="OM")
        ax.plot(t_ms, dataset["moving_displacement"].values[keep] * 1e6, label="MM")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("displacement [µm]")
        ax.legend()
        ax.grid(alpha=0.3)

    return Measured(result.metrics()["free_oscillation_frequency"], plot=plot)


# The preset's 43.3 V is fitted to this speed (Fig.5.6 states no voltage): the check keeps the
# fit true, it predicts nothing.
@check("fig5.6-speed", quantity="SPA35XS speed with its Fig.5.6 drive (x² + dead time, 2 kHz, "
       "voltage fitted to it)", source="thesis Fig.5.6 (1.4 mm/s)", reference=1.4e-3,
       unit="mm/s", rel_tol=0.30)
def _():
    return _spa35xs_default().metrics()["mean_speed"]


def _stuck_mode(index: int) -> float:
    from ..compile import linear_part, stuck_modes

    motor = load_preset("SPA35XS")
    return float(stuck_modes(motor, linear_part(motor))[0][index])


@check("fig5.7-first-actuation-mode", quantity="SPA35XS linearised (stuck) first mode",
       source="thesis Fig.5.7 (lumped model 2400 Hz; laser 2367 Hz)", reference=2400.0,
       unit="Hz", rel_tol=0.05)
def _():
    return _stuck_mode(0)


@check("fig5.7-second-actuation-mode", quantity="SPA35XS linearised (stuck) second mode",
       source="thesis Fig.5.7 (lumped model 5742 Hz; laser 5515 Hz)", reference=5742.0,
       unit="Hz", rel_tol=0.05)
def _():
    return _stuck_mode(1)


# -- Fig.6.6 and Fig.6.7: LSPA35XS on a stiff and a soft link -----------------------------------
@check("fig6.6-lspa35xs-stiff-link", quantity="LSPA35XS speed, 1e7 N/m actuator-base link",
       source="thesis Fig.6.6 (17 mm/s)", reference=17e-3, unit="mm/s", rel_tol=0.30)
def _():
    return simulate(load_preset("LSPA35XS"), periods=PERIODS).metrics()["mean_speed"]


@check("fig6.7-lspa35xs-soft-link", quantity="LSPA35XS speed, 1e3 N/m actuator-base link",
       source="thesis Fig.6.7 (6 mm/s)", reference=6e-3, unit="mm/s", rel_tol=0.30, quick=False)
def _():
    stiff = load_preset("LSPA35XS")
    # Q = 5 on the 1 g casing on 1e3 N/m; the 160 Hz casing mode takes ~70 periods to settle.
    soft = stiff.replace(structure=dataclasses.replace(
        stiff.structure, ground_stiffness=1e3, ground_damping=np.sqrt(1e3 * 1e-3) / 5))
    return simulate(soft, periods=100).metrics()["mean_speed"]


# -- Fig.2.10: threshold voltage ------------------------------------------------------------------
@check("fig2.10-threshold-voltage", quantity="SPA35XS threshold voltage, x² at 300 Hz "
       "(below the first resonance)", source="thesis Fig.2.10 (≈ 30 V)", reference=30.0,
       unit="V", rel_tol=0.30, quick=False)
def _():
    from ..experiments.speedmap import speed_map

    motor = load_preset("SPA35XS")
    motor = motor.with_drive(make_signal("x2", frequency=300.0, amplitude=150.0))
    voltages = np.arange(5.0, 151.0, 5.0)
    dataset = speed_map(motor, [300.0], voltages, directions=(1,), workers=1, progress=False)
    speed = dataset["mean_speed"].values[0, 0]
    threshold = float(dataset["threshold_voltage"].values[0, 0])

    def plot(ax):
        ax.plot(voltages, speed * 1e3, "o-", label="model, 300 Hz")
        ax.axvline(30.0, ls="--", color="0.4", label="Fig.2.10 threshold ≈ 30 V")
        ax.axvline(threshold, ls=":", color="tab:red", label=f"model threshold {threshold:.3g} V")
        ax.set_xlabel("voltage [V]")
        ax.set_ylabel("speed [mm/s]")
        ax.legend()
        ax.grid(alpha=0.3)

    return Measured(threshold, plot=plot)


# -- hybrid model: the modal form of a chain is the chain (§5.1.2) -------------------------------
@check("s5.1.2-hybrid-equals-lumped", quantity="SPA35XS on its own chain's modes (two-way, rigid "
       "casing): relative speed difference to the lumped chain",
       source="exact modal form of a linear chain (thesis §5.1.2, Eq.5.10)", reference=0.0,
       unit="", abs_tol=5e-3)
def _():
    from ..compile import automatic_step, linear_part
    from ..structure.lumped import LumpedStructure
    from ..structure.modal_structure import ModalStructure, lumped_modal_model

    motor = load_preset("SPA35XS")
    motor = motor.replace(structure=LumpedStructure(motor.structure.oscillating_mass))
    model = lumped_modal_model(motor.structure, motor.actuator.stiffness, motor.actuator.damping)
    twin = motor.replace(structure=ModalStructure(model, "two-way"))
    step = automatic_step(motor, linear_part(motor))
    lumped = simulate(motor, 10, step).metrics()["mean_speed"]
    modal = simulate(twin, 10, step).metrics()["mean_speed"]
    return modal / lumped - 1


# -- Fig.2.10 and Eq.1.12: speed against frequency and voltage -----------------------------------
def _spa35xs_speed(frequency: float, voltage: float) -> float:
    motor = load_preset("SPA35XS")
    motor = motor.with_drive(make_signal("x2", frequency=frequency, amplitude=voltage))
    return simulate(motor, periods=10).metrics()["mean_speed"]


@check("eq1.12-speed-proportional-to-frequency", quantity="SPA35XS x² 150 V: speed at 200 Hz over "
       "speed at 100 Hz", source="Eq.1.12 (one step per period far below resonance), Fig.2.10",
       reference=2.0, unit="", rel_tol=0.10)
def _():
    return _spa35xs_speed(200.0, 150.0) / _spa35xs_speed(100.0, 150.0)


@check("fig2.10-speed-linear-in-voltage", quantity="SPA35XS x² 300 Hz: speed slope 90–120 V over "
       "slope 60–90 V", source="thesis Fig.2.10 (linear increase of speed with voltage below "
       "≈ 500 Hz)", reference=1.0, unit="", abs_tol=0.30)
def _():
    # 1.03, 2.37, 3.41 mm/s: linear once the casing's ringing is damped (Q = 2, SPA35XS.toml);
    # with Q = 5 the moving mass rode it back and the speed saturated (1.33, 1.70, 1.74 mm/s)
    low, middle, high = (_spa35xs_speed(300.0, v) for v in (60.0, 90.0, 120.0))
    return (high - middle) / (middle - low)


@check("fig6.11-dead-time-halves-fundamental", quantity="x² with one pattern of dead time at "
       "800 Hz: acoustic fundamental", source="thesis Fig.6.11-c (period 2/f: 400 Hz)",
       reference=400.0, unit="Hz", rel_tol=1e-9)
def _():
    from ..noise import relative_estimate

    motor = load_preset("SPA-noise")  # Fig.6.9-6.11's motor, 800 Hz, 150 V
    return relative_estimate(motor.with_drive(make_signal(
        "x2-delay", frequency=800.0, amplitude=150.0))).acoustic_fundamental
