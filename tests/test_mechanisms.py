"""Mechanisms on the driven side of the contact (§7.3): rotary body, gear, platform, offset."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.compile import compile_motor, discretise
from stickslip.config import load_preset
from stickslip.errors import ConfigError
from stickslip.friction import FrictionLaw
from stickslip.mechanisms import Gear, Guidance, RotaryBody, rotary_part
from stickslip.mechanisms.platform import (Mount, Platform, calibrate, kinetic_energy, plan,
                                           simulate_platform, single_step_tilt)
from stickslip.motor import STANDARD_GRAVITY, Load, ThrustOffset
from stickslip.piezo import Amplifier
from stickslip.simulate import run_compiled, simulate
from stickslip.validation.asymmetry import speed_asymmetry

PERIODS = 4


def _with_rotary(motor, body):
    return motor.replace(slider=body.driven_slider(), mechanism=body)


def test_a_rotary_body_in_its_own_coordinates_moves_as_the_slider_of_mass_j_over_r2():
    """J θ̈ = -r F - c ω - T_c sign ω + T, run in (θ, ω), against the slider (J/r², T_c/r,
    c/r², T/r) in (u, u̇): u = r θ and the same contact forces to 1e-9."""
    motor = load_preset("MSPA-rotary")
    body = dataclasses.replace(motor.mechanism, bearing_torque=2e-4, bearing_damping=1e-4,
                               load_torque=-3e-3)
    motor = _with_rotary(motor, body)
    compiled = compile_motor(motor, PERIODS)
    x, force, _ = run_compiled(compiled)
    own = rotary_part(motor)
    matrices = tuple(np.ascontiguousarray(np.stack(p))
                     for p in zip(*[discretise(own, h) for h in compiled.grid.h_values]))
    theta, torque_side, _ = run_compiled(dataclasses.replace(compiled, part=own,
                                                             matrices=matrices))
    index = compiled.part.state_names.index("moving_displacement")
    u, angle = x[:, index], theta[:, index]
    assert np.max(np.abs(u)) > 1e-6  # it moved
    assert np.max(np.abs(body.radius * angle - u)) <= 1e-9 * np.max(np.abs(u))
    assert np.max(np.abs(torque_side[:, 0] - force[:, 0])) <= 1e-9 * np.max(np.abs(force[:, 0]))
    # The bearing torque is the guidance force T_c/r at the contact.
    assert np.allclose(torque_side[:, 1], force[:, 1] * body.radius, rtol=1e-9,
                       atol=1e-12 * body.bearing_torque)


def test_rotary_reporting_is_angular_and_tangential():
    result = simulate(load_preset("MSPA-rotary"), PERIODS)
    m = result.metrics()
    r = result.motor.mechanism.radius
    assert m["tangential_speed"] == m["mean_speed"]
    assert m["angular_speed"] == pytest.approx(m["mean_speed"] / r, rel=1e-12)
    assert m["angular_step"] == pytest.approx(m["step_size"] / r, rel=1e-12)
    assert result.dataset.attrs["coordinate_unit"] == "rad"


def test_gear_output_follows_ratio_and_efficiency():
    """Output speed v/N; driving a load the output power is η times the contact's."""
    gear = Gear(ratio=50, efficiency=0.8, input_mass=0.05, payload_mass=2.0, output_force=-30.0,
                vertical=True)
    slider = gear.driven_slider()
    load = gear.output_load()
    assert load == pytest.approx(-30.0 - 2.0 * STANDARD_GRAVITY)
    # Rising against the load the contact pushes |F|/N plus the loss friction: |F|/(N·η).
    contact = abs(slider.constant_force()) + slider.guidance_friction
    assert contact == pytest.approx(abs(load) / (50 * 0.8), rel=1e-12)
    assert gear.output_force_of(contact) == pytest.approx(abs(load), rel=1e-12)
    v_contact = 0.01
    assert (abs(load) * v_contact / 50) / (contact * v_contact) == pytest.approx(0.8)
    motor = load_preset("MSPA-force")
    m = simulate(motor, PERIODS).metrics()
    assert m["output_speed"] == pytest.approx(m["mean_speed"] / motor.mechanism.ratio, rel=1e-12)
    assert slider.mass == pytest.approx(0.05 + 2.0 / 50**2)


