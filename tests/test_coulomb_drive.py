"""Closed-form stall of a kinematic x² drive under Coulomb friction (experiments/coulomb_drive)."""

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.errors import ConfigError
from stickslip.experiments import coulomb_drive as cd
from stickslip.signals import make_signal
from stickslip.validation.blocked_force import DRIVE, kinematic_motor, spa_noise_x2

# A drive of SPA-noise's kind (its earlier least-squares values): S 30.04 µm, T 1.25 ms, a 118 µs
# slewed drop, m 2.487 g, F_N 8.066 N.
SLOW = cd.KinematicDrive(30.04e-6, 1.25e-3, 117.9e-6, 2.487e-3, 8.066, 0.4, 0.3)


def _two_slips(d, load):
    """Step by hand for a drive whose mass slides ahead through the whole drop, then behind
    until it re-sticks on the parabola (the regime of SLOW at 0-1.4 N)."""
    T, S, t_d, m = d.period, d.stroke, d.drop_time, d.mass
    sliding = d.dynamic_coefficient * d.normal_force
    ramp = S * ((t_d / T) ** 2 - 1) / t_d
    v1 = 2 * S / T  # the mass leaves the parabola's top with it
    ahead = (sliding + load) / m
    v_r0 = v1 - ramp
    assert v_r0 - ahead * t_d > 0  # still ahead when the ramp ends
    area = v_r0 * t_d - 0.5 * ahead * t_d**2
    behind = v1 - ahead * t_d - 2 * S * t_d / T**2  # v_m - v_s on the parabola's start
    assert behind < 0
    catch_up = (sliding - load) / m - 2 * S / T**2
    return area - behind**2 / (2 * catch_up)


@pytest.mark.parametrize("load", [0.0, 0.5, 1.0, 1.3])
def test_periodic_step_matches_the_hand_solution(load):
    assert cd.periodic_step(SLOW, load) == pytest.approx(_two_slips(SLOW, load), rel=1e-12)


def test_instant_drop_stalls_at_static_friction_less_the_rise_inertia():
    instant = dataclasses.replace(SLOW, drop_time=0.0)
    expected = instant.static_bound - 2 * instant.mass * instant.stroke / instant.period**2
    assert cd.blocked_force(instant) == pytest.approx(expected, rel=1e-9)


def test_blocked_force_falls_with_the_drop_time_and_stays_below_the_bound():
    forces = [cd.blocked_force(dataclasses.replace(SLOW, drop_time=t))
              for t in (0.0, 30e-6, 60e-6, 118e-6, 200e-6)]
    assert all(a >= b for a, b in zip(forces, forces[1:]))
    assert forces[0] < SLOW.static_bound
    # A drop where the mass slides back after it: stalls below μd·F_N.
    assert forces[3] < SLOW.dynamic_coefficient * SLOW.normal_force


def test_the_blocked_force_is_the_zero_of_the_periodic_step():
    force = cd.blocked_force(SLOW)
    assert abs(cd.periodic_step(SLOW, force)) < 1e-12
    assert cd.periodic_step(SLOW, 0.99 * force) > 0 > cd.periodic_step(SLOW, 1.01 * force)


def test_a_heavier_mass_loses_less_in_the_drop_and_gives_more_force():
    heavy = dataclasses.replace(SLOW, mass=2 * SLOW.mass)
    assert cd.blocked_force(heavy) > cd.blocked_force(SLOW)


def test_the_reduction_reads_the_motor():
    motor = spa_noise_x2()
    assert DRIVE.period == pytest.approx(1 / 800)
    assert DRIVE.stroke == pytest.approx(motor.actuator.free_stroke)  # 150 V of 150 V
    # C·ΔV/I_lim = 119 µs, less the parabola's own rise while the ramp falls.
    slew = motor.actuator.capacitance * 150.0 / motor.amplifier.current_limit
    assert 0.95 * slew < DRIVE.drop_time < slew


def test_the_model_meets_the_closed_form_in_the_rigid_limit():
    from stickslip.experiments.loadcurve import load_curve

    curve = load_curve(kinematic_motor(spa_noise_x2()), 1)
    assert curve.blocked_force == pytest.approx(cd.blocked_force(DRIVE), rel=0.03)
    assert curve.no_load_speed == pytest.approx(cd.no_load_speed(DRIVE), rel=0.03)


