"""The thesis' chapter-2/5/6 motors against the thesis' numbers (SPA-noise, SPA35XS).

SPA-noise is the motor of Fig.6.9-6.13: "a same SPA" on its housing, driven at 800 Hz by x²,
QST-2f and QST-3f (acceptance: speeds ±30 %, forces ±50 %, QST-2f < QST-3f ≤ x² in force, and
QST-2f/QST-3f within 4 dB of 61/64 dBA with x² calibrated to 80 dBA). SPA35XS is Table 5.1's
lumped/LuGre motor under Fig.5.6's drive (x² + one pattern of dead time at 2 kHz, 1.4 mm/s).
What the model does not reproduce is an ``xfail(strict=True)`` test carrying the numbers: it
fails the suite the day the model meets the thesis, so the departure cannot go stale.
"""

import dataclasses
import math
import tomllib
from importlib import resources

import numpy as np
import pytest

from stickslip.compile import free_oscillation, linear_part, stuck_modes
from stickslip.config import load_preset, preset_text
from stickslip.experiments.batch import steady_speeds
from stickslip.experiments.compare import THESIS_FIG_6_13, compare_signals
from stickslip.experiments.loadcurve import load_curve
from stickslip.experiments.optimise import optimise_signals
from stickslip.housing import preset_housing
from stickslip.noise import HousingMode, ModalHousing
from stickslip.signals import make_signal
from stickslip.units import quantity

FIG_6_13 = dict(zip(("x2", "qst2", "qst3"), THESIS_FIG_6_13))
SPEED_TOLERANCE, FORCE_TOLERANCE, LEVEL_TOLERANCE = 0.30, 0.50, 4.0  # issue 9 acceptance


def drive(name, frequency=800.0, amplitude=150.0, **options):
    return make_signal(name, frequency=frequency, amplitude=amplitude, **options)


@pytest.fixture(scope="module")
def spa_noise():
    return load_preset("SPA-noise")


@pytest.fixture(scope="module")
def spa35xs():
    return load_preset("SPA35XS")


@pytest.fixture(scope="module")
def noise_speeds(spa_noise):
    motors = [spa_noise.with_drive(s) for name in FIG_6_13
              for s in (drive(name), drive(name).reversed())]
    speeds = [s.mean_speed for s in steady_speeds(motors)]
    return {name: (speeds[2 * i], speeds[2 * i + 1]) for i, name in enumerate(FIG_6_13)}


@pytest.fixture(scope="module")
def noise_forces(spa_noise):
    return {name: load_curve(spa_noise.with_drive(drive(name)), 1) for name in FIG_6_13}


@pytest.fixture(scope="module")
def noise_levels(spa_noise):
    comparison = compare_signals(spa_noise, list(FIG_6_13), calibration="80dBA:x2@800Hz",
                                 forces=False)
    return {name: comparison.row(name).noise.dba for name in FIG_6_13}


# assumption: one housing mode above QST-3f's third line (2.4 kHz), as a housing of a few
# centimetres has (Fig.6.10 shows the landscape, the text gives no frequency)
HOUSING_ABOVE_QST = ModalHousing((HousingMode(3150.0, 10.0),))


@pytest.fixture(scope="module")
def modal_levels(spa_noise):
    comparison = compare_signals(spa_noise, list(FIG_6_13), calibration="80dBA:x2@800Hz",
                                 forces=False, housing=HOUSING_ABOVE_QST)
    return {name: comparison.row(name).noise.dba for name in FIG_6_13}


# -- SPA-noise: Fig.6.13 ----------------------------------------------------------------------
def test_spa_noise_speeds_are_fig_6_13s_in_the_same_direction(noise_speeds):
    for name, (forward, backward) in noise_speeds.items():
        assert forward > 0 > backward, name  # every signal drives the nominal way
        assert forward == pytest.approx(FIG_6_13[name].speed, rel=SPEED_TOLERANCE), name
        assert backward == pytest.approx(-forward, rel=0.02)  # a symmetric motor
    assert noise_speeds["qst2"][0] < 0.3 * noise_speeds["x2"][0]  # thesis 1.5 against 7.5 mm/s


