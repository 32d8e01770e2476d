"""`stickslip design` on a motor that drives a mechanism (issue 13): the spec's [mechanism]
in every candidate, targets and report in the mechanism's coordinate (rad/s of a rotary body,
output speed after a gear), the gear ratio as a search variable, one-line bad input."""

import csv
import math
from importlib import resources

import pytest
from hypothesis import given, settings, strategies as st

from stickslip.cli import main
from stickslip.config import load_motor
from stickslip.design import catalogue as cat
from stickslip.design.report import csv_fields, performance_rows, write_outputs, _row
from stickslip.design.search import design_motor, search, variables
from stickslip.design.spec import load_spec, spec_from_dict
from stickslip.errors import ConfigError, UnitError

ROTARY = resources.files("stickslip") / "data" / "specs" / "rotary-stage.toml"
TINY = dict(budget=16, population=8, workers=1, progress=False)
RADIUS = 0.040  # [m] the stage's contact radius (rotary-stage.toml)
SUPPLY = {"voltage": ["-20 V", "150 V"], "current_limit": "1 A"}
GEAR = {"kind": "gear", "efficiency": 0.9, "input_mass": "10 g", "payload_mass": "100 g"}


def _catalogue(spec):
    return cat.select(cat.load_catalogue(None), spec.actuators, spec.ceramic)


@pytest.fixture(scope="module")
def rotary_search():
    spec = load_spec(ROTARY)
    return search(spec, _catalogue(spec), **TINY)


def test_rotary_target_is_the_stage_angular_speed_and_the_contact_its_tangential():
    spec = load_spec(ROTARY)
    assert spec.speed.value == pytest.approx(45e-3)  # 45 mrad/s, rad/s inside
    # Fig.7.5: 1.8 mm/s at the contact, both ways: ω·r
    assert spec.at_contact().speed.value == pytest.approx(1.8e-3, rel=1e-12)
    assert spec.at_contact().backward_speed.value == pytest.approx(1.8e-3, rel=1e-12)
    assert spec.coordinate().unit == "rad" and spec.coordinate().speed_unit == "mrad/s"


def test_rotary_stage_design_reports_angular_speed_meeting_its_target(rotary_search, tmp_path):
    result = rotary_search
    spec = result.spec
    best = result.best(1)
    assert best, result.infeasibility()
    written = write_outputs(result, tmp_path, count=1, load_curves=False)
    rows = list(csv.DictReader((tmp_path / "pareto.csv").open()))
    assert set(csv_fields(spec)) >= {"forward_angular_speed", "backward_angular_speed",
                                    "blocked_torque"}
    for row in rows:  # rad/s columns: the contact's tangential speed over the radius
        assert float(row["forward_angular_speed"]) == pytest.approx(
            float(row["forward_speed"]) / RADIUS, rel=1e-12)
        assert float(row["backward_angular_speed"]) == pytest.approx(
            float(row["backward_speed"]) / RADIUS, rel=1e-12)
    first = rows[0]
    assert first["design"] == "design-01"
    for key in ("forward_angular_speed", "backward_angular_speed"):
        assert spec.speed.within(abs(float(first[key])))  # 45 mrad/s ± 20 %
    table = performance_rows(result, best[0], None)
    speeds = [row for row in table if "angular speed" in row[0]]
    assert len(speeds) == 2 and all(row[3] == "mrad/s" and row[4] for row in speeds)
    assert speeds[0][1] == pytest.approx(abs(best[0].result["forward_speed"]) / RADIUS * 1e3)
    motor = load_motor(config=tmp_path / "design-01.toml")  # the stage is in the designed motor
    assert motor.mechanism.kind == "rotary" and motor.mechanism.radius == pytest.approx(RADIUS)
    assert motor.slider.mass == pytest.approx((2.0e-5 + 4.6e-4) / RADIUS**2)  # J/r²
    assert any(p.name == "design-01.html" for p in written)
    assert "mrad/s" in (tmp_path / "design-01.html").read_text()


