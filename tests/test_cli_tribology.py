"""`stickslip tribology lifetime|circuit`, in-process."""

import json

import numpy as np
import pytest

from stickslip.cli import main


def write_log(path, seed=0, drop=3e5):
    """A Fig.4.16-like log in mm/s: rise to 5e4 cycles, slow fall, drop at ``drop``."""
    cycles = np.linspace(1e3, 1e6, 600)
    rng = np.random.default_rng(seed)
    speed = np.where(cycles < 5e4, 15 + 5 * cycles / 5e4, 20 - 5 * (cycles - 5e4) / (drop - 5e4))
    speed = np.where(cycles < drop, speed, 10.0) + rng.normal(0, 0.4, cycles.size)
    rows = "\n".join(f"{c:.0f},{v:.3f},{-0.9 * v:.3f}" for c, v in zip(cycles, speed))
    path.write_text("cycles,speed_forward[mm/s],speed_backward[mm/s]\n" + rows + "\n")
    return path


def test_lifetime_json_compares_two_logs(tmp_path, capsys):
    first, second = write_log(tmp_path / "LT1.csv"), write_log(tmp_path / "LT1b.csv", 1, 4e5)
    rc = main(["tribology", "lifetime", str(first), str(second), "--json"])
    assert rc == 0
    tests = json.loads(capsys.readouterr().out)["tests"]
    assert [t["name"] for t in tests] == ["LT1", "LT1b"]
    assert tests[0]["running_in_end"] == pytest.approx(5e4, rel=0.1)
    assert tests[0]["drops"][0] == pytest.approx(3e5, rel=0.1)
    assert tests[1]["drops"][0] == pytest.approx(4e5, rel=0.1)
    assert tests[0]["failure"] is None
    assert tests[0]["stable_band"][0] < tests[0]["stable_level"] < tests[0]["stable_band"][1]


def test_lifetime_table_and_plot_never_overwrite(tmp_path, capsys):
    log, figure = write_log(tmp_path / "LT1.csv"), tmp_path / "lt1.png"
    assert main(["tribology", "lifetime", str(log), "--plot", str(figure), "--log-x"]) == 0
    out = capsys.readouterr().out
    assert "running-in end" in out and "LT1" in out and figure.exists()
    assert main(["tribology", "lifetime", str(log), "--plot", str(figure)]) == 2
    err = capsys.readouterr().err
    assert "exists; pass --overwrite" in err and err.count("\n") == 1
    assert main(["tribology", "lifetime", str(log), "--plot", str(figure), "--overwrite"]) == 0


@pytest.mark.parametrize(
    "content, message",
    [
        (None, "no such file"),
        ("speed\n1\n", "no 'cycles' column"),
        ("cycles,speed\n0,1\n5,1\n3,1\n", "bad.csv:4: column 'cycles' must be strictly increasing"),
    ],
)
def test_lifetime_bad_log_is_one_line_exit_2(tmp_path, capsys, content, message):
    path = tmp_path / "bad.csv"
    if content is not None:
        path.write_text(content)
    assert main(["tribology", "lifetime", str(path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.startswith("stickslip: error: ") and err.count("\n") == 1


def test_circuit_by_name_prints_markdown(capsys):
    assert main(["tribology", "circuit", "ST1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("### ST1") and "| T0→T1 | 0–500 | 0.2–0.3 |" in out


def test_circuit_html_and_plot(tmp_path, capsys):
    page, figure = tmp_path / "lt1.html", tmp_path / "lt1.png"
    rc = main(
        ["tribology", "circuit", "LT1", "--html", str(page), "--plot", str(figure), "--log-x"]
    )
    assert rc == 0
    assert "<table" in page.read_text() and figure.read_bytes()[:4] == b"\x89PNG"
    assert f"wrote {page}" in capsys.readouterr().out
    assert main(["tribology", "circuit", "LT1", "--html", str(page)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    rc = main(["tribology", "circuit", "LT1", "--html", str(page), "--overwrite", "--markdown"])
    assert rc == 0 and capsys.readouterr().out.startswith("### LT1")


def test_circuit_bad_file_reports_its_line(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(
        'id = "B"\npin = "glass"\npad = "ti"\n\n[[stages]]\nlabel = "T0→T1"\n'
        'cycles = [0, 10]\naccommodation = ["S3M3", "S7M3"]\n'
    )
    assert main(["tribology", "circuit", str(path)]) == 2
    err = capsys.readouterr().err
    assert (
        err
        == f"stickslip: error: {path}:8: stage 1 (T0→T1): unknown accommodation site 'S7' (known: S0–S5)\n"
    )


def test_circuit_unknown_name(capsys):
    assert main(["tribology", "circuit", "ST9"]) == 2
    err = capsys.readouterr().err
    assert "unknown circuit 'ST9'" in err and "ST1" in err and err.count("\n") == 1
