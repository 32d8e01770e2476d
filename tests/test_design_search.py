"""Design search: a tiny NSGA-II run on the tribometer spec (§3.1.1) and a noise-priority spec;
the search's evaluation agrees with the simulator on the written motor files."""

import csv
import json
import math
from importlib import resources

import pytest

from stickslip.config import load_motor
from stickslip.design.catalogue import load_catalogue, select
from stickslip.design.milestones import check_consistency
from stickslip.design.report import write_outputs
from stickslip.design.search import Settings, design_motor, evaluate_case, search
from stickslip.design.spec import load_spec
from stickslip.errors import OutputExistsError
from stickslip.simulate import simulate

SPECS = resources.files("stickslip") / "data" / "specs"
TINY = dict(budget=16, population=8, workers=1, progress=False)


def viable(spec):
    catalogue = select(load_catalogue(), spec.actuators, spec.ceramic)
    return {n: catalogue[n] for n in check_consistency(spec, catalogue).viable}


@pytest.fixture(scope="module")
def tribometer(tmp_path_factory):
    spec = load_spec(SPECS / "tribometer.toml")
    store = tmp_path_factory.mktemp("design") / "search.jsonl"
    return spec, search(spec, viable(spec), store=store, **TINY), store


def test_tribometer_search_proposes_a_5x5x20_design_near_the_target(tribometer):
    spec, result, _ = tribometer
    front = result.front
    assert front, "no admissible design"
    best = front[0]
    actuator = result.settings.actuators[best.case["actuator"]]
    assert actuator.ceramic == pytest.approx((5e-3, 5e-3, 20e-3))  # APA60S class (§3.1.1.1)
    assert best.speed_error <= spec.speed.tolerance
    assert 0.8e3 <= best.case["frequency"] <= 1.2e3  # the imposed ≈ 1 kHz
    lo, hi = spec.oscillating_mass
    assert lo <= best.case["oscillating_mass"] <= hi


@pytest.mark.parametrize("oscillating, moving, thesis", [(10e-3, 40e-3, 15e-3),
                                                          (12e-3, 36e-3, 20e-3)])
def test_thesis_designs_search_agrees_with_simulator(oscillating, moving, thesis):
    """Fig.3.3 (10/40 g, ≈ 15 mm/s) and Fig.3.8 (12/36 g, 20 mm/s) at 1 kHz + 3 ms, 5 N: the
    search's evaluation and `simulate` on the same motor agree within 10 %, and both are within
    15 % of the thesis' lumped sizing."""
    spec = load_spec(SPECS / "tribometer.toml")
    catalogue = load_catalogue()
    case = {"actuator": "APA60S", "oscillating_mass": oscillating, "moving_mass": moving,
            "normal_force": 5.0, "signal": "x2", "frequency": 1000.0, "dead_fraction": 3.0}
    result = evaluate_case(Settings(spec, tuple(catalogue.values())), case)
    simulated = simulate(design_motor(spec, catalogue["APA60S"], case),
                         periods=30).metrics()["mean_speed"]
    assert result["forward_speed"] == pytest.approx(simulated, rel=0.10)
    assert -result["backward_speed"] == pytest.approx(simulated, rel=0.10)
    assert simulated == pytest.approx(thesis, rel=0.15)


def test_screened_out_candidates_are_not_simulated():
    spec = load_spec(SPECS / "tribometer.toml")
    catalogue = load_catalogue()
    # 8 g on the APA120S in series with 3.7e6 N/m: slip resonance ≈ 1.1 kHz < 3 × ... (x2: 1x)
    case = {"actuator": "APA120S", "oscillating_mass": 20e-3, "moving_mass": 40e-3,
            "normal_force": 5.0, "signal": "x2", "frequency": 1200.0, "dead_fraction": 3.0}
    result = evaluate_case(Settings(spec, tuple(catalogue.values())), case)
    assert result["violation_frequency"] > 0 and result["simulated"] == 0.0
    assert math.isnan(result["forward_speed"])


