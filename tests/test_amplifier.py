"""The current-limited amplifier: exact slew windows at any frequency (issue 10)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip
from stickslip.compile import drive_voltage, time_grid
from stickslip.config import load_preset
from stickslip.electrical import max_frequency_at_full_voltage
from stickslip.piezo import Amplifier, slew_corners, slew_windows
from stickslip.signals import make_signal

MOTOR = load_preset("SPA35XS")
CAPACITANCE = MOTOR.actuator.capacitance
LIMIT = MOTOR.amplifier.current_limit
DV = 150.0
LOAD_TIME = CAPACITANCE * DV / LIMIT  # 45 µs (footnote to Eq.1.11)


def _applied(drive, samples_per_period=500):
    """Command and applied voltage on a grid far coarser than the ramp (its corners included)."""
    motor = MOTOR.with_drive(drive)
    corners = slew_corners(drive, motor.amplifier, CAPACITANCE)
    grid = time_grid(drive, 2, drive.period / samples_per_period, corners)
    command, applied = drive_voltage(motor, grid)
    return grid.time, command, applied


def _check_drive(drive):
    windows = slew_windows(drive, MOTOR.amplifier, CAPACITANCE)
    assert len(windows) == len(drive.jumps())  # one ramp per ideal edge, none missed
    for window in windows:
        # A full-range edge into the dead time takes t_load = C·ΔV/I_lim; without one the
        # rising command meets the ramp earlier. Either way the ramp ends on the command.
        if drive.dead_time > 0:
            assert window.end - window.start == pytest.approx(LOAD_TIME, rel=1e-9)
        else:
            assert 0 < window.end - window.start < LOAD_TIME
        meet = window.level + window.sign * LIMIT / CAPACITANCE * (window.end - window.start)
        assert meet == pytest.approx(float(drive.voltage(window.end)), abs=1e-9 * DV)
    time, command, applied = _applied(drive)
    current = CAPACITANCE * np.abs(np.diff(applied) / np.diff(time))  # exact between grid points
    assert current.max() <= LIMIT * (1 + 1e-9)
    assert current.max() >= LIMIT * (1 - 1e-9)  # the edge is slewed at the limit, not dropped
    # After each ramp the applied voltage is the command again.
    outside = np.ones_like(time, dtype=bool)
    initial = slew_windows(drive, MOTOR.amplifier, CAPACITANCE, initial=True)
    for window, periods in [(w, range(3)) for w in windows] + [(w, [0]) for w in initial]:
        for k in periods:
            t0, t1 = k * drive.period + window.start, k * drive.period + window.end
            outside &= ~((time > t0 - 1e-12 * drive.period) & (time < t1 - 1e-12 * drive.period))
    np.testing.assert_allclose(applied[outside], command[outside], atol=1e-9 * DV)


@pytest.mark.parametrize("name", ["x2", "x2-delay"])
@pytest.mark.parametrize("direction", [1, -1])
def test_current_limit_holds_from_0p1_hz_to_the_highest_frequency(name, direction):
    dead_time = 5e-4 if name == "x2-delay" else None
    probe = make_signal(name, frequency=1.0, amplitude=DV, dead_time=dead_time)
    highest = max_frequency_at_full_voltage(probe, CAPACITANCE, LIMIT)
    for frequency in np.geomspace(0.1, highest, 9):
        drive = make_signal(name, frequency=frequency, amplitude=DV, dead_time=dead_time,
                            direction=direction)
        _check_drive(drive)


@settings(max_examples=25, deadline=None)
@given(frequency=st.floats(0.1, 2000.0), dead_time=st.floats(5e-5, 0.05),
       amplitude=st.floats(1.0, DV), direction=st.sampled_from([1, -1]))
def test_slew_window_is_the_load_time_of_the_edge(frequency, dead_time, amplitude, direction):
    drive = make_signal("x2-delay", frequency=frequency, amplitude=amplitude,
                        dead_time=dead_time, direction=direction)
    (window,) = slew_windows(drive, MOTOR.amplifier, CAPACITANCE)
    assert window.end - window.start == pytest.approx(CAPACITANCE * amplitude / LIMIT, rel=1e-8)
    assert window.sign == (-1.0 if direction > 0 else 1.0)  # x² reverses by the voltage mirror


def test_ideal_amplifier_has_no_windows():
    drive = make_signal("x2", frequency=10.0, amplitude=DV)
    assert slew_windows(drive, Amplifier(), CAPACITANCE) == []


def test_10_hz_simulation_keeps_the_current_limit_and_a_continuous_step():
    # Below ≈ 11 Hz the 45 µs ramp used to fall between the search samples: the edge was then
    # applied as an ideal jump (13 A peak). The step must now follow on from 12 Hz's.
    steps = []
    for frequency in (10.0, 12.0):
        result = stickslip.simulate(MOTOR.with_drive(
            make_signal("x2-delay", frequency=frequency, amplitude=DV, dead_time=5e-4)), periods=1)
        metrics = result.metrics()
        assert metrics["peak_current"] <= LIMIT * (1 + 1e-6)
        steps.append(metrics["step_size"])
    assert steps[0] == pytest.approx(steps[1], rel=0.05)
