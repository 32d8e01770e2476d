"""Command lines for what was Python only: power, wear, scan, capacity."""

import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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
    c, dv, f, r = MOTOR.actuator.capacitance, payload["signal"]["amplitude"], 1000.0, 0.9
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
    # an actuator weaker below mid-range (Fig.2.12's asymmetry, contraction_force_ratio r; 0.8 on
    # this preset) moves over the scan's 0-100 V by the mean stroke per volt, (1 + r)/2
    ratio = MOTOR.actuator.contraction_force_ratio
    assert payload["displacement_per_volt"] == pytest.approx(expected * (1 + ratio) / 2, rel=1e-3)


def test_scan_needs_a_frequency(capsys):
    assert main(["scan"]) == 2
    assert "--frequency is needed" in capsys.readouterr().err


def test_capacity_reproduces_the_python_function(capsys):
    from stickslip.experiments.loadcurve import load_capacity

    payload = _json(capsys, "capacity", "--loads", "0:0.5N:3", "--periods", "5")
    direct = load_capacity(MOTOR, "carrying", 1, [0.0, 0.25, 0.5], periods=5)
    assert payload["capacity"] == pytest.approx(direct["capacity"], rel=1e-12)
    assert payload["speeds"] == pytest.approx(list(direct["speeds"]), rel=1e-12)
    assert payload["speeds"][0] > payload["speeds"][1] > payload["speeds"][2]  # the load slows it


def test_gravity_capacity_force_is_the_weight_along_the_axis(capsys):
    payload = _json(capsys, "capacity", "--mode", "gravity", "--angle", "30deg", "--loads",
                    "0:20g:2", "--periods", "5")
    weight = (MOTOR.slider.mass + payload["capacity"]) * 9.80665 * math.sin(math.radians(30))
    assert payload["capacity_force"] == pytest.approx(weight, rel=1e-12)
    assert payload["unit"] == "kg"


# Values these commands' own checks must sort out; random text is the unit parser's concern
# (units.quantity), fuzzed with the parser.
quantities = st.one_of(
    st.sampled_from(["5N", "2km", "1e-15m^3/N/m", "7GPa", "1mm", "-3N", "0", "nan", "1e400",
                     "2kHz", "150V", "0.5ms", "x", "", "1e-300", "1e300 N", "3 furlong",
                     "1e-9 kHz", "1e9 Hz", "-150V", "0.001 V", "1 s"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr))


def _one_line_or_finite(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    assert code in (0, 2), (argv, code)
    if code == 2:
        assert captured.err.count("\n") == 1 and captured.err.startswith("stickslip: error:")
        return None
    payload = json.loads(captured.out)
    return payload


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(force=quantities, distance=quantities, rate=st.one_of(st.none(), quantities),
       coefficient=st.one_of(st.none(), st.floats(allow_nan=True, allow_infinity=True)),
       hardness=st.one_of(st.none(), quantities))
def test_wear_is_finite_or_a_one_line_error(capsys, force, distance, rate, coefficient,
                                            hardness):
    argv = ["wear", f"--force={force}", f"--distance={distance}", "--json"]
    if rate is not None:
        argv.append(f"--wear-rate={rate}")
    if coefficient is not None:
        argv.append(f"--wear-coefficient={coefficient!r}")
    if hardness is not None:
        argv.append(f"--hardness={hardness}")
    payload = _one_line_or_finite(argv, capsys)
    if payload is not None:
        for key in ("normal_force", "sliding_distance", "specific_wear_rate", "wear_volume"):
            assert isinstance(payload[key], float) and math.isfinite(payload[key]), key


# Drive settings within the ranges the signals accept; the extremes (a dead time 1e12 patterns
# long, a 1e-135 Hz pattern) are the signals' own bounds, tested with them.
drive_quantities = st.one_of(st.none(), st.sampled_from(
    ["2kHz", "150V", "0.5ms", "x", "", "-150V", "0.001 V", "1 s", "200V", "3 furlong", "nan"]),
    st.floats(1e-3, 1e5).map(lambda f: f"{f!r} Hz"), st.floats(-50, 200).map(lambda v: f"{v!r} V"),
    st.floats(0, 1e-2).map(lambda t: f"{t!r} s"))


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(signal=st.sampled_from([None, "x2", "sawtooth", "qst3", "sine", "cycloid", "nope"]),
       frequency=drive_quantities, voltage=drive_quantities, delay=drive_quantities)
def test_power_is_finite_or_a_one_line_error(capsys, signal, frequency, voltage, delay):
    argv = ["power", "--json"]
    for option, value in (("--signal", signal), ("--frequency", frequency),
                          ("--voltage", voltage), ("--delay", delay)):
        if value is not None:
            argv.append(f"{option}={value}")
    payload = _one_line_or_finite(argv, capsys)
    if payload is not None:
        for key in ("rms_current", "peak_current", "active_power", "reactive_power",
                    "apparent_power"):
            assert isinstance(payload[key], float) and math.isfinite(payload[key]), key
