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
from . import Measured, check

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


@check("table5.4-tribometer-notch-mode",
       quantity="tribometer FEM geometry: notch-bending mode (default mesh, refinement 1)",
       source="thesis Table 5.4 (361 Hz)", reference=361.0, unit="Hz", rel_tol=0.05, quick=False)
def _():
    return Measured(notch_bending_frequency(1), detail="mesh convergence: docs/fem-convergence.md")


@check("table5.4-tribometer-notch-mode-converged",
       quantity="SPA-tribometer notch bending, FEM (refinement 2, 20 k nodes)",
       source="thesis Table 5.4 (361 Hz)", reference=361.0, unit="Hz", rel_tol=0.05,
       quick=False)
def _():
    return notch_bending_frequency(2)


@check("table3.1-tribometer-fr", quantity="SPA-tribometer BVD resonance f_r (modelling)",
       source="thesis Table 3.1", reference=731.0, unit="Hz", rel_tol=0.01)
def _():
    return _bvd().resonance_frequency


@check("table3.1-analogy-antiresonance", quantity="SPA-tribometer f_a through the "
       "electromechanical analogy (Table 5.3), modelling column", source="thesis Table 3.1",
       reference=770.0, unit="Hz", rel_tol=0.01)
def _():
    bvd = _bvd()
    return Measured(bvd.antiresonance_frequency,
                    detail=f"f_r {bvd.resonance_frequency:.4g} Hz, Cm/C0 "
                           f"{bvd.motional_capacitance / bvd.clamped_capacitance:.3g}")


@check("table3.1-tribometer-c0", quantity="SPA-tribometer clamped capacitance C0",
       source="thesis Table 3.1", reference=1.20e-6, unit="uF", rel_tol=0.005)
def _():
    return _bvd().clamped_capacitance


@check("table3.1-tribometer-cm", quantity="SPA-tribometer motional capacitance Cm",
       source="thesis Table 3.1", reference=0.13e-6, unit="uF", rel_tol=0.04)
def _():
    return _bvd().motional_capacitance


@check("table3.1-tribometer-lm", quantity="SPA-tribometer motional inductance Lm",
       source="thesis Table 3.1", reference=0.36, unit="H", rel_tol=0.014)
def _():
    return _bvd().motional_inductance


@check("table3.1-tribometer-fr-measured",
       quantity="SPA-tribometer |Y| maximum with the preset's damping",
       source="thesis Table 3.1 (measure)", reference=696.0, unit="Hz", rel_tol=0.05)
def _():
    return _bvd().admittance_extrema()[0]


@check("table3.1-tribometer-fa-measured",
       quantity="SPA-tribometer |Y| minimum with the preset's damping",
       source="thesis Table 3.1 (measure)", reference=771.0, unit="Hz", rel_tol=0.05)
def _():
    return _bvd().admittance_extrema()[1]


@check("s3.1.1.3-tribometer-static-stiffness", quantity="SPA-tribometer static stiffness at the "
       "pin (actuator in series with the hinge)", source="thesis §3.1.1.3 (1.2e6 N/m)",
       reference=1.2e6, unit="N/m", rel_tol=0.02)
def _():
    motor = load_preset("SPA-tribometer")
    structure = motor.structure.state_space(motor.actuator.stiffness, motor.actuator.damping)
    return 1.0 / structure.frequency_response(0.0)[0, 0, 1].real  # displacement per contact force


@check("fig3.8-tribometer-no-load-speed", quantity="SPA-tribometer no-load speed (lumped model, "
       "the preset's x² drive)", source="thesis Fig.3.8 (lumped sizing; measured 18–21 mm/s, "
       "§3.1.1.4)", reference=20e-3, unit="mm/s", rel_tol=0.10, quick=False)
def _():
    from ..simulate import simulate

    return simulate(load_preset("SPA-tribometer")).metrics()["mean_speed"]
