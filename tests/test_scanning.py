"""Scanning mode (§2.2.5): a slow sine the moving mass follows stuck, and where it stops sticking."""

import dataclasses
import math

import pytest

from stickslip.config import load_preset
from stickslip.experiments.loadcurve import blocked_force_bound, with_load
from stickslip.experiments.scanning import (
    SLIP_TOLERANCE, amplitude_limit, frequency_limit, inertial_frequency_limit, scan)
from stickslip.motor import Load


@pytest.fixture(scope="module")
def spa35xs():
    # The closed forms (Eq.1.6, Eq.1.8) are those of a linear actuator: the preset without its
    # actuator asymmetry (Fig.2.12's contraction_force_ratio: a force factor whose slope changes
    # at mid-range; on it the moving mass leaves the sine by more than the 1 nm slip tolerance).
    preset = load_preset("SPA35XS")
    return preset.replace(actuator=dataclasses.replace(preset.actuator,
                                                       contraction_force_ratio=1.0))


@pytest.fixture(scope="module")
def limit(spa35xs):
    return frequency_limit(spa35xs)


def test_slow_sine_sticks_and_moves_by_the_free_stroke_per_volt(spa35xs):
    result = scan(spa35xs, 50.0)
    assert result["stuck"] and result["slip"] == 0
    assert result["creep"] < SLIP_TOLERANCE and result["drift"] < SLIP_TOLERANCE
    actuator = spa35xs.actuator
    quasi_static = actuator.free_stroke / actuator.max_voltage
    assert result["quasi_static_displacement_per_volt"] == pytest.approx(quasi_static, rel=1e-9)
    assert result["displacement_per_volt"] == pytest.approx(quasi_static, rel=0.002)


def test_spring_on_the_moving_mass_scales_the_stroke_as_eq_1_8(spa35xs):
    spring = 5e4  # [N/m]; at 60 V its force stays well inside the static friction
    loaded = with_load(spa35xs, load=Load("spring", stiffness=spring))
    result = scan(loaded, 50.0, 60.0)
    actuator, structure = spa35xs.actuator, spa35xs.structure
    # Eq.1.8 with the ground stiffness in series with the actuator's
    ratio = 1 / (1 + spring * (1 / actuator.stiffness + 1 / structure.ground_stiffness))
    expected = actuator.free_stroke / actuator.max_voltage * ratio
    assert result["slip"] == 0
    assert result["displacement_per_volt"] == pytest.approx(expected, rel=0.002)
    # the contact's own compliance, spring/σ0 = 0.06 %, is left out of the closed form
    assert result["quasi_static_displacement_per_volt"] == pytest.approx(expected, rel=0.002)


def test_above_the_frequency_limit_the_moving_mass_slips(spa35xs, limit):
    assert limit["limited_by"] == "slip"
    assert scan(spa35xs, 0.95 * limit["frequency"])["stuck"]
    above = scan(spa35xs, 1.1 * limit["frequency"])
    assert not above["stuck"] and above["slip"] > 100 * SLIP_TOLERANCE


def test_frequency_limit_against_the_inertial_criterion(spa35xs, limit):
    inertial = inertial_frequency_limit(spa35xs)
    bound = blocked_force_bound(spa35xs)
    # m_MM·(2πf)²·X/2 = μs·F_N with the quasi-static stroke X
    stroke = spa35xs.actuator.free_stroke
    assert spa35xs.slider.mass * (2 * math.pi * inertial) ** 2 * stroke / 2 == pytest.approx(bound)
    # An upper bound: near the 2302 Hz mode the stroke grows, the start of the sine rings that
    # mode, and LuGre's exponential presliding passes μs·F_N/σ0 at 1 - 1/e of μs·F_N.
    assert 0.5 * inertial < limit["frequency"] < inertial
    peak = scan(spa35xs, limit["frequency"])["peak_inertial_force"]
    assert peak / bound == pytest.approx(1 - 1 / math.e, rel=0.15)


def test_amplitude_limit_holds_the_same_inertial_force(spa35xs, limit):
    frequency = 1.3 * limit["frequency"]
    found = amplitude_limit(spa35xs, frequency)
    assert found["limited_by"] == "slip" and 0 < found["amplitude"] < 150
    assert scan(spa35xs, frequency, found["amplitude"])["stuck"]
    assert not scan(spa35xs, frequency, 1.05 * found["amplitude"])["stuck"]
    at_amplitude = scan(spa35xs, frequency, found["amplitude"])["peak_inertial_force"]
    at_frequency = scan(spa35xs, limit["frequency"])["peak_inertial_force"]
    assert at_amplitude == pytest.approx(at_frequency, rel=0.1)
    assert amplitude_limit(spa35xs, 100.0)["limited_by"] == "voltage"
