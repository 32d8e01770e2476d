"""Ultrasonic SPA (§6.2.4): Eq.6.11 drive and its tuning, regimes, start-up, amplifier, heating,
shell sizing by FEM, the US-SPA preset and its noise."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip
from stickslip import ultrasonic as us
from stickslip.cli import main
from stickslip.errors import ConfigError, FileFormatError
from stickslip.fem import sizing
from stickslip.fem.geometries import load_geometry
from stickslip.heating import Thermal, heating, temperature_history
from stickslip.metrics import stuck_fractions
from stickslip.signals import changed_signal, make_signal
from stickslip.simulate import simulate

PERIODS = 300  # 13.6 ms at 22 kHz: start-up (~12 cycles) and speed (~140 cycles) settled


@pytest.fixture(scope="module")
def preset():
    return stickslip.load_preset("US-SPA")


@pytest.fixture(scope="module")
def co_located(preset):
    """The thesis' hybrid model (Fig.6.18): the preset without its thrust-axis offset."""
    return us.co_located(preset)


@pytest.fixture(scope="module")
def tuned_runs(co_located):
    runs = {}
    for direction in (1, -1):
        tuning = us.tune_from_model(co_located, direction=direction)
        runs[direction] = (tuning, simulate(us.tuned_motor(co_located, tuning), periods=PERIODS))
    return runs


# ---------------------------------------------------------------------- Eq.6.11 signal
def test_the_phase_of_eq_6_11_is_a_signal_parameter():
    default = make_signal("ultrasonic-qst", frequency="22kHz", amplitude="150V")
    assert default.harmonic_phase == pytest.approx(math.pi)
    shifted = make_signal("ultrasonic-qst", frequency="22kHz", amplitude="150V",
                          harmonic_phase=math.pi / 2)
    for signal, phase in ((default, math.pi), (shifted, math.pi / 2)):
        _, a, b = signal.fourier(2)
        # V ∝ C sin θ' + D sin(2θ' + Φ): the harmonic phase relative to twice the fundamental's
        phi1, phi2 = math.atan2(a[0], b[0]), math.atan2(a[1], b[1])
        assert us.wrap(phi2 - 2 * phi1) == pytest.approx(us.wrap(phase), abs=1e-9)
        assert math.hypot(a[1], b[1]) / math.hypot(a[0], b[0]) == pytest.approx(0.34)
    assert changed_signal(shifted, frequency="20kHz").harmonic_phase == pytest.approx(math.pi / 2)


@given(st.one_of(st.just(math.nan), st.just(math.inf), st.floats(13.0, 1e9), st.text(max_size=3)))
@settings(max_examples=25, deadline=None)
def test_a_bad_harmonic_phase_is_one_line(value):
    with pytest.raises(ConfigError, match="harmonic_phase"):
        make_signal("ultrasonic-qst", frequency="22kHz", amplitude="150V", harmonic_phase=value)


# ---------------------------------------------------------------------- tuning
def test_the_thesis_weights_from_2_78_and_2_76_um():
    tuning = us.tune_qst(us.ToneResponse(22.0e3, 2.78e-6), us.ToneResponse(45.1e3, 2.76e-6))
    assert tuning.first_mode_weight == 1.0
    assert tuning.second_mode_weight == pytest.approx(1 / 3 * 2.78 / 2.76)  # 0.336
    assert round(tuning.second_mode_weight, 2) == 0.34  # §6.2.4
    # Eq.6.11 read literally (D·1/3) would need D ≈ 1, and D = 0.34 would give about 1/9.
    assert tuning.literal_second_weight == pytest.approx(2.78 / 2.76)
    assert 0.34 / 3 * 2.76 / 2.78 == pytest.approx(1 / 9, rel=0.02)
    assert not tuning.phases_measured
    # Both tones at resonance (−90°): Φ = π − (−π/2) + 2(−π/2) = π/2 for the forward QST.
    assert tuning.harmonic_phase == pytest.approx(math.pi / 2)