def _gear_spec(ratio=(2, 8), **targets):
    return spec_from_dict({
        "name": "geared", "targets": {"speed": {"value": "0.4 mm/s", "tolerance": 0.5},
                                      "frequency": "800 Hz", "normal_force": "5 N", **targets},
        "supply": SUPPLY, "budget": {"actuators": ["APA60S"]},
        "search": {"oscillating_mass": ["15 g", "25 g"], "dead_time": [3, 3],
                   "gear_ratio": list(ratio)},
        "mechanism": GEAR})


def test_gear_ratio_is_a_search_variable_and_output_speed_is_contact_speed_over_it():
    spec = _gear_spec()
    names = {name: (low, high) for name, low, high in variables(spec, tuple(
        _catalogue(spec).values()))}
    assert names["gear_ratio"] == (2.0, 8.0) and "moving_mass" not in names
    result = search(spec, _catalogue(spec), budget=8, population=8, workers=1,
                    progress=False)
    ratios = {c.case["gear_ratio"] for c in result.candidates}
    assert len(ratios) > 1 and all(2.0 <= n <= 8.0 for n in ratios)
    simulated = [c for c in result.candidates if c.simulated]
    assert simulated
    for candidate in simulated:
        n = candidate.case["gear_ratio"]
        row = _row(result, None, candidate)
        assert row["gear_ratio"] == n
        assert row["forward_output_speed"] == pytest.approx(row["forward_speed"] / n,
                                                            rel=1e-12)
        assert row["output_blocked_force"] is not None
        report = performance_rows(result, candidate, None)
        assert report[0][0] == "no-load output speed, forward" and report[0][3] == "µm/s"
        assert report[0][1] == pytest.approx(abs(row["forward_speed"]) / n * 1e6, rel=1e-12)
        # the error is the output's: |v_out|/target - 1 in the worse direction
        worse = max(abs(abs(row[f"{d}_output_speed"]) / spec.speed.value - 1)
                    for d in ("forward", "backward"))
        assert candidate.speed_error == pytest.approx(worse, rel=1e-9)
        motor = design_motor(spec, result.settings.actuators["APA60S"], candidate.case)
        assert motor.mechanism.ratio == n  # the searched ratio is the candidate's gear
        assert motor.slider.mass == pytest.approx(0.010 + 0.100 / n**2, rel=1e-12)  # m/N²


@settings(max_examples=30, deadline=None)
@given(st.floats(5.0, 200.0), st.floats(1e-3, 1e3), st.floats(0.1, 10.0))
def test_rotary_targets_reach_the_contact_as_omega_r_and_torque_over_r(radius_mm, speed, torque):
    spec = spec_from_dict({
        "targets": {"speed": f"{speed!r} mrad/s", "force": f"{torque!r} mN*m",
                    "normal_force": "5 N"}, "supply": SUPPLY,
        "mechanism": {"kind": "rotary", "inertia": "1e-5 kg*m^2", "radius": f"{radius_mm!r} mm"}})
    contact = spec.at_contact()
    r = radius_mm * 1e-3
    assert contact.speed.value == pytest.approx(speed * 1e-3 * r, rel=1e-12)  # v = ω·r
    assert contact.force.value == pytest.approx(torque * 1e-3 / r, rel=1e-12)  # F = T/r
    assert contact.at_contact() is contact  # converted once


def test_gear_force_target_is_the_output_force():
    spec = _gear_spec(force="2 N")
    # η·N·F = F_out: at the lowest ratio (2) the contact carries 2/(0.9·2) N
    assert spec.at_contact().force.value == pytest.approx(2.0 / (0.9 * 2.0), rel=1e-12)
    assert spec.at_contact(4.0).force.value == pytest.approx(2.0 / (0.9 * 4.0), rel=1e-12)


def _one_line(error):
    return "\n" not in str(error) and str(error)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.01, 100.0), st.sampled_from(["mrad/s", "rad/s", "urad/s"]),
       st.sampled_from([GEAR, {"kind": "slider", "mass": "30 g"}]))
