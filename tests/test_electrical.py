"""BVD admittance (Eq.1.9–1.11), electromechanical analogy (Table 5.3, Table 3.1), drive current."""

import json
import math
import sys
import types
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from stickslip.cli import main
from stickslip.electrical import (
    BVD,
    bvd_from_mechanical,
    bvd_from_motor,
    drive_current,
    drive_power,
    force_factor,
    max_frequency_at_full_voltage,
)
from stickslip.errors import ConfigError, SimulationError
from stickslip.signals import make_signal

# Table 3.1, SPA-tribometer translation mode (modelling column).
C0, CM, LM = 1.20e-6, 0.13e-6, 0.36
TABLE_3_1 = BVD(clamped_capacitance=C0, motional_capacitance=CM, motional_inductance=LM)


def test_table_3_1_resonance_and_antiresonance():
    f_r, f_a = TABLE_3_1.resonance_frequency, TABLE_3_1.antiresonance_frequency
    assert f_r == pytest.approx(731, rel=0.02)  # 735.7 Hz
    assert f_a == pytest.approx(770, rel=0.02)  # 774.5 Hz
    # Pole and zero of the lossless Eq.1.9: |Y| → ∞ at f_r, Y = 0 at f_a.
    capacitive = 2 * math.pi * f_r * C0
    assert abs(TABLE_3_1.admittance(f_r * (1 + 1e-9))) > 1e7 * capacitive
    assert abs(TABLE_3_1.admittance(f_a)) < 1e-9 * capacitive
    assert TABLE_3_1.response_time == pytest.approx(1 / (2 * f_r))  # Eq.1.11, 0.68 ms


@pytest.mark.parametrize("resistance, tolerance", [(1.0, 1e-4), (10.0, 1e-2)])
def test_admittance_extrema_are_at_f_r_and_f_a_for_small_losses(resistance, tolerance):
    circuit = BVD(C0, CM, LM, resistance)
    f_max, f_min = circuit.admittance_extrema()
    assert f_max == pytest.approx(TABLE_3_1.resonance_frequency, rel=tolerance)
    assert f_min == pytest.approx(TABLE_3_1.antiresonance_frequency, rel=tolerance)
    grid = np.linspace(600, 900, 30001)
    magnitude = np.abs(circuit.admittance(grid))
    assert grid[np.argmax(magnitude)] == pytest.approx(f_max, abs=0.02)
    assert abs(circuit.admittance(f_max)) >= magnitude.max()


def test_admittance_limits_and_passivity():
    circuit = BVD(C0, CM, LM, 50.0)
    low, high = 1.0, 1e6  # [Hz]
    assert circuit.admittance(low) / (2j * math.pi * low) == pytest.approx(C0 + CM, rel=1e-5)
    assert circuit.admittance(high) / (2j * math.pi * high) == pytest.approx(C0, rel=1e-5)
    assert np.all(circuit.admittance(np.geomspace(10, 1e5, 500)).real >= 0)
    with pytest.raises(SimulationError, match="no maximum"):
        BVD(C0, CM, LM, 5e4).admittance_extrema()


def test_electromechanical_analogy_gives_back_the_mechanics():
    mass, stiffness, damping, factor = 0.048, 1.2e6, 3.0, 0.5  # Fig.3.8: OM 12 g + MM 36 g
    circuit = bvd_from_mechanical(mass, stiffness, damping, factor, C0)
    assert circuit.resonance_frequency == pytest.approx(math.sqrt(stiffness / mass) / (2 * math.pi))
    back = circuit.mechanical(factor)
    assert (back.mass, back.stiffness, back.damping) == pytest.approx((mass, stiffness, damping))
    # Table 3.1 seen mechanically: with M = 48 g, N = 0.365 N/V and K = 1.03e6 N/m.
    implied_factor = math.sqrt(0.048 / LM)
    assert TABLE_3_1.mechanical(implied_factor).stiffness == pytest.approx(1.026e6, rel=1e-3)


