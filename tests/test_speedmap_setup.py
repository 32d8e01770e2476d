"""The set-up of a speed map's points (issue 11): the slew-window ends every point's grid and
voltage hang on, against their closed forms; what a column shares (the stuck decay) against
what each point would find alone; a column that meets the amplifier's limit."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset
from stickslip.experiments import steady
from stickslip.experiments.speedmap import drive_at, speed_map
from stickslip.experiments.steady import steady_continuation
from stickslip.piezo import Amplifier, _crossing, slew_windows
from stickslip.signals import signal_from_dict


@settings(max_examples=60, deadline=None)
@given(frequency=st.floats(100.0, 3000.0), voltage=st.floats(5.0, 150.0),
       direction=st.sampled_from([1, -1]), limit=st.floats(0.3, 3.0))
def test_a_ramp_into_the_dead_time_ends_where_it_reaches_the_constant_command(
        frequency, voltage, direction, limit):
    """x² with a dead time (Eq.6.7): the edge into the dead time is slewed at I_lim/C from the
    level before it to the constant command, which it meets after |ΔV|·C/I_lim."""
    motor = load_preset("SPA35XS")
    motor = drive_at(motor, frequency, voltage, direction).replace(
        amplifier=Amplifier(current_limit=limit))
    capacitance = motor.actuator.capacitance
    drive = motor.drive
    if capacitance * voltage / limit >= drive.dead_time:
        return  # refused upstream (check_amplifier): the ramp must fit in the dead time
    (window,) = slew_windows(drive, motor.amplifier, capacitance)
    target = float(drive.voltage(window.start + 0.5 * drive.dead_time))  # the dead time's
    rate = motor.amplifier.slew_rate(capacitance, window.sign)
    closed_form = window.start + abs(target - window.level) / rate
    # to 16 ulp of the time: the gap's rounding (ulp(t)·I_lim/C) leaves a few ulp open
    assert window.end == pytest.approx(closed_form, rel=0, abs=16 * np.spacing(window.end))


@settings(max_examples=60, deadline=None)
@given(frequency=st.floats(100.0, 3000.0), voltage=st.floats(5.0, 150.0))
def test_a_ramp_onto_the_next_parabola_ends_at_the_quadratics_root(frequency, voltage):
    """x² without a dead time (Eq.6.5): the drop from ΔV ramps down at I_lim/C until it meets
    the next rise ΔV·(t/a)²: ΔV - r·t = ΔV·t²/a², t = 2ΔV / (r + √(r² + 4ΔV²/a²))."""
    motor = load_preset("SPA35XS")
    drive = signal_from_dict({"type": "x2", "frequency": frequency, "amplitude": voltage,
                              "dead_time": 0.0, "direction": 1})
    amplifier = Amplifier(current_limit=1.0)
    capacitance = motor.actuator.capacitance
    (window,) = slew_windows(drive, amplifier, capacitance)
    rate = amplifier.slew_rate(capacitance, -1.0)
    a = drive.pattern_duration
    closed_form = 2 * voltage / (rate + math.sqrt(rate**2 + 4 * voltage**2 / a**2))
    end = window.end - window.start if window.end > window.start else window.end
    # to 16 ulp of the period: the end is an offset in it (the ramp's few µs lose digits there)
    assert end == pytest.approx(closed_form, rel=0, abs=16 * np.spacing(drive.period))


@settings(max_examples=50, deadline=None)
@given(root=st.floats(1e-6, 1.0 - 1e-6), curvature=st.floats(-0.4, 0.4),
       power=st.integers(2, 7))
def test_crossing_of_a_curved_gap_to_a_few_ulp_within_bounded_evaluations(root, curvature,
                                                                          power):
    """A gap curved on one side of its root (the rise of x² caught by a ramp) is found to a few
    ulp in a bounded number of evaluations, never past the root."""
    calls = []

    def gap(t):
        calls.append(t)
        return (root - t) * (1.0 + curvature * (t - root) ** (power - 1))

    found = _crossing(gap, 0.0, 1.0)
    assert gap(found) > 0 or found == 0.0
    assert abs(found - root) <= 8 * np.spacing(root) + 4 * np.finfo(float).eps
    assert len(calls) <= 40


def test_a_column_shares_its_stuck_decay_and_walks_as_it_would_alone(monkeypatch):
    """SPA35XS (asymmetric actuator, slew-limited amplifier) on two columns: the stuck decay is
    found once per column and equals what each point finds alone; the two columns walked in one
    call give the very numbers each gives walked alone (nothing leaks from one to the next)."""
    motor = load_preset("SPA35XS")
    assert motor.actuator.contraction_force_ratio != 1.0 and not motor.amplifier.ideal
    columns = [[drive_at(motor, f, v, d) for v in np.linspace(30.0, 150.0, 5)]
               for f, d in ((900.0, 1), (2400.0, -1))]
    for column in columns:
        assert len({steady._stuck_decay(m) for m in column}) == 1
    alone = [steady_continuation(column) for column in columns]
    calls = []
    original = steady._stuck_decay

    def counted(m):
        calls.append(m)
        return original(m)

    monkeypatch.setattr(steady, "_stuck_decay", counted)
    together = steady_continuation(columns[0] + columns[1])
    assert len(calls) == 2
    assert together == alone[0] + alone[1]
    assert all(r.steady and r.status == "ok" for r in together)


def test_a_column_whose_amplifier_limit_is_hit_at_high_voltage():
    """With I_lim = 0.1 A into SPA35XS's 0.3 µF, x² at 1500 Hz needs 2·ΔV·f·C <= I_lim: above
    111 V the amplifier cannot follow (NaN, marked), below it the walk runs as without them."""
    motor = load_preset("SPA35XS").replace(amplifier=Amplifier(current_limit=0.1))
    frequency, voltages = 1500.0, np.array([40.0, 70.0, 100.0, 110.0, 112.0, 130.0, 150.0])
    highest = 0.1 / (2 * frequency * motor.actuator.capacitance)  # 111.1 V
    dataset = speed_map(motor, [frequency], voltages, directions=(1,), workers=1,
                        progress=False)
    limited = dataset["amplifier_limited"].values[0, 0]
    np.testing.assert_array_equal(limited, voltages > highest)
    speed = dataset["mean_speed"].values[0, 0]
    assert np.all(np.isnan(speed[limited])) and np.all(np.isfinite(speed[~limited]))
    below = steady_continuation([drive_at(motor, frequency, v, 1) for v in voltages[~limited]])
    np.testing.assert_array_equal(speed[~limited], [r.mean_speed for r in below])
    # The drop slewed over C·ΔV/I_lim (0.33 ms at 110 V, most of the 0.5 ms dead time) drags the
    # moving mass back with it: the steps all but vanish against the 1 A amplifier's.
    fast = steady_continuation([drive_at(load_preset("SPA35XS"), frequency, v, 1)
                                for v in voltages[~limited]])
    assert np.all(np.abs(speed[~limited]) < 0.01 * np.array([r.mean_speed for r in fast]))


def test_the_stuck_poles_are_shared_by_a_maps_points_but_not_by_a_part_of_its_own():
    """The eigenvalues of the stuck system (automatic step, settling bound, stuck decay) do not
    depend on the drive: two points of a map get the same array, equal to a fresh eigvals; a
    part of its own (a stiffer contact coupling) gets its own."""
    import dataclasses

    from stickslip.compile import linear_part, stuck_poles, stuck_system

    motor = load_preset("SPA35XS")
    a, b = drive_at(motor, 300.0, 20.0, 1), drive_at(motor, 2900.0, 150.0, -1)
    shared = stuck_poles(a, linear_part(a))
    assert stuck_poles(b) is shared
    np.testing.assert_array_equal(np.sort_complex(shared), np.sort_complex(
        np.linalg.eigvals(stuck_system(a, linear_part(a)))))
    part = linear_part(a)
    own = dataclasses.replace(part, B_contact=2.0 * part.B_contact)
    expected = np.linalg.eigvals(stuck_system(a, own))
    np.testing.assert_array_equal(np.sort_complex(stuck_poles(a, own)), np.sort_complex(expected))
    assert not np.allclose(np.sort_complex(expected), np.sort_complex(shared))
