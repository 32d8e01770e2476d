"""The presets re-identified with the identification tool from their shipped targets files."""

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from stickslip.config import load_preset
from stickslip.electrical import bvd_from_motor
from stickslip.identify import identify, load_targets, model

TARGETS = Path(str(resources.files("stickslip").joinpath("data", "targets")))


def test_lossless_admittance_targets_are_eq_1_10_and_the_damped_ones_the_extrema_of_y():
    motor = load_preset("SPA-tribometer")
    targets = load_targets(TARGETS / "SPA-tribometer.toml").targets
    bvd = bvd_from_motor(motor)
    f_r, f_a = model.evaluate(motor, targets[:2])
    assert f_r[0] == pytest.approx(bvd.resonance_frequency, rel=1e-12)
    assert f_a[0] == pytest.approx(bvd.antiresonance_frequency, rel=1e-12)
    # Eq.1.10: f_a = f_r·sqrt(1 + Cm/C0); Table 3.1's modelling column 731 / 770 Hz
    ratio = np.sqrt(1 + bvd.motional_capacitance / bvd.clamped_capacitance)
    assert f_a[0] / f_r[0] == pytest.approx(ratio, rel=1e-12)
    assert f_r[0] == pytest.approx(731, abs=3) and f_a[0] == pytest.approx(770, abs=3)
    # the damped |Y| peaks below f_r and dips above f_a (Rm > 0), as the measured 696/771 Hz
    peak, dip = bvd.admittance_extrema()
    assert peak < f_r[0] - 10 and dip > f_a[0] + 10


def test_spa_tribometer_preset_is_what_the_tool_identifies_from_its_targets():
    motor = load_preset("SPA-tribometer")
    fit = identify(motor, TARGETS / "SPA-tribometer.toml", workers=1, sensitivity=False)
    start = fit.problem.residuals(model.evaluate(fit.problem.start_motor(), fit.problem.targets))
    # never worse than the start, which the global stage evaluates
    assert fit.cost <= 0.5 * float(start @ start)
    assert fit.cost < 0.5  # every target within its uncertainty
    for path, fitted in fit.values.items():
        shipped = fit.start_values[path]
        assert abs(fitted - shipped) <= 2 * fit.standard_errors[path], path
    assert not fit.warnings