def test_other_signals_are_refused():
    motor = spa_noise_x2().with_drive(make_signal("qst2", frequency=800.0, amplitude=150.0))
    with pytest.raises(ConfigError, match="drive"):
        cd.kinematic_drive(motor)


@settings(max_examples=40, deadline=None)
@given(field=st.sampled_from(["stroke", "period", "mass", "normal_force", "static_coefficient",
                              "dynamic_coefficient"]),
       value=st.one_of(st.floats(max_value=0.0), st.sampled_from([math.nan, math.inf])))
def test_non_positive_parameters_are_refused(field, value):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(SLOW, **{field: value})


@settings(max_examples=30, deadline=None)
@given(drop=st.floats(min_value=0.0, max_value=0.3), mass=st.floats(min_value=0.5, max_value=10),
       load=st.floats(min_value=0.0, max_value=0.9))
def test_the_step_falls_with_the_load(drop, mass, load):
    d = dataclasses.replace(SLOW, drop_time=drop * SLOW.period, mass=mass * 1e-3)
    bound = d.static_bound
    assert cd.periodic_step(d, load * bound) >= cd.periodic_step(d, (load + 0.1) * bound) - 1e-15


def test_drop_time_outside_the_period_is_refused():
    with pytest.raises(ConfigError, match="drop_time"):
        dataclasses.replace(SLOW, drop_time=SLOW.period)
    with pytest.raises(ConfigError, match="dynamic_coefficient"):
        dataclasses.replace(SLOW, dynamic_coefficient=0.5)


def test_dead_time_instant_drop_limits():
    # x² + dead time (Eq.6.7): the mass leaves the top at 2S/a, the surface rests at 0 V.
    d = cd.KinematicDrive(36.25e-6, 1e-3, 0.0, 0.72e-3, 5.0, 0.4, 0.3, dead_time=0.5e-3)
    a = d.rise_time
    assert cd.blocked_force(d) == pytest.approx(d.static_bound - 2 * d.mass * d.stroke / a**2,
                                                rel=1e-9)
    v1, slide = 2 * d.stroke / a, d.dynamic_coefficient * d.normal_force / d.mass
    assert v1 / slide < d.dead_time  # it sticks within the rest
    assert cd.no_load_speed(d) == pytest.approx((d.stroke + v1**2 / (2 * slide)) / d.period,
                                                rel=1e-12)


def test_a_ramp_longer_than_the_dead_time_is_refused():
    with pytest.raises(ConfigError, match="drop_time"):
        cd.KinematicDrive(30e-6, 1e-3, 0.3e-3, 1e-3, 5.0, 0.4, 0.3, dead_time=0.2e-3)


def test_the_reduction_reads_a_dead_time():
    from stickslip.config import load_preset

    preset = load_preset("SPA35XS")  # Fig.5.6: x² + one pattern of dead time at 2 kHz
    drive = cd.kinematic_drive(preset)
    assert drive.dead_time == pytest.approx(preset.drive.dead_time)
    assert drive.rise_time == pytest.approx(1 / preset.drive.frequency)


def test_a_higher_preload_behind_raises_the_stall_of_a_drive_that_slides_back():
    # SLOW stalls on its slip back after the drop: the catch-up friction μd·F_N,rev decides.
    forces = [cd.blocked_force(dataclasses.replace(SLOW,
                                                   reverse_normal_force=r * SLOW.normal_force))
              for r in (0.9, 1.0, 1.15, 1.3)]
    assert all(a < b for a, b in zip(forces, forces[1:]))
    assert forces[1] == pytest.approx(cd.blocked_force(SLOW), rel=1e-12)
    with pytest.raises(ConfigError, match="reverse_normal_force"):
        dataclasses.replace(SLOW, reverse_normal_force=0.0)


def test_a_vanishing_drop_is_the_instant_one():
    instant = dataclasses.replace(SLOW, drop_time=0.0)
    for drop in (5e-324, 1e-300, 1e-15):
        tiny = dataclasses.replace(SLOW, drop_time=drop)
        assert cd.periodic_step(tiny, 1.0) == pytest.approx(cd.periodic_step(instant, 1.0),
                                                            rel=1e-6)