def test_search_resumes_from_its_store(tribometer):
    spec, result, store = tribometer
    lines = store.read_text().splitlines()
    again = search(spec, viable(spec), store=store, **TINY)
    assert store.read_text().splitlines() == lines  # nothing recomputed
    assert [c.case for c in again.candidates] == [c.case for c in result.candidates]
    assert [c.result["forward_speed"] for c in again.candidates if c.simulated] == [
        c.result["forward_speed"] for c in result.candidates if c.simulated]


def test_outputs_are_loadable_motor_files_and_refuse_to_overwrite(tribometer, tmp_path):
    spec, result, _ = tribometer
    written = write_outputs(result, tmp_path, count=1, load_curves=False)
    names = {p.name for p in written}
    assert {"pareto.csv", "pareto.json", "design-01.toml", "design-01.html"} <= names
    motor = load_motor(config=tmp_path / "design-01.toml")
    best = result.best(1)[0]
    speed = simulate(motor, periods=30).metrics()["mean_speed"]
    assert speed == pytest.approx(best.result["forward_speed"], rel=0.10)
    rows = list(csv.DictReader((tmp_path / "pareto.csv").open()))
    assert rows[0]["design"] == "design-01" and len(rows) == len(result.front)
    assert json.loads((tmp_path / "pareto.json").read_text())["evaluated"] == 16
    page = (tmp_path / "design-01.html").read_text()
    assert "Fig.7.1" in page and "milestone" in page
    with pytest.raises(OutputExistsError, match="pareto.csv exists"):
        write_outputs(result, tmp_path, count=1, load_curves=False)


def test_noise_priority_selects_qst3_on_a_stiff_actuator():
    spec = load_spec(SPECS / "quiet.toml")
    actuators = viable(spec)
    assert "APA30uXS" not in actuators  # too soft for QST-3f's third harmonic (§7.2)
    result = search(spec, actuators, seed=2, **TINY)
    best = result.best(1)
    assert best, "no admissible quiet design"
    assert best[0].case["signal"] == "qst3"
    assert result.objectives[-1] == "dba"
    assert best[0].result["dba"] == min(c.result["dba"] for c in result.front)


def test_hybrid_check_on_the_modal_twin_reproduces_the_lumped_speeds(tribometer, tmp_path):
    """Step IV of Fig.7.1: the modes of the design's own lumped chain (an independent modal
    route through the same physics) give the speeds of the lumped chain: exactly with
    stiffness-proportional damping (the modal model is then exact), within a few per cent with
    the design's damping (the off-diagonal modal damping is dropped, §5.1.2)."""
    import dataclasses

    from stickslip.design.report import hybrid_speeds
    from stickslip.experiments.batch import steady_speeds
    from stickslip.structure.modal_structure import lumped_modal_model

    spec, result, _ = tribometer
    best = result.best(1)[0]
    motor = design_motor(spec, result.settings.actuators[best.case["actuator"]], best.case)

    def twin(m, name):
        return lumped_modal_model(m.structure, m.actuator.stiffness,
                                  m.actuator.damping).save(tmp_path / name)

    structure = motor.structure
    proportional = motor.replace(structure=dataclasses.replace(
        structure, ground_damping=motor.actuator.damping * structure.ground_stiffness
        / motor.actuator.stiffness))
    lumped = steady_speeds([proportional, proportional.with_drive(proportional.drive.reversed())])
    exact = hybrid_speeds(proportional, twin(proportional, "proportional.json"))
    assert exact[0] == pytest.approx(lumped[0].mean_speed, rel=1e-3)
    assert exact[1] == pytest.approx(lumped[1].mean_speed, rel=1e-3)
    modes = twin(motor, "modes.json")
    forward, backward = hybrid_speeds(motor, modes)
    assert forward == pytest.approx(best.result["forward_speed"], rel=0.05)
    assert backward == pytest.approx(best.result["backward_speed"], rel=0.05)
    write_outputs(result, tmp_path / "out", count=1, load_curves=False, modes=modes)
    assert "hybrid model" in (tmp_path / "out" / "design-01.html").read_text()


