"""Drive signals against their closed forms (Eq.6.4, Eq.6.8–6.11, Table 2.1) and quadrature."""

from __future__ import annotations

import math

import numpy as np

from ..signals import make_signal, stick_slip_acceleration_ratio
from . import Measured, check

DV = 150.0  # [V] the thesis' peak-to-peak voltage
F = 1000.0  # [Hz]
HARMONICS = 20


def _x2():
    return make_signal("x2", frequency=F, amplitude=DV)


def _qst2_closed_form():
    """A and the offset of Eq.6.4 for QST-2f: sin θ − sin 2θ/3 is extreme at cos θ = (3 − √41)/8."""
    phi = -math.acos((3 - math.sqrt(41)) / 8)
    lowest = math.sin(phi) - math.sin(2 * phi) / 3
    return DV / (-2 * lowest), -lowest


def _quadrature_coefficient(signal, n: int, kind: str) -> float:
    """a_n or b_n of Eq.6.9 by adaptive quadrature, split at the breakpoints (independent of
    the closed forms ``Signal.fourier`` uses)."""
    from scipy.integrate import quad

    period = signal.period
    points = [p for p in sorted(set(signal.breakpoints()) | {signal.pattern_duration})
              if 0 < p < period]
    weight = math.cos if kind == "a" else math.sin
    value = quad(lambda t: float(signal.voltage(t)) * weight(2 * math.pi * n * t / period), 0.0,
                 period, points=points or None, limit=400, epsabs=1e-12)[0]
    return 2 / period * value


def _plot_x2_series(a_n, b_n):
    n = np.arange(1, len(a_n) + 1)

    def plot(ax):
        ax.semilogy(n, np.abs(a_n), "o", label="|a_n| model")
        ax.semilogy(n, DV / (np.pi * n) ** 2, "-", label="ΔV/(πn)² (Eq.6.10)")
        ax.semilogy(n, np.abs(b_n), "s", label="|b_n| model")
        ax.semilogy(n, DV / (np.pi * n), "--", label="ΔV/(πn) (Eq.6.9)")
        ax.set_xlabel("harmonic n")
        ax.set_ylabel("coefficient [V]")
        ax.legend()
        ax.grid(alpha=0.3)

    return plot


@check("eq6.10-x2-mean", quantity="x² mean value a0 (ΔV/3)", source="thesis Eq.6.10",
       reference=DV / 3, unit="V", rel_tol=1e-12)
def _():
    return _x2().fourier(1)[0]


@check("eq6.10-x2-cosine-series", quantity="x² cosine coefficients a_n = ΔV/(πn)², worst n ≤ 20",
       source="thesis Eq.6.10", reference=0.0, unit="", abs_tol=1e-10)
def _():
    a0, a_n, b_n = _x2().fourier(HARMONICS)
    n = np.arange(1, HARMONICS + 1)
    worst = float(np.max(np.abs(a_n / (DV / (np.pi * n) ** 2) - 1)))
    return Measured(worst, plot=_plot_x2_series(a_n, b_n),
                    detail="largest relative deviation of a_n from ΔV/(πn)² over n = 1..20")


@check("eq6.9-x2-sine-series", quantity="x² sine coefficient b_1 (−ΔV/π by Eq.6.9)",
       source="thesis Eq.6.9 (Eq.6.10 prints −ΔV/n)", reference=-DV / math.pi, unit="V",
       rel_tol=1e-9)
def _():
    return float(_x2().fourier(1)[2][0])


@check("eq6.9-x2-quadrature", quantity="x² b_5 against adaptive quadrature of Eq.6.9",
       source="Eq.6.9 by scipy quad", reference=-DV / (5 * math.pi), unit="V", rel_tol=1e-7)
def _():
    return _quadrature_coefficient(_x2(), 5, "b")


@check("eq6.10-x2-delay-mean", quantity="x² with one pattern of dead time, mean a0 (ΔV/6)",
       source="thesis Eq.6.10", reference=DV / 6, unit="V", rel_tol=1e-12)
def _():
    return make_signal("x2-delay", frequency=F, amplitude=DV).fourier(1)[0]


@check("eq6.4-qst2-mean", quantity="QST-2f mean a0 = A·offset (Eq.6.4 normalised to ΔV)",
       source="thesis Eq.6.4, Eq.6.10", reference=math.prod(_qst2_closed_form()), unit="V",
       rel_tol=1e-10)
def _():
    return make_signal("qst2", frequency=F, amplitude=DV).fourier(1)[0]


@check("s6.2.3.2-qst2-acceleration-ratio", quantity="QST-2f stick/slip acceleration ratio",
       source="thesis §6.2.3.2 (\"3 for QST-2f\")", reference=3.0, unit="", abs_tol=0.1)
def _():
    return stick_slip_acceleration_ratio(make_signal("qst2", frequency=F, amplitude=DV))


@check("s6.2.3.2-qst3-acceleration-ratio", quantity="QST-3f stick/slip acceleration ratio",
       source="thesis §6.2.3.2 (4 for QST-3f)", reference=4.0, unit="", abs_tol=0.01)
def _():
    return stick_slip_acceleration_ratio(make_signal("qst3", frequency=F, amplitude=DV))


@check("eq6.11-ultrasonic-qst-weights", quantity="ultrasonic QST: 2nd/1st harmonic magnitude",
       source="thesis Eq.6.11", reference=0.34, unit="", rel_tol=1e-9)
def _():
    _, a_n, b_n = make_signal("ultrasonic-qst", frequency=F, amplitude=DV).fourier(2)
    magnitude = np.hypot(a_n, b_n)
    return magnitude[1] / magnitude[0]


@check("closed-form-sawtooth-a1", quantity="sawtooth (rise 70 %) a_1, Dirac-comb closed form",
       source="closed form: c_n = −ΔV(1 − e^{−2πinr})/(r(1−r)(2πn)²)",
       reference=float(2 * (-DV * (1 - np.exp(-2j * np.pi * 0.7))
                            / (0.7 * 0.3 * (2 * np.pi) ** 2)).real), unit="V", rel_tol=1e-9)
def _():
    return float(make_signal("sawtooth", frequency=F, amplitude=DV,
                             slow_phase_fraction=0.7).fourier(1)[1][0])


@check("table2.1-cycloid-peak-slope", quantity="cycloid (rise 80 %) peak rising slope 2ΔV/t_rise",
       source="closed form of the cycloid, Table 2.1", reference=2 * DV / (0.8 / F), unit="V/s",
       rel_tol=1e-9)
def _():
    signal = make_signal("cycloid", frequency=F, amplitude=DV, slow_phase_fraction=0.8)
    return float(signal.derivative(0.4 / F))