@pytest.mark.parametrize("fraction, holds", [(0.9, True), (1.1, False)])
def test_blocked_force_at_rest_is_the_static_friction_through_the_gear(fraction, holds):
    """No drive (1 mV): an output load ramped to just below N·μs·F_N/(2 - 1/η) is held, just
    above it falls (Coulomb friction, whose stick is exact; the ramp keeps the structure's
    ringing from overshooting the static friction as a sudden load would)."""
    motor = load_preset("MSPA-force")
    motor = motor.replace(contact=dataclasses.replace(motor.contact, friction=FrictionLaw.create(
        "coulomb", static_coefficient=0.4, dynamic_coefficient=0.3)))
    gear = dataclasses.replace(motor.mechanism, vertical=False, payload_mass=0.0)
    blocked = gear.blocked_force_at_rest(0.4 * motor.contact.normal_force)
    loaded = dataclasses.replace(gear, output_force=-fraction * blocked)
    reduced = loaded.driven_slider()
    ramp = 8e-3  # [s]
    slider = dataclasses.replace(reduced, load=Load("external", history=lambda t: (
        reduced.constant_force() * np.clip(np.asarray(t) / ramp, 0.0, 1.0))))
    held = motor.replace(slider=slider, mechanism=loaded,
                         amplifier=Amplifier(math.inf)).with_drive(
        dataclasses.replace(motor.drive, amplitude=1e-3))
    fall = simulate(held, 4).dataset["moving_displacement"].values[-1]
    if holds:
        assert abs(fall) < 1e-6  # the structure's elastic deflection only
    else:
        assert fall < -1e-5


def _platform(radius=0.04, angles=(90.0, 210.0, 330.0), gravity=True, motor=None):
    motor = load_preset("MSPA-linear") if motor is None else motor
    motor = motor.with_drive(dataclasses.replace(motor.drive, dead_time=1e-3))
    mounts = tuple(Mount(motor, radius * math.cos(math.radians(a)),
                         radius * math.sin(math.radians(a))) for a in angles)
    return Platform("test", 0.03, 1.9e-5, 1.9e-5, mounts, gravity)


def test_equal_drives_on_three_motors_give_pure_heave():
    data = simulate_platform(_platform(), np.ones((PERIODS, 3)))
    assert data["z"].values[-1] > 1e-5
    assert np.max(np.abs(data["theta_x"].values)) <= 1e-9
    assert np.max(np.abs(data["theta_y"].values)) <= 1e-9


def test_one_motor_alone_tilts_as_the_kinematics_predicts():
    """Motor 1 steps, 2 and 3 stick: their contacts stay (presliding only) and the pose is
    G⁻¹·(u1, 0, 0)."""
    platform = _platform(gravity=False)
    schedule = np.zeros((PERIODS, 3))
    schedule[:, 0] = 1
    data = simulate_platform(platform, schedule)
    u = data["contact_displacement"].values[-1]
    assert u[0] > 1e-5
    assert np.all(np.abs(u[1:]) < 1e-2 * u[0])
    predicted = np.linalg.solve(platform.kinematic_map(), [u[0], 0.0, 0.0])
    pose = np.array([data[c].values[-1] for c in ("z", "theta_x", "theta_y")])
    assert np.allclose(pose, predicted, rtol=2e-2, atol=2e-2 * abs(predicted[1]))


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=3, max_size=3),
       st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_virtual_work_of_the_motor_forces_is_that_of_the_generalized_forces(forces, rates):
    platform = _platform()
    rates = np.array(rates)
    contact_rates = platform.kinematic_map() @ rates
    assert np.dot(forces, contact_rates) == pytest.approx(
        np.dot(platform.generalized_forces(forces), rates), abs=1e-12)


