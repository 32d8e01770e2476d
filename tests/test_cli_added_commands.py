"""Command lines for what was Python only: power, wear, scan, capacity."""

import json
import math

import pytest

from stickslip import load_preset
from stickslip.cli import main

MOTOR = load_preset("SPA35XS")


def _json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_power_of_a_sawtooth_is_its_closed_form(capsys):
    # Into C0 alone a 90/10 sawtooth draws C·ΔV·f/r during the rise and C·ΔV·f/(1 − r) during
    # the fall: I_rms = C·ΔV·f·sqrt(1/r + 1/(1 − r)), I_peak = C·ΔV·f/(1 − r); no active power.
    payload = _json(capsys, "power", "--signal", "sawtooth", "--frequency", "1kHz",
                    "--delay", "0")
    c, dv, f, r = MOTOR.actuator.capacitance, 150.0, 1000.0, 0.9
    assert payload["rms_current"] == pytest.approx(c * dv * f * math.sqrt(1 / r + 1 / (1 - r)),
                                                   rel=1e-9)
    assert payload["peak_current"] == pytest.approx(c * dv * f / (1 - r), rel=1e-9)
    assert payload["active_power"] == 0.0


def test_power_with_the_bvd_dissipates_in_rm(capsys):
    payload = _json(capsys, "power", "--bvd")
    assert payload["active_power"] > 0 and payload["apparent_power"] >= payload["active_power"]


def test_wear_is_archard(capsys):
    payload = _json(capsys, "wear", "--force", "5N", "--distance", "2km",
                    "--wear-coefficient", "1e-5", "--hardness", "5GPa")
    assert payload["specific_wear_rate"] == pytest.approx(1e-5 / 5e9)
    assert payload["wear_volume"] == pytest.approx(1e-5 / 5e9 * 5 * 2000, rel=1e-12)
    assert main(["wear", "--force", "5N", "--distance", "2km"]) == 2
    assert "give specific_wear_rate" in capsys.readouterr().err


def test_worn_depth_of_a_pin_matches_its_segment_area(capsys):
    from stickslip.tribology.wear import circular_segment_area

    payload = _json(capsys, "wear", "--force", "5N", "--distance", "2km", "--wear-rate",
                    "1e-15 m^3/N/m", "--pin-radius", "1mm", "--pin-length", "2mm")
    # The flat removes a circular segment of depth h over the pin's length: A(h)·L = V.
    area = circular_segment_area(1e-3, payload["worn_depth"])
    assert area * 2e-3 == pytest.approx(payload["wear_volume"], rel=1e-9)


def test_scan_at_low_frequency_follows_the_actuator_stuck(capsys):
    # Far below the modes the stuck moving mass moves by the free stroke per volt (Eq.1.6).
    payload = _json(capsys, "scan", "--frequency", "20Hz", "--voltage", "100V")
    assert payload["stuck"] is True
    expected = MOTOR.actuator.free_stroke / MOTOR.actuator.max_voltage
    assert payload["quasi_static_displacement_per_volt"] == pytest.approx(expected, rel=1e-9)
    assert payload["displacement_per_volt"] == pytest.approx(expected, rel=1e-3)


def test_scan_needs_a_frequency(capsys):
    assert main(["scan"]) == 2
    assert "--frequency is needed" in capsys.readouterr().err


def test_capacity_reproduces_the_python_function(capsys):
    from stickslip.experiments.loadcurve import load_capacity

    payload = _json(capsys, "capacity", "--loads", "0:0.5N:3", "--periods", "5")
    direct = load_capacity(MOTOR, "carrying", 1, [0.0, 0.25, 0.5], periods=5)
    assert payload["capacity"] == pytest.approx(direct["capacity"], rel=1e-12)
    assert payload["speeds"] == pytest.approx(list(direct["speeds"]), rel=1e-12)
    assert payload["speeds"][0] > 0 > payload["speeds"][-1]


def test_gravity_capacity_force_is_the_weight_along_the_axis(capsys):
    payload = _json(capsys, "capacity", "--mode", "gravity", "--angle", "30deg", "--loads",
                    "0:20g:2", "--periods", "5")
    weight = (MOTOR.slider.mass + payload["capacity"]) * 9.80665 * math.sin(math.radians(30))
    assert payload["capacity_force"] == pytest.approx(weight, rel=1e-12)
    assert payload["unit"] == "kg"
