"""Hinge, springs and dovetail of §3.1.1.2: closed forms, properties, and the thesis' printed
numbers (reproduced, or their discrepancy documented)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.design import mechanics as mech
from stickslip.errors import ConfigError

E, B, R = 200e-6, 10e-3, 2e-3  # §3.1.1.2: e = 200 µm, b = 10 mm, r = 10e


@given(thickness=st.floats(50e-6, 1e-3), ratio=st.floats(5.5, 40.0), width=st.floats(1e-3, 0.05))
@settings(max_examples=50, deadline=None)
def test_angular_stroke_is_limit_moment_over_bending_stiffness(thickness, ratio, width):
    radius = ratio * thickness
    expected = mech.limit_moment(width, thickness) / mech.bending_stiffness(width, thickness,
                                                                            radius)
    assert mech.angular_stroke(thickness, radius) == pytest.approx(expected, rel=1e-12)
    assert mech.notch_ratio_ok(radius, thickness)  # Eq.3.1


def test_notch_ratio_rule_eq_3_1():
    assert not mech.notch_ratio_ok(5 * E, E)  # r/e > 5 strictly
    assert mech.notch_ratio_ok(10 * E, E)


def test_eq_3_4_printed_constant_is_not_the_equations():
    """Documented discrepancy: 3π(σ/S)/(4E) is 0.147°, the printed constant 5.9e-2° (2.5×)."""
    constant = math.degrees(mech.angular_stroke(1.0, 1.0))
    assert constant == pytest.approx(0.1473, rel=1e-3)
    assert constant / 5.9e-2 == pytest.approx(2.5, rel=0.01)
    # The printed result 0.19° is the printed constant × √10, not the equation's 0.47°.
    assert 5.9e-2 * math.sqrt(10) == pytest.approx(0.19, abs=0.005)
    assert math.degrees(mech.angular_stroke(E, R)) == pytest.approx(0.466, rel=1e-3)


def test_eq_3_5_printed_modulus_and_value_do_not_match():
    """Documented discrepancy: E = 110 GPa gives 1.23e8 N/m; the printed E = 1.1e9 gives
    1.23e6 N/m (below the APA60S, against the text); the printed 1.3e7 matches neither."""
    assert mech.tension_stiffness(B, E, R) == pytest.approx(1.228e8, rel=1e-3)
    assert mech.tension_stiffness(B, E, R, youngs_modulus=1.1e9) == pytest.approx(1.228e6,
                                                                                  rel=1e-3)
    assert mech.tension_stiffness(B, E, R, youngs_modulus=1.1e9) < 1.8e6


def test_springs_in_series_thesis_values():
    assert mech.series_stiffness(1.8e6, 3.7e6) == pytest.approx(1.2e6, rel=0.01)  # Fig.3.5
    assert mech.series_stiffness(1.8e6, 1.3e7) == pytest.approx(1.5e6, rel=0.06)
    assert mech.series_stiffness(1.8e6, math.inf) == pytest.approx(1.8e6, rel=1e-12)


@given(st.lists(st.floats(1.0, 1e9), min_size=1, max_size=5))
def test_series_stiffness_properties(stiffnesses):
    k = mech.series_stiffness(*stiffnesses)
    assert k <= min(stiffnesses) * (1 + 1e-12)
    assert k == pytest.approx(mech.series_stiffness(*reversed(stiffnesses)), rel=1e-12)
    if len(stiffnesses) == 1:
        assert k == pytest.approx(stiffnesses[0])


def test_series_stiffness_rejects_bad_input():
    with pytest.raises(ConfigError, match="at least one"):
        mech.series_stiffness()
    with pytest.raises(ConfigError, match="stiffness"):
        mech.series_stiffness(1e6, -1.0)


def test_wear_angle_and_vertical_stiffness():
    assert math.degrees(mech.wear_angle(100e-6, 45e-3)) == pytest.approx(0.13, rel=0.03)
    # Documented discrepancy: K_αM/L² at 45 mm is 486 N/m, the thesis prints 1.0 kN/m.
    vertical = mech.vertical_stiffness(mech.bending_stiffness(B, E, R), 45e-3)
    assert vertical == pytest.approx(486.0, rel=0.01)
    # The wear angle stays below α_lim whichever constant is used (the design is safe).
    assert mech.wear_angle(100e-6, 45e-3) < math.radians(0.19) < mech.angular_stroke(E, R)


def test_preload_spring_choice():
    """2.4 kN/m passes against the 1.0 kN/m hinge; softer than the hinge fails; so does one
    whose 100 µm of wear changes the 5 N preload by more than 10 %."""
    ok, change = mech.preload_spring_ok(2.4e3, 1.0e3, 5.0, 100e-6)
    assert ok and change == pytest.approx(0.048)
    assert not mech.preload_spring_ok(0.8e3, 1.0e3, 5.0, 100e-6)[0]
    assert not mech.preload_spring_ok(1e4, 1.0e3, 5.0, 100e-6)[0]


def test_dovetail_eq_3_6():
    angle = mech.dovetail_angle(5.0, 36e-3)
    assert math.degrees(angle) == pytest.approx(65.0, abs=1.0)
    # Balance of Eq.3.6: 2 F cos α + F0 = F.
    load = 5.0 + 36e-3 * 9.80665
    assert 2 * 30.0 * math.cos(angle) + load == pytest.approx(30.0)
    with pytest.raises(ConfigError, match="bearing thrust"):
        mech.dovetail_angle(40.0, 36e-3)
