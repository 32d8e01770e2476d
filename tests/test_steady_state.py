"""Periodic steady state by shooting (stickslip.experiments.steady) against long brute-force
runs, its periodicity, warm starts, the symmetry of a symmetric motor, and the speed map."""

import dataclasses

import numpy as np
import pytest

from stickslip import load_preset, simulate
from stickslip.config import preset_names
from stickslip.errors import ConfigError, UnknownNameError
from stickslip.experiments.speedmap import drive_at, speed_map
from stickslip.experiments.steady import brute_force_step, periodic_orbit, steady_walk

BRUTE_FORCE_PERIODS = 150  # > 25 decay times of the slowest stuck mode of every preset
# In slip-slip (US-SPA) the moving mass never sticks: its speed relaxes through the viscous σ2
# with m/σ2 = 1.7 ms, 38 patterns at 22 kHz, so the brute force runs 1500 (39 of those).
SLIP_SLIP_PERIODS = 1500


@pytest.mark.parametrize("name", preset_names())
def test_shooting_equals_a_long_brute_force_run(name):
    motor = load_preset(name)
    for frequency, voltage in ((motor.drive.frequency, motor.drive.amplitude), (700.0, 90.0)):
        point = drive_at(motor, frequency, voltage, 1)
        orbit = periodic_orbit(point)
        reference = brute_force_step(point, SLIP_SLIP_PERIODS if name == "US-SPA"
                                     else BRUTE_FORCE_PERIODS)
        assert orbit.converged and orbit.spectral_radius < 1
        assert orbit.step_size == pytest.approx(reference, rel=1e-3)  # the 0.1 %
        assert orbit.step_size == pytest.approx(reference, rel=1e-6)  # what it reaches
        assert orbit.patterns < BRUTE_FORCE_PERIODS / 5


def test_the_orbit_is_periodic():
    motor = load_preset("SPA35XS")
    orbit = periodic_orbit(motor)
    run = simulate(motor, 4, start=orbit.start, record="none")
    steps = np.diff(run.dataset["pattern_displacement"].values)
    np.testing.assert_allclose(steps, orbit.step_size, rtol=1e-7)
    moving = run.final_state.state_names.index("moving_displacement")
    others = [i for i in range(len(orbit.start.state)) if i != moving]
    end, start = run.final_state.state[others], np.asarray(orbit.start.state)[others]
    assert np.max(np.abs(end - start) / orbit.scales[others]) < 1e-6
    assert orbit.mean_speed == pytest.approx(orbit.step_size / motor.drive.period)


def test_a_warm_start_from_a_neighbour_is_the_same_orbit_for_fewer_patterns():
    motor = load_preset("SPA35XS")
    neighbour = periodic_orbit(drive_at(motor, 1500.0, 80.0, 1))
    point = drive_at(motor, 1500.0, 86.0, 1)
    cold = periodic_orbit(point)
    warm = periodic_orbit(point, neighbour.start, jacobian=neighbour.jacobian,
                          scales=neighbour.scales)
    assert warm.converged and warm.step_size == pytest.approx(cold.step_size, rel=1e-7)
    assert warm.patterns < cold.patterns


def test_a_symmetric_motor_runs_as_fast_both_ways():
    preset = load_preset("SPA35XS")
    # the preset without its one asymmetry, the actuator's (Fig.2.12, §2.2.3.3)
    motor = preset.replace(actuator=dataclasses.replace(preset.actuator,
                                                        contraction_force_ratio=1.0))
    assert motor.contact.reverse_normal_change == 0 and motor.amplifier.falling_current_limit is None
    for frequency, voltage in ((2000.0, 43.3), (400.0, 120.0)):
        forward = periodic_orbit(drive_at(motor, frequency, voltage, 1))
        backward = periodic_orbit(drive_at(motor, frequency, voltage, -1))
        assert backward.step_size == pytest.approx(-forward.step_size, rel=1e-7)


def test_the_walk_equals_brute_force_point_by_point_and_falls_back():
    motor = load_preset("SPA35XS")
    voltages = np.linspace(30.0, 150.0, 5)
    motors = [drive_at(motor, 1200.0, v, 1) for v in voltages]
    limited = drive_at(motor, 40_000.0, 150.0, 1)  # beyond the amplifier's current limit
    results = steady_walk(motors[:2] + [limited] + motors[2:])
    assert results[2].status == "amplifier" and np.isnan(results[2].mean_speed)
    for point, result in zip(motors, results[:2] + results[3:]):
        assert result.status == "ok" and result.steady
        assert result.step_size == pytest.approx(brute_force_step(point, 100), rel=1e-3)


def test_shooting_map_is_the_brute_force_map_where_that_one_has_settled():
    preset = load_preset("SPA35XS")
    # symmetric (without the preset's actuator asymmetry), for the mirror check at the end
    motor = preset.replace(actuator=dataclasses.replace(preset.actuator,
                                                        contraction_force_ratio=1.0))
    frequencies, voltages = [500.0, 2000.0], [40.0, 100.0, 150.0]
    kwargs = dict(progress=False, workers=1)
    brute = speed_map(motor, frequencies, voltages, **kwargs)
    shooting = speed_map(motor, frequencies, voltages, method="shooting", **kwargs)
    settled = brute["steady"].values & (np.abs(brute["mean_speed"].values) > 1e-4)
    assert settled.sum() >= 6
    np.testing.assert_allclose(shooting["mean_speed"].values[settled],
                               brute["mean_speed"].values[settled], rtol=5e-3)
    # The exact orbit is symmetric where the motor is (brute force is not, by its transient).
    np.testing.assert_allclose(shooting["mean_speed"].sel(direction=-1).values,
                               -shooting["mean_speed"].sel(direction=1).values, rtol=1e-6)


def test_bad_inputs():
    with pytest.raises(ConfigError, match="motor"):
        periodic_orbit("SPA35XS")
    with pytest.raises(UnknownNameError, match="method"):
        speed_map(load_preset("SPA35XS"), [500.0], [100.0], method="newton", progress=False)
    with pytest.raises(ConfigError, match="periods"):
        brute_force_step(load_preset("SPA35XS"), 1)
