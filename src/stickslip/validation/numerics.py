"""The kernel against an independent integrator (scipy LSODA) and its own step refinement."""

from __future__ import annotations

import numpy as np

from ..config import load_preset
from ..reference import moving_displacement
from ..simulate import convergence_check, simulate
from . import Measured, check

PERIODS = 4


@check("kernel-vs-lsoda-spa35xs", quantity="SPA35XS mean speed over periods 1–4: kernel over "
       "LSODA (rtol 1e-10) − 1", source="independent adaptive integration of the same model "
       "(scipy solve_ivp)", reference=0.0, unit="", abs_tol=5e-3, quick=False)
def _():
    motor = load_preset("SPA35XS")
    time, reference = moving_displacement(motor, PERIODS, method="LSODA", rtol=1e-10, atol=1e-14)
    dataset = simulate(motor, periods=PERIODS).dataset
    kernel = np.interp(time, dataset["time"].values, dataset["moving_displacement"].values)
    period = motor.drive.period

    def advance(curve):
        return curve[-1] - np.interp(period, time, curve)

    def plot(ax):
        ax.plot(time * 1e3, reference * 1e6, label="LSODA")
        ax.plot(time * 1e3, kernel * 1e6, "--", label="kernel")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("moving mass [µm]")
        ax.legend()
        ax.grid(alpha=0.3)

    return Measured(advance(kernel) / advance(reference) - 1, plot=plot)


@check("kernel-step-halving", quantity="SPA35XS mean speed change when the step is halved",
       source="convergence of the exact-propagation kernel (first-order contact force)",
       reference=0.0, unit="", abs_tol=5e-3)
def _():
    return convergence_check(load_preset("SPA35XS"), periods=10, halvings=1)["relative_changes"][0]
