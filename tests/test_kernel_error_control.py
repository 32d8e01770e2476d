"""The error-controlled kernel: convergence at every step length, error vs tolerance, the
adaptive reference (scipy LSODA at tight tolerance)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset, simulate
from stickslip.compile import (DEFAULT_TOLERANCE, MIN_STEPS_PER_PATTERN_GIVEN, automatic_step,
                               checked_tolerance, compile_motor, discretise, discretise_levels,
                               input_corners, linear_part, presliding_part, without_presliding)
from stickslip.config import preset_names
from stickslip.errors import ConfigError
from stickslip.friction.laws import COULOMB
from stickslip.simulate import run_compiled, to_dataset
from stickslip.validation import REGISTRY, evaluate
from stickslip.validation.kernel import (error_against_reference,
                                         hold_error_column_departure, lsoda_reference,
                                         presliding_pole_departure, solves)

STEP_FACTORS = np.geomspace(0.05, 20.0, 50)


@pytest.fixture(scope="module")
def spa35xs_reference():
    motor = load_preset("SPA35XS")
    return motor, lsoda_reference(motor, 4)


@pytest.mark.parametrize("name", preset_names())
def test_every_step_factor_converges_on_every_preset(name):
    # 50 fixed steps from 0.05x to 20x the automatic step (the longest a given step may be:
    # 1/10 of the pattern): a step whose contact solve does not converge is halved, so every run
    # ends, and each lands near the finest run (the coarsest steps are 20x too long for the
    # accuracy, not for the solve).
    motor = load_preset(name)
    h = automatic_step(motor, linear_part(motor))
    longest = motor.drive.pattern_duration / MIN_STEPS_PER_PATTERN_GIVEN
    travel = []
    for factor in STEP_FACTORS:
        dataset = simulate(motor, 1, step=min(factor * h, longest)).dataset
        x = dataset["moving_displacement"].values
        assert np.all(np.isfinite(x))
        travel.append(x[-1])
    travel = np.array(travel)
    stroke = motor.actuator.free_stroke * motor.drive.amplitude / motor.actuator.max_voltage
    assert np.all(np.abs(travel - travel[0]) <= 0.5 * stroke)


def test_the_halved_steps_are_the_exact_discretisation():
    # Each level squared is the coarser level: the ladder from one exponential equals the
    # discretisation computed directly at every level.
    motor = load_preset("SPA35XS")
    part = linear_part(motor)
    h = 12.5e-6
    levels = discretise_levels(part, [h], 9)
    for level in (0, 4, 8):
        direct = discretise(part, h / 2 ** level)
        for ladder, exact in zip((levels[0], levels[1], levels[2], levels[4], levels[5],
                                  levels[6]), direct):
            scale = np.max(np.abs(exact))
            np.testing.assert_allclose(ladder[0, level].reshape(exact.shape), exact, rtol=0,
                                       atol=1e-9 * scale)


def test_error_decreases_monotonically_with_the_tolerance(spa35xs_reference):
    motor, reference = spa35xs_reference
    tolerances = [1e-3, 3e-4, 1e-4, 3e-5, 1e-5]
    errors = [error_against_reference(motor, 4, reference, tolerance=t) for t in tolerances]
    assert all(a > b for a, b in zip(errors[:-1], errors[1:])), errors
    # And the cost rises as it falls: more steps for a smaller tolerance.
    steps = [simulate(motor, 4, tolerance=t).dataset.sizes["time"] for t in tolerances]
    assert all(a < b for a, b in zip(steps[:-1], steps[1:])), steps


def test_default_tolerance_is_at_least_as_accurate_as_the_automatic_step(spa35xs_reference):
    motor, reference = spa35xs_reference
    automatic = error_against_reference(motor, 4, reference,
                               step=automatic_step(motor, linear_part(motor)))
    controlled = error_against_reference(motor, 4, reference, tolerance=DEFAULT_TOLERANCE)
    assert controlled <= automatic
    assert controlled < 1e-3  # the thesis motor's 4 periods within 0.1 % of LSODA


def test_fixed_step_order_check_passes():
    # The fixed step's error against LSODA falls by 2-4x per halving (order 1-2: second order
    # between the stick-slip transitions, less across them).
    import stickslip.validation.kernel  # noqa: F401 - registers the kernel's checks

    outcome = evaluate(REGISTRY["kernel-fixed-step-order"])
    assert outcome.status == "pass", outcome


def test_error_controlled_steps_are_long_in_stick_and_short_around_slip():
    motor = load_preset("SPA35XS")
    dataset = simulate(motor, 4, tolerance=DEFAULT_TOLERANCE).dataset
    time = dataset["time"].values
    steps = np.diff(time)
    slipping = np.abs(np.diff(dataset["moving_displacement"].values)
                      - np.diff(dataset["oscillating_displacement"].values)) / steps > 1e-3
    assert steps.max() / steps.min() >= 16
    assert np.median(steps[slipping]) < np.median(steps[~slipping])


def test_continuing_an_error_controlled_run_is_the_longer_run():
    # The kernel's step history (the last two step lengths, the level) travels in the run
    # state: 3 + 3 periods take the 6-period run's steps, to rounding.
    motor = load_preset("SPA35XS")
    first = simulate(motor, 3, tolerance=DEFAULT_TOLERANCE)
    second = simulate(motor, 3, tolerance=DEFAULT_TOLERANCE, start=first.final_state)
    single = simulate(motor, 6, tolerance=DEFAULT_TOLERANCE).dataset
    time = np.concatenate([first.dataset["time"].values,
                           second.dataset["time"].values[1:] + 3 * motor.drive.period])
    joined = np.concatenate([first.dataset["moving_displacement"].values,
                             second.dataset["moving_displacement"].values[1:]])
    np.testing.assert_allclose(time, single["time"].values, rtol=0, atol=1e-15)
    scale = float(np.max(np.abs(joined)))
    np.testing.assert_allclose(joined, single["moving_displacement"], rtol=0, atol=1e-9 * scale)


def test_step_and_tolerance_together_are_refused():
    motor = load_preset("SPA35XS")
    with pytest.raises(ConfigError, match="step or a tolerance"):
        compile_motor(motor, 2, step=1e-6, tolerance=1e-4)


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.text(),
                 st.booleans(), st.none()))
def test_any_tolerance_is_accepted_in_range_or_a_config_error(value):
    try:
        tolerance = checked_tolerance(value)
    except ConfigError as error:
        assert "tolerance" in str(error) and "\n" not in str(error)
        return
    assert 0 < tolerance <= 0.1 and math.isfinite(tolerance)
    assert float(value) == tolerance


def test_default_tolerance_and_progress_count_the_base_steps():
    motor = load_preset("SPA35XS")
    compiled = compile_motor(motor, 2, tolerance=DEFAULT_TOLERANCE)
    seen = []
    result = simulate(motor, 2, tolerance=DEFAULT_TOLERANCE,
                      progress=lambda done, total: seen.append((done, total)))
    assert seen[-1] == (compiled.grid.step_set.size, compiled.grid.step_set.size)
    assert result.dataset.attrs["tolerance"] == DEFAULT_TOLERANCE
    x, _, _ = run_compiled(compiled)
    column = compiled.part.state_names.index("moving_velocity")
    np.testing.assert_array_equal(x[:, column], result.dataset["moving_velocity"].values)


@pytest.mark.parametrize("law", ["lugre", "coulomb", "presliding"])
def test_hold_error_columns_are_the_response_to_the_departure_from_the_hold(law):
    # Γerr (the embedded error estimate's columns) against quadrature of the exact response to
    # the force's departure from its hold: σ² - σ held linear (bristle laws, and the drift of
    # the presliding part), σ - 1 held at the end value (Coulomb).
    assert hold_error_column_departure(law) < 1e-8


def test_the_presliding_part_is_the_stuck_system_with_the_deflection_as_a_state():
    # With no drift, z' = C_v·x: the presliding part's poles are the stuck system's and a zero.
    assert presliding_pole_departure() < 1e-9
    outcome = evaluate(REGISTRY["kernel-presliding-poles"])
    assert outcome.status == "pass", outcome


@pytest.mark.parametrize("change", ["coulomb", "two motors", "separation"])
def test_the_presliding_step_applies_to_one_bristle_contact_at_a_constant_normal_force(change):
    motor = load_preset("SPA35XS")
    assert presliding_part(linear_part(motor)) is not None
    part = linear_part(motor)
    if change == "coulomb":
        part.law_ids = np.array([COULOMB])
    elif change == "two motors":
        part.law_ids = np.repeat(part.law_ids, 2)
    else:
        part.normal_source = np.array([1])
    assert presliding_part(part) is None


@pytest.mark.parametrize("name", ["SPA-noise", "LSPA35XS"])
def test_the_error_falls_with_the_tolerance_on_other_one_contact_presets(name):
    # The presliding step on two more motors of one LuGre contact (a 2.5 g bench slider at
    # 800 Hz; the linear SPA): the error against LSODA falls with every tolerance.
    motor = load_preset(name)
    reference = lsoda_reference(motor, 4)
    errors = [error_against_reference(motor, 4, reference, tolerance=t)
              for t in (3e-4, 1e-4, 3e-5, 1e-5)]
    assert all(later < earlier for earlier, later in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-4


def _stuck_velocity_reversals(dataset, period):
    """Sign changes of the contact's relative velocity in the last period's stuck phases (the
    drop at half the pattern and its slip excluded)."""
    time = dataset["time"].values
    relative = dataset["moving_velocity"].values - dataset["oscillating_velocity"].values
    phase = time % period / period
    last = time >= time[-1] - period * (1 - 1e-9)
    stuck = last & ((phase < 0.5) | (phase > 0.65))
    return int(np.sum(np.diff(np.sign(relative[stuck])) != 0))


def test_the_error_controlled_kernel_does_not_ring_where_the_contact_sticks():
    # Held on its parabola, the bristle force of the stuck contact makes the step a two-step
    # method whose parasitic root leaves the unit circle at ωh ≈ 1.7 of the bristle mode
    # (~53-82 kHz on SPA35XS): at a loose tolerance the force-held kernel rang there, its
    # relative velocity changing sign from step to step. The presliding step carries that
    # mode exactly: as few reversals as a run a hundred times tighter.
    motor = load_preset("SPA35XS")
    period = motor.drive.period
    reversals = {}
    for tolerance in (3e-4, 3e-6):
        reversals[tolerance] = _stuck_velocity_reversals(
            simulate(motor, 4, tolerance=tolerance).dataset, period)
    compiled = compile_motor(motor, 4, tolerance=3e-4)
    compiled.levels = without_presliding(compiled.levels)
    held = _stuck_velocity_reversals(to_dataset(compiled, *run_compiled(compiled)), period)
    assert reversals[3e-4] <= reversals[3e-6] + 4
    assert held >= 5 * max(reversals[3e-6], 1)


def test_the_embedded_estimate_costs_fewer_solves_than_the_fixed_step_at_a_smaller_error(
        spa35xs_reference):
    # One contact solve per step (no step doubling): at the default tolerance the run takes
    # fewer solves, its rejected steps included, than the automatic fixed step, and errs less.
    motor, reference = spa35xs_reference
    taken, rejected = solves(compile_motor(motor, 4, tolerance=DEFAULT_TOLERANCE))
    assert 0 < rejected < 0.2 * taken  # the estimate rejects a few steps, not most
    assert taken + rejected < compile_motor(motor, 4).grid.step_set.size
    h = automatic_step(motor, linear_part(motor))
    assert (error_against_reference(motor, 4, reference, tolerance=DEFAULT_TOLERANCE)
            < error_against_reference(motor, 4, reference, step=h))


def test_solves_at_the_fixed_step_accuracy_check_passes():
    outcome = evaluate(REGISTRY["kernel-solves-at-the-fixed-step-accuracy"])
    assert outcome.status == "pass", outcome


def test_an_asymmetric_actuators_pivot_crossings_are_step_boundaries():
    # piezo_force changes slope where the applied voltage crosses amplitude/2: those instants are
    # nodes of the grid (the inputs are held polynomial over a step), on every period.
    motor = load_preset("SPA35XS")
    assert motor.actuator.contraction_force_ratio != 1.0
    compiled = compile_motor(motor, 3)
    pivot = 0.5 * motor.drive.amplitude
    period = motor.drive.period
    for p in range(3):
        in_period = (compiled.grid.time >= p * period) & (compiled.grid.time < (p + 1) * period)
        nodes = np.abs(compiled.voltage[in_period] - pivot)
        assert np.sum(nodes < 1e-6 * motor.drive.amplitude) >= 2  # the rise and the drop


def test_an_error_controlled_run_from_rest_is_accurate_on_the_asymmetric_preset(
        spa35xs_reference):
    # The preset's actuator pushes 0.1·N·ΔV at 0 V: a jolt at the start, which a run without
    # force history took in one coarse step (a 2e-3 floor at every tolerance).
    motor, reference = spa35xs_reference
    assert error_against_reference(motor, 4, reference, tolerance=1e-5) < 1e-4


def test_the_one_contact_solve_is_the_general_contact_solve():
    # The steppers solve one contact at a constant normal force without the Gauss-Seidel
    # sweeps (kernel.integrator._single_contact); forced through the sweeps by a coupling of
    # 1e-300 (the same equation), both kernels give the same states to rounding.
    from stickslip.validation.kernel import single_contact_departure

    assert single_contact_departure(2) <= 1e-12


def test_the_one_contact_solve_check_passes():
    outcome = evaluate(REGISTRY["kernel-single-contact-solve"])
    assert outcome.status == "pass", outcome


def test_the_kinks_flag_the_first_base_step_of_every_segment():
    # Every base step that starts at a breakpoint of the drive or an input corner (a slew
    # window's end, a pivot crossing) is flagged, and only those, on every period.
    motor = load_preset("SPA35XS")
    compiled = compile_motor(motor, 3, tolerance=1e-4)
    period = motor.drive.period
    points = np.unique(np.concatenate([[0.0], motor.drive.breakpoints(),
                                       input_corners(motor)]))
    points = points[points < period]
    points = points[np.concatenate([[True], np.diff(points) > 1e-12 * period])]
    starts = compiled.grid.time[:-1]
    offsets = np.mod(starts, period)
    at_point = np.min(np.abs(offsets[:, None] - points[None, :]), axis=1) <= 1e-12 * period
    # Two corners within 1e-12 of the period make one segment boundary (compile._segments).
    assert compiled.kinks.shape == compiled.grid.step_set.shape
    np.testing.assert_array_equal(compiled.kinks.astype(bool), at_point)
    assert int(compiled.kinks.sum()) == 3 * points.size
    # A given step has no error control, hence no flags.
    assert compile_motor(motor, 3, step=5e-6).kinks is None


def test_the_error_keeps_falling_below_1e_5_past_the_input_corners(spa35xs_reference):
    # After a kink of the drive (its end of rise at 0.5 ms, the slew window's ends) the contact
    # force keeps its slope but not its curvature. Held on a parabola through the force before
    # the kink, its hold and its estimate saw h/(h + h1) of the new curvature: the error stalled
    # at 1.2e-5 from tolerance 1e-5 to 3e-6 (1.44e-5, 1.24e-5). Held from the slope the
    # forces before the corner give there, it keeps falling (5.5e-6, 2.0e-6).
    motor, reference = spa35xs_reference
    errors = [error_against_reference(motor, 4, reference, tolerance=t) for t in (1e-5, 3e-6)]
    assert errors[1] < 0.5 * errors[0], errors


def test_kink_flags_of_the_wrong_length_are_refused():
    from stickslip.kernel.integrator import integrate_levels

    compiled = compile_motor(load_preset("SPA35XS"), 1, tolerance=1e-4)
    grid, part = compiled.grid, compiled.part
    with pytest.raises(ValueError, match="one flag per base step"):
        integrate_levels(grid.step_set, grid.h_values, grid.time, compiled.levels,
                         compiled.inputs_midpoints, part.initial_state, part.C_relative,
                         part.C_relative_position, part.law_ids, part.law_params,
                         part.normal_force, part.normal_source, compiled.error_weights,
                         compiled.tolerance, kinks=compiled.kinks[:-1])


def test_the_backward_slope_is_exact_on_a_parabola():
    # F'(0) from the values at 0, -h1, -h1-h2 (unequal steps) is exact for a quadratic in time.
    from stickslip.kernel.integrator import _backward_slope

    def force(t):
        return 0.3 - 2.0 * t + 5.0 * t * t

    h1, h2 = 0.7, 1.3
    assert _backward_slope(force(0.0), force(-h1), force(-h1 - h2), h1, h2) == pytest.approx(
        -2.0, abs=1e-12)
    # Without the older node, the chord.
    assert _backward_slope(force(0.0), force(-h1), 0.0, h1, 0.0) == pytest.approx(
        (force(0.0) - force(-h1)) / h1, abs=1e-12)
