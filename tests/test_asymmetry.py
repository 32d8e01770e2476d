"""Asymmetry sources of §2.2.3.3: symmetric by default, each gives Fig.2.12's 10-15 %."""

import dataclasses
import math

import numpy as np
import pytest

from stickslip.config import motor_from_dict, preset_text
from stickslip.errors import ConfigError
from stickslip.piezo import Actuator, Amplifier, slew_windows
from stickslip.signals import make_signal
from stickslip.validation import asymmetry

# Fig.2.12's operating point (150 V), the preset made symmetric; its own drive is Fig.5.6's.
MOTOR = asymmetry.fig_2_12_motor()


@pytest.fixture(scope="module")
def symmetric():
    return asymmetry.speed_asymmetry(MOTOR)


def test_symmetric_settings_reproduce_todays_speeds_exactly(symmetric):
    v_plus, v_minus, value = symmetric
    # Reversible to the kernel's accuracy (the two senses start from rest differently).
    assert v_plus == pytest.approx(-v_minus, rel=1e-5) and v_plus > 0
    explicit = MOTOR.replace(
        amplifier=dataclasses.replace(MOTOR.amplifier, falling_current_limit=1.0),
        actuator=dataclasses.replace(MOTOR.actuator, contraction_force_ratio=1.0),
        contact=dataclasses.replace(MOTOR.contact, reverse_normal_force=MOTOR.contact.normal_force))
    assert asymmetry.speed_asymmetry(explicit) == symmetric


@pytest.mark.parametrize("source, sign", [("amplifier", -1), ("actuator", 1), ("normal force", 1)])
def test_each_source_gives_fig_2_12_asymmetry_in_the_sense_physics_says(symmetric, source, sign):
    v_plus, v_minus, value = asymmetry.speed_asymmetry(asymmetry.asymmetric_motors(MOTOR)[source])
    assert v_plus > 0 > v_minus  # still reversible
    assert math.copysign(1.0, value) == sign
    assert 0.10 <= abs(value) <= 0.15
    if source == "amplifier":
        # Only the forward drive slips on a falling edge (x² reverses by the voltage mirror).
        assert v_minus == symmetric[1] and v_plus < symmetric[0]


def test_falling_current_limit_slews_the_falling_edge_more_slowly():
    drive = make_signal("x2-delay", frequency=2e3, amplitude=150.0, dead_time=5e-4)
    capacitance = MOTOR.actuator.capacitance
    amplifier = Amplifier(1.0, falling_current_limit=0.575)  # Breguet: 2.3 µs vs 4 µs
    (fall,) = slew_windows(drive, amplifier, capacitance)
    (rise,) = slew_windows(drive.reversed(), amplifier, capacitance)
    assert fall.sign < 0 < rise.sign
    assert fall.end - fall.start == pytest.approx(capacitance * 150.0 / 0.575, rel=1e-9)
    assert rise.end - rise.start == pytest.approx(capacitance * 150.0 / 1.0, rel=1e-9)
    assert amplifier.load_time(capacitance, -150.0) / amplifier.load_time(capacitance, 150.0) \
        == pytest.approx(1 / 0.575)


def test_contraction_force_ratio_scales_the_lower_half_continuously():
    actuator = dataclasses.replace(MOTOR.actuator, contraction_force_ratio=0.8)
    v = np.linspace(0.0, 150.0, 301)
    force = actuator.piezo_force(v, 150.0)
    n = MOTOR.actuator.force_factor
    np.testing.assert_allclose(force[v >= 75], n * v[v >= 75], rtol=1e-12)
    np.testing.assert_allclose(force[v < 75], n * (75 + 0.8 * (v[v < 75] - 75)), rtol=1e-12)
    assert np.all(np.diff(force) > 0)
    np.testing.assert_array_equal(MOTOR.actuator.piezo_force(v, 150.0), n * v)


def test_motor_file_keys_and_bad_values():
    import tomllib
    data = tomllib.loads(preset_text("SPA35XS"))
    data["amplifier"]["falling_current_limit"] = "575 mA"
    data["actuator"]["contraction_force_ratio"] = 0.9
    data["contact"]["reverse_normal_force"] = "5.15 N"
    motor = motor_from_dict(data)
    assert motor.amplifier.limit(-1) == pytest.approx(0.575)
    assert motor.actuator.contraction_force_ratio == 0.9
    assert motor.contact.reverse_normal_change == pytest.approx(0.03)
    for section, key, value, message in [
        ("actuator", "contraction_force_ratio", -1.0, "contraction_force_ratio"),
        ("contact", "reverse_normal_force", "0 N", "reverse_normal_force"),
        ("amplifier", "falling_current_limit", "2 m", "falling_current_limit"),
    ]:
        bad = tomllib.loads(preset_text("SPA35XS"))
        bad[section][key] = value
        with pytest.raises(ConfigError, match=message):
            motor_from_dict(bad)
    with pytest.raises(ConfigError, match="finite current_limit"):
        Amplifier(falling_current_limit=0.5)
    with pytest.raises(ConfigError, match="contraction_force_ratio"):
        Actuator("a", 1e-5, 1e6, 1e-6, 150.0, contraction_force_ratio=0.0)


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from stickslip.motor import Contact  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(value=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(0.0)))
def test_asymmetry_parameters_are_accepted_or_refused_by_name(value):
    cases = [
        ("contraction_force_ratio", lambda: dataclasses.replace(
            MOTOR.actuator, contraction_force_ratio=value)),
        ("falling_current_limit", lambda: Amplifier(1.0, falling_current_limit=value)),
        ("reverse_normal_force", lambda: Contact(5.0, MOTOR.contact.friction,
                                                 reverse_normal_force=value)),
    ]
    for name, build in cases:
        try:
            built = build()
        except ConfigError as error:
            assert name in str(error)
            continue
        assert value > 0 and (math.isfinite(value) or name == "falling_current_limit")
        assert built is not None