def test_the_bench_moving_mass_is_what_gives_fig_6_13s_forces(spa_noise, noise_forces):
    # Table 5.1's bare 0.72 g moving mass in place of the bench's 2.5 g: QST's smooth patterns
    # no longer reach the slip threshold μs·F_N/m (they stand still) and x² runs backwards; on
    # the earlier soft-mount fit with 0.72 g the forces were 0.10 / 0.015 / 0.08 N.
    light = spa_noise.replace(slider=dataclasses.replace(spa_noise.slider, mass=0.72e-3))
    speeds = [s.mean_speed for s in steady_speeds([light.with_drive(drive(name))
                                                   for name in FIG_6_13])]
    assert speeds[0] < 0
    assert abs(speeds[1]) < 0.01 * FIG_6_13["qst2"].speed
    assert abs(speeds[2]) < 0.01 * FIG_6_13["qst3"].speed
    assert noise_forces["x2"].blocked_force > 10 * 0.10  # the soft-mount fit's x² force


def test_spa_noise_force_ordering_of_fig_6_13(noise_forces):
    forces = {name: curve.blocked_force for name, curve in noise_forces.items()}
    assert 0 < forces["qst2"] < forces["qst3"] <= forces["x2"]  # thesis 0.5 < 1 <= 2 N
    for name, curve in noise_forces.items():  # the load curves' own no-load speeds agree
        assert curve.no_load_speed == pytest.approx(FIG_6_13[name].speed, rel=SPEED_TOLERANCE)


def test_the_load_curves_no_load_speed_is_the_free_run_of_the_batch_kernel(noise_speeds,
                                                                         noise_forces):
    # Fig.6.12's bench reads the no-load speed before the moving mass meets the spring: the
    # load curve's (simulate, fixed step, from rest) is the batch kernel's steady speed.
    for name, curve in noise_forces.items():
        assert curve.no_load_speed == pytest.approx(noise_speeds[name][0], rel=0.02), name
    # QST-2f's curve bends at small loads: from 5 % of its blocked force on it runs below
    # 0.85 of the free speed, so a line through its first periods would miss the no-load end.
    qst2 = noise_forces["qst2"]
    loaded = qst2.speed[1:-1][qst2.force[1:-1] > 0.05 * qst2.blocked_force]
    assert loaded.max() < 0.85 * qst2.no_load_speed


def test_the_comparison_measures_qst2s_force_as_the_load_curve(spa_noise, noise_forces):
    row = compare_signals(spa_noise, ["qst2"], forces=True).row("qst2")
    for force in (row.force_forward, row.force_backward):
        assert force == pytest.approx(noise_forces["qst2"].blocked_force, rel=0.05)


def test_spa_noise_blocked_forces_are_fig_6_13s(noise_forces):
    for name, curve in noise_forces.items():
        assert curve.blocked_force == pytest.approx(FIG_6_13[name].force, rel=FORCE_TOLERANCE)


def test_spa_noise_levels_keep_the_order_below_x2_on_a_modal_housing(noise_levels,
                                                                   modal_levels):
    # The rigid housing (pressure ∝ dF/dt) weighs QST's strong 800 Hz line as much as x²'s
    # ringing: QST is as loud as x². A housing radiating through a mode above QST's lines
    # removes that line's share, as the thesis explains QST's gain (§6.2.3.1, Fig.6.10-6.11).
    assert noise_levels["x2"] == pytest.approx(80.0)
    assert min(noise_levels["qst2"], noise_levels["qst3"]) > noise_levels["x2"] - 3.0
    assert modal_levels["x2"] == pytest.approx(80.0)
    assert modal_levels["qst2"] < modal_levels["qst3"] < modal_levels["x2"]
    for name in ("qst2", "qst3"):  # 82.6 -> 67.7 and 80.9 -> 77.2 dBA
        assert modal_levels[name] < noise_levels[name] - 3.0, name
    assert abs(modal_levels["qst2"] - FIG_6_13["qst2"].dba) < 8.0  # 68 against 61 dBA


