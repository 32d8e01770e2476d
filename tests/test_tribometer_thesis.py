"""The SPA-tribometer agrees with the thesis: notch mode 361 Hz (Table 5.4) from the shipped
geometry on a converged mesh; Table 3.1's BVD and Fig.3.8's 20 mm/s from one actuator set, the
set that a least-squares fit to the targets file gives back."""

import tomllib
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from stickslip.config import load_preset, motor_from_dict, preset_text
from stickslip.electrical import bvd_from_motor, force_factor
from stickslip.errors import ConfigError, UnitError
from stickslip.fem.geometries import load_geometry
from stickslip.simulate import simulate
from stickslip.units import quantity
from stickslip.validation.tribometer import notch_bending_frequency

NOTCH = 361.0  # Hz, Table 5.4


def targets():
    text = (resources.files("stickslip.data") / "targets" / "SPA-tribometer.toml").read_text()
    return tomllib.loads(text)


# ---------------------------------------------------------------- Table 5.4: notch bending
def test_notch_mode_is_table_5_4():
    assert notch_bending_frequency(1) == pytest.approx(NOTCH, rel=0.05)


@pytest.mark.slow
def test_notch_mode_holds_on_a_converged_mesh():
    """Refinement 2 (20 k nodes, cells halved everywhere) moves the mode by 1.5 %: the default mesh
    is converged to well within Table 5.4's ±5 %, and so is the finer one."""
    coarse, fine = notch_bending_frequency(1), notch_bending_frequency(2)
    assert fine == pytest.approx(NOTCH, rel=0.05)
    assert 0 < coarse - fine < 0.02 * fine  # a finer mesh softens it, monotonically


@settings(max_examples=25, deadline=None)
@given(st.floats(max_value=0.0, allow_nan=False, allow_infinity=False))
def test_a_non_positive_preload_mass_is_refused(grams):
    with pytest.raises(ConfigError, match="preload_mass"):
        load_geometry("tribometer", {"preload_mass": f"{grams} g"})


@settings(max_examples=10, deadline=None)
@given(st.sampled_from(["0.8 N", "0.8 m", "heavy", "0.8 g/s"]))
def test_a_preload_mass_in_a_wrong_unit_is_refused(text):
    with pytest.raises((ConfigError, UnitError), match="preload_mass"):
        load_geometry("tribometer", {"preload_mass": text})


# ---------------------------------------------------------------- Table 3.1 and Fig.3.8
def test_table_3_1_through_the_analogy():
    bvd = bvd_from_motor(load_preset("SPA-tribometer"))
    assert bvd.clamped_capacitance == pytest.approx(1.20e-6)
    assert bvd.motional_capacitance == pytest.approx(0.13e-6, abs=0.005e-6)  # two digits
    assert bvd.motional_inductance == pytest.approx(0.36, abs=0.005)
    assert bvd.resonance_frequency == pytest.approx(731.0, rel=0.005)
    assert bvd.antiresonance_frequency == pytest.approx(770.0, rel=0.005)
    # With the preset's damping the |Y| extrema move towards the measured column (696, 771 Hz).
    peak, dip = bvd.admittance_extrema()
    assert 696.0 <= peak < bvd.resonance_frequency and bvd.antiresonance_frequency < dip
    assert dip == pytest.approx(771.0, rel=0.05)


def test_fig_3_8_speed_from_the_same_set():
    speed = simulate(load_preset("SPA-tribometer")).metrics()["mean_speed"]
    assert speed == pytest.approx(20e-3, rel=0.10)


def test_the_former_stroke_cannot_give_table_3_1_whatever_the_mass():
    """80 µm made N = 0.96 N/V. Cm ∝ N² and hardly depends on the mass (exactly N²/k on a rigid
    casing), so f_a/f_r = √(1 + Cm/C0) stays near 1.13 for any oscillating mass, where Table 3.1
    has 770/731 = 1.053: the force factor, not the mass, was off."""
    assert force_factor(1.8e6, 80e-6, 150.0) == pytest.approx(0.96)
    for grams in (12, 20, 30):
        data = tomllib.loads(preset_text("SPA-tribometer"))
        data["actuator"]["free_stroke"]["value"] = "80 um"
        data["structure"]["oscillating_mass"]["value"] = f"{grams} g"
        bvd = bvd_from_motor(motor_from_dict(data))
        assert bvd.antiresonance_frequency / bvd.resonance_frequency > 1.10


def test_a_fit_to_the_targets_gives_back_the_preset():
    """Least squares on the targets file's Table 3.1 frequencies over its free parameters, from a
    start 40 % heavier and with a 1.5 times smaller stroke, returns the preset's oscillating
    mass and stroke (within 0.5 %)."""
    spec = targets()
    assert spec["motor"] == "SPA-tribometer"
    wanted = {t["kind"]: (quantity(t["value"], "Hz"), quantity(t["uncertainty"], "Hz"))
              for t in spec["target"] if t["kind"] in ("resonance_admittance", "antiresonance")}
    units = {"structure.oscillating_mass": "kg", "actuator.free_stroke": "m"}
    free = [(f["path"], quantity(f["lower"], units[f["path"]]),
             quantity(f["upper"], units[f["path"]])) for f in spec["free"]]
    base = tomllib.loads(preset_text("SPA-tribometer"))

    def motor(values):
        data = tomllib.loads(preset_text("SPA-tribometer"))
        for (path, _, _), value in zip(free, values):
            table, key = path.split(".")
            data[table][key]["value"] = f"{value:.12g} {units[path]}"
        return motor_from_dict(data)

    def residuals(log_values):
        bvd = bvd_from_motor(motor(np.exp(log_values)))
        model = {"resonance_admittance": bvd.resonance_frequency,
                 "antiresonance": bvd.antiresonance_frequency}
        return [(model[k] - value) / sigma for k, (value, sigma) in wanted.items()]

    preset = [quantity(base["structure"]["oscillating_mass"]["value"], "kg"),
              quantity(base["actuator"]["free_stroke"]["value"], "m")]
    start = np.log(np.array(preset) * [1.4, 1 / 1.5])
    fit = least_squares(residuals, start, bounds=(np.log([lo for _, lo, _ in free]),
                                                  np.log([hi for _, _, hi in free])))
    assert np.abs(fit.fun).max() < 0.1  # 0.3 Hz
    assert np.exp(fit.x) == pytest.approx(preset, rel=5e-3)
    # Fig.3.8's speed target is then a prediction of the fitted set (test above).
    speed = next(t for t in spec["target"] if t["kind"] == "speed")
    assert quantity(speed["value"], "m/s") == pytest.approx(20e-3)