@given(g1=st.floats(1e-9, 1e-5), g2=st.floats(1e-9, 1e-5), psi1=st.floats(-3.1, 3.1),
       psi2=st.floats(-3.1, 3.1), ratio=st.floats(0.05, 2.0), direction=st.sampled_from([1, -1]))
@settings(max_examples=60, deadline=None)
def test_the_tuning_gives_the_displacement_pattern_it_promises(g1, g2, psi1, psi2, ratio,
                                                               direction):
    tuning = us.tune_qst(us.ToneResponse(1.0, g1, psi1), us.ToneResponse(2.0, g2, psi2),
                         ratio=ratio, direction=direction)
    assert max(tuning.first_mode_weight, tuning.second_mode_weight) == pytest.approx(1.0)
    # The linear response to C sin θ + D sin(2θ + Φ): tone by tone, gain and phase.
    theta = np.linspace(0, 2 * np.pi, 4097)[:-1]
    x = (tuning.first_mode_weight * g1 * np.sin(theta + psi1)
         + tuning.second_mode_weight * g2 * np.sin(2 * theta + tuning.harmonic_phase + psi2))
    spectrum = np.fft.rfft(x) / theta.size
    h1, h2 = spectrum[1], spectrum[2]
    assert abs(h2) / abs(h1) == pytest.approx(ratio, rel=1e-9)
    # A·sin(kθ + φ) has the DFT coefficient A/2·e^{j(φ − π/2)}: φ_k = arg + π/2.
    phase = (np.angle(h2) + np.pi / 2) - 2 * (np.angle(h1) + np.pi / 2)
    assert abs(us.wrap(phase - us.target_phase(direction))) < 1e-7


def test_tuned_displacement_has_the_qst_ratio_and_phase_and_reverses(tuned_runs):
    for direction, (tuning, result) in tuned_runs.items():
        content = us.harmonic_content(result.dataset)
        assert content["ratio"] == pytest.approx(1 / 3, rel=0.02)  # acceptance: within 2 %
        assert abs(us.wrap(content["displacement_phase"] - us.target_phase(direction))) < 0.02
        speed = result.metrics()["mean_speed"]
        assert speed * direction > 5e-3  # the requested direction
    forward, backward = (tuned_runs[d][1].metrics()["mean_speed"] for d in (1, -1))
    assert forward == pytest.approx(-backward, rel=0.02)  # linear modes, symmetric friction


def test_measured_phases_from_a_csv_give_the_models_tuning(tmp_path, preset):
    tones = [us.model_tone(preset, f) for f in (22.0e3, 44.0e3)]
    path = tmp_path / "tones.csv"
    path.write_text("# single tones at full voltage\nfrequency[kHz],amplitude[um],phase[deg],"
                    "voltage[V]\n" + "".join(
                        f"{t.frequency / 1e3!r},{t.amplitude * 1e6!r},{math.degrees(t.phase)!r},"
                        f"{t.voltage!r}\n" for t in tones))
    read = us.read_tones(path)
    assert read[1].amplitude == pytest.approx(tones[1].amplitude, rel=1e-12)
    from_file = us.tune_qst(*read)
    from_model = us.tune_from_model(preset)
    assert from_file.second_mode_weight == pytest.approx(from_model.second_mode_weight)
    assert from_file.harmonic_phase == pytest.approx(from_model.harmonic_phase)


