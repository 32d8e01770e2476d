"""The FMU's co-simulation stepper (no FMI): the kernel's own steps at any communication step."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.config import load_preset
from stickslip.errors import ConfigError
from stickslip.fmu import OUTPUTS, CoSimulation, with_force_input
from stickslip.motor import Load
from stickslip.protocols import Protocol, Step, run_protocol
from stickslip.simulate import simulate


@pytest.fixture(scope="module")
def motor():
    return load_preset("SPA35XS")


def drive_through(co, times, commands=None, forces=None):
    """Advance ``co`` to each time; the command/force of index k is set before advancing."""
    rows = []
    for k, t in enumerate(times):
        if commands is not None:
            co.set_command(int(commands[k]))
        if forces is not None:
            co.set_external_force(float(forces[k]))
        rows.append(co.advance(float(t)))
    return {key: np.array([row[key] for row in rows]) for key in rows[0]}


def relative_error(values, reference):
    return float(np.max(np.abs(values - reference)) / np.max(np.abs(reference)))


@pytest.mark.parametrize("divisions", [8, 7.3, 0.61])  # on the grid, off it, longer than a period
def test_any_communication_step_gives_the_direct_trajectory(motor, divisions):
    periods = 5
    period = motor.drive.period
    direct = simulate(motor, periods).dataset
    times = np.arange(1, int(periods * divisions) + 1) * (period / divisions)
    out = drive_through(CoSimulation(motor), times)
    for name, variable in (("slider_position", "moving_displacement"),
                           ("slider_velocity", "moving_velocity"),
                           ("oscillating_mass_position", "oscillating_displacement"),
                           ("friction_force", "friction_force"),
                           ("housing_force", "housing_force"), ("voltage", "voltage")):
        reference = np.interp(times, direct["time"].values, direct[variable].values)
        assert relative_error(out[name], reference) < 1e-9, name
    assert out["slider_position"][-1] > 5e-6  # the motor's own drive moves it forward


def test_a_command_sequence_is_the_protocol_with_the_same_steps(motor):
    """+1 for 3 periods, -1 for 6, 0 for 2 (a change read mid-period acts at the next period):
    run_protocol's drive, reverse and two one-period holds."""
    period = motor.drive.period
    dt = period / 6.7
    times = np.arange(1, int(11 * 6.7)) * dt
    commands = np.where(times <= 2.5 * period, 1, np.where(times <= 8.5 * period, -1, 0))
    out = drive_through(CoSimulation(motor), times, commands)
    protocol = Protocol((Step.drive(3), Step.reverse(6), Step.hold(period), Step.hold(period)))
    reference = run_protocol(motor, protocol)
    expected = np.interp(times, reference["time"].values, reference["moving_displacement"].values)
    assert relative_error(out["slider_position"], expected) < 1e-9
    # a reversed command reverses the motion (once its transient is over); a hold holds the
    # voltage (the masses ring on)
    position = lambda t: np.interp(t, times, out["slider_position"])  # noqa: E731
    assert position(3 * period) > 2e-6
    assert position(9 * period) - position(6 * period) < -2e-6
    held = times > 9.2 * period
    assert np.ptp(out["voltage"][held]) == pytest.approx(0.0, abs=1e-12)


def test_the_external_force_is_the_slider_load(motor):
    periods, force = 4, -0.05
    period = motor.drive.period
    loaded = motor.replace(slider=dataclasses.replace(motor.slider, load=Load("constant",
                                                                              force=force)))
    direct = simulate(loaded, periods).dataset
    times = np.arange(1, periods * 9 + 1) * (period / 9)
    out = drive_through(CoSimulation(motor), times, forces=np.full(times.size, force))
    expected = np.interp(times, direct["time"].values, direct["moving_displacement"].values)
    assert relative_error(out["slider_position"], expected) < 1e-9
    # the FMU's force adds to a motor's own constant load
    free = drive_through(CoSimulation(loaded), times, forces=np.full(times.size, -force))
    unloaded = simulate(motor, periods).dataset
    expected = np.interp(times, unloaded["time"].values, unloaded["moving_displacement"].values)
    assert relative_error(free["slider_position"], expected) < 1e-9


