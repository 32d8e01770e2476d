"""Backlash and end stops on the driven side (mechanisms.transmission, §7.3.2, Fig.7.7)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stickslip.cli import main
from stickslip.compile import linear_part
from stickslip.config import load_preset, preset_text
from stickslip.errors import ConfigError
from stickslip.kernel.integrator import initial_contact_state
from stickslip.compile import RunState
from stickslip.mechanisms import Gear, Guidance, SliderMechanism
from stickslip.mechanisms.transmission import stops_from
from stickslip.piezo import Amplifier
from stickslip.simulate import simulate

SETTINGS = settings(max_examples=20, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))
RATIO = 10.0


def _gear_motor(backlash, stiffness=1e9, guidance=Guidance("rolling", 0.1, 25.0), stops=(),
                **changes):
    """MSPA-force's module on a horizontal gear of ratio 10 whose payload has its own guidance
    (so it stays where the carriage leaves it)."""
    motor = load_preset("MSPA-force")
    gear = dataclasses.replace(motor.mechanism, ratio=RATIO, vertical=False, input_mass=0.05,
                               output_guidance=guidance, backlash=backlash,
                               backlash_stiffness=stiffness, end_stops=stops, **changes)
    return motor.replace(mechanism=gear, slider=gear.driven_slider())


def _forward_then_back(motor, periods=10):
    ahead = simulate(motor, periods)
    back = simulate(motor.with_drive(motor.drive.reversed()), periods, start=ahead.final_state)
    return ahead, back


def test_a_reversal_loses_the_backlash():
    """After a forward move the payload leans on the carriage's forward face; reversed, the
    carriage crosses the gap before the payload moves: the output's reverse travel is the
    carriage's (through the ratio) less the backlash (faces of 1e9 N/m: 0.1 %)."""
    backlash = 20e-6
    ahead, back = _forward_then_back(_gear_motor(backlash))
    carriage = back.dataset["moving_displacement"].values
    payload = back.dataset["payload_displacement"].values
    lost = abs(carriage[-1] - carriage[0]) / RATIO - abs(payload[-1] - payload[0])
    assert abs(carriage[-1] - carriage[0]) / RATIO > 2 * backlash  # it crossed the gap
    assert lost == pytest.approx(backlash, rel=1e-2)
    # Forward from the centre of the gap: half the backlash lost.
    carriage = ahead.dataset["moving_displacement"].values
    payload = ahead.dataset["payload_displacement"].values
    assert (carriage[-1] - carriage[0]) / RATIO - (payload[-1] - payload[0]) == pytest.approx(
        backlash / 2, rel=5e-2)


def test_zero_backlash_is_the_rigid_gear():
    """Backlash 0 is today's rigid reduction: the same run as the equivalent slider alone."""
    motor = _gear_motor(0.0)
    rigid = simulate(motor, 6).dataset["moving_displacement"].values
    plain = simulate(motor.replace(mechanism=None), 6).dataset["moving_displacement"].values
    assert np.max(np.abs(rigid)) > 1e-5
    assert np.max(np.abs(rigid - plain)) <= 1e-9 * np.max(np.abs(plain))


def _launched(motor, velocity, offset=0.0):
    """The motor at rest at 0 V with its payload moving at ``velocity`` [m/s at the contact],
    ``offset`` [m at the contact] from its rest position."""
    part = linear_part(motor)
    state = part.initial_state.copy()
    p = part.state_names.index("payload_displacement")
    state[p] += offset
    state[p + 1] = velocity
    return RunState(0.0, state, initial_contact_state(part.law_ids.size), 0.0, part.state_names)


def _kinetic(dataset, motor):
    gear = motor.mechanism
    carriage = 0.5 * gear.input_mass * dataset["moving_velocity"].values ** 2
    payload = 0.5 * gear.payload_mass * dataset["payload_velocity"].values ** 2  # output side
    return carriage + payload


def test_the_gap_creates_no_energy():
    """A payload thrown across the gap at the carriage (held by the contact, 0 V): the bodies'
    kinetic energy never exceeds what it started with (the faces and the contact only take)."""
    motor = _gear_motor(50e-6, guidance=Guidance())
    motor = motor.with_drive(dataclasses.replace(motor.drive, amplitude=1e-3)).replace(
        amplifier=Amplifier())
    v0 = 0.05 * RATIO  # 50 mm/s at the output
    run = simulate(motor, 4, start=_launched(motor, v0))
    energy = _kinetic(run.dataset, motor)
    assert energy[0] == pytest.approx(0.5 * motor.mechanism.payload_mass * 0.05**2, rel=1e-12)
    assert np.max(energy) <= energy[0] * (1 + 1e-9)
    assert energy[-1] < energy[0]  # the faces' damping took some
    faces = run.dataset["payload_displacement"].values - run.dataset[
        "moving_displacement"].values / RATIO
    assert np.max(faces) > 25e-6 * 0.99  # it reached the forward face