@pytest.mark.parametrize("text, message", [
    ("frequency (Hz),amplitude\n1,2\n3,4\n", "header of column names with units"),
    ("frequency[Hz],phase[deg]\n1,2\n3,4\n", "no 'amplitude' column"),
    ("frequency[Hz],amplitude[um]\n22000,2.78\n", "expected two rows"),
    ("frequency[Hz],amplitude[um]\n22000,2.78\n44000,-1\n", "amplitude: must be a finite"),
    ("frequency[Hz],amplitude[kg]\n22000,2.78\n44000,2\n", "wrong dimension"),
    ("frequency[Hz],amplitude[um]\n22000\n44000,2\n", "missing the amplitude cell"),
])
def test_a_bad_tone_file_is_one_line(tmp_path, text, message):
    path = tmp_path / "tones.csv"
    path.write_text(text)
    with pytest.raises(FileFormatError, match=message) as error:
        us.read_tones(path)
    assert "\n" not in str(error.value)


def test_optimising_for_speed_beats_the_fixed_qst(co_located, tuned_runs):
    preset = co_located
    result = us.optimise_qst(preset, "speed", ratios=(1 / 3, 0.5), phase_offsets=(-0.3, 0.0))
    fixed = tuned_runs[1][1].metrics()["mean_speed"]
    assert result["forward_speed"] >= fixed * 0.999  # the 1/3, δ = 0 candidate is in the grid
    assert len(result["candidates"]) == 4 and result["backward_speed"] < 0
    symmetric = us.optimise_qst(preset, "symmetry", ratios=(1 / 3,), phase_offsets=(0.0,))
    assert abs(symmetric["asymmetry"]) < 0.02  # linear modes: mirror-image directions
    with pytest.raises(ConfigError, match="objective"):
        us.optimise_qst(preset, "noise")


# ---------------------------------------------------------------------- regimes, start-up
def test_slip_slip_at_22_khz_and_stick_slip_at_low_frequency(tuned_runs):
    ultrasonic = us.regime(tuned_runs[1][1].dataset)
    assert ultrasonic["regime"] == "slip-slip" and ultrasonic["largest_stuck_fraction"] < 0.01
    low = simulate(stickslip.load_preset("SPA35XS"), periods=12)
    classic = us.regime(low.dataset)
    assert classic["regime"] == "stick-slip" and classic["stuck_fraction"] > 0.2
    assert low.metrics()["stuck_fraction"] == pytest.approx(classic["stuck_fraction"], rel=0.5)
    assert stuck_fractions(low.dataset).shape == (12,)


def test_the_start_up_settles_as_the_slowest_mode_rings_up(preset, tuned_runs):
    # A mode's response builds up as 1 − exp(−t/τ), τ = 2Q/ω: within 2 % after ln(50)·τ.
    modes = preset.structure.retained_model.modes
    slowest = max(2 * m.quality_factor / m.angular_frequency for m in modes)
    expected = math.log(1 / us.PATTERN_TOLERANCE) * slowest * preset.drive.frequency
    settled = us.startup(tuned_runs[1][1].dataset)["pattern_settled_cycle"]
    assert abs(settled - expected) <= 3  # 11.8 cycles, Fig.6.18's quick start
    # The moving mass takes longer: its speed builds up under the mean friction force.
    assert us.startup(tuned_runs[1][1].dataset)["speed_steady_cycle"] > settled


def test_the_amplifier_demand_is_c_omega_v(preset):
    demand = us.amplifier_demand(preset)
    t = np.linspace(0, preset.drive.period, 20001)
    numeric = preset.actuator.capacitance * np.max(np.abs(np.gradient(
        preset.drive.voltage(t), t)))
    assert demand["peak_current"] == pytest.approx(numeric, rel=1e-4)
    slower = us.amplifier_demand(preset.with_drive(changed_signal(preset.drive,
                                                                  frequency="11kHz")))
    assert slower["peak_current"] == pytest.approx(demand["peak_current"] / 2, rel=1e-9)
    assert demand["follows"] and demand["highest_frequency"] > 22e3
    weak = preset.replace(amplifier=dataclasses.replace(preset.amplifier, current_limit=1.0))
    assert not us.amplifier_demand(weak)["follows"]