def tribometer():
    from stickslip.structure.lumped import LumpedStructure

    actuator = SimpleNamespace(stiffness=1.2e6, free_stroke=60e-6, max_voltage=150.0,
                               capacitance=C0, damping=2.0)
    # A rigid casing: the actuator is the only spring.
    return SimpleNamespace(actuator=actuator, structure=LumpedStructure(oscillating_mass=0.012),
                           slider=SimpleNamespace(mass=0.036))


def test_bvd_from_motor_moves_both_masses_together():
    circuit = bvd_from_motor(tribometer())
    factor = force_factor(1.2e6, 60e-6, 150.0)
    assert factor == pytest.approx(0.48)  # blocked force 72 N over 150 V
    assert circuit.resonance_frequency == pytest.approx(math.sqrt(1.2e6 / 0.048) / (2 * math.pi))
    assert circuit.clamped_capacitance == C0
    back = circuit.mechanical(factor)
    assert (back.mass, back.stiffness, back.damping) == pytest.approx((0.048, 1.2e6, 2.0))


# -- current and power -------------------------------------------------------------------------
DV = 100.0  # [V]


def test_sine_into_a_capacitance():
    f = 800.0
    signal = make_signal("sine", frequency=f, amplitude=DV)
    t = np.linspace(0, 1 / f, 50)
    current = drive_current(signal, t, capacitance=C0)
    assert current == pytest.approx(C0 * DV * math.pi * f * np.sin(2 * math.pi * f * t), abs=1e-12)
    power = drive_power(signal, capacitance=C0)
    assert power.rms_current == pytest.approx(C0 * DV * math.pi * f / math.sqrt(2), rel=1e-10)
    assert power.peak_current == pytest.approx(C0 * DV * math.pi * f, rel=1e-9)
    assert power.active_power == 0
    assert power.reactive_power == pytest.approx(math.pi * f * C0 * DV**2 / 4, rel=1e-10)


def test_sine_at_resonance_dissipates_in_the_motional_resistance():
    resistance = 40.0
    circuit = BVD(C0, CM, LM, resistance)
    f_r = circuit.resonance_frequency
    signal = make_signal("sine", frequency=f_r, amplitude=DV)
    t = np.linspace(0, 2 / f_r, 101)
    motional = drive_current(signal, t, bvd=circuit) - C0 * signal.derivative(t)
    # At f_r the branch is Rm alone: i_m = V_ac/Rm, in phase with V.
    assert motional == pytest.approx(-DV / 2 * np.cos(2 * math.pi * f_r * t) / resistance, abs=1e-9)
    assert drive_power(signal, bvd=circuit).active_power == pytest.approx(
        DV**2 / (8 * resistance), rel=1e-9)


def test_motional_current_of_x2_is_the_periodic_steady_state_of_the_branch():
    # Lm·q'' + Rm·q' + q/Cm = V, integrated over many periods from rest (τ = 2Lm/Rm = 3.6 ms).
    circuit = BVD(C0, CM, LM, 200.0)
    signal = make_signal("x2", frequency=300.0, amplitude=DV)
    period, periods = signal.period, 30
    state = np.zeros(2)
    for k in range(periods):
        solution = solve_ivp(
            lambda t, y: [y[1], (float(signal.voltage(t)) - 200.0 * y[1] - y[0] / CM) / LM],
            (k * period, (k + 1) * period * (1 - 1e-12)), state, rtol=1e-10, atol=1e-14,
            dense_output=True)
        state = solution.y[:, -1]
    t = np.linspace(0, period, 40, endpoint=False) + (periods - 1) * period
    reference = solution.sol(t)[1]
    motional = drive_current(signal, t, bvd=circuit, harmonics=1024) - C0 * signal.derivative(t)
    assert motional == pytest.approx(reference, abs=2e-3 * np.abs(reference).max())


def test_x2_needs_a_current_limit_and_its_slewed_drop_adds_to_the_rms():
    f, current_limit = 500.0, 1.0
    signal = make_signal("x2", frequency=f, amplitude=DV)
    with pytest.raises(ConfigError, match="give current_limit"):
        drive_power(signal, capacitance=C0)
    power = drive_power(signal, capacitance=C0, current_limit=current_limit)
    # ∫(C·2ΔVf²t)² over the rise + I_lim² during t_load = C·ΔV/I_lim, per period.
    expected = f * (4 * C0**2 * DV**2 * f / 3 + current_limit * C0 * DV)
    assert power.rms_current == pytest.approx(math.sqrt(expected), rel=1e-9)
    assert power.peak_current == current_limit
    with pytest.raises(ConfigError, match="above current_limit"):
        drive_power(signal, capacitance=C0, current_limit=0.5 * C0 * 2 * DV * f)