@pytest.fixture(scope="module")
def radiating_levels(spa_noise):
    comparison = compare_signals(spa_noise, list(FIG_6_13), calibration="80dBA:x2@800Hz",
                                 forces=False, housing=preset_housing("SPA-noise-bench"))
    return {name: comparison.row(name).noise.dba for name in FIG_6_13}


def test_spa_noise_levels_on_the_fig_6_12_bench_are_fig_6_13s(radiating_levels):
    # Fit targets: the bench's radiator is identified on these two levels (its file says why);
    # through the housing of Fig.6.5/6.10 instead QST is as loud as x² (test_spa_noise_housing)
    assert radiating_levels["x2"] == pytest.approx(80.0)
    for name in ("qst2", "qst3"):
        assert abs(radiating_levels[name] - FIG_6_13[name].dba) <= LEVEL_TOLERANCE
    assert radiating_levels["qst2"] < radiating_levels["qst3"] < radiating_levels["x2"]


@pytest.mark.xfail(strict=True, reason=(
    "departure: the bench's 2.3 g moving mass and the 2.9e5 N/m mount (casing mode ~1100 Hz) "
    "give x² 100 V 0.68 / 2.51 / -0.20 mm/s at 200 / 400 / 1200 Hz and no run at 2 kHz (the "
    "0.38 A amplifier): no resonance rise; Fig.2.10 is a speed map of SPA35XS, measured on "
    "another mount"))
def test_spa_noise_speed_map_has_fig_2_10s_shape(spa_noise):
    # Fig.2.10 (a measured SPA35XS on a compliant mount, the motor this preset stands for):
    # speed rising with frequency below the first resonance, a strong rise at resonance, a fall
    # beyond it from partial slip in the stick phase.
    frequencies = (200.0, 400.0, 1200.0, 2000.0)
    speeds = [s.mean_speed for s in steady_speeds(
        [spa_noise.with_drive(drive("x2", f, 100.0)) for f in frequencies])]
    low, below, peak, high = speeds
    assert 0 < low < below  # below ~500 Hz
    assert peak > 4 * below  # resonance of the casing-on-housing mode (~1100 Hz)
    assert 0 < high < peak  # beyond it


def test_optimiser_on_spa_noise_sees_qst3_forwards(spa_noise):
    result = optimise_signals(spa_noise, budget=4, population=4, seed=3, frequency=800.0,
                              periods=3, workers=1, progress=False,
                              calibration="80dBA:x2@800Hz")
    qst3 = result.references["qst3"].result
    assert qst3["speed"] > 0  # on SPA35XS at 150 V it runs backwards (test_compare.py)
    assert qst3["speed"] == pytest.approx(FIG_6_13["qst3"].speed, rel=SPEED_TOLERANCE)
    assert result.front and result.against("qst3")["front"] == len(result.front)


# -- SPA35XS: Fig.5.6 -------------------------------------------------------------------------
def test_spa35xs_preset_drive_gives_fig_5_6s_speed_and_free_oscillation(spa35xs):
    assert spa35xs.drive.name == "x2" and spa35xs.drive.frequency == 2000.0
    assert spa35xs.drive.dead_time == pytest.approx(0.5e-3)
    assert steady_speeds([spa35xs])[0].mean_speed == pytest.approx(1.4e-3, rel=0.10)
    assert free_oscillation(spa35xs, linear_part(spa35xs)) == pytest.approx(2400.0, rel=0.05)


def test_spa35xs_at_150_v_is_far_too_fast_for_fig_5_6_at_any_dead_time(spa35xs):
    # The evidence for fitting the voltage: the 150 V of Fig.2.12 gives 8.2-18 mm/s for dead
    # times of one to four patterns, six to thirteen times Fig.5.6's 1.4 mm/s.
    speeds = [s.mean_speed for s in steady_speeds(
        [spa35xs.with_drive(drive("x2", 2000.0, 150.0, dead_time=b))
         for b in (0.5e-3, 1e-3, 2e-3)])]
    assert min(speeds) > 3.5 * 1.4e-3