# ---------------------------------------------------------------------- heating
def test_dielectric_loss_is_pi_f_c_v2_tan_delta(preset):
    sine = make_signal("sine", frequency="22kHz", amplitude="150V")
    result = heating(preset.with_drive(sine), Thermal(loss_tangent=0.01))
    assert result.dielectric == pytest.approx(math.pi * 22e3 * 0.15e-6 * 75.0**2 * 0.01,
                                              rel=1e-6)


def test_mechanical_loss_is_the_power_the_piezo_force_puts_in(preset):
    # Energy balance of the modes: ½·Re(F̄·v) of the modal force on each modal velocity.
    frequencies, amplitudes = np.array([22e3, 44e3]), np.array([60.0, 20.0])
    force = preset.actuator.force_factor * amplitudes
    omega = 2 * np.pi * frequencies
    supplied = 0.0
    for mode in preset.structure.retained_model.modes:
        a, _ = mode.normalised_ports()
        q = a * force / (mode.angular_frequency**2 - omega**2
                         + 1j * omega * mode.angular_frequency / mode.quality_factor)
        supplied += float(np.sum(0.5 * np.real(np.conj(a * force) * 1j * omega * q)))
    from stickslip.heating import mechanical_loss

    assert mechanical_loss(preset, frequencies, amplitudes) == pytest.approx(supplied, rel=1e-9)


def test_heating_scales_with_v_squared_and_the_preset_stays_below_curie(preset):
    full = heating(preset)
    assert full.steady_temperature < 190.0  # Fig.6.20: below the Curie temperature
    hot = Thermal(conductance=0.02)  # a poorly cooled mount: the duty limit binds
    levels = {v: heating(preset.with_drive(changed_signal(preset.drive, amplitude=v)), hot)
              for v in (75.0, 120.0, 150.0)}
    assert levels[150.0].power == pytest.approx(4 * levels[75.0].power, rel=1e-9)  # P ∝ V²
    assert levels[150.0].safe_duty < levels[120.0].safe_duty < 1
    assert levels[120.0].safe_duty / levels[150.0].safe_duty == pytest.approx((150 / 120) ** 2,
                                                                              rel=1e-9)
    assert levels[75.0].continuous_voltage == pytest.approx(levels[150.0].continuous_voltage)
    # At the duty limit the mean temperature settles exactly at the limit.
    duty = levels[150.0].safe_duty
    late = temperature_history(levels[150.0], [50 * hot.time_constant], duty)[0]
    assert late == pytest.approx(hot.limit, rel=1e-6)


@given(st.sampled_from(["loss_tangent", "heat_capacity", "conductance", "ambient", "limit"]),
       st.sampled_from([math.nan, math.inf, -1.0, 0.0, -300.0, 5000.0]))
@settings(max_examples=40, deadline=None)
def test_a_bad_thermal_setting_is_one_line(name, value):
    try:
        Thermal(**{name: value})
    except ConfigError as error:
        assert "\n" not in str(error)
        return
    # The few physical combinations that pass: a temperature or a quantity in range.
    assert math.isfinite(value)


# ---------------------------------------------------------------------- FEM sizing
@pytest.fixture(scope="module")
def nominal_modes():
    return sizing.actuation_analysis(load_geometry("us-spa"))


def test_the_us_spa_shell_has_table_6_3s_modes(nominal_modes):
    modes, found = nominal_modes
    f1, f2 = modes.frequencies[found]
    assert f1 == pytest.approx(21.9e3, rel=0.03) and f2 == pytest.approx(42.2e3, rel=0.03)
    # Thesis: 42.2 kHz is 3.7 % below the ideal 2 x 21.9 = 43.8 kHz.
    assert sizing.ratio_error(21.9e3, 42.2e3) == pytest.approx(0.0365, abs=5e-4)
    assert 0.0 < sizing.ratio_error(f1, f2) < 0.06


