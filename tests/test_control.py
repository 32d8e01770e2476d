"""Closed loops: continuation, positioning to the sensor resolution, environments,
the tribotronic layer model and its surrogate."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip import load_preset
from stickslip.control import PositioningController, Sensor, Stepping, position
from stickslip.control.environments import environment, environments, in_environment
from stickslip.control.loop import Plant, Scanning, run_loop
from stickslip.control.tribotronic import (LayerModel, LayerState, SpeedSurrogate, advance,
                                           lifetime_study, material_budget, speed_surrogate,
                                           surrogate_error)
from stickslip.errors import ConfigError
from stickslip.motor import Load
from stickslip.simulate import simulate

POSITIONING_TARGETS = 200


@pytest.fixture(scope="module")
def spa35xs():
    return load_preset("SPA35XS")


def test_pattern_by_pattern_is_one_long_run(spa35xs):
    plant = Plant(spa35xs, record=True)
    for _ in range(12):
        plant.apply(Stepping(1))
    series = plant.recorded()
    long = simulate(spa35xs, 12).dataset
    assert series.sizes["time"] == long.sizes["time"]
    np.testing.assert_allclose(series["time"].values, long["time"].values, rtol=0, atol=1e-15)
    scale = np.max(np.abs(long["moving_displacement"].values))
    assert np.max(np.abs(series["moving_displacement"].values
                         - long["moving_displacement"].values)) <= 1e-9 * scale
    assert plant.position == pytest.approx(float(long["moving_displacement"][-1]), rel=1e-9)


def test_scanning_move_follows_the_static_gain(spa35xs):
    """A slow ramp moves the stuck moving mass by the stuck motor's static gain."""
    from stickslip.experiments.frf import static_displacement_per_volt

    plant = Plant(spa35xs)
    plant.apply(Scanning(60.0, ramp=5e-3, hold=20e-3))
    expected = static_displacement_per_volt(spa35xs) * 60.0
    assert plant.position == pytest.approx(expected, rel=2e-3)
    assert plant.voltage == pytest.approx(60.0)


def _random_case(rng):
    target = float(rng.uniform(-100e-6, 100e-6))
    kind = rng.choice(["none", "constant", "gravity"])
    if kind == "constant":
        return target, Load("constant", force=float(rng.uniform(-0.1, 0.1)))
    if kind == "gravity":
        return target, Load("gravity", angle=float(rng.choice([math.pi / 2, -math.pi / 2])))
    return target, None


def test_positioning_reaches_the_sensor_resolution(spa35xs):
    """≥ 95 % of random targets and loads end within the sensor resolution."""
    rng = np.random.default_rng(2026)
    sensor = Sensor(resolution=10e-9)
    within, stepped = 0, 0
    for _ in range(POSITIONING_TARGETS):
        target, load = _random_case(rng)
        summary = position(spa35xs, target, sensor, load=load).summary
        within += summary["converged"] and abs(summary["final_error"]) <= sensor.resolution
        stepped += summary["patterns"] > 0
    assert within >= 0.95 * POSITIONING_TARGETS
    assert stepped >= POSITIONING_TARGETS // 2  # most targets need stepping, not scanning alone


def test_positioning_with_noise_and_delay_settles(spa35xs):
    sensor = Sensor(resolution=5e-9, noise=1e-9, delay=0.2e-3, seed=3)
    summary = position(spa35xs, 42e-6, sensor).summary
    assert summary["converged"]
    assert abs(summary["final_error"]) <= 2 * sensor.resolution + 3 * sensor.noise
    assert summary["time_to_target"] > 0


def test_positioning_under_a_load_both_ways(spa35xs):
    for target in (60e-6, -60e-6):
        summary = position(spa35xs, target, Sensor(resolution=10e-9),
                           load=Load("constant", force=-0.1)).summary
        assert summary["converged"] and abs(summary["final_error"]) <= 10e-9


@pytest.mark.parametrize("settings_", [
    {"target": 1e-3, "tolerance": -1e-9},
    {"target": 2e-3, "stroke": 1e-3},
    {"target": float("nan")},
    {"target": 5.0},
    {"target": 1e-6, "settle_readings": 0},
    {"target": 1e-6, "max_burst": -3},
    {"target": 1e-6, "stepping": {"gain": 2}},
])
def test_bad_controller_settings_are_one_line_errors(settings_):
    with pytest.raises(ConfigError) as error:
        PositioningController(**settings_)
    assert "\n" not in str(error.value)


def test_a_load_beyond_the_static_friction_is_refused(spa35xs):
    with pytest.raises(ConfigError, match="exceeds the static friction"):
        position(spa35xs, 1e-6, load=Load("constant", force=-50.0))


