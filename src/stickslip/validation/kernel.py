"""The error-controlled kernel: its error against LSODA at tight tolerance, falling with the
tolerance, and the order of convergence of a fixed step (issue 11)."""

from __future__ import annotations

import math

import numpy as np

from ..compile import DEFAULT_TOLERANCE, automatic_step, linear_part
from ..config import load_preset
from ..reference import moving_displacement
from ..simulate import simulate
from . import Measured, check

PERIODS = 4
TOLERANCES = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
# The reference sampled finely enough that interpolating it adds nothing (50 ns on SPA35XS).
REFERENCE_SAMPLES_PER_PERIOD = 20000


def lsoda_reference(motor, periods: int = PERIODS):
    """(time, moving-mass displacement) of scipy LSODA at rtol 1e-10, atol 1e-14."""
    return moving_displacement(motor, periods, rtol=1e-10, atol=1e-14,
                               samples_per_period=REFERENCE_SAMPLES_PER_PERIOD)


def error_against_reference(motor, periods: int, reference, **options) -> float:
    """Largest |x_kernel − x_reference| at the kernel's own steps over max |x_reference|
    (``options``: simulate's ``tolerance`` or ``step``)."""
    time, x = reference
    dataset = simulate(motor, periods, **options).dataset
    own = np.interp(dataset["time"].values, time, x)
    return float(np.max(np.abs(dataset["moving_displacement"].values - own)) / np.max(np.abs(x)))


@check("kernel-default-tolerance-vs-lsoda", quantity="SPA35XS periods 1–4: largest moving-mass "
       "error at the default tolerance over its stroke", source="scipy LSODA at rtol 1e-10 on "
       "the same model (reference.py)", reference=0.0, unit="", abs_tol=1e-3, quick=False)
def _():
    motor = load_preset("SPA35XS")
    return error_against_reference(motor, PERIODS, lsoda_reference(motor),
                                   tolerance=DEFAULT_TOLERANCE)


@check("kernel-error-falls-with-tolerance", quantity="SPA35XS periods 1–4: tolerances "
       "1e-3…1e-5 whose error is not below the previous one's", source="error control: the "
       "error against LSODA (rtol 1e-10) decreases monotonically with the tolerance",
       reference=0.0, unit="", abs_tol=0.0, quick=False)
def _():
    motor = load_preset("SPA35XS")
    reference = lsoda_reference(motor)
    errors = [error_against_reference(motor, PERIODS, reference, tolerance=t)
              for t in TOLERANCES]

    def plot(ax):
        ax.loglog(TOLERANCES, errors, "o-")
        ax.set_xlabel("tolerance")
        ax.set_ylabel("largest error / stroke")
        ax.grid(alpha=0.3, which="both")

    rises = sum(b >= a for a, b in zip(errors[:-1], errors[1:]))
    return Measured(float(rises), plot=plot,
                    detail=", ".join(f"{t:g}: {e:.2e}" for t, e in zip(TOLERANCES, errors)))


@check("kernel-fixed-step-order", quantity="SPA35XS periods 1–4: lowest observed order of the "
       "fixed step's error against LSODA (h → h/2 → h/4 from the automatic step)",
       source="second-order scheme (exact linear part, implicit contact force linear over the "
       "step), lower across the stick-slip transitions", reference=2.0, unit="", abs_tol=1.0,
       quick=False)
def _():
    motor = load_preset("SPA35XS")
    reference = lsoda_reference(motor)
    h = automatic_step(motor, linear_part(motor))
    errors = [error_against_reference(motor, PERIODS, reference, step=h / 2**k)
              for k in range(3)]
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    return Measured(min(orders), detail=", ".join(f"{e:.2e}" for e in errors))
