"""`stickslip noise` and `stickslip signals` as a user runs them: JSON, files, one-line errors."""

import json
import re

import pytest

from stickslip.cli import main
from stickslip.config import preset_text

FAST = ["--preset", "SPA35XS", "--frequency", "800Hz", "--periods", "3"]


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_noise_json_per_signal_calibrated(capsys, tmp_path):
    plot = tmp_path / "noise.png"
    code, out, err = run(capsys, "noise", *FAST, "--signal", "x2", "qst2,qst3", "--calibrate",
                         "80dBA:x2@800Hz", "--json", "--plot", str(plot))
    assert code == 0, err
    payload = json.loads(out)
    assert [p["signal"]["type"] for p in payload] == ["x2", "qst2", "qst3"]
    assert all(p["calibrated"] and p["unit"] == "dBA" for p in payload)
    assert payload[0]["dba"] == pytest.approx(80.0)
    assert payload[1]["dba"] < payload[2]["dba"] < payload[0]["dba"]
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_noise_of_the_preset_drive_is_relative_without_calibration(capsys):
    code, out, _ = run(capsys, "noise", "--preset", "SPA35XS", "--periods", "3", "--json")
    payload = json.loads(out)
    assert code == 0 and payload["calibrated"] is False
    assert payload["unit"] == "dBA re arbitrary" and payload["signal"]["type"] == "x2"
    # The preset's x² at 2 kHz with 0.5 ms of dead time repeats every 1 ms.
    assert payload["acoustic_fundamental"] == pytest.approx(1000.0)


def test_noise_text_delay_distance_and_paths(capsys):
    code, out, _ = run(capsys, "noise", *FAST, "--signal", "x2", "--delay", "1.25ms",
                       "--distance", "60cm", "--friction-path", "--calibrate", "80dBA:x2@800Hz")
    assert code == 0
    assert "60 cm" in out and "calibrated by 80dBA@0.3m:x2@800Hz" in out
    assert "fundamental 400 Hz" in out and "solid" in out and "friction" in out


def test_noise_with_a_housing_frf(capsys, tmp_path):
    frf = tmp_path / "housing.csv"
    frf.write_text("frequency,magnitude[dB]\n100,-20\n1000,0\n10000,20\n")
    code, out, _ = run(capsys, "noise", *FAST, "--signal", "qst2", "--housing", str(frf),
                       "--json")
    assert code == 0 and json.loads(out)["housing"] == "measured"


def test_noise_on_a_shipped_housing_by_name(capsys):
    # Fig.6.13 on the bench it was heard on, without a path into the installed package
    code, out, _ = run(capsys, "noise", "--preset", "SPA-noise", "--signal", "x2,qst2",
                       "--frequency", "800Hz", "--calibrate", "80dBA:x2@800Hz", "--housing",
                       "SPA-noise-bench", "--json")
    rows = json.loads(out)
    assert code == 0 and {row["housing"] for row in rows} == {"radiating"}
    levels = {row["signal"]["type"]: row["dba"] for row in rows}
    assert levels["x2"] == pytest.approx(80.0) and abs(levels["qst2"] - 61.0) <= 4.0
    code, _, err = run(capsys, "noise", *FAST, "--housing", "SPA-noise-benchh")
    assert code == 2 and err.count("\n") == 1 and "SPA-noise, SPA-noise-bench" in err


def test_signals_compare_json(capsys, tmp_path):
    tradeoff, fft = tmp_path / "tradeoff.png", tmp_path / "fft.png"
    code, out, err = run(capsys, "signals", "compare", "--preset", "SPA35XS", "--frequency",
                         "800Hz", "--signal", "x2,qst3", "--calibrate", "80dBA:x2@800Hz",
                         "--no-forces", "--json", "--plot", str(tradeoff), "--fft-plot", str(fft))
    assert code == 0, err
    payload = json.loads(out)
    assert payload["calibrated"] and [s["signal"]["type"] for s in payload["signals"]] == [
        "x2", "qst3"]
    assert payload["signals"][1]["dba"] < payload["signals"][0]["dba"] == pytest.approx(80.0)
    assert tradeoff.read_bytes()[:4] == b"\x89PNG" and fft.read_bytes()[:4] == b"\x89PNG"


def test_signals_optimise_writes_its_folder_and_resumes(capsys, tmp_path):
    # SPA35XS at Fig.6.9's 150 V: at its own near-threshold drive (Fig.5.6's 43.3 V) a budget of
    # four finds no signal that moves forward, and the front (best_01.toml) is empty.
    config = tmp_path / "spa35xs-150V.toml"
    config.write_text(re.sub(r"^amplitude = .*$", 'amplitude = { value = "150 V", source = '
                             '"Fig.6.9" }', preset_text("SPA35XS"), flags=re.M))
    out_dir = tmp_path / "search"
    argv = ["signals", "optimise", "--config", str(config), "--frequency", "800Hz", "--objectives",
            "speed,dba", "--budget", "4", "--population", "4", "--seed", "2", "--periods", "2",
            "--workers", "1", "--out", str(out_dir)]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    assert "against QST-3f on (speed, dBA)" in out
    for name in ("pareto.csv", "pareto.json", "front.png", "best_01.toml", "evaluations.jsonl"):
        assert (out_dir / name).exists()
    code, _, err = run(capsys, *argv)
    assert code == 2 and "pass --overwrite" in err
    code, out, _ = run(capsys, *argv, "--overwrite", "--json")
    assert code == 0 and json.loads(out)["evaluations"] == 4


@pytest.mark.parametrize("argv, message", [
    (["noise", *FAST, "--signal", "square"], "unknown signal 'square'"),
    (["noise", *FAST, "--calibrate", "80:x2@1kHz"], "calibration: cannot read"),
    (["noise", *FAST, "--distance=0m"], "--distance: must be > 0"),
    (["signals", "compare", *FAST[:4], "--signal", "qst3", "--calibrate", "80dBA:x2@1kHz"],
     "x2@1000Hz is not among the signals run"),
    (["signals", "optimise", "--preset", "SPA35XS", "--objectives", "speed,loudness", "--out",
      "x"], "unknown objective 'loudness'"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("stickslip: error: ") and message in err and err.count("\n") == 1


def test_harmonic_amplitudes_beyond_the_amplifier_range(capsys, tmp_path):
    loud = tmp_path / "loud.toml"
    loud.write_text('type = "harmonic"\nfrequency = 800.0\namplitude = 150.0\n'
                    "coefficients = [1.0, 0.5]\nnormalise = false\noffset = 0.5\n")
    code, _, err = run(capsys, "noise", "--preset", "SPA35XS", "--signal", str(loud))
    assert code == 2 and "outside the actuator's range -20..150 V" in err


@pytest.mark.parametrize("text, message", [
    ("frequency,magnitude\n100,1\n90,2\n", "housing.csv:3: frequency 90 Hz is not above"),
    ("frequency,level\n100,1\n200,2\n", "missing column 'magnitude'"),
])
def test_bad_housing_files(capsys, tmp_path, text, message):
    housing = tmp_path / "housing.csv"
    housing.write_text(text)
    code, _, err = run(capsys, "noise", *FAST, "--housing", str(housing))
    assert code == 2 and message in err and err.count("\n") == 1
