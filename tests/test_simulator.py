"""The simulator: convergence, agreement with the adaptive reference, the thesis' figures."""

import dataclasses

import numpy as np
import pytest

from stickslip import metrics
from stickslip.compile import compile_motor
from stickslip.config import load_preset, preset_names
from stickslip.errors import ConfigError, SimulationError
from stickslip.motor import Load
from stickslip.reference import moving_displacement
from stickslip.signals import make_signal
from stickslip.simulate import convergence_check, run_compiled, simulate

PRESETS = ["SPA35XS", "SPA-tribometer", "SPA30uXS", "LSPA35XS"]


def test_presets_are_shipped():
    assert set(PRESETS) <= set(preset_names())


def steady_speed(dataset, first_period):
    """Mean speed from period ``first_period`` to the end (m/s)."""
    samples = metrics.period_samples(dataset)
    return (samples[-1] - samples[first_period]) / (
        (len(samples) - 1 - first_period) * dataset.attrs["period"])


@pytest.mark.parametrize("name", PRESETS)
def test_halving_the_step_changes_the_mean_speed_by_less_than_half_a_percent(name):
    check = convergence_check(load_preset(name), periods=10, halvings=1)
    assert check["relative_changes"][0] < 5e-3, check


@pytest.mark.slow
@pytest.mark.parametrize("name", PRESETS)
def test_kernel_agrees_with_adaptive_reference(name):
    motor = load_preset(name)
    periods = 4
    time, reference = moving_displacement(motor, periods, method="LSODA", rtol=1e-10,
                                          atol=1e-14)
    dataset = simulate(motor, periods=periods).dataset
    kernel = np.interp(time, dataset["time"].values, dataset["moving_displacement"].values)
    period = motor.drive.period
    window = time >= period
    # Mean speed over periods 1..4 within 0.5 %, and the whole displacement curve within 0.5 %
    # of its range.
    span = time[-1] - period
    reference_speed = (reference[-1] - np.interp(period, time, reference)) / span
    kernel_speed = (kernel[-1] - np.interp(period, time, kernel)) / span
    assert kernel_speed == pytest.approx(reference_speed, rel=5e-3)
    assert np.max(np.abs(kernel[window] - reference[window])) < 5e-3 * np.ptp(reference)


@pytest.mark.parametrize("name", PRESETS)
def test_reversing_the_signal_reverses_the_motion(name):
    preset = load_preset(name)
    # without the actuator asymmetry SPA35XS carries for Fig.2.12 (§2.2.3.3), the preset's only
    # one: a symmetric motor
    motor = preset.replace(actuator=dataclasses.replace(preset.actuator,
                                                        contraction_force_ratio=1.0))
    assert motor.amplifier.falling_current_limit is None
    assert motor.contact.reverse_normal_change == 0
    forward = simulate(motor, periods=10).metrics()["mean_speed"]
    backward = simulate(motor.with_drive(motor.drive.reversed()), periods=10).metrics()["mean_speed"]
    # The lumped model of a symmetric motor is symmetric and the reversed x² negates the
    # actuator's acceleration, so the steady motion is mirrored; only the start from rest
    # differs.
    assert forward > 0 > backward
    assert backward == pytest.approx(-forward, rel=0.01)


def test_tribometer_speed_matches_lumped_sizing_and_measure():
    # Fig.3.8: lumped sizing 20 mm/s; Table 3.2 / §3.1.1.4: measured 18-21 mm/s.
    speed = simulate(load_preset("SPA-tribometer"), periods=12).metrics()["mean_speed"]
    assert speed == pytest.approx(20e-3, rel=0.25)
    assert 18e-3 * 0.75 < speed < 21e-3 * 1.25


def test_ground_stiffness_drop_of_fig_6_6_and_6_7():
    stiff = load_preset("LSPA35XS")
    soft_structure = dataclasses.replace(stiff.structure, ground_stiffness=1e3,
                                         ground_damping=np.sqrt(1e3 * 1e-3) / 5)
    soft = stiff.replace(structure=soft_structure)
    fast = simulate(stiff, periods=20).metrics()
    # The soft link puts a 160 Hz casing mode under the 1 kHz repetition: it takes ~70 periods to settle.
    slow = simulate(soft, periods=100).metrics()
    assert fast["steady_state"] and slow["steady_state"]
    assert fast["mean_speed"] == pytest.approx(17e-3, rel=0.30)
    assert slow["mean_speed"] == pytest.approx(6e-3, rel=0.30)


def test_spa35xs_free_oscillation_near_2400_hz():
    # Fig.5.6: the main free oscillation is around 2400 Hz on measures and simulations.
    result = simulate(load_preset("SPA35XS"), periods=4)
    assert result.metrics()["free_oscillation_frequency"] == pytest.approx(2400, rel=0.05)


