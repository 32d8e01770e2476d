"""Electrical side against Table 3.1 (BVD of the tribometer), Eq.1.9–1.11 and the load time."""

from __future__ import annotations

import math

import numpy as np

from ..electrical import BVD, drive_power, load_time, max_frequency_at_full_voltage
from ..signals import make_signal
from . import Measured, check

# Table 3.1, SPA-tribometer translation mode, modelling column.
C0, CM, LM = 1.20e-6, 0.13e-6, 0.36
TABLE_3_1 = BVD(clamped_capacitance=C0, motional_capacitance=CM, motional_inductance=LM)
DV = 150.0  # [V]


def _admittance_plot(circuit):
    def plot(ax):
        frequency = np.linspace(600, 900, 3001)
        ax.semilogy(frequency, np.abs(circuit.admittance(frequency)), label="|Y| (Eq.1.9, Rm 1 Ω)")
        ax.axvline(731, ls="--", color="tab:red", label="f_r Table 3.1")
        ax.axvline(770, ls=":", color="tab:green", label="f_a Table 3.1")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|Y| [S]")
        ax.legend()
        ax.grid(alpha=0.3)

    return plot


@check("table3.1-resonance",
       quantity="f_r of the tribometer's BVD (C0 1.2 µF, Cm 0.13 µF, Lm 0.36 H)",
       source="thesis Table 3.1, Eq.1.10", reference=731.0, unit="Hz", rel_tol=0.02)
def _():
    return TABLE_3_1.resonance_frequency


@check("table3.1-antiresonance", quantity="f_a of the tribometer's BVD",
       source="thesis Table 3.1, Eq.1.10", reference=770.0, unit="Hz", rel_tol=0.02)
def _():
    return TABLE_3_1.antiresonance_frequency


@check("eq1.9-admittance-maximum", quantity="|Y| maximum of Eq.1.9 with Rm = 1 Ω (lossless f_r)",
       source="Eq.1.9–1.10: 1/(2π√(LmCm))", reference=1 / (2 * math.pi * math.sqrt(LM * CM)),
       unit="Hz", rel_tol=1e-4)
def _():
    circuit = BVD(C0, CM, LM, 1.0)
    return Measured(circuit.admittance_extrema()[0], plot=_admittance_plot(circuit))


@check("eq1.11-response-time", quantity="step response time t_r = 1/(2 f_r) of Table 3.1",
       source="thesis Eq.1.11 (0.68 ms)", reference=0.68e-3, unit="ms", rel_tol=0.02)
def _():
    return TABLE_3_1.response_time


@check("eq1.4-load-time", quantity="SPA35XS simulated x² drop time (0.3 µF, 150 V, 1 A amplifier)",
       source="Eq.1.4 (Q = C0·V) charged at I_lim: t_load = C·ΔV/I_lim",
       reference=load_time(0.3e-6, DV, 1.0), unit="µs", rel_tol=0.01)
def _():
    from ..config import load_preset
    from ..simulate import simulate

    import dataclasses

    motor = load_preset("SPA35XS")  # at the stated 150 V (its own drive is Fig.5.6's 43.3 V)
    motor = motor.with_drive(dataclasses.replace(motor.drive, amplitude=DV))
    dataset = simulate(motor, periods=2).dataset
    voltage, time = dataset["voltage"].values, dataset["time"].values
    steepest = float(np.min(np.gradient(voltage, time)))  # the slewed drop
    return motor.drive.amplitude / -steepest


@check("sine-drive-rms-current", quantity="RMS current of a 1 kHz 150 V sine into 1.2 µF",
       source="closed form: I_rms = π f C ΔV/√2", reference=math.pi * 1e3 * C0 * DV / math.sqrt(2),
       unit="mA", rel_tol=1e-6)
def _():
    return drive_power(make_signal("sine", frequency=1e3, amplitude=DV), capacitance=C0).rms_current


@check("x2-max-frequency-rise", quantity="x² highest frequency whose rise 2ΔV·f fits I_lim/C0",
       source="closed form: f = I_lim/(2 C0 ΔV)", reference=0.5 / (2 * C0 * DV), unit="Hz",
       rel_tol=1e-6)  # the peak slope is sampled on a grid
def _():
    x2 = make_signal("x2", frequency=1e3, amplitude=DV)
    return max_frequency_at_full_voltage(x2, C0, 0.5, drop_fraction=1.0)