def test_the_bodys_kinetic_energy_is_the_work_of_its_generalized_forces():
    """ΔKE = ∫ (-Gᵀ f + weight)·q̇ dt along a run (the contact forces act as -f on the body)."""
    platform = _platform()
    schedule = np.array([[1, 1, 0], [1, -1, 1], [0, 1, 1], [1, 0, -1]])
    data = simulate_platform(platform, schedule)
    time = data["time"].values
    rate = np.column_stack([data[c].values for c in ("z_rate", "theta_x_rate",
                                                     "theta_y_rate")])
    q_force = -platform.generalized_forces(data["friction_force"].values)
    q_force[:, 0] -= platform.mass * STANDARD_GRAVITY
    power = np.einsum("ti,ti->t", q_force, rate)
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(time))])
    energy = kinetic_energy(platform, data)
    scale = np.max(np.abs(np.concatenate([[0.0], np.cumsum(np.abs(power[1:]) * np.diff(time))])))
    assert np.max(np.abs(energy - energy[0] - work)) < 2e-3 * scale


def test_a_planned_move_reaches_the_target_within_a_step():
    platform = _platform()
    calibration = calibrate(platform, periods=4)
    target = np.array([3 * calibration.forward_step, 0.0, 0.0])
    moves = plan(platform, target, calibration, settle=1)
    assert list(moves["steps"]) == [3, 3, 3]
    data = simulate_platform(platform, moves["schedule"])
    assert data["z"].values[-1] == pytest.approx(target[0], rel=0.15)
    assert single_step_tilt(platform, calibration.forward_step) == pytest.approx(
        calibration.forward_step / (1.5 * 0.04), rel=1e-9)  # 3 motors at 120°: u/(1.5 R)


@pytest.mark.parametrize("angles", [(0.0, 180.0, 360.0), (10.0, 10.0, 130.0)])
def test_singular_maps_and_shared_contacts_are_refused(angles):
    with pytest.raises(ConfigError, match="singular|share one contact"):
        _platform(angles=angles)


def test_the_thrust_offset_asymmetry_grows_with_the_offset_and_follows_its_sign():
    motor = load_preset("SPA-tribometer")

    def asymmetry(offset):
        contact = dataclasses.replace(motor.contact, thrust_offset=ThrustOffset(offset, 0.01))
        return speed_asymmetry(motor.replace(contact=contact))[2]

    symmetric = speed_asymmetry(motor)[2]
    values = [asymmetry(o) for o in (0.0, 0.5e-3, 1e-3, 2e-3)]
    assert abs(values[0] - symmetric) <= 1e-6
    assert all(b < a for a, b in zip(values, values[1:]))  # κ > 0 slows the forward steps
    assert asymmetry(-1e-3) - symmetric == pytest.approx(-(values[2] - symmetric), rel=0.3)


@settings(max_examples=40, deadline=None)
@given(st.floats(-1e3, 0.0))
def test_a_gear_ratio_not_above_zero_is_refused(ratio):
    with pytest.raises(ConfigError, match="mechanism.ratio"):
        Gear(ratio=ratio, input_mass=0.01)


@settings(max_examples=20, deadline=None)
@given(st.sampled_from([0.0, -1.0, None, float("nan")]))
def test_a_rotary_body_without_inertia_is_refused(inertia):
    with pytest.raises(ConfigError, match="mechanism.inertia"):
        RotaryBody(inertia=inertia, radius=0.02)


def test_guidance_friction_is_coefficient_times_load():
    guidance = Guidance("air", coefficient=1e-5, load=30.0)
    assert guidance.friction_force == pytest.approx(3e-4)
    with pytest.raises(ConfigError, match="guidance kind"):
        Guidance("magnetic")


def test_the_offset_lowers_the_actuation_stiffness_as_fig_3_5():
    """Eq.3.3's bending compliance d²/K_αM in series with Eq.3.5's 1.3e7 N/m: the FEM's
    3.7e6 N/m (Fig.3.5) at a sub-millimetre offset, the axial stiffness when co-located."""
    from stickslip.design.mechanics import bending_stiffness
    from stickslip.mechanisms import offset_actuation_stiffness

    bending = bending_stiffness(10e-3, 200e-6, 2e-3)
    assert offset_actuation_stiffness(1.3e7, bending, 0.0) == 1.3e7
    values = [offset_actuation_stiffness(1.3e7, bending, d) for d in (1e-4, 3e-4, 4.4e-4, 1e-3)]
    assert all(b < a for a, b in zip(values, values[1:]))
    assert values[2] == pytest.approx(3.7e6, rel=0.05)
