"""The error-controlled kernel: its error against LSODA at tight tolerance, falling with the
tolerance, and the order of convergence of a fixed step (issue 11)."""

from __future__ import annotations

import math

import numpy as np

from ..compile import (DEFAULT_TOLERANCE, automatic_step, compile_motor, discretise_levels,
                       linear_part, presliding_part, stuck_poles, without_presliding)
from ..friction.laws import COULOMB, THRUST_COUPLING
from ..config import load_preset
from ..reference import moving_displacement
from ..simulate import run_compiled, simulate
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


def hold_error_column_departure(law: str = "lugre", h: float = 12.5e-6, levels: int = 3) -> float:
    """Largest |Γerr - exact| over max |exact| on SPA35XS's linear part, levels h·2^-l: the
    embedded estimate's columns (compile.discretise_levels) against quadrature of the exact
    response ∫0^h e^{A(h-s)}·B_c·w(s/h) ds to the force's departure w from its hold, σ² - σ for
    a force held linear (``law`` "lugre"), σ - 1 for one held at its end value ("coulomb");
    "presliding": the drift's column of the presliding part (compile.presliding_part), held
    linear."""
    from scipy.integrate import quad_vec
    from scipy.linalg import expm

    part = linear_part(load_preset("SPA35XS"))
    if law == "coulomb":
        part.law_ids = np.array([COULOMB])
    if law == "presliding":
        part = presliding_part(part)
    G_err = discretise_levels(part, [h], levels)[7][0]
    departure = (lambda r: r - 1.0) if law == "coulomb" else (lambda r: r * r - r)
    worst = 0.0
    for level in range(levels):
        step = h / 2 ** level
        exact, _ = quad_vec(lambda s: expm(part.A * (step - s)) @ part.B_contact[:, 0]
                            * departure(s / step), 0.0, step, epsabs=0, epsrel=1e-12)
        worst = max(worst, float(np.max(np.abs(G_err[level][:, 0] - exact))
                                 / np.max(np.abs(exact))))
    return worst


@check("kernel-hold-error-columns", quantity="SPA35XS: largest relative departure of the error "
       "estimate's columns Γerr from the exact response to a force's departure from its hold "
       "(linear and end-value holds, and the presliding part's drift, 3 levels)",
       source="closed form: quadrature of ∫ e^{A(h-s)} B_c w(s/h) ds", reference=0.0, unit="",
       abs_tol=1e-8)
def _():
    return max(hold_error_column_departure(law) for law in ("lugre", "coulomb", "presliding"))


def presliding_pole_departure(preset: str = "SPA35XS") -> float:
    """Largest distance of the presliding part's eigenvalues (compile.presliding_part) from the
    stuck system's poles and one at zero, over the largest pole: the bristle deflection z as a
    state is the relative displacement up to a constant while the drift is zero."""
    motor = load_preset(preset)
    part = linear_part(motor)
    expected = np.append(stuck_poles(motor, part), 0.0)
    found = np.linalg.eigvals(presliding_part(part).A)
    worst = max(float(np.min(np.abs(found - pole))) for pole in expected)
    return worst / float(np.max(np.abs(expected)))


@check("kernel-presliding-poles", quantity="SPA35XS: the presliding part's eigenvalues (the "
       "bristle spring inside the linear part, the drift held) against the stuck system's "
       "poles and zero, largest distance over the largest pole", source="identity: with no "
       "drift, z' = C_v·x makes z the relative displacement up to a constant",
       reference=0.0, unit="", abs_tol=1e-9)
def _():
    return presliding_pole_departure()


def solves(compiled) -> tuple[int, int]:
    """(steps taken, steps rejected) of the error-controlled kernel on a compiled motor."""
    done = np.zeros(2, dtype=np.int64)
    run_compiled(compiled, done=done)
    return compiled.record_time.size - 1, int(done[1])


@check("kernel-solves-at-the-fixed-step-accuracy", quantity="SPA35XS periods 1–4: contact "
       "solves (steps and rejected steps) of the loosest tolerance 1e-3…1e-5 within the "
       "automatic fixed step's error, over the fixed step's solves", source="error control: "
       "one solve per step (embedded estimate), long steps while the motor sticks; the fixed "
       "automatic step against LSODA (rtol 1e-10)", reference=0.5, unit="", abs_tol=0.5,
       quick=False)
def _():
    motor = load_preset("SPA35XS")
    reference = lsoda_reference(motor)
    fixed = error_against_reference(motor, PERIODS, reference,
                                    step=automatic_step(motor, linear_part(motor)))
    fixed_solves = compile_motor(motor, PERIODS).grid.step_set.size
    for tolerance in TOLERANCES:
        error = error_against_reference(motor, PERIODS, reference, tolerance=tolerance)
        if error <= fixed:
            taken, rejected = solves(compile_motor(motor, PERIODS, tolerance=tolerance))
            return Measured((taken + rejected) / fixed_solves,
                            detail=f"tolerance {tolerance:g}: error {error:.2e} (fixed step "
                                   f"{fixed:.2e}), {taken} steps + {rejected} rejected, fixed "
                                   f"step {fixed_solves}")
    return float("inf")


def single_contact_departure(periods: int = 2) -> float:
    """Largest |x_single - x_sweeps| over max |x| (every state, every record) of SPA35XS, both
    kernels (the fixed automatic step and the default tolerance): one contact solved by
    kernel.integrator._single_contact against the general Gauss-Seidel solve
    (_contact_forces), forced by a thrust-axis coupling of 1e-300 (1 + κF/F_N rounds to 1:
    the same physics, solved by the sweeps)."""

    motor = load_preset("SPA35XS")
    worst = 0.0
    for options in ({}, {"tolerance": DEFAULT_TOLERANCE}):
        compiled = compile_motor(motor, periods, **options)
        if compiled.levels is not None:  # the force held on every step, as by the sweeps
            compiled.levels = without_presliding(compiled.levels)
        single = run_compiled(compiled)[0]
        compiled = compile_motor(motor, periods, **options)
        params = compiled.part.law_params.copy()  # the cached linear part's stays as it is
        params[0, THRUST_COUPLING] = 1e-300
        compiled.part.law_params = params
        sweeps = run_compiled(compiled)[0]
        if sweeps.shape != single.shape:
            return float("inf")
        worst = max(worst, float(np.max(np.abs(sweeps - single)) / np.max(np.abs(single))))
    return worst


@check("kernel-single-contact-solve", quantity="SPA35XS 2 periods, both kernels: largest "
       "departure of the one-contact solve (scalars, no reference counting) from the general "
       "Gauss-Seidel contact solve, over the largest state", source="identity: the same "
       "implicit contact equation (friction.laws.contact_step) solved by both paths",
       reference=0.0, unit="", abs_tol=1e-12)
def _():
    return single_contact_departure()