def test_a_rotary_target_unit_on_a_linear_mechanism_is_a_unit_error(value, unit, mechanism):
    with pytest.raises(UnitError) as error:
        spec_from_dict({"targets": {"speed": f"{value:g} {unit}", "normal_force": "5 N"},
                        "supply": SUPPLY, "mechanism": {**mechanism, "ratio": 2.0}
                        if mechanism["kind"] == "gear" else mechanism})
    assert _one_line(error.value) and "targets.speed" in str(error.value)


@settings(max_examples=25, deadline=None)
@given(st.floats(0.01, 100.0), st.sampled_from(["mm/s", "m/s", "um/s"]))
def test_a_linear_target_unit_on_a_rotary_body_is_a_unit_error(value, unit):
    data = {"targets": {"speed": f"{value:g} {unit}", "normal_force": "5 N"},
            "supply": SUPPLY, "mechanism": {"kind": "rotary", "inertia": "1e-5 kg*m^2",
                                            "radius": "40 mm"}}
    with pytest.raises(UnitError) as error:
        spec_from_dict(data)
    assert _one_line(error.value) and "targets.speed" in str(error.value)


@settings(max_examples=40, deadline=None)
@given(st.floats(-10.0, 0.0), st.floats(-10.0, 10.0))
def test_a_gear_ratio_range_at_or_below_zero_is_refused(low, high):
    with pytest.raises(ConfigError) as error:
        _gear_spec(ratio=(low, high))
    assert _one_line(error.value) and "search.gear_ratio" in str(error.value)


@settings(max_examples=10, deadline=None)
@given(st.floats(0.5, 5.0))
def test_a_gear_ratio_range_without_a_gear_is_refused(low):
    for mechanism in (None, {"kind": "rotary", "inertia": "1e-5 kg*m^2", "radius": "40 mm"}):
        data = {"targets": {"speed": "1 mm/s" if mechanism is None else "10 mrad/s",
                            "normal_force": "5 N"}, "supply": SUPPLY,
                "search": {"gear_ratio": [low, 2 * low]}}
        if mechanism is not None:
            data["mechanism"] = mechanism
        with pytest.raises(ConfigError, match="search.gear_ratio: needs a"):
            spec_from_dict(data)


def test_mechanism_table_is_read_by_the_motor_files_reader():
    with pytest.raises(ConfigError, match="rotary body needs its inertia"):
        spec_from_dict({"targets": {"speed": "10 mrad/s", "normal_force": "5 N"},
                        "supply": SUPPLY, "mechanism": {"kind": "rotary", "radius": "4 cm"}})
    with pytest.raises(ConfigError, match="mechanism"):
        spec_from_dict({"targets": {"speed": "1 mm/s", "normal_force": "5 N"},
                        "supply": SUPPLY, "mechanism": {**GEAR, "ratio": 2, "gear": 1}})


def test_cli_refuses_a_bad_mechanism_spec_in_one_line(tmp_path, capsys):
    text = ROTARY.read_text().replace('"45 mrad/s"', '"1.8 mm/s"')
    (tmp_path / "spec.toml").write_text(text)
    code = main(["design", str(tmp_path / "spec.toml"), "--check"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "targets.speed" in err
    assert math.isfinite(load_spec(ROTARY).speed.value)


def test_cli_design_on_the_rotary_stage_prints_angular_speeds(tmp_path, capsys):
    code = main(["design", str(ROTARY), "--out", str(tmp_path / "out"), "--budget", "16",
                 "--population", "8", "--designs", "1", "--no-load-curves", "--workers", "1",
                 "--quiet"])
    out = capsys.readouterr().out
    assert code == 0, out
    line = next(line for line in out.splitlines() if "design-01" in line)
    assert "rotary mechanism" in line and "angular speed" in line and "mrad/s" in line
    forward = float(line.split("angular speed ")[1].split("/")[0])
    assert 45 * 0.8 <= abs(forward) <= 45 * 1.2  # Fig.7.5: 1.8 mm/s at 40 mm, ±20 %
