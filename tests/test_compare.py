"""Signal comparison (Fig.6.13 as an experiment) on SPA35XS at 800 Hz (Fig.6.9's frequency) and
150 V (Fig.2.12; the preset's own drive is Fig.5.6's 43.3 V). The motor of Fig.6.13 itself is the
SPA-noise preset (tests/test_presets_thesis.py); this is Table 5.1's motor under the same drives.

What the model reproduces of Fig.6.13 (x² 80 dBA, 7.5 mm/s, 2 N; QST-2f 61 dBA, 1.5 mm/s, 0.5 N;
QST-3f 64 dBA, 7.5 mm/s, 1 N): the order of the levels, QST-2f much slower than x², QST-3f
moving with less force than x². What it does not: QST-3f runs the motor *against* its nominal
direction, at a third of x²'s speed. Its third harmonic (2.4 kHz) lies just above the stuck mode
(2.3 kHz, Q = 4.7), whose phase lag inverts that harmonic in the oscillating mass' motion: the
fast phase becomes the rise. Below resonance a smooth 800 Hz pattern has far too little
acceleration to slip the slider (μs·F_N/m = 2.8e3 m/s² against ~5e2), so in this model QST-3f
moves only through that resonance -- and QST-2f, whose harmonics miss it, not at all; the test
states it rather than hiding it behind magnitudes.
"""

import dataclasses

import numpy as np
import pytest

from stickslip.config import load_preset
from stickslip.errors import ConfigError
from stickslip.experiments.compare import (
    THESIS_FIG_6_13,
    check_drive,
    compare_signals,
    plot_signal_spectra,
    plot_tradeoff,
)
from stickslip.signals import make_signal

SIGNALS = ("x2", "x2-delay", "qst2", "qst3")


@pytest.fixture(scope="module")
def motor():
    return load_preset("SPA35XS")


@pytest.fixture(scope="module")
def comparison(motor):
    return compare_signals(motor, SIGNALS, frequency=800.0, amplitude=150.0,
                           calibration="80dBA:x2@800Hz")


def speed(row):
    return np.mean(np.abs([row.speed_forward, row.speed_backward]))


def test_levels_follow_fig_6_13(comparison):
    x2, qst2, qst3 = (comparison.row(name).noise for name in ("x2", "qst2", "qst3"))
    assert x2.calibrated and x2.dba == pytest.approx(80.0)
    assert qst2.dba < qst3.dba < x2.dba
    assert qst2.dba < 70.0  # thesis 61 dBA; the model gives ~63


def test_qst2_is_quieter_and_much_slower_than_x2(comparison):
    x2, qst2 = comparison.row("x2"), comparison.row("qst2")
    assert speed(qst2) < 0.2 * speed(x2)  # thesis 1.5 against 7.5 mm/s; the model stalls
    assert qst2.force_forward < 0.25 * x2.force_forward  # thesis 0.5 against 2 N


def test_qst3_moves_through_the_resonance_with_less_force_but_runs_backwards(comparison):
    x2, qst2, qst3 = (comparison.row(name) for name in ("x2", "qst2", "qst3"))
    # QST-3f's third harmonic drives the stuck mode, QST-2f's pattern does not: one moves, the
    # other stands (thesis: QST-3f as fast as x², a departure on this motor, module docstring).
    assert speed(qst3) > 100 * speed(qst2)
    assert speed(qst3) < speed(x2)
    assert 0 < qst3.force_forward < x2.force_forward  # thesis: 1 N against 2 N
    assert qst3.noise.dba < x2.noise.dba
    # The model's departure from the thesis (module docstring): resonant inversion.
    assert qst3.against_nominal_direction and qst3.speed_forward < 0 < qst3.speed_backward
    assert not x2.against_nominal_direction and x2.speed_forward > 0 > x2.speed_backward


def test_dead_time_lowers_level_and_speed_of_x2(comparison):
    x2, delayed = comparison.row("x2"), comparison.row("x2-delay")
    assert delayed.noise.dba < x2.noise.dba
    assert speed(delayed) < 0.7 * speed(x2)
    assert delayed.noise.acoustic_fundamental == pytest.approx(400.0)


def test_mirror_on_a_symmetric_motor_asymmetry_on_the_preset_and_peak_currents(comparison,
                                                                               motor):
    # Each signal reversed by its voltage mirror mirrors the motion of a symmetric motor: the
    # preset without its actuator asymmetry (contraction_force_ratio 1).
    symmetric = motor.replace(actuator=dataclasses.replace(motor.actuator,
                                                           contraction_force_ratio=1.0))
    mirrored = compare_signals(symmetric, SIGNALS, frequency=800.0, amplitude=150.0,
                               forces=False)
    for row in mirrored.rows:
        assert row.speed_backward == pytest.approx(-row.speed_forward, rel=0.02, abs=1e-5)
    # The preset's actuator is weaker in its contraction half, where x²'s backward kick starts
    # (Fig.2.12): the backward x² is the slower one.
    x2 = comparison.row("x2")
    assert 0 < -x2.speed_backward < x2.speed_forward
    limit = motor.amplifier.current_limit
    # The x² drop is slewed at the current limit; the smooth QST patterns stay below it.
    assert comparison.row("x2").peak_current == pytest.approx(limit)
    qst2 = comparison.row("qst2")
    assert qst2.peak_current == pytest.approx(motor.actuator.capacitance
                                              * qst2.signal.peak_slope(), rel=1e-6)
    assert qst2.peak_current < comparison.row("qst3").peak_current < limit


def test_table_and_dict(comparison):
    table = comparison.table()
    assert "qst3 @ 800 Hz" in table and "thesis Fig.6.13" in table
    payload = comparison.to_dict()
    assert payload["calibrated"] and len(payload["signals"]) == len(SIGNALS)
    assert [p["dba"] for p in payload["thesis_fig_6_13"]] == [p.dba for p in THESIS_FIG_6_13]


def test_figures(comparison, tmp_path):
    plot_tradeoff(comparison, tmp_path / "tradeoff.png")
    plot_signal_spectra([row.signal for row in comparison.rows], tmp_path / "fft.png")
    for name in ("tradeoff.png", "fft.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_calibration_signal_must_be_run(motor):
    with pytest.raises(ConfigError, match=r"x2@1000Hz is not among the signals run \(qst3@800Hz"):
        compare_signals(motor, ["qst3"], frequency=800.0, calibration="80dBA:x2@1kHz")


def test_unknown_signal_and_out_of_range_harmonics(motor):
    with pytest.raises(ConfigError, match="unknown signal 'square'"):
        compare_signals(motor, ["square"], forces=False)
    loud = make_signal("harmonic", frequency=800, amplitude=150, coefficients=[1.0, 0.5],
                       normalise=False, offset=0.5)
    with pytest.raises(ConfigError, match=r"outside the actuator's range -20\.\.150 V"):
        check_drive(motor.with_drive(loud))
    steep = make_signal("qst3", frequency=20e3, amplitude=150)
    with pytest.raises(ConfigError, match="above amplifier.current_limit"):
        check_drive(motor.with_drive(steep))
