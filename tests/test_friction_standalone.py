"""Friction laws on their own: Stribeck Coulomb, external forces, end stops, step control."""

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.errors import ConfigError, FileFormatError, StickslipError
from stickslip.friction import FrictionLaw
from stickslip.friction.standalone import (StepRefinedWarning, end_stops, external_force,
                                           largest_stable_step, read_force_table, sliding_block,
                                           stop_damping, stop_restitution)
from stickslip.signals import make_signal
from stickslip.validation import friction_benchmarks as benchmarks

LUGRE = dict(sigma0=8e7, sigma1=29.0, sigma2=2.9, static_coefficient=0.4,
             dynamic_coefficient=0.3, stribeck_velocity=1e-4)  # Table 5.1


def test_stribeck_coulomb_steady_force_is_luGre_g_of_v():
    law, normal = benchmarks.modelica_law()
    v = np.array([-2.0, -0.1, 0.05, 0.5, 3.0])
    # Modelica's MassWithStopAndFriction: F_Coulomb + F_prop·|v| + F_Stribeck·exp(-fexp·|v|).
    modelica = (5.0 + 1.0 * np.abs(v) + 10.0 * np.exp(-2.0 * np.abs(v))) * np.sign(v)
    np.testing.assert_allclose(law.steady_state_force(v, normal), modelica, rtol=1e-12)
    plain = FrictionLaw.create("coulomb", static_coefficient=0.4, dynamic_coefficient=0.3)
    assert not plain.has_stribeck and plain.steady_state_force(0.2, 5.0) == pytest.approx(1.5)


def test_sine_driven_stribeck_block_breaks_away_at_the_static_force():
    run = benchmarks.modelica_block(1e-4, 1.0)
    moving = np.abs(run.velocity) > 1e-9
    # Stuck below Fs = 15 N: within a step the held friction does not follow the rising force,
    # a creep of h³·|dF/dt|/(12 m) per step, second order in h over the run.
    creep = 0.6 * 1e-4**2 * 25.0 / 12.0
    assert np.max(np.abs(run.position[run.time < 0.6])) < 1.01 * creep
    assert run.time[np.argmax(moving)] == pytest.approx(math.asin(15 / 25), abs=2e-4)


def test_sine_driven_stribeck_block_converges_to_the_event_driven_reference():
    times = np.linspace(0.0, 5.0, 11)
    reference = benchmarks.reference_sine_block(times)
    errors = []
    for step in (1e-2, 1e-3):
        run = benchmarks.modelica_block(step, 5.0)
        errors.append(np.max(np.abs(np.interp(times, run.time, run.position) - reference)))
        law, normal = benchmarks.modelica_law()
        assert np.all(np.abs(run.friction) <= law.force_bound(run.velocity, normal) + 1e-9)
    assert errors[1] < 8e-3  # of 25 m of travel
    assert errors[0] / errors[1] == pytest.approx(10.0, rel=0.3)  # first order (held force)


def test_coulomb_oscillator_meets_its_closed_form_stick_and_slip_durations():
    closed = benchmarks.oscillator_closed_form()
    run, spring, starts, ends = benchmarks._oscillator()
    assert ends[0] - starts[0] == pytest.approx(closed["slip"], rel=2e-3)
    assert starts[1] - ends[0] == pytest.approx(closed["stick"], rel=2e-3)
    assert spring.max() == pytest.approx(closed["peak"], rel=2e-3)


def test_external_force_sources_agree(tmp_path):
    law = FrictionLaw.create("coulomb", static_coefficient=0.4, dynamic_coefficient=0.3)
    t = np.linspace(0.0, 0.02, 2001)
    sawtooth = make_signal("sawtooth", frequency=100.0, amplitude=8.0)
    table = (t, sawtooth.voltage(t))
    path = tmp_path / "force.csv"
    path.write_text("time[ms],force[N]\n" + "\n".join(f"{a * 1e3:.17g},{b:.17g}" for a, b in zip(*table)))
    runs = [sliding_block(law, 0.01, 5.0, 0.02, 1e-5, force=source)
            for source in (sawtooth, table, str(path), lambda s: sawtooth.voltage(s))]
    for run in runs[1:]:
        np.testing.assert_allclose(run.position, runs[0].position, atol=1e-9)
    # 8 N against a 2 N static limit: the block slides; while stuck it does not move.
    assert runs[0].position[-1] > 0
    time, force = read_force_table(path)
    assert time[-1] == pytest.approx(0.02) and force.max() == pytest.approx(8.0, rel=1e-3)


