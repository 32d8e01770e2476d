"""The batch of steady speeds and its stacked preparation: against one-by-one runs, a long
brute-force run and the closed-form exponential of a damped oscillator."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..config import load_preset
from ..experiments.batch import CONVERGED_SPREAD, period_positions, steady_speeds
from ..experiments.steady import brute_force_step
from ..expm import expm_stack
from ..simulate import simulate
from . import Measured, check


def _variant(motor, mass=1.0, preload=1.0, stiffness=1.0):
    slider, contact, actuator = motor.slider, motor.contact, motor.actuator
    return motor.replace(
        slider=dataclasses.replace(slider, mass=slider.mass * mass),
        contact=dataclasses.replace(contact, normal_force=contact.normal_force * preload),
        actuator=dataclasses.replace(actuator, stiffness=actuator.stiffness * stiffness))


@check("batch-vs-simulate", quantity="SPA35XS ±20 % variants: largest |batch − simulate| of the "
       "moving mass at the period ends over the largest |position|", source="the same runs "
       "one by one (simulate, the same fixed-step stepper)", reference=0.0, unit="",
       abs_tol=1e-9)
def _():
    base = load_preset("SPA35XS")
    motors = [_variant(base, 0.8, 1.2, 1.0), _variant(base, 1.2, 0.8, 1.2),
              _variant(base, 1.0, 1.0, 0.8)]
    worst = 0.0
    for motor, positions in zip(motors, period_positions(motors)):
        periods = positions.size - 1
        dataset = simulate(motor, periods).dataset
        ends = np.searchsorted(dataset["time"].values,
                               (np.arange(periods + 1) - 1e-9) * motor.drive.period)
        want = dataset["moving_displacement"].values[ends]
        worst = max(worst, float(np.max(np.abs(positions - want)) / np.max(np.abs(want))))
    return Measured(worst, detail=f"{len(motors)} motors")


@check("batch-steady-vs-brute-force", quantity="SPA35XS steady step: batch (stopped on its "
       "converged step) over 100 brute-force periods − 1", source="the motor's own long run; "
       "SPA35XS's steps never agree within 0.2 % before the settling bound (5 decay times of "
       "the slowest stuck mode, e^-5 of the start transient left)", reference=0.0, unit="",
       abs_tol=3e-3)
def _():
    motor = load_preset("SPA35XS")
    result = steady_speeds([motor], converged_spread=CONVERGED_SPREAD)[0]
    return Measured(result.step_size / brute_force_step(motor, 100) - 1,
                    detail=f"{result.periods} periods in the batch")


@check("expm-stack-damped-oscillator", quantity="exp(A·t) of x'' + 2ζωx' + ω²x = 0 "
       "(f = 5 kHz, ζ = 0.02, t = 0.1 µs … 2 ms): largest error over the largest entry",
       source="closed form of the damped free response", reference=0.0, unit="",
       abs_tol=1e-12)
def _():
    omega, zeta = 2 * np.pi * 5e3, 0.02
    wd, sigma = omega * np.sqrt(1 - zeta**2), zeta * omega
    A = np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])
    times = np.array([1e-7, 1e-5, 3e-4, 2e-3])
    worst = 0.0
    for t, E in zip(times, expm_stack(A[None] * times[:, None, None])):
        c, s, decay = np.cos(wd * t), np.sin(wd * t), np.exp(-sigma * t)
        closed = decay * np.array([[c + sigma / wd * s, s / wd],
                                   [-omega**2 / wd * s, c - sigma / wd * s]])
        worst = max(worst, float(np.max(np.abs(E - closed) / np.abs(closed).max(axis=0))))
    return worst
