"""Signal optimiser: a small NSGA-II run on SPA35XS at 800 Hz (coarse: short noise records)."""

import csv
import dataclasses
import json

import numpy as np
import pytest

from stickslip.config import load_preset
from stickslip.errors import ConfigError
from stickslip.experiments import optimise
from stickslip.experiments.optimise import (
    Settings,
    decision_bounds,
    decision_case,
    dominates,
    evaluate_signal,
    harmonic_candidate,
    optimise_signals,
    write_outputs,
)
from stickslip.motor import Motor
from stickslip.piezo import Amplifier
from stickslip.signals import QST3_COEFFICIENTS, QST3_PHASES, load_signal, make_signal

FAST = dict(frequency=800.0, periods=3, workers=1, progress=False)


@pytest.fixture(scope="module")
def motor():
    # At Fig.2.12's 150 V, the voltage of Fig.6.9-6.13; the preset's own drive is Fig.5.6's
    # near-threshold 43.3 V, where smooth 800 Hz patterns do not slip at all.
    preset = load_preset("SPA35XS")
    return preset.with_drive(dataclasses.replace(preset.drive, amplitude=150.0))


@pytest.fixture(scope="module")
def run(motor, tmp_path_factory):
    store = tmp_path_factory.mktemp("optimise") / "evaluations.jsonl"
    result = optimise_signals(motor, budget=8, population=4, seed=3, store=store,
                              calibration="80dBA:x2@800Hz", **FAST)
    return result, store


def test_small_budget_returns_a_front_of_admissible_non_dominated_signals(run):
    result, _ = run
    assert len(result.evaluations) == 8 and result.calibrated and result.unit == "dBA"
    front = result.front
    assert front and all(result.admissible(e) for e in front)
    for member in front:
        assert not any(dominates(other, member, result.objectives)
                       for other in result.evaluations if result.admissible(other))
    speeds = [abs(e.result["speed"]) for e in front]
    assert speeds == sorted(speeds, reverse=True)
    # Along a two-objective front, faster costs noise.
    levels = [e.result["dba"] for e in front]
    assert levels == sorted(levels, reverse=True)
    assert result.references["x2"].result["dba"] == pytest.approx(80.0)
    verdict = result.against("qst3")
    assert 0 <= verdict["dominating"] <= verdict["not_dominated"] <= verdict["front"] == len(front)


def test_rerun_with_the_same_seed_replays_from_the_store(run, motor, monkeypatch):
    result, store = run
    lines = store.read_text().splitlines()

    def must_not_run(settings, cases):
        raise AssertionError("a stored candidate was evaluated again")

    monkeypatch.setattr(optimise, "evaluate_cases", must_not_run)
    again = optimise_signals(motor, budget=8, population=4, seed=3, store=store,
                             calibration="80dBA:x2@800Hz", **FAST)
    assert [e.case for e in again.evaluations] == [e.case for e in result.evaluations]
    def objectives(front):
        return [(e.result["speed"], e.result["dba"]) for e in front]

    assert objectives(again.front) == objectives(result.front)
    assert store.read_text().splitlines() == lines


def test_outputs_are_reusable_signal_files_and_figures(run, motor, tmp_path):
    result, _ = run
    written = write_outputs(result, tmp_path / "out")
    folder = tmp_path / "out"
    rows = list(csv.DictReader((folder / "pareto.csv").open()))
    assert len(rows) == len(result.front) and "force" not in rows[0]
    summary = json.loads((folder / "pareto.json").read_text())
    assert summary["against_qst3"] == result.against("qst3")
    assert set(summary["references"]) == {"qst2", "qst3", "x2"}
    signal = load_signal(folder / "best_01.toml")
    assert signal.name == "harmonic" and signal.frequency == 800.0
    assert signal == result.signal(result.best()[0])
    for name in ("best_01.png", "front.png"):
        assert (folder / name).read_bytes()[:4] == b"\x89PNG"
    assert folder / "pareto.csv" in written
    with pytest.raises(ConfigError, match="exists; pass --overwrite"):
        write_outputs(result, folder)


def test_force_objective_and_dba_ceiling(motor):
    result = optimise_signals(motor, objectives=("speed", "force", "dba"), budget=4,
                              population=4, seed=5, max_dba=112.0, **FAST)
    simulated = [e for e in result.evaluations if e.simulated]
    assert simulated and all(e.result["force"] >= 0 for e in simulated)
    assert all(e.result["dba"] <= 112.0 for e in result.front)
    assert result.references["qst3"].result["force"] > 0


def test_family_contains_qst3_and_respects_the_amplifier(motor):
    # The search space holds QST-3f itself: c = (1, 1/3, 0.161), φ = (0, π, 0).
    qst3 = make_signal("qst3", frequency=800, amplitude=150)
    candidate = harmonic_candidate(QST3_COEFFICIENTS, QST3_PHASES, 0.0, 800.0, 150.0)
    t = np.linspace(0, qst3.period, 200)
    assert np.allclose(candidate.voltage(t), qst3.voltage(t), atol=1e-9)
    lower, upper = decision_bounds(3)
    x = np.array([1 / 3, 0.16138, np.pi, 0.0, 0.5])
    assert np.all((lower <= x) & (x <= upper))
    case = decision_case(x, 3)
    assert case["coefficients"][0] == 1.0 and case["phases"][:2] == [0.0, np.pi]
    assert case["dead_fraction"] == 0.5
    # An amplifier of 10 mA cannot follow QST-3f at 800 Hz (C·max|dV/dt| ≈ 0.2 A): not simulated.
    weak = Motor(**{**vars(motor), "amplifier": Amplifier(current_limit=0.01)})
    result = evaluate_signal(Settings(weak, 800.0, forces=False), candidate)
    assert result["current_excess"] > 0 and np.isnan(result["dba"])


@pytest.mark.parametrize("options, message", [
    (dict(objectives=("speed",)), "need two or three"),
    (dict(objectives=("speed", "loudness")), "unknown objective 'loudness'"),
    (dict(budget=1), "budget"),
    (dict(harmonics=1), "harmonics"),
])
def test_bad_options(motor, options, message):
    with pytest.raises(ConfigError, match=message):
        optimise_signals(motor, **{**FAST, **options})
