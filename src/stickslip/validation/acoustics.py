"""Acoustics against IEC 61672-1 (A/C weighting table), IEC 61260-1 (bands) and Eq.6.1–6.3."""

from __future__ import annotations

import numpy as np

from ..acoustics import (
    a_weighting,
    c_weighting,
    level_at_distance,
    sound_pressure_level,
    sum_levels,
    third_octave_bands,
)
from . import Measured, check

# IEC 61672-1:2013 Table 3 at the nominal frequencies 10 Hz ... 20 kHz [dB], evaluated by the
# standard at the exact base-10 frequencies 1000·10^(n/10) Hz and rounded to 0.1 dB.
IEC_A = np.array([
    -70.4, -63.4, -56.7, -50.5, -44.7, -39.4, -34.6, -30.2, -26.2, -22.5,
    -19.1, -16.1, -13.4, -10.9, -8.6, -6.6, -4.8, -3.2, -1.9, -0.8,
    0.0, 0.6, 1.0, 1.2, 1.3, 1.2, 1.0, 0.5, -0.1, -1.1,
    -2.5, -4.3, -6.6, -9.3,
])  # fmt: skip
IEC_C = np.array([
    -14.3, -11.2, -8.5, -6.2, -4.4, -3.0, -2.0, -1.3, -0.8, -0.5,
    -0.3, -0.2, -0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    0.0, 0.0, -0.1, -0.2, -0.3, -0.5, -0.8, -1.3, -2.0, -3.0,
    -4.4, -6.2, -8.5, -11.2,
])  # fmt: skip
EXACT = 1000 * 10 ** (np.arange(-20, 14) / 10)
ROUNDING = 0.05  # [dB] half a step of the table's 0.1 dB


def _weighting_plot(function, table, name):
    def plot(ax):
        grid = np.geomspace(10, 20000, 400)
        ax.semilogx(grid, function(grid), label=f"{name} weighting (model)")
        ax.semilogx(EXACT, table, "o", ms=4, label="IEC 61672-1 table")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("weighting [dB]")
        ax.legend()
        ax.grid(alpha=0.3, which="both")

    return plot


@check("iec61672-a-table", quantity="A weighting, worst deviation from the table (34 bands)",
       source="IEC 61672-1:2013 Table 3", reference=0.0, unit="dB", abs_tol=ROUNDING)
def _():
    deviation = float(np.max(np.abs(a_weighting(EXACT) - IEC_A)))
    return Measured(deviation, plot=_weighting_plot(a_weighting, IEC_A, "A"))


@check("iec61672-c-table", quantity="C weighting, worst deviation from the table (34 bands)",
       source="IEC 61672-1:2013 Table 3", reference=0.0, unit="dB", abs_tol=ROUNDING)
def _():
    deviation = float(np.max(np.abs(c_weighting(EXACT) - IEC_C)))
    return Measured(deviation, plot=_weighting_plot(c_weighting, IEC_C, "C"))


@check("iec61672-a-100hz", quantity="A weighting at 100 Hz", source="IEC 61672-1:2013 Table 3",
       reference=-19.1, unit="dB", abs_tol=ROUNDING)
def _():
    return a_weighting(EXACT[10])


@check("iec61672-a-1khz", quantity="A weighting at 1 kHz (normalisation)",
       source="IEC 61672-1:2013 §5.4.11", reference=0.0, unit="dB", abs_tol=1e-9)
def _():
    return a_weighting(1000.0)


@check("iec61260-band-1khz-upper", quantity="1 kHz third-octave upper edge 1000·10^(1/20)",
       source="IEC 61260-1:2014 Eq.(4), base 10", reference=1000 * 10 ** 0.05, unit="Hz",
       rel_tol=1e-12)
def _():
    return next(band.upper for band in third_octave_bands() if band.nominal == 1000)


@check("table6.1-pain-threshold", quantity="level of 100 Pa (threshold of pain)",
       source="thesis Table 6.1", reference=134.0, unit="dB", abs_tol=0.5)
def _():
    return sound_pressure_level(100.0)


@check("table6.1-conversation", quantity="level of 0.02 Pa (conversation)",
       source="thesis Table 6.1", reference=60.0, unit="dB", abs_tol=0.5)
def _():
    return sound_pressure_level(0.02)


@check("eq6.3-distance-doubling", quantity="level drop for twice the distance (20·log10 2)",
       source="thesis Eq.6.3, spherical spreading", reference=20 * np.log10(2.0), unit="dB",
       abs_tol=1e-9)
def _():
    return 92.0 - level_at_distance(92.0, 0.3, 0.6)


@check("level-sum-two-equal-sources", quantity="two incoherent 80 dB sources (80 + 10·log10 2)",
       source="energetic sum, IEC 61672-1 Eq.(3)", reference=80 + 10 * np.log10(2.0), unit="dB",
       abs_tol=1e-9)
def _():
    return sum_levels([80.0, 80.0])