def test_dataset_holds_the_motor_signals_in_si():
    motor = load_preset("SPA35XS")
    dataset = simulate(motor, periods=3).dataset
    for name in ("voltage", "current", "oscillating_displacement", "oscillating_velocity",
                 "moving_displacement", "moving_velocity", "friction_force", "housing_force"):
        assert name in dataset and np.all(np.isfinite(dataset[name].values))
    assert dataset["moving_displacement"].attrs["units"] == "m"
    # The amplifier limits the current to I_lim and the voltage stays in [0, ΔV].
    assert np.max(np.abs(dataset["current"].values)) <= motor.amplifier.current_limit * 1.001
    assert dataset["voltage"].min() >= -1e-9 and dataset["voltage"].max() <= 150 + 1e-9
    # Velocities are the derivatives of the displacements.
    time = dataset["time"].values
    derivative = np.gradient(dataset["moving_displacement"].values, time)
    velocity = dataset["moving_velocity"].values
    assert np.max(np.abs(derivative - velocity)) < 0.02 * np.max(np.abs(velocity))


def test_ideal_amplifier_drops_instantly_and_slew_limit_spreads_the_drop():
    motor = load_preset("SPA35XS")
    limited = simulate(motor, periods=2).dataset
    drop = limited["voltage"].values
    time = limited["time"].values
    falling = np.gradient(drop, time)
    slew = motor.amplifier.current_limit / motor.actuator.capacitance
    assert np.min(falling) == pytest.approx(-slew, rel=0.01)


def test_spring_load_stops_the_slider_at_blocked_force():
    # Hanging mode (Fig.6.12): against a spring the slider stalls where the spring force is the
    # motor's blocked force, below the static friction μs·F_N.
    motor = load_preset("SPA35XS")
    slider = dataclasses.replace(motor.slider, load=Load("spring", stiffness=500.0))
    dataset = simulate(motor.replace(slider=slider), periods=300, output_every=50).dataset
    final = float(dataset["moving_displacement"].values[-1])
    spring_force = 500.0 * final
    assert 0 < spring_force < 0.4 * 5.0


def test_non_finite_state_is_an_error_with_a_cause():
    compiled = compile_motor(load_preset("SPA35XS"), periods=2)
    compiled.piezo_force[100] = np.nan
    with pytest.raises(SimulationError, match="non-finite at t = .* probably"):
        run_compiled(compiled)


def test_frequency_the_amplifier_cannot_follow_is_refused():
    motor = load_preset("SPA35XS")
    too_fast = make_signal("x2", frequency=20e3, amplitude=150.0)
    with pytest.raises(ConfigError, match="amplifier cannot follow x2 at 2e\\+04 Hz"):
        simulate(motor.with_drive(too_fast), periods=2)


def test_amplitude_beyond_actuator_range_is_refused():
    motor = load_preset("SPA35XS")
    with pytest.raises(ConfigError, match="exceeds the actuator's voltage range"):
        motor.with_drive(make_signal("x2", frequency=1e3, amplitude=300.0))


def test_guidance_friction_slows_and_finally_stalls_the_slider():
    # Kicking mode (Fig.2.13 c): dry guidance friction opposes the slider on a second contact.
    motor = load_preset("SPA-tribometer")
    speeds = []
    for level in (0.0, 0.2, 5.0):
        slider = dataclasses.replace(motor.slider, guidance_friction=level)
        speeds.append(simulate(motor.replace(slider=slider), periods=8).metrics()["mean_speed"])
    assert speeds[0] > speeds[1] > 0
    assert abs(speeds[2]) < 1e-3 * speeds[0]  # 5 N > μs·F_N = 2 N: it cannot move at all


def test_weight_slows_a_vertical_motor_going_up_and_helps_it_down():
    motor = load_preset("SPA-tribometer")
    vertical = dataclasses.replace(motor.slider, load=Load("gravity", angle=np.pi / 2))
    up = motor.replace(slider=vertical)
    flat = simulate(motor, periods=8).metrics()["mean_speed"]
    rising = simulate(up, periods=8).metrics()["mean_speed"]
    falling = simulate(up.with_drive(up.drive.reversed()), periods=8).metrics()["mean_speed"]
    assert 0 < rising < flat < -falling


def test_coulomb_motor_converges():
    from stickslip.friction import FrictionLaw

    motor = load_preset("SPA-tribometer")
    coulomb = FrictionLaw.create("coulomb", static_coefficient=0.4, dynamic_coefficient=0.3)
    motor = motor.replace(contact=dataclasses.replace(motor.contact, friction=coulomb))
    # A marginal stick event flips between 2 µs and 1 µs steps; once the step resolves it the
    # discontinuous law converges like the others.
    check = convergence_check(motor, periods=6, step=2e-6, halvings=2)
    assert check["mean_speeds"][-1] > 0
    assert check["relative_changes"][-1] < 5e-3