@pytest.mark.parametrize("text, message", [
    ("time[s],force[N]\n0,1\n0,2\n", "increase strictly"),
    ("t[s],force[N]\n0,1\n1,2\n", "header"),
    ("time[s],force[N]\n0,1\n1,x\n", "not a number"),
    ("time[s],force[N]\n0,1\n1\n", "expected 2 values"),
    ("time[s],force[m]\n0,1\n1,2\n", "force"),
])
def test_bad_force_tables_are_one_line_errors(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises((ConfigError, FileFormatError), match=message):
        external_force(str(path))


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.none(), st.integers(), st.text(max_size=5),
                 st.lists(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
                          max_size=3)))
def test_external_force_input_is_accepted_or_refused_cleanly(source):
    try:
        force = external_force(source)
        force(np.array([0.0, 1.0]))
    except StickslipError:
        pass


@pytest.mark.parametrize("restitution", [1.0, 0.9, 0.6, 0.3])
def test_end_stop_rebounds_with_its_coefficient_of_restitution(restitution):
    assert benchmarks.rebound_ratio(restitution) == pytest.approx(restitution, abs=1e-3)


def test_restitution_closed_form_and_damping_inversion():
    assert stop_restitution(0.0) == 1.0
    assert stop_restitution(1 - 1e-9) == pytest.approx(math.exp(-2), rel=1e-4)
    c = stop_damping(0.5, 1e6, 0.2)
    assert stop_restitution(c / (2 * math.sqrt(1e6 * 0.2))) == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(ConfigError, match="restitution"):
        stop_damping(0.05, 1e6, 0.2)


def test_block_pressed_on_a_stop_rests_at_its_static_penetration():
    law = FrictionLaw.create("coulomb", static_coefficient=0.2, dynamic_coefficient=0.1)
    stops = end_stops(0.05, lower=-1e-3, upper=1e-3, stiffness=1e6, restitution=0.3)
    run = sliding_block(law, 0.05, 1.0, 0.2, 1e-5, force=lambda t: np.full_like(t, 3.0),
                        stops=stops)
    # 3 N pushes against 0.1 N sliding friction, then rests on the stop: k·δ = 3 N - friction.
    penetration = run.position[-1] - 1e-3
    assert 0 < penetration
    assert -run.stop_force[-1] + run.friction[-1] == pytest.approx(3.0, rel=1e-6)
    assert 1e6 * penetration == pytest.approx(-run.stop_force[-1], rel=1e-6)
    assert np.all(run.position >= -1e-3 - 1e-12)


