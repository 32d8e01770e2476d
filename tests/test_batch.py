"""The batch of steady speeds (stickslip.experiments.batch) against one-by-one runs, and its
stacked preparation: the batched matrix exponential against scipy and a closed form, the
stacked discretisation against the per-case one, the early stop against long runs."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset, simulate
from stickslip.compile import _generator, automatic_step, discretise, discretise_stack, linear_part
from stickslip.errors import ConfigError
from stickslip.experiments import batch
from stickslip.experiments.batch import period_positions, settling_periods, steady_speeds
from stickslip.experiments.impact import with_separation
from stickslip.experiments.steady import brute_force_step
from stickslip.expm import expm_stack


def variants(count, seed=11, name="SPA35XS"):
    """Heterogeneous motors: moving mass, preload and actuator stiffness ±20 %."""
    motor = load_preset(name)
    rng = np.random.default_rng(seed)
    motors = []
    for a, b, c in rng.uniform(0.8, 1.2, (count, 3)):
        motors.append(motor.replace(
            slider=dataclasses.replace(motor.slider, mass=motor.slider.mass * a),
            contact=dataclasses.replace(motor.contact, normal_force=motor.contact.normal_force * b),
            actuator=dataclasses.replace(motor.actuator, stiffness=motor.actuator.stiffness * c)))
    return motors


def period_ends(motor, periods):
    """The moving mass' position at each period end of simulate(motor, periods)."""
    dataset = simulate(motor, periods).dataset
    time = dataset["time"].values
    ends = np.searchsorted(time, (np.arange(periods + 1) - 1e-12) * motor.drive.period)
    np.testing.assert_allclose(time[ends], np.arange(periods + 1) * motor.drive.period, rtol=0,
                               atol=1e-12 * motor.drive.period)
    return dataset["moving_displacement"].values[ends]


def relative_column_error(a, b):
    """Largest error of each column over that column's largest entry (the input blocks of the
    augmented exponentials are many orders smaller than the state block)."""
    scale = np.maximum(np.abs(b).max(axis=-2, keepdims=True), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


# ---- the batched exponential -------------------------------------------------------------

@pytest.mark.parametrize("name", ["SPA35XS", "MSPA-linear", "US-SPA", "SPA30uXS"])
def test_expm_stack_equals_scipy_on_the_augmented_generators(name):
    motor = load_preset(name)
    part = linear_part(motor)
    M = _generator(part)[0]
    h = automatic_step(motor, part)
    stack = np.stack([M * h * factor for factor in (0.05, 0.5, 1.0, 3.0, 20.0)])
    reference = np.stack([scipy.linalg.expm(a) for a in stack])
    assert relative_column_error(expm_stack(stack), reference) < 1e-12


def test_expm_stack_of_a_damped_oscillator_is_its_closed_form():
    # x'' + 2ζω x' + ω² x = 0: exp(A t) from the damped free response (ω_d = ω√(1-ζ²)).
    omega, zeta = 2 * np.pi * 5e3, 0.02
    wd, sigma = omega * np.sqrt(1 - zeta**2), zeta * omega
    A = np.array([[0.0, 1.0], [-omega**2, -2 * zeta * omega]])
    times = np.array([1e-7, 1e-5, 3e-4, 2e-3])
    got = expm_stack(A[None] * times[:, None, None])
    for t, E in zip(times, got):
        c, s, decay = np.cos(wd * t), np.sin(wd * t), np.exp(-sigma * t)
        closed = decay * np.array([[c + sigma / wd * s, s / wd],
                                   [-omega**2 / wd * s, c - sigma / wd * s]])
        assert relative_column_error(E[None], closed[None]) < 1e-12


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 9), st.floats(-3, 0.5), st.integers(0, 2**32 - 1))
def test_expm_stack_equals_scipy_on_random_matrices(size, log_scale, seed):
    A = np.random.default_rng(seed).normal(size=(3, size, size)) * 10.0**log_scale
    reference = np.stack([scipy.linalg.expm(a) for a in A])
    for got, want in zip(expm_stack(A), reference):
        assert np.abs(got - want).max() < 1e-12 * np.abs(want).max()


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((2, 3)), np.full((2, 2), np.nan),
                                 np.array([[np.inf, 0.0], [0.0, 1.0]])])
def test_expm_stack_refuses_what_is_not_finite_square_matrices(bad):
    with pytest.raises(ConfigError, match="expm_stack"):
        expm_stack(bad)