@given(position_=st.floats(-1e-3, 1e-3), resolution=st.floats(1e-10, 1e-6))
@settings(max_examples=200, deadline=None)
def test_sensor_reads_whole_counts_within_half_a_count(position_, resolution):
    reading = Sensor(resolution=resolution).measure(position_, np.random.default_rng(0))
    counts = reading / resolution
    assert abs(counts - round(counts)) < 1e-6
    assert abs(reading - position_) <= 0.5 * resolution * (1 + 1e-9)


@given(resolution=st.one_of(st.floats(max_value=0.0), st.floats(1e-2, 1e3)),
       noise=st.floats(-1.0, -1e-12))
@settings(max_examples=50, deadline=None)
def test_bad_sensors_are_refused(resolution, noise):
    with pytest.raises(ConfigError):
        Sensor(resolution=resolution)
    with pytest.raises(ConfigError):
        Sensor(noise=noise)


def test_loop_bounds_its_actions(spa35xs):
    class Forever:
        def decide(self, reading):
            return Stepping(1)

        def summary(self, plant, readings):
            return {"patterns": plant.patterns}

    result = run_loop(spa35xs, Forever(), max_actions=5)
    assert result.summary["patterns"] == 5
    with pytest.raises(ConfigError):
        run_loop(spa35xs, Forever(), max_actions=0)


# -- environments ----------------------------------------------------------------------------
def test_every_environment_value_has_a_source():
    for chosen in environments().values():
        for path in chosen.factors:
            assert chosen.sources[path], (chosen.name, path)
        assert chosen.sources["temperature"]


def test_environments_act_on_the_named_parameters(spa35xs):
    cold = in_environment(spa35xs, "cold")
    factors = environment("cold").factors
    assert cold.actuator.free_stroke == pytest.approx(
        spa35xs.actuator.free_stroke * factors["actuator.free_stroke"])
    assert cold.actuator.capacitance == pytest.approx(
        spa35xs.actuator.capacitance * factors["actuator.capacitance"])
    vacuum = in_environment(spa35xs, "vacuum")
    ratio = environment("vacuum").factors["contact.friction.static_coefficient"]
    assert vacuum.contact.friction.static_coefficient == pytest.approx(
        spa35xs.contact.friction.static_coefficient * ratio)
    assert in_environment(spa35xs, "ambient") is spa35xs
    assert vacuum.slider.guidance_friction == 0  # no air bearing to replace


def test_vacuum_replaces_the_tribometers_air_bearing_by_a_rolling_one():
    tribometer = load_preset("SPA-tribometer")
    assert tribometer.mechanism.guidance.kind == "air"
    assert tribometer.slider.guidance_friction == 0
    vacuum = in_environment(tribometer, "vacuum")
    rolling = environment("vacuum").rolling_coefficient
    assert vacuum.mechanism.guidance.kind == "rolling"
    assert vacuum.slider.guidance_friction == pytest.approx(rolling * 5.35)
    assert in_environment(tribometer, "cold").mechanism.guidance.kind == "air"
    with pytest.raises(ConfigError, match="unknown environment"):
        in_environment(tribometer, "moon")


def test_the_motor_works_in_every_environment_and_its_speed_changes():
    """Belly et al. (2011), §8.1: SPA work cold, hot and in vacuum, with changed speed."""
    tribometer = load_preset("SPA-tribometer")
    ambient = simulate(tribometer, 20).metrics()["mean_speed"]
    for name in ("cold", "hot", "vacuum"):
        speed = simulate(in_environment(tribometer, name), 20).metrics()["mean_speed"]
        assert speed > 0.1 * ambient
        assert abs(speed / ambient - 1) > 0.05


# -- tribotronic -----------------------------------------------------------------------------
def test_layer_closed_form_matches_a_cycle_by_cycle_integration():
    model = LayerModel()
    wear_per_cycle, layer_volume = 1e-17, 1e-11
    closed = advance(LayerState(), model, "sharp", 4e5, wear_per_cycle, layer_volume)
    theta, damage, wear, fragments = 0.0, 0.0, 0.0, 0
    form, rate = model.formation_rate["sharp"], model.damage_rate["sharp"]
    substeps = 4
    for _ in range(400_000 * substeps):  # explicit midpoint steps of a quarter cycle
        h = 1.0 / substeps
        middle = theta + 0.5 * h * form * (1 - theta)
        wear += h * wear_per_cycle * ((1 - middle) + model.layer_wear_ratio * middle)
        damage += h * rate * middle
        theta += h * form * (1 - middle)
        if damage >= 1.0:
            wear += model.fragmentation_share * theta * layer_volume
            theta *= 1 - model.fragmentation_share
            damage, fragments = 0.0, fragments + 1
    assert closed.fragmentations == fragments == 1
    assert closed.coverage == pytest.approx(theta, rel=1e-3)
    assert closed.wear_volume == pytest.approx(wear, rel=1e-3)


