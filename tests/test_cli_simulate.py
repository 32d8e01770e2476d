"""`stickslip simulate` as a user runs it: output, files, and one-line errors."""

import json

import pytest

from stickslip.cli import main

FAST = ["--periods", "4"]


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_default_run_prints_a_summary(capsys):
    code, out, err = run(capsys, "simulate", *FAST)
    assert code == 0 and err == ""
    assert out.startswith("SPA35XS: x2 at 2000 Hz")
    for label in ("step size", "mean speed", "free oscillation", "peak current"):
        assert label in out


def test_json_has_signed_speed_and_step_and_the_preset(capsys):
    code, out, _ = run(capsys, "simulate", "--json", *FAST)
    payload = json.loads(out)
    assert code == 0 and payload["preset"] == "SPA35XS" and payload["config"] is None
    assert payload["mean_speed"] > 0 and payload["step_size"] > 0
    code, out, _ = run(capsys, "simulate", "--json", "--direction", "-1", *FAST)
    backward = json.loads(out)
    assert backward["mean_speed"] < 0 and backward["step_size"] < 0
    assert backward["signal"]["direction"] == -1


def test_drive_options_with_units(capsys):
    code, out, _ = run(capsys, "simulate", "--json", "--signal", "sawtooth", "--frequency",
                       "0.5 kHz", "--voltage", "100V", "--delay", "1ms", *FAST)
    signal = json.loads(out)["signal"]
    assert code == 0
    assert signal["type"] == "sawtooth" and signal["frequency"] == 500.0
    assert signal["amplitude"] == 100.0 and signal["dead_time"] == pytest.approx(1e-3)


def test_plot_and_dataset_files_and_no_silent_overwrite(capsys, tmp_path):
    plot, data = tmp_path / "run.png", tmp_path / "run.nc"
    code, out, _ = run(capsys, "simulate", "--plot", str(plot), "--out", str(data), *FAST)
    assert code == 0 and plot.read_bytes()[:4] == b"\x89PNG" and data.stat().st_size > 0
    before = plot.read_bytes()
    code, _, err = run(capsys, "simulate", "--plot", str(plot), *FAST)
    assert code == 2 and "exists; pass --overwrite" in err and plot.read_bytes() == before
    code, _, _ = run(capsys, "simulate", "--plot", str(plot), "--overwrite", *FAST)
    assert code == 0


def test_config_file(capsys, tmp_path):
    from stickslip.config import preset_text

    config = tmp_path / "motor.toml"
    config.write_text(preset_text("SPA35XS").replace('"0.72 g"', '"1.5 g"'))
    code, out, _ = run(capsys, "simulate", "--config", str(config), "--json", *FAST)
    payload = json.loads(out)
    assert code == 0 and payload["config"] == str(config) and payload["preset"] is None


@pytest.mark.parametrize("argv, message", [
    (["--preset", "SPA99"], "unknown preset 'SPA99'; known: "),
    (["--signal", "square"], "unknown signal 'square'"),
    (["--frequency", "5kg"], "--frequency: '5kg' has the wrong dimension, expected Hz"),
    (["--voltage", "lots"], "--voltage: cannot read 'lots'"),
    (["--frequency", "20kHz", "--voltage", "150V"], "amplifier cannot follow"),
    (["--periods", "0"], "--periods must be >= 1"),
    (["--config", "/nonexistent/motor.toml"], "config file /nonexistent/motor.toml not found"),
    (["--out", "run.csv"], "--out: writes .nc/.zarr, got 'run.csv'"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, "simulate", *FAST, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("stickslip: error: ")
    assert message in err


@pytest.mark.parametrize("edit, message", [
    (('mass = { value = "0.72 g"', 'mass = { value = "-0.72 g"'), "slider.mass: must be > 0"),
    (('normal_force = { value = "5 N"', 'normal_force = { value = "0 N"'),
     "contact.normal_force: must be > 0"),
    (('stiffness = { value = "4.9e5 N/m"', 'stiffness = { value = "4.9e5 N"'),
     "actuator.stiffness: '4.9e5 N' has the wrong dimension"),
    (("[slider]", "[slidr]"), "unknown section 'slidr'"),
    (("[slider]", "[slider"), "not valid TOML"),
])
def test_bad_config_is_one_line_and_exit_2(capsys, tmp_path, edit, message):
    from stickslip.config import preset_text

    config = tmp_path / "motor.toml"
    config.write_text(preset_text("SPA35XS").replace(*edit, 1))
    code, _, err = run(capsys, "simulate", "--config", str(config), *FAST)
    assert code == 2 and err.count("\n") == 1 and message in err


def test_signal_needing_parameters_is_refused_in_one_line(capsys):
    code, _, err = run(capsys, "simulate", *FAST, "--signal", "harmonic")
    assert code == 2 and err.count("\n") == 1
    assert "signal 'harmonic': parameter 'coefficients' is required" in err