def test_pinning_the_pin_removes_its_bending_modes(nominal_modes):
    modes, found = nominal_modes
    pinned, pinned_found = sizing.actuation_analysis(load_geometry("us-spa",
                                                                   {"pinned_pin": True}))
    below_free = int(np.sum(modes.frequencies < modes.frequencies[found[0]]))
    below_pinned = int(np.sum(pinned.frequencies < pinned.frequencies[pinned_found[0]]))
    assert below_pinned < below_free
    # Along the thrust axis the pin's lateral guide barely matters (§6.2.4's assumption).
    assert pinned.frequencies[pinned_found[0]] == pytest.approx(
        modes.frequencies[found[0]], rel=0.01)


def test_sizing_converges_on_a_two_mass_chain(monkeypatch):
    # The chain base-k1-m1-k2(t)-m2 in closed form, k2 = E·t·b/L: the routine against it.
    class Chain:
        name = "chain"

        def __init__(self, thickness):
            self.thickness = thickness

    def frequencies(chain):
        k1, m1, m2 = 1.26e8, 5.13e-3, 1.0e-3
        k2 = 200e9 * chain.thickness * 6e-3 / 7.1e-3
        K = np.array([[k1 + k2, -k2], [-k2, k2]])
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([m1, m2]), K)).real)
        return tuple(np.sqrt(w2) / (2 * np.pi))

    monkeypatch.setattr(sizing, "actuation_frequencies", frequencies)
    monkeypatch.setattr(sizing, "load_geometry", lambda name, overrides=None: Chain(
        (overrides or {}).get("shaft_thickness", 0.32e-3)))
    result = sizing.size_shell(bounds=(0.2e-3, 0.6e-3), min_first=20e3)
    assert result.achieved_ratio == pytest.approx(2.0, rel=5e-3)  # acceptance: within 0.5 %
    assert result.first_above_target and result.ratio_error == pytest.approx(0.0, abs=5e-3)
    assert frequencies(Chain(0.32e-3))[1] / frequencies(Chain(0.32e-3))[0] < 2  # Table 6.3-like
    assert result.value > 0.32e-3  # a thicker shaft stiffens the out-of-phase mode


@pytest.mark.slow
def test_sizing_the_shaft_thickness_by_fem():
    result = sizing.size_shell("us-spa", "shaft_thickness", bounds=(0.33e-3, 0.39e-3))
    assert result.achieved_ratio == pytest.approx(2.0, rel=5e-3)
    assert result.first > 20e3 and 0.33e-3 < result.value < 0.39e-3


def test_sizing_refuses_a_bracket_without_a_root(monkeypatch):
    monkeypatch.setattr(sizing, "actuation_frequencies", lambda geometry: (20e3, 30e3))
    with pytest.raises(ConfigError, match="stays below 2"):
        sizing.size_shell(bounds=(0.2e-3, 0.4e-3))
    with pytest.raises(ConfigError, match="parameter"):
        sizing.size_shell(parameter="width")
    with pytest.raises(ConfigError, match="ratio"):
        sizing.size_shell(ratio=math.nan)


# ---------------------------------------------------------------------- preset, noise
def test_the_preset_has_the_measured_modes_and_tones(preset):
    f1, f2 = preset.structure.retained_model.frequencies
    assert f1 == pytest.approx(22.0e3) and f2 == pytest.approx(45.1e3)  # Fig.6.19
    assert us.model_tone(preset, 22.0e3).amplitude == pytest.approx(2.78e-6, rel=0.01)
    assert us.model_tone(preset, 45.1e3).amplitude == pytest.approx(2.76e-6, rel=0.01)


def test_the_preset_speeds_against_fig_6_18_and_6_21(preset, tuned_runs):
    model = tuned_runs[1][1].metrics()["mean_speed"]
    assert model == pytest.approx(25e-3, rel=0.30)  # Fig.6.18, a QST displacement
    thesis = simulate(preset, periods=PERIODS)  # C = 1, D = 0.34, with the 45.1/44 kHz mismatch
    assert thesis.metrics()["mean_speed"] == pytest.approx(30e-3, rel=0.30)  # Fig.6.21
    assert us.regime(thesis.dataset)["regime"] == "slip-slip"