def test_coarse_step_on_a_stiff_lugre_block_is_refined_not_unphysical():
    law = FrictionLaw.create("lugre", **LUGRE)
    limit = largest_stable_step(law, 0.01, 5.0, 1e4)
    assert limit == pytest.approx(0.9 / math.sqrt((8e7 + 1e4) / 0.01), rel=0.02)
    with pytest.warns(StepRefinedWarning, match="refined"):
        coarse = sliding_block(law, 0.01, 5.0, 0.3, 1e-3, spring_stiffness=1e4,
                               pull_velocity=1e-3)
    assert coarse.substeps > 1 and coarse.time[1] == pytest.approx(1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fine = sliding_block(law, 0.01, 5.0, 0.3, 1e-6, spring_stiffness=1e4,
                             pull_velocity=1e-3)
    bound = law.force_bound(coarse.velocity, 5.0)
    assert np.all(np.abs(coarse.friction) <= bound)
    assert np.max(np.abs(coarse.friction)) == pytest.approx(np.max(np.abs(fine.friction)),
                                                            rel=5e-3)
    with pytest.raises(ConfigError, match="too coarse"):
        sliding_block(law, 0.01, 5.0, 0.3, 1e-3, spring_stiffness=1e4, refine=False)


def test_bad_block_input():
    law = FrictionLaw.create("coulomb", static_coefficient=0.4, dynamic_coefficient=0.3)
    with pytest.raises(ConfigError, match="mass"):
        sliding_block(law, -1.0, 5.0, 0.1, 1e-3)
    with pytest.raises(ConfigError, match="beyond the end stop"):
        sliding_block(law, 0.01, 5.0, 0.1, 1e-3, stops=end_stops(0.01, upper=-1.0))
    with pytest.raises(ConfigError, match="lower"):
        end_stops(0.01, lower=1.0, upper=0.0)
    with pytest.raises(ConfigError, match="longer than the duration"):
        sliding_block(law, 0.01, 5.0, 0.1, 1.0)


def test_motor_slider_takes_a_time_varying_external_force(tmp_path):
    import dataclasses
    import tomllib

    import stickslip
    from stickslip.config import motor_from_dict, preset_text
    from stickslip.experiments.batch import steady_speeds
    from stickslip.motor import Load

    motor = stickslip.load_preset("SPA35XS")
    # At Fig.2.12's full 150 V, where a 0.5 N pull takes the slider backwards (at the preset's
    # own drive, Fig.5.6's 37.5 V, it still creeps forward at ~46 µm/s).
    full = motor.with_drive(dataclasses.replace(motor.drive, amplitude=150.0))
    constant = full.replace(slider=dataclasses.replace(full.slider,
                                                       load=Load("constant", force=-0.5)))
    external = full.replace(slider=dataclasses.replace(
        full.slider, load=Load("external", history=lambda t: np.full_like(t, -0.5))))
    # A constant history is the constant load, through the kernel's second input column.
    speeds = [s.mean_speed for s in steady_speeds([constant, external])]
    assert speeds[1] == pytest.approx(speeds[0], rel=1e-12) and speeds[0] < 0.0  # rounding
    # From the motor file: a CSV force history, read relative to the file's folder. A 3 N
    # pull back after 4 ms (above μd·F_N = 1.5 N) turns the slider round.
    data = tomllib.loads(preset_text("SPA35XS"))
    (tmp_path / "push.csv").write_text("time[ms],force[N]\n0,0\n4,0\n4.001,-3\n100,-3\n")
    data["slider"]["load"] = {"kind": "external", "file": "push.csv"}
    pushed = motor_from_dict(data, folder=tmp_path)
    run = stickslip.simulate(pushed, periods=16).dataset
    time = run["time"].values
    position = run["moving_displacement"].values
    free = stickslip.simulate(motor, periods=16).dataset["moving_displacement"].values
    early = time <= 4e-3
    np.testing.assert_array_equal(position[early], free[early])
    assert position[-1] < position[np.argmin(np.abs(time - 4e-3))]
    data["slider"]["load"] = {"kind": "external"}
    with pytest.raises(ConfigError, match="external"):
        motor_from_dict(data, folder=tmp_path)
    data["slider"]["load"] = {"kind": "external", "file": "missing.csv"}
    with pytest.raises(FileFormatError, match="missing.csv"):
        motor_from_dict(data, folder=tmp_path)


def test_motor_with_stribeck_coulomb_contact_runs_with_a_bounded_step():
    import dataclasses

    import stickslip
    from stickslip.compile import automatic_step, linear_part

    motor = stickslip.load_preset("SPA35XS")
    coulomb = dict(static_coefficient=0.4, dynamic_coefficient=0.3)  # Table 5.1's μs, μd
    plain = FrictionLaw.create("coulomb", **coulomb)
    stribeck = FrictionLaw.create("coulomb", **coulomb, stribeck_velocity=1e-4)
    motors = [motor.replace(contact=dataclasses.replace(motor.contact, friction=law))
              for law in (plain, stribeck)]
    steps = [automatic_step(m, linear_part(m)) for m in motors]
    part = linear_part(motors[1])
    mobility = abs(part.C_relative[0] @ part.B_contact[:, 0])
    assert steps[1] <= 0.5 / (stribeck.stribeck_slope(5.0) * mobility) * (1 + 1e-12)
    speeds = [stickslip.simulate(m, periods=12).metrics()["mean_speed"] for m in motors]
    # The Stribeck peak (Fs above Fc at low slip speed) holds the slider better: both move
    # forward, at speeds of the same order.
    assert speeds[0] > 0 and speeds[1] > 0
    assert 0.3 < speeds[1] / speeds[0] < 3
    with pytest.raises(ConfigError, match="stribeck_exponent must be >= 1"):
        FrictionLaw.create("coulomb", **coulomb, stribeck_velocity=1e-4, stribeck_exponent=0.5)
