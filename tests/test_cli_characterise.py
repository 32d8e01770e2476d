"""`stickslip loadcurve` and `stickslip frf` as a user runs them: output, files, one-line errors."""

import json

import pytest

from stickslip.cli import main

STIFF = ["--spring", "500N/m"]  # soft enough, and a shorter run than the default spring


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture(scope="module")
def loadcurve_json():
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["loadcurve", "--preset", "SPA35XS", "--json", *STIFF])
    assert code == 0
    return json.loads(out.getvalue())


def test_loadcurve_json_has_both_directions(loadcurve_json):
    payload = loadcurve_json
    assert payload["preset"] == "SPA35XS" and payload["signal"]["type"] == "x2"
    forward, backward = payload["forward"], payload["backward"]
    for curve in (forward, backward):
        assert 0.2 < curve["blocked_force"] < 2.0  # below μs·F_N = 2 N
        # the preset drive is Fig.5.6's (43.3 V fitted to its 1.4 mm/s): the no-load speed is it
        assert curve["no_load_speed"] == pytest.approx(1.4e-3, rel=0.1)
        assert curve["spring_stiffness"] == pytest.approx(500.0)
        assert len(curve["force"]) == len(curve["speed"]) == len(curve["power"]) > 10
        assert curve["max_power"] == pytest.approx(max(curve["power"]))
        assert curve["power"][0] == 0 and curve["power"][-1] == 0
    assert forward["direction"] == 1 and backward["direction"] == -1
    assert backward["signed_no_load_speed"] < 0 < forward["signed_no_load_speed"]
    assert backward["signed_blocked_force"] < 0 < forward["signed_blocked_force"]


def test_loadcurve_table_and_plot(capsys, tmp_path):
    plot = tmp_path / "load.png"
    code, out, err = run(capsys, "loadcurve", *STIFF, "--plot", str(plot))
    assert code == 0 and err == ""
    assert out.startswith("SPA35XS: x2 at 2000 Hz")
    for label in ("no-load speed", "blocked force", "max power", "forward", "backward"):
        assert label in out
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_existing_output_is_refused_before_computing(capsys, tmp_path):
    plot = tmp_path / "taken.png"
    plot.write_bytes(b"user data")
    for command in (["loadcurve", *STIFF], ["frf"]):
        code, out, err = run(capsys, *command, "--plot", str(plot))
        assert code == 2 and out == "" and "exists; pass --overwrite" in err
        assert err.count("\n") == 1 and plot.read_bytes() == b"user data"


def test_frf_reports_the_resonances_of_fig_5_7(capsys, tmp_path):
    code, out, _ = run(capsys, "frf", "--preset", "SPA35XS", "--json",
                       "--frequencies", "100Hz:10kHz:991")
    payload = json.loads(out)
    assert code == 0
    first, second = payload["modes"]
    assert first == pytest.approx(2400, rel=0.05) and second == pytest.approx(5742, rel=0.05)
    assert payload["resonances"][0] == pytest.approx(first, rel=0.01)
    assert len(payload["frequency"]) == len(payload["magnitude"]) == len(payload["phase"]) == 991
    plot = tmp_path / "frf.png"
    code, out, _ = run(capsys, "frf", "--plot", str(plot))
    assert code == 0 and "resonance peaks" in out and "stuck modes" in out
    assert plot.read_bytes()[:4] == b"\x89PNG"
    code, _, _ = run(capsys, "frf", "--plot", str(plot), "--overwrite")
    assert code == 0


@pytest.mark.parametrize("argv, message", [
    (["frf", "--frequencies", "10kHz:10Hz:5"], "STOP"),
    (["frf", "--frequencies", "10Hz:20kHz"], "START:STOP:N"),
    (["frf", "--frequencies", "10V:20kHz:5"], "wrong dimension"),
    (["loadcurve", "--spring", "3kg"], "wrong dimension"),
    (["loadcurve", "--spring=-200N/m"], "must be > 0"),
    (["loadcurve", "--periods", "1"], "--periods"),
    (["loadcurve", "--preset", "nope"], "unknown preset"),
    (["frf", "--config", "missing.toml"], "not found"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert message in err and err.count("\n") == 1


def test_frf_compares_the_lumped_model_with_modal_superposition(tmp_path, capsys):
    # Fig.5.12: the same chain as modes (stiffness-proportional damping makes it exact).
    import dataclasses

    from stickslip.config import load_preset, preset_text
    from stickslip.structure.modal_structure import lumped_modal_model

    motor = load_preset("SPA-tribometer")
    ratio = motor.actuator.damping / motor.actuator.stiffness
    chain = dataclasses.replace(motor.structure,
                                ground_damping=ratio * motor.structure.ground_stiffness)
    modes = tmp_path / "modes.json"
    lumped_modal_model(chain, motor.actuator.stiffness, motor.actuator.damping).save(modes)
    config = tmp_path / "motor.toml"
    text = preset_text("SPA-tribometer").replace(
        'ground_damping = { value = "38.5 N*s/m"',
        f'ground_damping = {{ value = "{chain.ground_damping} N*s/m"')
    config.write_text(text)
    plot = tmp_path / "frf.png"
    assert main(["frf", "--config", str(config), "--modal", str(modes), "--json",
                 "--frequencies", "100Hz:10kHz:400", "--plot", str(plot)]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["structure"] == "lumped model"
    assert payload["modal"]["structure"].startswith("modal superposition, 2 modes")
    assert payload["modal"]["magnitude"] == pytest.approx(payload["magnitude"], rel=1e-6)
    assert plot.read_bytes()[:4] == b"\x89PNG"