@pytest.mark.parametrize("restitution", [0.3, 0.8])
def test_an_end_stop_returns_the_payload_at_its_restitution(restitution):
    """A free payload (no guidance friction) hits the output's upper stop: it comes back at e
    times its speed, the unilateral spring-dashpot of the standalone block's stops."""
    gear = _gear_motor(1e-3, guidance=Guidance()).mechanism
    stops = stops_from(gear.stop_mass, None, 0.2e-3, stiffness=1e7, restitution=restitution)
    motor = _gear_motor(1e-3, guidance=Guidance(), stops=stops)
    motor = motor.with_drive(dataclasses.replace(motor.drive, amplitude=1e-3)).replace(
        amplifier=Amplifier())
    v0 = 0.1  # [m/s] at the output: at the stop after 2 ms
    run = simulate(motor, 2, start=_launched(motor, v0 * RATIO))
    velocity = run.dataset["payload_velocity"].values
    force = run.dataset["end_stop_force"].values
    assert np.any(force < 0)  # the upper stop pushed back
    after = velocity[np.flatnonzero(force < 0)[-1] + 1]
    assert after == pytest.approx(-restitution * v0, rel=2e-2)


def test_a_slider_stops_at_its_end_stop_and_says_so():
    """MSPA-linear with a stop 50 µm ahead: the slider goes no further than the stop's
    penetration (the impact's v·sqrt(m/k) and the contact's static force over k) and rattles
    against it (each fast phase drags it back, each slow phase carries it up to the stop); the
    run reports at_end_stop = "upper"."""
    motor = load_preset("MSPA-linear")
    mass, k = motor.slider.mass, 1e8
    body = SliderMechanism(mass, load=motor.slider.load,
                           end_stops=stops_from(mass, None, 50e-6, stiffness=k))
    motor = motor.replace(mechanism=body)
    run = simulate(motor, 20)
    x = run.dataset["moving_displacement"].values
    v = run.dataset["moving_velocity"].values
    static = motor.contact.friction.parameters["static_coefficient"] * motor.contact.normal_force
    assert x.max() <= 50e-6 + np.abs(v).max() * np.sqrt(mass / k) + static / k
    assert x.max() > 50e-6
    last = run.dataset["time"].values >= run.dataset["time"].values[-1] - motor.drive.period
    assert np.any(run.dataset["end_stop_force"].values[last] < 0)  # pressed in the last period
    metrics = run.metrics()
    assert metrics["at_end_stop"] == "upper" and metrics["end_stop_reached"]
    free = simulate(motor.replace(mechanism=dataclasses.replace(body, end_stops=())), 20)
    assert free.dataset["moving_displacement"].values[-1] > 2 * 50e-6
    assert "at_end_stop" not in free.metrics()


def test_mspa_force_has_its_6_mm_stroke():
    gear = load_preset("MSPA-force").mechanism
    assert [(s.position, s.sense) for s in gear.end_stops] == [(-3e-3, -1), (3e-3, 1)]