@settings(max_examples=8, deadline=None)
@given(st.lists(st.sampled_from([0.0, 0.0, 0.0, -0.08, 0.03]), min_size=60, max_size=60),
       st.sampled_from([13.0, 20.0, 3.7]))
def test_running_ahead_while_the_force_holds_changes_nothing(forces, divisions):
    """A force that changes at some communication points: the kernel's run past the current
    point is redone from its start; the trajectory is the one of a kernel call per point."""
    motor = _shared().motor
    period = motor.drive.period
    times = np.arange(1, 61) * (period / divisions)
    ahead = drive_through(CoSimulation(motor), times, forces=forces)
    step_by_step = drive_through(CoSimulation(motor, run_ahead=False), times, forces=forces)
    for name in ahead:
        assert np.array_equal(ahead[name], step_by_step[name]), name


def test_a_force_against_the_motion_slows_the_slider(motor):
    period = motor.drive.period
    times = np.arange(1, 6 * 10 + 1) * (period / 10)
    free = drive_through(CoSimulation(motor), times)
    braked = drive_through(CoSimulation(motor), times,
                           forces=np.where(times > 2 * period, -0.1, 0.0))
    assert np.array_equal(free["slider_position"][times <= 2 * period],
                          braked["slider_position"][times <= 2 * period])
    assert braked["slider_position"][-1] < free["slider_position"][-1] - 1e-6


def test_current_is_c_dv_dt_of_the_kernel_step(motor):
    co = CoSimulation(motor)
    period = motor.drive.period
    times = np.linspace(period / 50, period, 50)
    out = drive_through(co, times)
    # the x² rise, away from the edges: C dV/dt of the sampled command
    inside = (times > 0.2 * period) & (times < 0.45 * period)
    slope = np.gradient(out["voltage"], times)
    capacitance = motor.actuator.capacitance
    assert np.allclose(out["current"][inside], capacitance * slope[inside], rtol=0.05)
    assert set(out) == set(OUTPUTS)


def test_a_spring_load_is_refused_with_the_reason(motor):
    spring = motor.replace(slider=dataclasses.replace(
        motor.slider, load=Load("spring", stiffness=100.0, position=0.0)))
    with pytest.raises(ConfigError, match="spring load cannot be combined"):
        with_force_input(spring)


def test_communication_points_must_not_go_back(motor):
    co = CoSimulation(motor)
    co.advance(2e-4)
    with pytest.raises(ConfigError, match="before the last one"):
        co.advance(1e-4)
    with pytest.raises(ConfigError, match="before the last one"):
        co.advance(math.nan)


@settings(max_examples=40, deadline=None)
@given(st.one_of(st.integers(), st.floats(allow_nan=True), st.booleans(), st.text(max_size=3)))
def test_commands_other_than_1_minus1_0_are_refused(command):
    co = _shared()
    if not isinstance(command, bool) and command in (1, -1, 0):
        co.set_command(command)
        assert co.command == int(command)
        return
    with pytest.raises(ConfigError, match="drive_command"):
        co.set_command(command)


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4),
                 st.none(), st.integers(-10**6, 10**6)))
def test_an_external_force_must_be_a_finite_plausible_number(force):
    co = _shared()
    plausible = (not isinstance(force, (str, type(None))) and math.isfinite(force)
                 and abs(force) <= 1e5)
    if plausible:
        co.set_external_force(force)
        assert co.external_force == force
    else:
        with pytest.raises(ConfigError, match="external_force"):
            co.set_external_force(force)


_CO = []


def _shared() -> CoSimulation:
    if not _CO:
        _CO.append(CoSimulation(load_preset("SPA35XS")))
    return _CO[0]
