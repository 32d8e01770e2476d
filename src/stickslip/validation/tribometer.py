"""SPA-tribometer against the thesis: notch mode (Table 5.4), BVD (Table 3.1), speed (Fig.3.8).

The preset's actuator set (stroke, mass on the OM) is fitted to Table 3.1's f_r and f_a
(``data/targets/SPA-tribometer.toml``); Lm, Cm, the damped admittance extrema against the measured
column and Fig.3.8's speed are then predictions of that one set.
"""

from __future__ import annotations

import functools

import numpy as np

from ..config import load_preset
from ..electrical import bvd_from_motor
from ..fem.geometries import load_geometry
from ..fem.solver import frequency_analysis
from . import check

N_MODES = 6  # the actuation mode of the shipped geometry is the 5th


def notch_bending_frequency(refinement: int = 1) -> float:
    """Notch-bending frequency [Hz] of the shipped tribometer geometry: of the modes below the
    actuation mode (the one that moves most mass along x), the one that moves most mass along x,
    which the CEMPF keeps with the actuation mode (Fig.5.16)."""
    deck = load_geometry("tribometer", {"refinement": refinement}).deck
    modes = frequency_analysis(deck, N_MODES)
    along_x = modes.effective_mass[:, 0]
    actuation = int(np.argmax(along_x))
    return float(modes.frequencies[int(np.argmax(along_x[:actuation]))])


@functools.lru_cache(maxsize=1)
def _bvd():
    return bvd_from_motor(load_preset("SPA-tribometer"))


@check("tribometer-table5.4-notch", quantity="SPA-tribometer notch bending, FEM (refinement 1)",
       source="thesis Table 5.4", reference=361.0, unit="Hz", rel_tol=0.05, quick=False)
def _():
    return notch_bending_frequency(1)


@check("tribometer-table5.4-notch-converged",
       quantity="SPA-tribometer notch bending, FEM (refinement 2, 20 k nodes)",
       source="thesis Table 5.4", reference=361.0, unit="Hz", rel_tol=0.05, quick=False)
def _():
    return notch_bending_frequency(2)


@check("tribometer-table3.1-fr", quantity="SPA-tribometer BVD resonance f_r (modelling)",
       source="thesis Table 3.1", reference=731.0, unit="Hz", rel_tol=0.01)
def _():
    return _bvd().resonance_frequency


@check("tribometer-table3.1-fa", quantity="SPA-tribometer BVD anti-resonance f_a (modelling)",
       source="thesis Table 3.1", reference=770.0, unit="Hz", rel_tol=0.01)
def _():
    return _bvd().antiresonance_frequency


@check("tribometer-table3.1-c0", quantity="SPA-tribometer clamped capacitance C0",
       source="thesis Table 3.1", reference=1.20e-6, unit="uF", rel_tol=0.005)
def _():
    return _bvd().clamped_capacitance


@check("tribometer-table3.1-cm", quantity="SPA-tribometer motional capacitance Cm",
       source="thesis Table 3.1", reference=0.13e-6, unit="uF", rel_tol=0.04)
def _():
    return _bvd().motional_capacitance


@check("tribometer-table3.1-lm", quantity="SPA-tribometer motional inductance Lm",
       source="thesis Table 3.1", reference=0.36, unit="H", rel_tol=0.014)
def _():
    return _bvd().motional_inductance


@check("tribometer-table3.1-fr-measured",
       quantity="SPA-tribometer |Y| maximum with the preset's damping",
       source="thesis Table 3.1 (measure)", reference=696.0, unit="Hz", rel_tol=0.05)
def _():
    return _bvd().admittance_extrema()[0]


@check("tribometer-table3.1-fa-measured",
       quantity="SPA-tribometer |Y| minimum with the preset's damping",
       source="thesis Table 3.1 (measure)", reference=771.0, unit="Hz", rel_tol=0.05)
def _():
    return _bvd().admittance_extrema()[1]


@check("tribometer-fig3.8-speed", quantity="SPA-tribometer no-load speed (lumped model)",
       source="thesis Fig.3.8", reference=20e-3, unit="mm/s", rel_tol=0.10, quick=False)
def _():
    from ..simulate import simulate

    return simulate(load_preset("SPA-tribometer")).metrics()["mean_speed"]