def test_max_frequency_at_full_voltage():
    current_limit = 0.5
    base = current_limit / (C0 * DV)
    x2 = make_signal("x2", frequency=1e3, amplitude=DV)
    assert max_frequency_at_full_voltage(x2, C0, current_limit, drop_fraction=1.0) == pytest.approx(
        base / 2, rel=1e-9)  # the rise: peak slope 2ΔV·f
    assert max_frequency_at_full_voltage(x2, C0, current_limit) == pytest.approx(0.1 * base)
    assert max_frequency_at_full_voltage(x2, C0, current_limit, amplitude=2 * DV) == pytest.approx(
        0.05 * base)
    sine = make_signal("sine", frequency=1e3, amplitude=DV)
    assert max_frequency_at_full_voltage(sine, C0, current_limit) == pytest.approx(
        base / math.pi, rel=1e-9)
    sawtooth = make_signal("sawtooth", frequency=1e3, amplitude=DV, slow_phase_fraction=0.8)
    assert max_frequency_at_full_voltage(sawtooth, C0, current_limit) == pytest.approx(
        0.2 * base, rel=1e-9)  # the fall: ΔV·f/0.2
    delayed = make_signal("x2-delay", frequency=1e3, amplitude=DV)  # drop slewed into the dead time
    assert max_frequency_at_full_voltage(delayed, C0, current_limit) == pytest.approx(base / 2)
    with pytest.raises(ConfigError, match="longer than its dead time"):
        max_frequency_at_full_voltage(delayed, C0, 1e-3)


# -- command line ------------------------------------------------------------------------------
CIRCUIT = ["--c0", "1.2uF", "--cm", "0.13uF", "--lm", "0.36H"]


def test_cli_prints_the_resonances(capsys):
    assert main(["admittance", *CIRCUIT]) == 0
    out = capsys.readouterr().out
    assert "resonance_frequency: 735.694 Hz" in out
    assert "antiresonance_frequency: 774.52 Hz" in out