def test_reversing_the_harmonic_negates_the_speed_exactly(co_located):
    # Φ → Φ + π shifts the displacement by half a period and negates it: with linear modes
    # and an odd friction law the two directions are mirror images, mismatch or not.
    speeds = []
    for phase in (math.pi, 0.0):
        drive = us.QstTuning(1.0, 0.34, phase, 1 / 3, 0.0, False).signal(22e3, 150.0)
        speeds.append(simulate(co_located.with_drive(drive), periods=PERIODS).metrics()[
            "mean_speed"])
    assert speeds[0] == pytest.approx(-speeds[1], rel=0.02)


def _harmonic_phase_of(signal) -> float:
    """Φ = φ2 − 2φ1 of a signal's first two Fourier lines (V ∋ R_k sin(kωt + φ_k))."""
    _, a, b = signal.fourier(2)
    first, second = (math.atan2(a[k], b[k]) for k in (0, 1))
    return us.wrap(second - 2 * first)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.2, 1.0), st.floats(0.1, 1.0), st.floats(-math.pi, math.pi))
def test_the_two_reversals_map_the_phase_as_their_closed_forms(c, d, phase):
    drive = us.QstTuning(c, d, phase, 1 / 3, 0.0, False).signal(22e3, 150.0)
    harmonic = us.reversed_drive(drive, "harmonic")
    mirrored = us.reversed_drive(drive, "time")
    assert abs(us.wrap(_harmonic_phase_of(harmonic) - phase - math.pi)) < 1e-9  # Φ + π
    assert abs(us.wrap(_harmonic_phase_of(mirrored) - math.pi + phase)) < 1e-9  # π − Φ
    t = np.linspace(0.0, 2 / 22e3, 997)
    assert np.allclose(mirrored.voltage(t), drive.voltage(-t % drive.period), atol=1e-9)


def test_at_the_thesis_phase_both_reversals_are_one_signal(preset):
    t = np.linspace(0.0, 1 / 22e3, 1001)
    harmonic, mirrored = (us.reversed_drive(preset.drive, r) for r in us.REVERSALS)
    assert preset.drive.harmonic_phase == pytest.approx(math.pi)
    assert np.allclose(harmonic.voltage(t), mirrored.voltage(t), atol=1e-9)
    # The unipolar drive's offset B and its peak current C·max|dV/dt| are the same both ways.
    assert harmonic.voltage(t).mean() == pytest.approx(preset.drive.voltage(t).mean())
    assert us.amplifier_demand(preset.with_drive(harmonic))["peak_current"] == pytest.approx(
        us.amplifier_demand(preset)["peak_current"])


def test_the_time_mirror_of_a_tuned_drive_is_mistuned_by_two_modal_lags(co_located,
                                                                          tuned_runs):
    tuned = tuned_runs[1][1].motor
    delta = us.modal_phase_offset(co_located)
    assert abs(us.wrap(tuned.drive.harmonic_phase + delta - math.pi)) < 1e-6  # Φ_x = Φ + δ = π
    result = us.directions(tuned, "time", periods=PERIODS)
    assert abs(us.wrap(result["backward_displacement_phase"] - 2 * delta)) < 0.02  # π − π + 2δ
    mirror_speed = tuned_runs[-1][1].metrics()["mean_speed"]  # the exact mirror, Φ_x = 0
    assert mirror_speed < result["backward_speed"] < 0  # mistuned: slower, still backward
    assert result["asymmetry"] > 0.05


