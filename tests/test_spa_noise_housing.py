"""The evidence behind SPA-noise's two radiating structures (scripts/fit_housing.py,
docs/noise.md): what the housing identified on Fig.6.5 and Fig.6.10 meets, what the Fig.6.12
bench's radiator identified on Fig.6.13 meets, and why they cannot be one structure.

The force into the mounting is simulated once per drive (the SPA-noise preset, 150 V); every
housing filters the same lines, so the claims are about housings, not about runs."""

import numpy as np
import pytest

from stickslip.config import load_preset
from stickslip.housing import RadiatingHousing, largest_level_difference, preset_housing
from stickslip.validation.presets_chapter6 import (FIG_6_5_DIFFERENCE, FIG_6_10_DIFFERENCE,
                                                   FIG_6_10_SPREAD, force_lines,
                                                   housing_numbers)


@pytest.fixture(scope="module")
def lines():
    return force_lines(load_preset("SPA-noise"), report=lambda text: None)


def test_the_amplifier_limits_the_fig_6_10_sweep(lines):
    # 0.38 A into 0.3 µF: QST-2f up to 1865 Hz, x² up to 840 Hz
    assert ("qst2", 1250.0) in lines and ("qst2", 2000.0) not in lines
    assert ("x2-delay", 100.0) in lines


def test_the_identified_housing_meets_fig_6_10s_flat_delay_level(lines):
    numbers = housing_numbers(lines, preset_housing("SPA-noise"))
    rigid = housing_numbers(lines, RadiatingHousing(0.05, 0.02))
    assert numbers["spread"] <= FIG_6_10_SPREAD < rigid["spread"]  # 5.1 against 9.2 dB
    # it moves Fig.6.5's path difference 9.3 dB towards the thesis (-5.3 -> 4.0 dB of 10)
    assert rigid["fig6.5"] < numbers["fig6.5"] < FIG_6_5_DIFFERENCE
    assert numbers["fig6.10"] > 0  # x²+delay above QST-2f over the sweep (12 dB in Fig.6.10)


def test_no_housing_reaches_fig_6_5s_ten_decibels(lines):
    # Σg²a²/Σg²b² <= max (a/b)²: the friction path is within 8.1 dB of the solid one on every
    # line of the drive's harmonics (the bins between them hold what is left of the run's
    # transient, 100 dB below the 800 Hz line)
    frequencies, forces = lines["x2", 800.0]
    harmonics = np.isclose(np.mod(frequencies, 800.0), 0.0)
    assert largest_level_difference(forces["solid"][harmonics],
                                    forces["friction"][harmonics]) < FIG_6_5_DIFFERENCE


def test_the_bench_meets_fig_6_13_and_is_not_the_housing_of_fig_6_10(lines):
    # data/housing-SPA-noise-bench.toml: a quadrupole mode at 7.2 kHz (x²'s ninth line) with
    # Q 50 brings QST-2f and QST-3f within 4 dB of 61 / 64 dBA (x² calibrated to 80 dBA) ...
    bench = preset_housing("SPA-noise-bench")
    assert [(round(m.frequency, -2), m.order) for m in bench.modes] == [(7200.0, 2)]
    numbers = housing_numbers(lines, bench)
    assert abs(numbers["qst2"] - 61.0) <= 4 and abs(numbers["qst3"] - 64.0) <= 4
    # ... and, as the housing of Fig.6.10, would make x²+delay 30 dB louder than QST-2f (12),
    # not constant over the sweep, and the friction path louder than the solid one (Fig.6.5:
    # 10 dB quieter): one structure cannot be both set-ups, the thesis measured on two
    assert numbers["fig6.10"] > FIG_6_10_DIFFERENCE + 10
    assert numbers["spread"] > 2 * FIG_6_10_SPREAD
    assert numbers["fig6.5"] < 0
    # the quadrupole leaves QST's 800 and 1600 Hz lines at the rigid body's gain (within 2 dB,
    # 7 dB at 2.4 kHz) and radiates 60 dB more than it at the light 7.2 kHz mode, where x²'s
    # drop puts its lines
    rigid = RadiatingHousing(bench.mass, bench.radius)
    low = np.array([800.0, 1600.0])
    assert np.all(bench.gain(low) < rigid.gain(low) * 10 ** (2 / 20))
    assert bench.gain(np.array([2400.0]))[0] < rigid.gain(np.array([2400.0]))[0] * 10 ** (7 / 20)
    assert bench.gain(np.array([7201.0]))[0] > 1000 * rigid.gain(np.array([7201.0]))[0]


def test_the_identified_housing_leaves_qst_as_loud_as_x2_at_800_hz(lines):
    numbers = housing_numbers(lines, preset_housing("SPA-noise"))
    assert numbers["qst2"] > 80.0 and numbers["qst3"] > 80.0  # Fig.6.13: 61 and 64 dBA
    # in the force into the mount QST-2f's 800 Hz line is above x²'s
    f, x2 = lines["x2", 800.0]
    _, qst2 = lines["qst2", 800.0]
    line = np.argmin(abs(f - 800.0))
    assert qst2["solid"][line] > x2["solid"][line]


def test_the_casing_as_radiating_body_quiets_qst_but_not_to_fig_6_13():
    from stickslip.validation.presets_chapter6 import source_levels

    levels = source_levels(load_preset("SPA-noise"))
    mount, casing = levels["mount"], levels["casing"]
    # m_c·a_c is not isolated by the mount: x²'s lines above the 1.1 kHz mount mode count
    assert casing["qst2"] < mount["qst2"] - 10.0 and casing["qst3"] < mount["qst3"] - 2.0
    # still louder than Fig.6.13 (61 / 64 dBA ± 4), QST-3f most of all
    assert casing["qst2"] > 65.0 and casing["qst3"] > 68.0 + 5.0


def test_qst_3f_third_line_meets_the_stuck_actuation_mode():
    import math

    from stickslip.compile import linear_part, stuck_system

    motor = load_preset("SPA-noise")
    s, a = motor.structure, motor.actuator
    # closed form: oscillating + moving mass (stuck) against the free casing on the actuator
    stuck = s.oscillating_mass + motor.slider.mass
    reduced = stuck * s.casing_mass / (stuck + s.casing_mass)
    closed = math.sqrt(a.stiffness / reduced) / (2 * math.pi)  # 2.53 kHz
    poles = np.linalg.eigvals(stuck_system(motor, linear_part(motor)))
    modes = np.abs(poles.imag[poles.imag > 0]) / (2 * math.pi)
    actuation = modes[np.argmin(abs(modes - closed))]
    assert abs(actuation / closed - 1) < 0.1  # the soft mount shifts it a little
    assert abs(3 * 800.0 / actuation - 1) < 0.1  # QST-3f's 2.4 kHz line