def test_discretise_stack_equals_discretise_case_by_case():
    motors = variants(4, seed=3)
    parts = [linear_part(m) for m in motors]
    h = np.array([[automatic_step(m, p) * f for f in (1.0, 0.7, 0.31)]
                  for m, p in zip(motors, parts)])
    stacked = discretise_stack(parts, h)
    for i, part in enumerate(parts):
        for s in range(h.shape[1]):
            single = discretise(part, h[i, s])
            for got, want in zip(stacked, single):
                got = got[i, s]
                want = want if want.ndim == got.ndim else want[:, None]
                assert relative_column_error(got.reshape(want.shape)[None], want[None]) < 1e-12


# ---- the batch against one-by-one runs ---------------------------------------------------

def test_batch_positions_equal_simulate_one_by_one():
    # Heterogeneous SPA35XS variants and motors of other topologies in one batch (MSPA-linear:
    # a guidance contact; the impact mode: a normal degree of freedom whose states follow the
    # moving mass'; US-SPA: another drive).
    motors = variants(3) + [load_preset("MSPA-linear"), load_preset("SPA30uXS"),
                            with_separation(load_preset("SPA-tribometer"), True),
                            load_preset("US-SPA")]
    positions = period_positions(motors)
    for motor, got in zip(motors, positions):
        want = period_ends(motor, got.size - 1)
        assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


def test_chunks_keep_the_order_and_the_results(monkeypatch):
    motors = variants(5, seed=5)
    whole = steady_speeds(motors)
    monkeypatch.setattr(batch, "CHUNK", 2)
    assert steady_speeds(motors) == whole


def test_each_case_stops_once_its_step_has_converged():
    motors = variants(6, seed=7) + [load_preset(n) for n in ("MSPA-rotary", "SPA-tribometer",
                                                             "LSPA35XS")]
    bound = [settling_periods(m) + batch.MEASURE_PERIODS for m in motors]
    full = period_positions(motors)
    assert [p.size - 1 for p in full] == bound  # by default: the settling bound
    early = period_positions(motors, converged_spread=batch.CONVERGED_SPREAD)
    stopped = 0
    for positions, long, limit in zip(early, full, bound):
        periods = positions.size - 1
        np.testing.assert_array_equal(positions, long[:periods + 1])  # the same run, cut
        steps = np.diff(positions[-batch.MEASURE_PERIODS - 1:])
        if periods < limit:
            stopped += 1
            assert np.ptp(steps) < batch.CONVERGED_SPREAD * abs(steps.mean())
            # and not a period later than that
            before = np.diff(positions[-batch.MEASURE_PERIODS - 2:-1])
            assert periods - 1 <= batch.MEASURE_PERIODS or \
                np.ptp(before) >= batch.CONVERGED_SPREAD * abs(before.mean())
    assert stopped > 0


@pytest.mark.parametrize("spread", [0.0, batch.CONVERGED_SPREAD])
def test_steady_speeds_agree_with_long_brute_force_runs(spread):
    motors = variants(3, seed=2) + [load_preset("MSPA-rotary")]
    for motor, result in zip(motors, steady_speeds(motors, converged_spread=spread)):
        assert result.status == "ok" and result.steady
        reference = brute_force_step(motor, 60)
        assert result.step_size == pytest.approx(reference, rel=3e-3)


def test_a_drive_the_amplifier_cannot_follow_is_reported_not_run():
    motor = load_preset("SPA35XS")
    fast = motor.with_drive(dataclasses.replace(motor.drive, frequency=2e5))
    results = steady_speeds([fast, motor])
    assert results[0].status == "amplifier" and np.isnan(results[0].mean_speed)
    assert results[1].status == "ok"
    assert period_positions([fast])[0] is None


def test_the_batch_refuses_what_is_not_a_motor():
    with pytest.raises(ConfigError, match=r"motors\[1\]: expected a Motor"):
        steady_speeds([load_preset("SPA35XS"), "SPA35XS"])


@settings(max_examples=25, deadline=None)
@given(st.one_of(st.integers(-5, 0), st.booleans(), st.floats(0.5, 3.5), st.text(max_size=3)))
def test_measure_periods_must_be_a_positive_integer(bad):
    with pytest.raises(ConfigError, match="measure_periods"):
        steady_speeds([load_preset("SPA35XS")], measure_periods=bad)


@settings(max_examples=25, deadline=None)
@given(st.one_of(st.floats(1.0, 1e6), st.floats(-1e6, -1e-9), st.just(float("nan"))))
def test_the_converged_spread_must_be_a_fraction(bad):
    with pytest.raises(ConfigError, match="converged_spread"):
        steady_speeds([load_preset("SPA35XS")], converged_spread=bad)