def test_the_thrust_offset_gives_fig_6_21s_asymmetry_through_the_modal_path(preset):
    assert preset.contact.thrust_coupling == pytest.approx(-0.16 / 4.1)
    thesis = us.directions(preset, "harmonic", periods=PERIODS)  # C = 1, D = 0.34, Φ = π, 0
    assert thesis["forward_speed"] == pytest.approx(30e-3, rel=0.30)  # Fig.6.21: 30 mm/s
    assert thesis["backward_speed"] < 0  # reversing Φ reverses the motion
    assert thesis["asymmetry"] == pytest.approx(1.0, abs=0.5)  # 30/10 mm/s: +1.0, its sign
    assert max(thesis["forward_largest_stuck_fraction"],
               thesis["backward_largest_stuck_fraction"]) < 0.01  # slip-slip both ways
    tuned = us.tuned_motor(preset, us.tune_from_model(preset))
    both = us.directions(tuned, "harmonic", periods=PERIODS)
    assert both["forward_speed"] > 0 > both["backward_speed"] and both["asymmetry"] > 0.5


def test_the_asymmetry_holds_when_the_modes_feel_the_friction(preset):
    # §6.2.4's "the actuator will not see the moving mass" (one-input) is not what makes it.
    two_way = preset.replace(structure=dataclasses.replace(preset.structure, coupling="two-way"))
    result = us.directions(two_way, "harmonic", periods=PERIODS)
    assert result["forward_speed"] > 0 > result["backward_speed"]
    assert result["asymmetry"] == pytest.approx(1.0, abs=0.5)
    assert result["backward_largest_stuck_fraction"] < 0.01


def test_the_other_side_of_the_shaft_mirrors_the_directions(preset):
    # x → −x maps F_N0 + κF to F_N0 − κF: the offset on the other face swaps the directions
    # (to the step's error: 0.24 % at a pattern/400 step, 0.02 % at /800).
    from stickslip.motor import ThrustOffset

    offset = preset.contact.thrust_offset
    other = preset.replace(contact=dataclasses.replace(preset.contact, thrust_offset=ThrustOffset(
        -offset.offset, offset.arm)))
    step = 1 / 22e3 / 400
    speeds = [simulate(m, periods=PERIODS, step=step).metrics()["mean_speed"] for m in (
        preset, preset.with_drive(us.reversed_drive(preset.drive)), other,
        other.with_drive(us.reversed_drive(preset.drive)))]
    assert speeds[2] == pytest.approx(-speeds[1], rel=0.01)
    assert speeds[3] == pytest.approx(-speeds[0], rel=0.01)
    assert speeds[0] > 2 * abs(speeds[1])


@settings(max_examples=30, deadline=None)
@given(st.text(max_size=12).filter(lambda text: text not in us.REVERSALS))
def test_any_other_reversal_is_one_line(name):
    drive = us.QstTuning(1.0, 0.34, math.pi, 1 / 3, 0.0, False).signal(22e3, 150.0)
    with pytest.raises(ConfigError, match="unknown reversal") as error:
        us.reversed_drive(drive, name)
    assert "known: harmonic, time" in str(error.value)


def test_a_bad_reversal_is_one_line(preset):
    with pytest.raises(ConfigError, match="unknown reversal 'mirror'; known: harmonic, time"):
        us.reversed_drive(preset.drive, "mirror")
    with pytest.raises(ConfigError, match="the drive must be the ultrasonic QST"):
        us.reversed_drive(make_signal("x2", frequency=1e3, amplitude=100.0), "time")


def test_noise_says_the_ultrasonic_spa_is_inaudible(preset):
    from stickslip.noise import estimate_noise

    quiet = estimate_noise(preset)
    assert quiet.inaudible and quiet.ultrasonic_dba > quiet.audible_dba + 60
    loud = estimate_noise(stickslip.load_preset("SPA-noise"))
    assert not loud.inaudible and loud.audible_dba == pytest.approx(loud.dba, abs=0.1)
    assert json.loads(json.dumps(quiet.to_dict()))["inaudible"] is True


