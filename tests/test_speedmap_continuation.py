"""The speed map's default steady state, continuation along the voltages
(stickslip.experiments.steady.steady_continuation): against long brute-force runs to 0.1 %,
its warm start, its chunks of whole rows, and its input handling."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset
from stickslip.compile import RunState, linear_part
from stickslip.errors import ConfigError
from stickslip.experiments import sweep
from stickslip.experiments.batch import settling_periods
from stickslip.experiments.speedmap import drive_at, speed_map
from stickslip.experiments.steady import (brute_force_step, scaled_start,
                                          steady_continuation)
from stickslip.validation import asymmetry

BRUTE_FORCE_PERIODS = 150  # > 25 decay times of SPA35XS's slowest stuck mode at 3 kHz


def test_continuation_map_equals_long_brute_force_runs_to_a_tenth_of_a_percent():
    motor = load_preset("SPA35XS")
    frequencies, voltages = [300.0, 1500.0, 2900.0], np.linspace(20.0, 150.0, 6)
    dataset = speed_map(motor, frequencies, voltages, directions=(1,), workers=1,
                        progress=False)
    assert dataset["steady"].values.all()
    speed = dataset["mean_speed"].values[0]
    for i, frequency in enumerate(frequencies):
        reference = np.array([brute_force_step(drive_at(motor, frequency, v, 1),
                                               BRUTE_FORCE_PERIODS) for v in voltages])
        reference /= drive_at(motor, frequency, 1.0, 1).drive.period
        # 0.1 % of each point, or of the row's fastest below the threshold (creep of nm/s)
        floor = 1e-3 * np.max(np.abs(reference))
        np.testing.assert_allclose(speed[i], reference, rtol=1e-3, atol=floor)


def test_continuation_takes_fewer_patterns_than_settling_from_rest():
    motor = load_preset("SPA35XS")
    motors = [drive_at(motor, 2500.0, v, 1) for v in np.linspace(40.0, 150.0, 12)]
    results = steady_continuation(motors)
    assert all(r.steady and r.status == "ok" for r in results)
    # Brute force settles for five decay times of the slowest stuck mode and measures three.
    brute = settling_periods(motors[0]) + 3
    assert np.mean([r.periods for r in results[1:]]) < brute


def test_symmetric_motor_map_is_antisymmetric_between_directions():
    # SPA35XS without its actuator asymmetry (Fig.2.12's, contraction_force_ratio): symmetric
    motor = asymmetry.fig_2_12_motor(symmetric=True)
    assert motor.contact.reverse_normal_change == 0
    dataset = speed_map(motor, [800.0], [50.0, 100.0, 150.0], workers=1, progress=False)
    forward = dataset["mean_speed"].sel(direction=1).values
    backward = dataset["mean_speed"].sel(direction=-1).values
    np.testing.assert_allclose(backward, -forward, rtol=2e-4)


def test_a_point_beyond_the_amplifier_is_marked_and_the_walk_goes_on():
    motor = load_preset("SPA35XS")
    points = [drive_at(motor, 1200.0, v, 1) for v in (60.0, 90.0)]
    limited = drive_at(motor, 40_000.0, 150.0, 1)
    results = steady_continuation(points[:1] + [limited] + points[1:])
    assert results[1].status == "amplifier" and math.isnan(results[1].mean_speed)
    for point, result in zip(points, results[::2]):
        assert result.steady
        assert result.step_size == pytest.approx(brute_force_step(point, 100), rel=1e-3)


@settings(max_examples=40, deadline=None)
@given(ratio=st.floats(1e-3, 1e3))
def test_scaled_start_is_linear_about_rest(ratio):
    motor = load_preset("SPA35XS")
    part = linear_part(motor)
    rng = np.random.default_rng(3)
    n, nc = part.A.shape[0], part.law_ids.size
    state = RunState(0.0, part.initial_state + rng.normal(size=n),
                     (rng.normal(size=(4, nc)), np.ones(nc, dtype=bool)), 37.0,
                     part.state_names)
    there = scaled_start(state, part.initial_state, ratio, part.law_ids)
    back = scaled_start(there, part.initial_state, 1.0 / ratio, part.law_ids)
    np.testing.assert_allclose(back.state, state.state, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(back.contacts[0], state.contacts[0], rtol=1e-12)
    assert there.voltage == pytest.approx(37.0 * ratio)
    rest = RunState(0.0, part.initial_state, (np.zeros((4, nc)), np.ones(nc, dtype=bool)),
                    0.0, part.state_names)
    np.testing.assert_array_equal(scaled_start(rest, part.initial_state, ratio,
                                               part.law_ids).state, part.initial_state)


@given(tolerance=st.one_of(st.floats(max_value=0.0), st.floats(min_value=0.1),
                           st.just(float("nan")), st.text(max_size=3), st.none()))
def test_bad_tolerance_is_a_config_error(tolerance):
    with pytest.raises(ConfigError, match="tolerance"):
        steady_continuation([], tolerance=tolerance)


class Asking:
    """A serial backend that asks for chunks of ``size`` cases (as the Dask one does)."""

    def __init__(self, size):
        self.size, self.chunks = size, []

    def chunking(self, cases, requested):
        return self.size

    def map(self, function, chunks):
        for index, chunk in enumerate(chunks):
            self.chunks.append(len(chunk))
            yield index, function(chunk)


def _row_sums(cases):
    """Each case's running sum along its row (cases that build on each other)."""
    out, total, row = [], 0.0, None
    for case in cases:
        total = case["x"] + (total if case["row"] == row else 0.0)
        row = case["row"]
        out.append({"value": total})
    return out


@pytest.mark.parametrize("asked", [1, 4, 5, 7])
def test_chunks_hold_whole_rows_whatever_the_backend_asks(asked):
    cases = [{"row": r, "x": float(x)} for r in range(5) for x in range(3)]
    backend = Asking(asked)
    results = sweep.run_cases(_row_sums, cases, backend=backend, chunk_multiple=3,
                              progress=False)
    assert all(size % 3 == 0 for size in backend.chunks)
    assert [r["value"] for r in results] == [0.0, 1.0, 3.0] * 5