def test_cli_json(capsys):
    assert main(["admittance", *CIRCUIT, "--rm", "10ohm", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert set(payload) == {"resonance_frequency", "antiresonance_frequency", "c0", "cm", "lm",
                            "rm", "curve", }
    assert payload["resonance_frequency"] == pytest.approx(TABLE_3_1.resonance_frequency)
    assert (payload["c0"], payload["cm"], payload["lm"], payload["rm"]) == pytest.approx(
        (C0, CM, LM, 10.0))
    curve = payload["curve"]
    peak = curve["frequency"][int(np.argmax(curve["magnitude"]))]
    assert peak == pytest.approx(TABLE_3_1.resonance_frequency, rel=1e-3)


def test_cli_plot_and_overwrite(tmp_path, capsys):
    target = tmp_path / "admittance.png"
    assert main(["admittance", *CIRCUIT, "--rm", "5", "--plot", str(target)]) == 0
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["admittance", *CIRCUIT, "--plot", str(target)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert main(["admittance", *CIRCUIT, "--plot", str(target), "--overwrite"]) == 0


@pytest.mark.parametrize("arguments, message", [
    (["--c0", "1.2uF", "--lm", "0.36H"], "missing --cm"),
    (["--c0", "-1.2uF", "--cm", "0.13uF", "--lm", "0.36H"], "--c0: must be > 0"),
    (["--c0", "1.2", "--cm", "0.13uF", "--lm", "0.36H"], "give a unit, e.g. 1.2uF"),
    (["--c0", "1.2 kg", "--cm", "0.13uF", "--lm", "0.36H"], "--c0: '1.2 kg' has the wrong"),
    (["--preset", "SPA35XS", "--c0", "1.2uF"], "cannot be combined with --preset"),
])
def test_cli_errors_are_one_line_and_exit_2(arguments, message, capsys):
    assert main(["admittance", *arguments]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1


def test_cli_preset_goes_through_the_analogy(monkeypatch, capsys):
    config = types.ModuleType("stickslip.config")
    config.load_motor = lambda preset=None, config=None, default_preset=None: tribometer()
    monkeypatch.setitem(sys.modules, "stickslip.config", config)
    assert main(["admittance", "--preset", "tribometer", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["resonance_frequency"] == pytest.approx(math.sqrt(1.2e6 / 0.048) / (2 * math.pi))


def test_cli_with_a_shipped_preset(capsys):
    config = pytest.importorskip("stickslip.config")
    motor = config.load_motor(preset="SPA35XS")
    assert main(["admittance", "--preset", "SPA35XS", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    # The lowest root of the stuck casing-actuator chain's characteristic polynomial.
    assert payload["resonance_frequency"] == pytest.approx(chain_modes(motor)[0], rel=1e-9)
    assert main(["admittance", "--json"]) == 0  # no motor given: SPA35XS
    assert json.loads(capsys.readouterr().out) == payload
    assert payload["c0"] == pytest.approx(motor.actuator.capacitance)


def chain_modes(motor) -> tuple[float, float]:
    """Frequencies [Hz] of the stuck chain ground - K_g - m_c - k - (m_o + m_s), from the roots of
    det(K − ω²M) = m_c·m·ω⁴ − (m_c·k + m·(K_g + k))·ω² + K_g·k."""
    m_c, m = motor.structure.casing_mass, motor.structure.oscillating_mass + motor.slider.mass
    k, k_g = motor.actuator.stiffness, motor.structure.ground_stiffness
    b = m_c * k + m * (k_g + k)
    root = math.sqrt(b * b - 4 * m_c * m * k_g * k)
    return tuple(math.sqrt(w2) / (2 * math.pi) for w2 in ((b - root) / (2 * m_c * m),
                                                           (b + root) / (2 * m_c * m)))


def test_bvd_of_a_motor_is_the_translation_mode_seen_by_the_actuator():
    """§3.1.1.3: the APA60S (1.8e6 N/m) is in series with its hinge (3.7e6 N/m). The motional
    branch is the lowest stuck mode; its inductance is 1/(N²·residue) of the actuator's
    elongation receptance there, computed here from the 2-DOF receptance, and the capacitances of
    both modes add up to the static N²/k (the actuator alone deforms when the chain is free)."""
    from stickslip.config import load_preset

    motor = load_preset("SPA-tribometer")
    bvd = bvd_from_motor(motor)
    f_1, f_2 = chain_modes(motor)
    assert bvd.resonance_frequency == pytest.approx(f_1, rel=1e-9)
    m_c, m = motor.structure.casing_mass, motor.structure.oscillating_mass + motor.slider.mass
    k, k_g = motor.actuator.stiffness, motor.structure.ground_stiffness
    mass, stiffness = np.diag([m_c, m]), np.array([[k_g + k, -k], [-k, k]])
    pair = np.array([-1.0, 1.0])  # the piezo force pushes casing and OM apart

    def receptance(f):
        return pair @ np.linalg.solve(stiffness - (2 * np.pi * f) ** 2 * mass, pair)

    w1 = 2 * np.pi * f_1
    residue = np.mean([(w1**2 - (w1 * (1 + e)) ** 2) * receptance(f_1 * (1 + e))
                       for e in (1e-7, -1e-7)])
    factor = force_factor(k, motor.actuator.free_stroke, motor.actuator.max_voltage)
    assert bvd.motional_inductance == pytest.approx(1 / (factor**2 * residue), rel=1e-5)
    # The second (casing) mode holds the rest of the static compliance.
    w2 = 2 * np.pi * f_2
    residue_2 = np.mean([(w2**2 - (w2 * (1 + e)) ** 2) * receptance(f_2 * (1 + e))
                         for e in (1e-7, -1e-7)])
    assert bvd.motional_capacitance + factor**2 * residue_2 / w2**2 == pytest.approx(
        factor**2 / k, rel=1e-5)