# ---------------------------------------------------------------------- CLI
def _run(capsys, *arguments):
    code = main(list(arguments))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_tune_reproduces_the_thesis_weights(capsys, tmp_path):
    code, out, err = _run(capsys, "ultrasonic", "tune", "--preset", "US-SPA", "--amplitudes",
                          "2.78um,2.76um", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["C"] == 1.0 and round(report["D"], 2) == 0.34
    assert report["D_literal_reading"] == pytest.approx(1.007, abs=1e-3)
    target = tmp_path / "tuned.toml"
    code, out, err = _run(capsys, "ultrasonic", "tune", "--preset", "US-SPA", "--out",
                          str(target))
    assert code == 0 and f"wrote {target}" in out
    code, out, err = _run(capsys, "simulate", "--preset", "US-SPA", "--signal", str(target),
                          "--periods", "40", "--json")
    assert code == 0, err


@pytest.mark.parametrize("arguments, message", [
    (["tune", "--amplitudes", "2.78um"], "--amplitudes: expected two values"),
    (["tune", "--amplitudes", "2.78kg,1um"], "wrong dimension"),
    (["tune", "--phases", "0,0"], "--phases goes with --amplitudes"),
    (["tune", "--ratio", "1/0"], "--ratio"),
    (["tune", "--plot", "x.png"], "give --periods"),
    (["tune", "--optimise", "speed", "--amplitudes", "1um,1um"], "--optimise searches the model"),
    (["size", "--bounds", "1mm"], "--bounds: expected two values"),
    (["size", "--study", "1"], "--study: expected two or more"),
    (["size", "--min-f1", "5kg"], "--min-f1: '5kg' has the wrong dimension"),
    (["heat", "--conductance", "-1W/K"], "conductance: must be > 0"),
    (["heat", "--heat-capacity", "3kg"], "wrong dimension"),
])
def test_cli_mistakes_are_one_line(capsys, arguments, message):
    code, out, err = _run(capsys, "ultrasonic", *arguments, "--preset", "US-SPA") if \
        arguments[0] != "size" else _run(capsys, "ultrasonic", *arguments)
    assert code == 2 and out == "" and err.count("\n") == 1 and message in err, err


def test_cli_tune_optimised_and_simulated_both_ways(capsys):
    code, out, err = _run(capsys, "ultrasonic", "tune", "--preset", "US-SPA", "--optimise",
                          "speed", "--periods", "300", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["forward"]["mean_speed"] == pytest.approx(report["optimised"]["forward_speed"])
    assert report["forward"]["regime"] == "slip-slip" and report["backward"]["mean_speed"] < 0
    assert report["forward"]["ratio"] == pytest.approx(report["optimised"]["ratio"], rel=0.02)
    assert report["asymmetry"] == pytest.approx(report["optimised"]["asymmetry"])
    assert report["asymmetry"] > 0.5  # the preset's thrust-axis offset: Fig.6.21's sign


def test_cli_heat_reports_below_curie(capsys):
    code, out, err = _run(capsys, "ultrasonic", "heat", "--preset", "US-SPA", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["below_limit"] and report["limit"] == 190.0
    assert report["power"] == pytest.approx(report["dielectric_loss"]
                                            + report["mechanical_loss"])


@pytest.mark.slow
def test_cli_size_study_reports_the_mesh_change(capsys):
    code, out, err = _run(capsys, "ultrasonic", "size", "--study", "1,2", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["refinements"] == [1, 2] and report["nodes"][1] > report["nodes"][0]
    f1, f2 = report["f1"], report["f2"]
    assert report["relative_changes"][0] == pytest.approx(
        [abs(f1[1] - f1[0]) / f1[1], abs(f2[1] - f2[0]) / f2[1]])
    assert max(report["relative_changes"][0]) < 0.02  # the default mesh is within 2 %
