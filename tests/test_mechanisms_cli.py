"""The commands on mechanism motors (rotary, gear) and the platform command; bad mechanism and
platform input is one line on stderr with exit 2 (in the style of test_hostile_inputs)."""

from __future__ import annotations

import json
import re
from importlib import resources

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stickslip.cli import main
from stickslip.config import load_preset, preset_text

PLATFORM = resources.files("stickslip") / "data" / "platforms" / "MSPA-3dof.toml"
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))


def call(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit:
        code = exit.code
    out, err = capsys.readouterr()
    return code, out, err


def one_line(capsys, argv, fragment):
    code, out, err = call(capsys, *argv)
    assert code == 2 and err.count("\n") == 1 and err.startswith("stickslip: error: "), (code,
                                                                                        err)
    assert fragment in err, err
    return err


@pytest.mark.parametrize("preset", ["MSPA-rotary", "MSPA-force"])
def test_simulate_reports_the_mechanism_coordinate(capsys, tmp_path, preset):
    figure = tmp_path / "run.png"
    code, out, err = call(capsys, "simulate", "--preset", preset, "--periods", "3", "--json",
                          "--plot", figure)
    assert code == 0, err
    report = json.loads(out)
    mechanism = load_preset(preset).mechanism
    if preset == "MSPA-rotary":
        assert report["tangential_speed"] == report["mean_speed"]
        assert report["angular_speed"] == pytest.approx(report["mean_speed"] / mechanism.radius)
    else:
        assert report["output_speed"] == pytest.approx(report["mean_speed"] / mechanism.ratio)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, _ = call(capsys, "simulate", "--preset", preset, "--periods", "3")
    assert ("angular speed" in out and "mrad/s" in out) if preset == "MSPA-rotary" else (
        "output speed" in out and "µm/s" in out)


@pytest.mark.parametrize("preset", ["MSPA-rotary", "MSPA-force"])
def test_map_runs_on_mechanism_motors(capsys, tmp_path, preset):
    out_file = tmp_path / "map.nc"
    code, _, err = call(capsys, "map", "--preset", preset, "--frequencies", "600Hz:800Hz:2",
                        "--voltages", "120V:150V:2", "--directions", "1", "--workers", "1",
                        "--quiet", "--out", out_file)
    assert code == 0, err
    assert out_file.exists()


@pytest.mark.parametrize("preset, spring", [("MSPA-rotary", ["--spring", "1000N/m"]),
                                            ("MSPA-force", [])])
def test_loadcurve_reports_the_output_side(capsys, preset, spring):
    code, out, err = call(capsys, "loadcurve", "--preset", preset, "--quiet", "--json", *spring)
    assert code == 0, err
    forward = json.loads(out)["forward"]
    mechanism = load_preset(preset).mechanism
    if preset == "MSPA-rotary":
        assert forward["blocked_torque"] == pytest.approx(forward["blocked_force"]
                                                          * mechanism.radius)
    else:
        assert forward["output_blocked_force"] == pytest.approx(
            mechanism.efficiency * mechanism.ratio * forward["blocked_force"])
        assert forward["output_no_load_speed"] == pytest.approx(forward["no_load_speed"]
                                                                / mechanism.ratio)


def test_platform_moves_towards_the_target(capsys, tmp_path):
    figure, data = tmp_path / "move.png", tmp_path / "move.nc"
    code, out, err = call(capsys, "platform", PLATFORM, "--target", "1um,10urad,-5urad",
                          "--calibration-periods", "4", "--json", "--plot", figure, "--out",
                          data)
    assert code == 0, err
    report = json.loads(out)
    assert len(report["steps"]) == 3 and report["periods"] >= max(map(abs, report["steps"]))
    step = report["calibration"]["forward_step"]
    # Within a few steps of every contact's target (the steps are counted on the calibration).
    assert abs(report["pose"][0] - 1e-6) < 3 * step
    assert 1e-6 < report["resolution"] < 5e-6
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and data.exists()
    assert f"wrote {figure}" in err


def _motor_file(tmp_path, preset, mechanism: str):
    text = preset_text(preset)
    text = text[:text.index("[mechanism]")] + mechanism
    path = tmp_path / "motor.toml"
    path.write_text(text)
    return path


@SETTINGS
@given(st.one_of(st.floats(-1e6, 0.0), st.just(0), st.sampled_from(["-3", "0", "nan", "inf"])))
def test_a_gear_ratio_not_above_zero_is_one_line(capsys, tmp_path_factory, ratio):
    tmp_path = tmp_path_factory.mktemp("gear")
    value = ratio if isinstance(ratio, str) else repr(float(ratio))
    value = {"nan": "nan", "inf": "inf"}.get(value, value)
    path = _motor_file(tmp_path, "MSPA-force", f'[mechanism]\nkind = "gear"\nratio = {value}\n'
                                                'input_mass = "0.1 kg"\n')
    one_line(capsys, ["simulate", "--config", path, "--periods", "2"], "mechanism.ratio")


@SETTINGS
@given(st.sampled_from(["", 'inertia = 0\n', 'inertia = -1e-5\n', 'inertia = "0 kg*m^2"\n',
                        'inertia = "nan"\n']))
def test_a_rotary_body_without_inertia_is_one_line(capsys, tmp_path_factory, inertia):
    tmp_path = tmp_path_factory.mktemp("rotary")
    path = _motor_file(tmp_path, "MSPA-rotary",
                       f'[mechanism]\nkind = "rotary"\nradius = "20 mm"\n{inertia}')
    err = one_line(capsys, ["simulate", "--config", path, "--periods", "2"], "inertia")
    assert "Traceback" not in err


def _platform_file(tmp_path, points):
    lines = ['name = "bad"', "[body]", 'mass = "30 g"', "inertia_x = 1.9e-5",
             "inertia_y = 1.9e-5"]
    for x, y in points:
        lines += ["[[motor]]", 'preset = "MSPA-linear"', f'x = "{x} mm"', f'y = "{y} mm"']
    path = tmp_path / "platform.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


@SETTINGS
@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-3, 3))
def test_contact_points_on_one_line_are_a_singular_map(capsys, tmp_path_factory, a, b, slope):
    """Three contact points on the line y = slope·x + b: θ about that line is not actuated."""
    tmp_path = tmp_path_factory.mktemp("line")
    points = [(x, slope * x + b) for x in (a - 20.0, a, a + 20.0)]
    one_line(capsys, ["platform", _platform_file(tmp_path, points), "--target", "1um,0,0"],
             "singular")


@SETTINGS
@given(st.floats(-50, 50), st.floats(-50, 50))
def test_two_motors_on_one_contact_are_one_line(capsys, tmp_path_factory, x, y):
    tmp_path = tmp_path_factory.mktemp("shared")
    points = [(x, y), (x, y), (x + 30.0, y - 25.0)]
    one_line(capsys, ["platform", _platform_file(tmp_path, points), "--target", "1um,0,0"],
             "share one contact")


@SETTINGS
@given(st.text(max_size=30))
def test_any_target_text_is_a_move_or_one_line(capsys, text):
    """Garbage --target text: never a traceback (only those that parse would run)."""
    if re.fullmatch(r"\s*[^,]+,[^,]+,[^,]+\s*", text):
        return  # three fields might be valid; parsing is tested by the move above
    one_line(capsys, ["platform", PLATFORM, "--target", text], "--target")


def test_the_platform_file_must_exist(capsys, tmp_path):
    one_line(capsys, ["platform", tmp_path / "none.toml", "--target", "1um,0,0"], "not found")