def test_spa35xs_can_reach_30_mm_s(spa35xs):
    # "Resulting speed - 1.4 mm/s - is far below what can be reached - 30 mm/s" (§5.1.1), a
    # speed some drive reaches: x² with one pattern of dead time at 4 kHz and 150 V gives 55.
    speed = steady_speeds([spa35xs.with_drive(drive("x2-delay", 4000.0))])[0].mean_speed
    assert speed > (1 - SPEED_TOLERANCE) * 30e-3


def test_spa35xs_voltage_threshold_is_fig_2_10s_order(spa35xs):
    # The speed rises linearly with the voltage above a threshold (Fig.2.10: ~30 V).
    voltages = np.array([30.0, 40.0, 50.0])
    speeds = np.array([s.mean_speed for s in steady_speeds(
        [spa35xs.with_drive(drive("x2", 2000.0, v, dead_time=0.5e-3)) for v in voltages])])
    slope, intercept = np.polyfit(voltages, speeds, 1)
    threshold = -intercept / slope
    assert 15.0 < threshold < 45.0  # 30 V ±50 %
    below = steady_speeds([spa35xs.with_drive(drive("x2", 2000.0, 20.0, dead_time=0.5e-3))])
    assert abs(below[0].mean_speed) < 0.1 * speeds[-1]


def x2_speeds(motor, pairs):
    return np.array([s.mean_speed for s in steady_speeds(
        [motor.with_drive(drive("x2", f, v)) for f, v in pairs])])


def test_spa35xs_speed_is_linear_in_voltage_below_the_first_resonance(spa35xs):
    # Fig.2.10: above the ≈ 30 V threshold the speed rises linearly with the voltage below the
    # first resonance. Line through 60, 90, 120 V at 300 Hz: equal slopes, zero near 30 V.
    voltages = np.array([60.0, 90.0, 120.0])
    low, middle, high = x2_speeds(spa35xs, [(300.0, v) for v in voltages])
    assert (high - middle) / (middle - low) == pytest.approx(1.0, abs=0.3)
    slope, intercept = np.polyfit(voltages, [low, middle, high], 1)
    assert -intercept / slope == pytest.approx(30.0, rel=0.2)
    # The cause of the former saturation: a casing ringing at Q = 5 (instead of the preset's
    # Q = 2), which the re-stuck moving mass rides back -- the slope above 90 V collapses.
    structure = spa35xs.structure
    ringing = spa35xs.replace(structure=dataclasses.replace(
        structure, ground_damping=math.sqrt(structure.ground_stiffness * structure.casing_mass) / 5))
    low, middle, high = x2_speeds(ringing, [(300.0, v) for v in voltages])
    assert (high - middle) / (middle - low) < 0.4


def test_spa35xs_speed_against_frequency_has_fig_2_10s_shape(spa35xs):
    # Fig.2.10 at one voltage: one step per period far below the first resonance (speed ∝ f,
    # Eq.1.12), a larger step at the resonance, a lower speed beyond it.
    resonance = float(stuck_modes(spa35xs, linear_part(spa35xs))[0][0])
    v100, v200, v300, peak, beyond = x2_speeds(spa35xs, [
        (100.0, 100.0), (200.0, 100.0), (300.0, 100.0), (resonance, 100.0),
        (1.3 * resonance, 100.0)])
    assert v200 / v100 == pytest.approx(2.0, rel=0.1)
    assert v300 / v100 == pytest.approx(3.0, rel=0.1)
    assert peak / resonance > 1.3 * v300 / 300.0
    assert 0 < beyond < peak