def test_fragmentation_period_follows_the_damage_rate():
    model = LayerModel()
    state = advance(LayerState(coverage=1.0), model, "sharp", 2.9e5 * 3.5, 0.0, 1.0)
    assert state.fragmentations == 3


@pytest.fixture(scope="module")
def surrogates():
    tribometer = load_preset("SPA-tribometer")
    nodes = np.linspace(0.6, 1.2, 5)
    return tribometer, {"sharp": speed_surrogate(tribometer, "x2", nodes),
                        "smooth": speed_surrogate(tribometer, "qst3", nodes)}


def test_surrogate_agrees_with_full_simulation(surrogates):
    tribometer, built = surrogates
    for role in ("sharp", "smooth"):
        error = surrogate_error(tribometer, built[role], [0.68, 0.97])
        assert np.max(np.abs(error)) < 0.02, (role, error)


def test_strategies_over_a_million_cycles(surrogates):
    tribometer, built = surrogates
    studies = {s: lifetime_study(tribometer, s, built, cycles=1e6) for s in
               ("sharp", "smooth", "loop")}
    for study in studies.values():
        assert np.all(np.diff(study.wear_volume) >= 0)  # wear only grows
        assert 0 <= study.coverage.min() and study.coverage.max() <= 1
    # The sharp signal forms the layer fastest and fragments it most; the loop forms it as fast
    # and keeps it as long as the smooth signal does.
    assert studies["sharp"].fragmentations > studies["loop"].fragmentations
    assert studies["loop"].lifetime > 2 * studies["sharp"].lifetime
    early = studies["loop"].cycles <= 3e4
    assert np.all(studies["loop"].coverage[early] >= studies["smooth"].coverage[early])
    assert studies["loop"].summary["sharp_share"] < 0.5
    assert material_budget(tribometer) > 0


def test_surrogate_is_monotone_between_its_nodes():
    surrogate = SpeedSurrogate("x2", np.array([0.5, 1.0, 1.5]), np.array([1.0, 2.0, 2.5]))
    values = surrogate(np.linspace(0.5, 1.5, 50))
    assert np.all(np.diff(values) >= 0)


def test_tribotronic_needs_a_pin_on_pad_geometry(spa35xs, surrogates):
    _, built = surrogates
    with pytest.raises(ConfigError, match="pin-on-pad"):
        lifetime_study(spa35xs, "loop", built)
    with pytest.raises(ConfigError, match="unknown strategy"):
        lifetime_study(load_preset("SPA-tribometer"), "random", built)


# -- command line ----------------------------------------------------------------------------
def _cli(capsys, *arguments):
    from stickslip.cli import main

    try:
        code = main(list(arguments))
    except SystemExit as exit:
        code = exit.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_control_position_json_reports_error_resolution_and_time(capsys, tmp_path):
    import json

    code, out, err = _cli(capsys, "control", "position", "--target", "25um", "--resolution",
                          "20nm", "--json", "--out", str(tmp_path / "loop.nc"))
    assert code == 0, err
    report = json.loads(out)
    assert abs(report["final_error"]) <= report["resolution"] == pytest.approx(20e-9)
    assert report["time_to_target"] > 0 and report["converged"]
    assert (tmp_path / "loop.nc").exists()


@pytest.mark.parametrize("arguments", [
    ["control", "position", "--target", "2mm", "--stroke", "1mm"],
    ["control", "position", "--target", "5um", "--tolerance", "-1nm"],
    ["control", "position", "--target", "5um", "--resolution", "0nm"],
    ["control", "position", "--target", "abc"],
    ["control", "position", "--target", "5um", "--load", "constant", "--force", "-40N"],
    ["control", "tribotronic", "--cycles", "-5"],
    ["control", "tribotronic", "--preset", "SPA35XS"],
    ["simulate", "--environment", "moon"],
    ["identify", "targets.toml", "--environment", "cold", "--out", "fit"],
])
def test_control_mistakes_are_one_line_exit_2(capsys, arguments):
    code, out, err = _cli(capsys, *arguments)
    assert code == 2, (out, err)
    assert err.count("\n") == 1 and "Traceback" not in err


def test_environment_option_reaches_every_motor_command(capsys):
    import json

    code, ambient, _ = _cli(capsys, "simulate", "--periods", "10", "--json")
    code_cold, cold, err = _cli(capsys, "simulate", "--periods", "10", "--json",
                                "--environment", "cold")
    assert code == code_cold == 0, err
    assert json.loads(cold)["mean_speed"] < json.loads(ambient)["mean_speed"]