def _call(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit:
        code = exit.code
    return (code, *capsys.readouterr())


def _force_file(tmp_path, extra: str):
    text = preset_text("MSPA-force")
    text = "\n".join(line for line in text.splitlines()
                     if not line.startswith(("stroke", "stop_"))) + "\n" + extra + "\n"
    path = tmp_path / "motor.toml"
    path.write_text(text)
    return path


def test_simulate_json_reports_the_end_stop(capsys, tmp_path):
    path = _force_file(tmp_path, 'stroke = "6 mm"')
    code, out, err = _call(capsys, "simulate", "--config", path, "--periods", "3", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["at_end_stop"] == "none" and report["end_stop_reached"] is False


@SETTINGS
@given(st.sampled_from(['backlash = "-20 um"', "backlash = -1e-6", 'backlash = "nan"',
                        'stroke = "-6 mm"', "stroke = 0", 'stroke = "inf"',
                        'end_stops = ["1 mm", "3 mm"]', 'end_stops = ["-3 mm", "-1 mm"]',
                        'end_stops = ["-3 mm"]', 'stroke = "6 mm"\nend_stops = ["-1 mm", ""]',
                        "stop_stiffness = -1\nstroke = \"1 mm\"",
                        "stop_restitution = 2\nstroke = \"1 mm\"",
                        "backlash_restitution = 0\nbacklash = \"1 um\""]))
def test_bad_backlash_and_stroke_are_one_line(capsys, tmp_path_factory, extra):
    path = _force_file(tmp_path_factory.mktemp("stops"), extra)
    code, out, err = _call(capsys, "simulate", "--config", path, "--periods", "2")
    assert code == 2 and err.count("\n") == 1 and err.startswith("stickslip: error: "), err
    assert "mechanism" in err and "Traceback" not in err


@SETTINGS
@given(st.floats(-1.0, 0.0, exclude_max=True) | st.just(float("nan")))
def test_a_negative_backlash_is_refused(backlash):
    with pytest.raises(ConfigError, match="mechanism.backlash"):
        Gear(ratio=10, input_mass=0.05, payload_mass=0.5, backlash=backlash)


def test_a_backlash_needs_both_bodies():
    with pytest.raises(ConfigError, match="input_mass"):
        Gear(ratio=10, payload_mass=0.5, backlash=1e-6)


def test_the_offset_lowers_the_hinge_stiffness_inside_the_run():
    """Fig.3.5: K_eff = 1/(1/K + d²/K_αM) replaces the ground spring in the compiled motor:
    K at zero offset; the FEM's 3.7e6 N/m from 1.3e7 at the tribometer's offset (the series
    model's d fitted to Fig.3.5's two numbers with Eq.3.3's K_αM: 0.44 mm); the run's linear
    part is that of the motor with the ground stiffness K_eff."""
    from stickslip.design.mechanics import bending_stiffness
    from stickslip.mechanisms import actuation_structure, tribometer_offset
    from stickslip.motor import ThrustOffset

    bending = bending_stiffness(10e-3, 200e-6, 2e-3)  # Eq.3.3, the tribometer hinge
    d = tribometer_offset(bending)
    assert d == pytest.approx(0.44e-3, rel=0.02)
    motor = load_preset("MSPA-force")
    assert motor.structure.ground_stiffness == 1.3e7

    def with_offset(offset):
        contact = dataclasses.replace(motor.contact, thrust_offset=ThrustOffset(
            offset, 10e-3, bending_stiffness=bending))
        return motor.replace(contact=contact)

    assert actuation_structure(with_offset(0.0)).ground_stiffness == 1.3e7
    stiffness = actuation_structure(with_offset(d)).ground_stiffness
    assert stiffness == pytest.approx(3.7e6, rel=0.05)
    assert actuation_structure(with_offset(-d)).ground_stiffness == stiffness
    lowered = motor.replace(structure=dataclasses.replace(motor.structure,
                                                          ground_stiffness=stiffness))
    assert np.array_equal(linear_part(with_offset(d)).A, linear_part(lowered).A)
    values = [actuation_structure(with_offset(x)).ground_stiffness for x in (0, 1e-4, 3e-4, 1e-3)]
    assert all(b < a for a, b in zip(values, values[1:]))


def test_the_offset_stiffness_needs_a_hinge():
    from stickslip.mechanisms import actuation_structure
    from stickslip.motor import ThrustOffset

    motor = load_preset("MSPA-force")
    rigid = motor.replace(
        structure=dataclasses.replace(motor.structure, ground_stiffness=float("inf"),
                                      casing_mass=0.0),
        contact=dataclasses.replace(motor.contact, thrust_offset=ThrustOffset(
            1e-4, 1e-2, bending_stiffness=1.0)))
    with pytest.raises(ConfigError, match="bending_stiffness"):
        actuation_structure(rigid)
    with pytest.raises(ConfigError, match="bending_stiffness"):
        ThrustOffset(1e-4, 1e-2, bending_stiffness=-1.0)


@SETTINGS
@given(st.one_of(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False).map(
    lambda v: f'stroke = "{v!r} mm"'),
    st.floats(max_value=0.0, exclude_max=True, allow_nan=False, allow_infinity=False).map(
    lambda v: f"backlash = {v!r}"),
    st.floats(min_value=0.0, max_value=1e3, allow_nan=False).map(
    lambda v: f'end_stops = ["{v!r} mm", "{v + 1!r} mm"]')))
def test_any_non_positive_stroke_or_negative_backlash_is_one_line(capsys, tmp_path_factory,
                                                                   extra):
    path = _force_file(tmp_path_factory.mktemp("bad"), extra)
    code, out, err = _call(capsys, "simulate", "--config", path, "--periods", "2")
    assert code == 2 and err.count("\n") == 1 and err.startswith("stickslip: error: "), err
    assert "mechanism" in err