def test_tribometer_front_meets_the_force_target_by_simulation(tribometer):
    """Every admissible design had its load curve simulated both ways, and the worse blocked
    force carries the target (0.3 N - 10 %); it stays below the μs·F_N bound."""
    from stickslip.design.milestones import required_force
    from stickslip.experiments.loadcurve import blocked_force_bound

    spec, result, _ = tribometer
    assert result.front
    for candidate in result.front:
        force = candidate.result["blocked_force"]
        motor = design_motor(spec, result.settings.actuators[candidate.case["actuator"]],
                             candidate.case)
        assert required_force(spec) <= force < blocked_force_bound(motor)
    # Only candidates that met the speed were load-tested (the screening).
    for candidate in result.candidates:
        if not candidate.speed_ok:
            assert math.isnan(candidate.result["blocked_force"])


def test_force_that_no_simulated_candidate_reaches_is_reported_naming_the_force():
    """2 N at F_N = 5 N passes the μ·F_N milestone (2.5 N) but the tribometer designs deliver
    well under 1 N by simulation: no feasible design, the force named."""
    import dataclasses

    from stickslip.design.spec import Target

    spec = load_spec(SPECS / "tribometer.toml")
    strong = dataclasses.replace(spec, force=Target(2.0, 0.1))
    actuators = viable(strong)
    assert "APA60S" in actuators  # the milestones pass
    result = search(strong, actuators, **TINY)
    assert any(c.speed_ok for c in result.candidates)  # the speed is easy
    assert not result.front
    message = result.infeasibility()
    assert "target 'force'" in message and "1.8 N asked" in message


def test_report_wears_the_pin_with_the_designs_simulated_sliding(tribometer):
    """The pin's relative path is at least the moving mass' travel (the OM returns each period),
    so the simulated sliding per travel is >= 1, the ideal stick-slip of the milestone; the
    report's wear over the lifetime scales the milestone's by it (Archard is linear in s)."""
    import dataclasses

    from stickslip.design import milestones as ms
    from stickslip.design.report import lifetime_wear, performance_rows, slip_ratio

    spec, result, _ = tribometer
    best = result.best(1)[0]
    motor = design_motor(spec, result.settings.actuators[best.case["actuator"]], best.case)
    run = simulate(motor, periods=12)
    ratio = slip_ratio(run)
    assert ratio >= 0.99
    lasting = dataclasses.replace(spec, lifetime=1e5)
    worn, same = lifetime_wear(lasting, best, run)
    ideal = ms.pin_wear(best.case["normal_force"], 1e5, ms.cycle_path(lasting))
    assert same == ratio and worn.volume == pytest.approx(ratio * ideal.volume)
    assert worn.sliding_distance == pytest.approx(1e5 * 2 * spec.stroke * ratio)
    rows = performance_rows(result, best, None, wear=(worn, ratio))
    row = next(r for r in rows if r[0].startswith("pin wear depth"))
    assert row[1] == pytest.approx(worn.depth * 1e6) and row[4] == (worn.depth <= 100e-6)
    force = next(r for r in rows if "simulated blocked force" in r[0])
    assert force[1] == best.result["blocked_force"] and force[4] is True


def test_a_search_on_local_processes_evaluates_what_the_serial_one_does():
    """The parallel path (one sweep-engine pool kept for the whole search) gives the same
    candidates and results as the serial one."""
    spec = load_spec(SPECS / "tribometer.toml")
    settings = dict(budget=16, population=16, seed=3, progress=False)
    serial = search(spec, viable(spec), workers=1, **settings)
    parallel = search(spec, viable(spec), workers=2, **settings)
    assert ([c.case for c in parallel.candidates] == [c.case for c in serial.candidates])
    for a, b in zip(serial.candidates, parallel.candidates):
        assert a.result == pytest.approx(b.result, nan_ok=True)