# -- long-term asymmetry ---------------------------------------------------------------------
def test_long_term_asymmetry_follows_the_offset():
    from stickslip.control.longterm import long_term_test
    from stickslip.validation.control import fig_8_bench

    symmetric = long_term_test(fig_8_bench(0.0), checkpoints=1)
    # The hanging-mode fit's own scatter: 0.3 % on the tribometer's mirrored x².
    assert symmetric.attrs["speed_asymmetry"] == pytest.approx(1.0, abs=1e-2)
    assert symmetric.attrs["force_asymmetry"] == pytest.approx(1.0, abs=1e-2)
    offset = long_term_test(fig_8_bench(2e-3), checkpoints=1)
    mirrored = long_term_test(fig_8_bench(-2e-3), checkpoints=1)
    # Fig.8.2-8.3: the backward direction faster and stronger; the offset's sign swaps them.
    assert offset.attrs["speed_asymmetry"] > 1.2 and offset.attrs["force_asymmetry"] > 1.2
    assert mirrored.attrs["speed_asymmetry"] < 1 / 1.2
    assert float(offset.speed_forward[-1]) > 0 > float(offset.speed_backward[-1])
    assert float(offset.force_forward[-1]) > 0 > float(offset.force_backward[-1])


def test_long_term_layer_running_in_changes_force():
    from stickslip.control.longterm import long_term_test
    from stickslip.validation.control import fig_8_bench

    test = long_term_test(fig_8_bench(0.0), cycles=1e5, checkpoints=2)
    assert test.coverage.values[0] == 0 and test.coverage.values[-1] > 0.9
    assert test.force_forward.values[0] != pytest.approx(test.force_forward.values[-1], rel=0.02)
    with pytest.raises(ConfigError):
        long_term_test(fig_8_bench(0.0), checkpoints=0)


# -- resonance tracking ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def us_spa():
    # The co-located model (no thrust-axis offset): the offset's share of the speed grows
    # faster than the displacement amplitude, so a retuned drive (larger D, a smaller
    # fundamental within the 150 V range) keeps 88 % of the speed instead of 97 %.
    from stickslip.ultrasonic import co_located

    return co_located(load_preset("US-SPA"))


def test_tracking_keeps_the_speed_when_the_second_mode_drifts(us_spa):
    from stickslip.control.tracking import tracking_study

    study = tracking_study(us_spa, drift=0.05, blocks=4, cycles_per_block=100, mode=1)
    assert study.attrs["tracked_speed_ratio"] > 0.9
    assert study.attrs["fixed_speed_ratio"] < 0.8
    # The retuned harmonic weight grows as the harmonic falls off its drifting mode.
    assert study["tracked_D"].values[-1] > study["tracked_D"].values[0]


def test_tracking_a_first_mode_drift(us_spa):
    from stickslip.control.tracking import tracking_study

    study = tracking_study(us_spa, drift=0.02, blocks=3, cycles_per_block=100, mode=0)
    assert abs(study.attrs["tracked_speed_ratio"] - 1) < 0.1
    # The tracked drive follows the mode: the last block's frequency moved with the drift.
    drifted = us_spa.drive.frequency * (1 + float(study["drift"].values[-1]))
    assert study["tracked_frequency"].values[-1] == pytest.approx(drifted, rel=0.01)


def test_measured_resonance_finds_a_drifted_mode(us_spa):
    from stickslip.control.tracking import measured_resonance, with_mode_drift

    base = measured_resonance(us_spa, 22.0e3)
    shifted = measured_resonance(with_mode_drift(us_spa, 0.03), base)
    assert shifted / base == pytest.approx(1.03, rel=2e-3)


def test_tracking_needs_a_modal_motor_and_sane_settings(spa35xs, us_spa):
    from stickslip.control.tracking import tracking_study, with_mode_drift

    with pytest.raises(ConfigError, match="modal structure"):
        with_mode_drift(spa35xs, 0.02)
    with pytest.raises(ConfigError):
        with_mode_drift(us_spa, 0.9)
    with pytest.raises(ConfigError):
        with_mode_drift(us_spa, 0.02, mode=7)
    with pytest.raises(ConfigError):
        tracking_study(us_spa, blocks=0)


def test_a_speed_map_per_environment(capsys, tmp_path):
    """§8.1: the same map command in another environment; the speeds change, the motor works."""
    import xarray as xr

    maps = {}
    for name in ("ambient", "cold"):
        out = tmp_path / f"{name}.nc"
        code, _, err = _cli(capsys, "map", "--preset", "SPA-tribometer", "--environment", name,
                            "--frequencies", "400Hz:800Hz:2", "--voltages", "150V:150V:1",
                            "--directions", "1", "--workers", "1", "--quiet", "--out", str(out))
        assert code == 0, err
        with xr.open_dataset(out) as dataset:
            maps[name] = dataset["mean_speed"].values.ravel()
    assert np.all(maps["cold"] > 0) and np.all(maps["cold"] < maps["ambient"])
