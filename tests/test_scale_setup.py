"""A run's set-up at scale: drive_voltage (linear in the periods: benchmarks/bench_scale.py)
equal to the per-cycle windows, one BLAS thread around the set-up, and what a sweep over drives shares."""

import numpy as np
import pytest
from threadpoolctl import threadpool_info

from stickslip import load_preset
from stickslip.compile import (automatic_step, compile_motor, drive_voltage, linear_part,
                               time_grid)
from stickslip.experiments.speedmap import drive_at
from stickslip.piezo import slew_corners, slew_windows
from stickslip.signals import signal_from_dict
from stickslip.threads import one_blas_thread


def _grid(motor, periods, start_voltage=0.0):
    h = automatic_step(motor, linear_part(motor))
    corners = slew_corners(motor.drive, motor.amplifier, motor.actuator.capacitance,
                           start_level=start_voltage)
    return time_grid(motor.drive, periods, h, corners)


def _per_cycle_reference(motor, grid, start_voltage):
    """The applied voltage from each cycle's window as a mask over the whole grid."""
    per = grid.steps_per_period
    periods = (grid.time.size - 1) // per
    applied = motor.drive.voltage(grid.time)
    amplifier, capacitance, T = motor.amplifier, motor.actuator.capacitance, motor.drive.period
    for first, windows in ((True, slew_windows(motor.drive, amplifier, capacitance, initial=True,
                                                start_level=start_voltage)),
                           (False, slew_windows(motor.drive, amplifier, capacitance))):
        for window in windows:
            for k in ([0] if first else range(1, periods + 1)):
                t0 = k * T + window.start
                inside = (grid.time >= t0 - 1e-12 * T) & (grid.time < k * T + window.end
                                                           - 1e-12 * T)
                applied[inside] = window.level + window.sign * amplifier.slew_rate(
                    capacitance, window.sign) * np.maximum(grid.time[inside] - t0, 0.0)
    return applied


MOTORS = {
    "x2 with dead time": load_preset("SPA35XS"),
    "sawtooth": load_preset("SPA35XS").with_drive(signal_from_dict(
        {"type": "sawtooth", "frequency": 900.0, "amplitude": 120.0, "direction": -1})),
}


@pytest.mark.parametrize("name", MOTORS)
@pytest.mark.parametrize("start_voltage", [0.0, 60.0])
def test_drive_voltage_is_the_per_cycle_windows(name, start_voltage):
    motor = MOTORS[name]
    grid = _grid(motor, 7, start_voltage)
    command, applied = drive_voltage(motor, grid, start_voltage)
    np.testing.assert_allclose(command, motor.drive.voltage(grid.time), rtol=0, atol=1e-9)
    np.testing.assert_allclose(applied, _per_cycle_reference(motor, grid, start_voltage),
                               rtol=0, atol=1e-9 * motor.drive.amplitude)
    # The amplifier slews at most at I_lim/C (Eq.1.11 footnote), the command jumps.
    rate = np.abs(np.diff(applied) / np.diff(grid.time))
    limit = motor.amplifier.current_limit / motor.actuator.capacitance
    assert rate.max() <= limit * (1 + 1e-6)


def test_one_blas_thread_inside_and_restored_after():
    def blas_threads():
        return {p["filepath"]: p["num_threads"] for p in threadpool_info()
                if p["user_api"] == "blas"}

    before = blas_threads()
    with one_blas_thread():
        assert set(blas_threads().values()) == {1}
    assert blas_threads() == before


def test_the_set_up_on_one_thread_is_the_same_arrays():
    motor = load_preset("SPA35XS")
    one = compile_motor(motor, 3)
    from stickslip.compile import _compile_motor

    default = _compile_motor(motor, 3, None, None)
    for a, b in zip(one.matrices, default.matrices):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-300)
    np.testing.assert_array_equal(one.voltage, default.voltage)


def test_motors_differing_in_their_drive_share_the_linear_part_safely():
    motor = load_preset("SPA35XS")
    a, b = linear_part(drive_at(motor, 500.0, 80.0, 1)), linear_part(drive_at(motor, 900.0, 30.0, -1))
    assert a.A is b.A and a.initial_state is not b.initial_state
    heavier = motor.replace(slider=motor.slider.__class__(
        **{**motor.slider.__dict__, "mass": 2 * motor.slider.mass}))
    c = linear_part(heavier)
    assert c.B_contact is not a.B_contact and not np.array_equal(c.B_contact, a.B_contact)
    # A run continued from a state leaves the shared part at rest.
    first = compile_motor(motor, 2)
    from stickslip.simulate import simulate

    state = simulate(motor, 2).final_state
    compile_motor(motor, 2, start=state)
    np.testing.assert_array_equal(linear_part(motor).initial_state, first.part.initial_state)