def test_spa35xs_carries_fig_2_12s_asymmetry_and_mirrors_without_it(spa35xs):
    # Fig.2.12: 10-15 % between the directions at 150 V (x² 2 kHz + dead time), attributed to
    # the actuator (contraction_force_ratio < 1: the backward kick starts in the weaker half).
    from stickslip.validation.asymmetry import fig_2_12_motor, speed_asymmetry

    assert spa35xs.actuator.contraction_force_ratio < 1.0
    v_plus, v_minus, value = speed_asymmetry(fig_2_12_motor(symmetric=False))
    assert v_plus > 0 > v_minus and abs(v_plus) > abs(v_minus)
    assert 0.10 <= value <= 0.15
    v_plus, v_minus, value = speed_asymmetry(fig_2_12_motor(symmetric=True))
    assert abs(value) < 1e-5  # the ratio is the only asymmetry of the preset


# -- the targets files ------------------------------------------------------------------------
TARGET_UNITS = {"speed": "m/s", "blocked_force": "N", "free_oscillation": "Hz",
                "threshold_voltage": "V"}
FREE_UNITS = {"ground_stiffness": "N/m", "casing_mass": "kg", "normal_force": "N",
              "free_stroke": "m", "damping": "N*s/m", "ground_damping": "N*s/m",
              "current_limit": "A", "amplitude": "V", "mass": "kg",
              "guidance_damping": "N*s/m"}


def targets(preset):
    path = resources.files("stickslip") / "data" / "targets" / f"{preset}.toml"
    return tomllib.loads(path.read_text())


@pytest.mark.parametrize("preset", ["SPA-noise", "SPA35XS"])
def test_targets_file_follows_the_contract_and_brackets_the_preset(preset):
    spec = targets(preset)
    assert spec["motor"] == preset and spec["source"].startswith("thesis")
    for target in spec["target"]:
        unit = TARGET_UNITS[target["kind"]]
        assert quantity(target["value"], unit, "value") > 0
        assert quantity(target["uncertainty"], unit, "uncertainty") > 0
    data = tomllib.loads(preset_text(preset))
    for free in spec["free"]:
        *sections, key = free["path"].split(".")
        table = data
        for section in sections:
            table = table[section]
        value = quantity(table[key]["value"], FREE_UNITS[key], free["path"])
        lower = quantity(free["lower"], FREE_UNITS[key], "lower")
        upper = quantity(free["upper"], FREE_UNITS[key], "upper")
        assert lower <= value <= upper, free["path"]
        assert table[key]["source"].startswith(("identified:", "fitted")), free["path"]  # provenance


@pytest.mark.parametrize("preset", ["SPA-noise", "SPA35XS"])
def test_preset_meets_its_speed_targets_within_two_uncertainties(preset):
    motor = load_preset(preset)
    spec = targets(preset)
    speeds = [t for t in spec["target"] if t["kind"] == "speed"]
    motors = [motor.with_drive(make_signal(
        t["signal"], frequency=t["frequency"], amplitude=t.get("voltage", motor.drive.amplitude),
        dead_time=t.get("dead_time"))) for t in speeds]
    for target, result in zip(speeds, steady_speeds(motors)):
        value = quantity(target["value"], "m/s", "value")
        sigma = quantity(target["uncertainty"], "m/s", "uncertainty")
        assert abs(result.mean_speed - value) <= 2 * sigma, target["signal"]


def test_spa35xs_shipped_values_meet_every_target_of_its_file():
    # The file stickslip identify fitted the preset's free stroke and drive voltage to: Fig.5.6's
    # speed, the free oscillation and Fig.2.10's threshold, each within two uncertainties.
    from stickslip.identify import load_targets, model

    path = resources.files("stickslip") / "data" / "targets" / "SPA35XS.toml"
    targets = load_targets(path).targets
    values = model.evaluate(load_preset("SPA35XS"), targets)
    assert [t.kind for t in targets] == ["speed", "free_oscillation", "threshold_voltage"]
    for target, value in zip(targets, values):
        assert abs(value[0] - target.value) <= 2 * target.uncertainty, target.kind
