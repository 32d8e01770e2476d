"""identify on mechanism parameters: ``mechanism.*`` paths (issue 13)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.config import load_preset
from stickslip.errors import ConfigError
from stickslip.identify import FreeParameter, Target, identify, model, paths

FAST = {"method": "multistart", "samples": 8, "starts": 1, "sensitivity": False}


def test_identifies_the_rotary_payload_inertia_from_a_factor_two_start():
    """MSPA-rotary's speed set by its payload inertia (J + J_p)/r² at the contact: the speed
    of the true preset as the target, the fit from twice the inertia recovers it within 2 %."""
    motor = load_preset("MSPA-rotary")
    true = motor.mechanism.payload_inertia
    targets = [Target(value=float(model.evaluate(motor, [Target(kind="speed", value=1.0)])[0][0]),
                      kind="speed", label="speed")]
    free = [FreeParameter("mechanism.rotary.payload_inertia", true / 5, true * 5)]
    start = paths.with_values(motor, {"mechanism.payload_inertia": 2 * true})
    assert start.slider.mass > motor.slider.mass  # the equivalent slider followed
    fit = identify(start, targets, free, **FAST)
    assert fit.values["mechanism.rotary.payload_inertia"] == pytest.approx(true, rel=0.02)
    assert fit.motor.mechanism.payload_inertia == pytest.approx(true, rel=0.02)
    assert fit.motor.slider.mass == pytest.approx(motor.slider.mass, rel=0.02)


@pytest.mark.parametrize("path, value", [("mechanism.gear.ratio", 200.0),
                                         ("mechanism.payload_mass", 1.0),
                                         ("mechanism.guidance.coefficient", 0.01),
                                         ("mechanism.efficiency", 0.9)])
def test_gear_paths_set_the_mechanism_and_its_equivalent_slider(path, value):
    motor = load_preset("MSPA-force")
    changed = paths.with_values(motor, {path: value})
    assert paths.get_value(changed, path) == pytest.approx(value)
    assert changed.slider == changed.mechanism.driven_slider()
    assert paths.motor_file_key(path)[0].startswith("mechanism")


def test_thrust_offset_paths():
    motor = load_preset("MSPA-linear")
    changed = paths.with_values(motor, {"contact.thrust_offset.offset": -0.3e-3})
    assert changed.contact.thrust_coupling == pytest.approx(-0.03)
    assert paths.unit("contact.thrust_offset.offset") == "m"


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.sampled_from(["mechanism.rotary.ratio", "mechanism.gear.inertia", "mechanism.foo",
                        "mechanism.vertical", "slider.mass", "mechanism.guidance.bar",
                        "mechanism.gear", "mechanism.output_guidance.kind"])
       | st.text(min_size=1, max_size=30).map(lambda s: "mechanism." + s))
def test_unknown_mechanism_paths_are_one_line(path):
    motor = load_preset("MSPA-force")
    try:
        paths.validate_path(motor, path)
    except ConfigError as error:
        assert "\n" not in str(error) and "free parameter path" in str(error)
    else:
        assert paths.get_value(motor, path) == paths.get_value(motor, path)  # a real parameter
