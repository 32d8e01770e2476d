"""`stickslip design` as a user runs it: refusal in one line (exit 2), --explain, --check, a
tiny search writing loadable motor files, no overwriting."""

import json
from importlib import resources
from pathlib import Path

import pytest

from stickslip.cli import main
from stickslip.config import load_motor

SPECS = resources.files("stickslip") / "data" / "specs"
TRIBOMETER = str(SPECS / "tribometer.toml")
STRONG = """[targets]
speed = "5 mm/s"
force = "2 N"
[supply]
voltage = "150 V"
current_limit = "1 A"
"""
WEAK = (Path(__file__).parent / "data" / "weak-catalogue.toml").read_text()


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.fixture
def strong(tmp_path):
    (tmp_path / "spec.toml").write_text(STRONG)
    (tmp_path / "weak.toml").write_text(WEAK)
    return tmp_path


def test_inconsistent_spec_is_refused_in_one_line_naming_the_milestone(strong, capsys):
    code, out, err = run(capsys, "design", strong / "spec.toml", "--out", strong / "out",
                         "--catalogue", strong / "weak.toml")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "milestone 'force'" in err
    assert not (strong / "out").exists()  # refused before any simulation or output


def test_explain_prints_the_full_diagnosis(strong, capsys):
    code, out, err = run(capsys, "design", strong / "spec.toml", "--check", "--explain",
                         "--catalogue", strong / "weak.toml")
    assert code == 2 and "milestone 'force'" in err
    assert "APA-weak" in out and "FAIL force" in out and "threshold" in out


def test_check_json(capsys):
    code, out, _ = run(capsys, "design", TRIBOMETER, "--check", "--json")
    payload = json.loads(out)
    assert code == 0 and payload["consistent"] and "APA60S" in payload["viable"]
    assert {m["milestone"] for m in payload["milestones"]["APA60S"]} >= {"speed", "force",
                                                                        "supply", "contact"}


def test_missing_out_and_bad_spec(tmp_path, capsys):
    code, _, err = run(capsys, "design", TRIBOMETER)
    assert code == 2 and "--out" in err
    bad = tmp_path / "bad.toml"
    bad.write_text('[targets]\nspeed = "fast"\n[supply]\nvoltage = "150 V"\n'
                   'current_limit = "1 A"\n')
    code, _, err = run(capsys, "design", bad, "--check")
    assert code == 2 and "targets.speed" in err and err.count("\n") == 1


def test_design_writes_loadable_motors_and_keeps_existing_files(tmp_path, capsys):
    out = tmp_path / "out"
    args = ["design", TRIBOMETER, "--out", out, "--budget", 16, "--population", 8,
            "--workers", 1, "--designs", 1, "--no-load-curves"]
    code, stdout, err = run(capsys, *args)
    assert code == 0, err
    assert "design-01" in stdout
    motor = load_motor(config=out / "design-01.toml")
    assert motor.structure.ground_stiffness == 3.7e6
    assert (out / "search.jsonl").exists() and (out / "design-01.html").exists()
    code, _, err = run(capsys, *args)
    assert code == 2 and "exists" in err and err.count("\n") == 1
    code, _, err = run(capsys, *args, "--overwrite")
    assert code == 0, err


def test_force_out_of_simulated_reach_exits_2_naming_the_force(tmp_path, capsys):
    """The tribometer spec asking 2 N: the μ·F_N milestone (2.5 N at 5 N) passes, the load
    curves of the candidates that meet the speed do not reach it."""
    text = Path(TRIBOMETER).read_text().replace(
        'force = { value = "0.3 N", mode = "blocked" }', 'force = "2 N"')
    assert 'force = "2 N"' in text
    (tmp_path / "strong.toml").write_text(text)
    code, out, err = run(capsys, "design", tmp_path / "strong.toml", "--out", tmp_path / "out",
                         "--budget", "16", "--population", "8", "--quiet")
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    assert "no feasible design" in err and "target 'force'" in err and "1.8 N asked" in err
    assert not (tmp_path / "out" / "design-01.toml").exists()
