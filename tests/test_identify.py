"""Parameter identification: targets file, parameter paths, recovery of known parameters,
identifiability, resume, the CLI and its one-line errors."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import stickslip
from stickslip.cli import main
from stickslip.config import load_motor, load_preset
from stickslip.errors import ConfigError, FileFormatError
from stickslip.experiments.batch import steady_speeds
from stickslip.experiments.sweep import Serial
from stickslip.friction import FrictionLaw
from stickslip.identify import FreeParameter, Target, identify, load_targets
from stickslip.identify import model, paths
from stickslip.identify.targets import targets_from_dict
from stickslip.motor import Contact
from stickslip.simulate import simulate

# Five targets the SPA35XS preset is smooth in (a speed, three stuck-mode frequencies, the BVD
# anti-resonance) and three parameters they determine.
# The true values are the preset's own (the targets are synthesised from it).
_PRESET = load_preset("SPA35XS")
TRUE = {"actuator.free_stroke": _PRESET.actuator.free_stroke,
        "structure.ground_stiffness": _PRESET.structure.ground_stiffness,
        "actuator.stiffness": _PRESET.actuator.stiffness}
FREE = (FreeParameter("actuator.free_stroke", 10e-6, 100e-6),
        FreeParameter("structure.ground_stiffness", 1e5, 3e6),
        FreeParameter("actuator.stiffness", 1e5, 2e6))
KINDS = ({"kind": "speed"}, {"kind": "free_oscillation"}, {"kind": "resonance", "mode": 2},
         {"kind": "resonance_admittance"}, {"kind": "antiresonance"})
FAST = {"method": "multistart", "samples": 8, "starts": 1, "sensitivity": False}


@pytest.fixture(scope="module")
def spa35xs():
    return load_preset("SPA35XS")


def synthetic(motor, specs, noise=None, seed=1):
    """Targets the motor meets exactly (or with Gaussian noise of relative size ``noise``,
    declared as the uncertainty)."""
    values = model.evaluate(motor, [Target(value=1.0, **s) for s in specs])
    rng = np.random.default_rng(seed)
    targets = []
    for i, (spec, value) in enumerate(zip(specs, values)):
        exact = float(value[0])
        if noise is None:
            targets.append(Target(value=exact, label=f"{i + 1}. {spec['kind']}", **spec))
        else:
            sigma = noise * abs(exact)
            targets.append(Target(value=exact + sigma * rng.standard_normal(),
                                  uncertainty=sigma, label=f"{i + 1}. {spec['kind']}", **spec))
    return targets


def perturbed(motor, factor, free=FREE):
    """``motor`` with the true values of the ``free`` parameters times ``factor``."""
    return paths.with_values(motor, {f.path: TRUE[f.path] * factor for f in free
                                     if f.path in TRUE})


# -- parameter paths ----------------------------------------------------------------------------

def test_paths_read_and_set_every_kind_of_node(spa35xs):
    changed = paths.with_values(spa35xs, {"contact.friction.sigma0": 4e7,
                                          "structure.ground_stiffness": 1e6,
                                          "slider.mass": 1e-3, "drive.frequency": 1500.0,
                                          "amplifier.current_limit": 0.5})
    assert changed.contact.friction.parameters["sigma0"] == 4e7
    assert changed.contact.friction.parameters["sigma1"] == 29.0  # the rest kept
    assert changed.structure.ground_stiffness == 1e6
    assert changed.slider.mass == 1e-3
    assert changed.drive.frequency == 1500.0 and changed.drive.name == "x2"
    assert changed.amplifier.current_limit == 0.5
    assert spa35xs.contact.friction.parameters["sigma0"] == 8e7  # the original is untouched


def test_quality_factor_sets_the_damping_of_its_oscillator(spa35xs):
    changed = paths.with_values(spa35xs, {"actuator.quality_factor": 10.0,
                                          "actuator.stiffness": 9.8e5})
    mass = spa35xs.structure.oscillating_mass + spa35xs.slider.mass
    assert changed.actuator.damping == pytest.approx(math.sqrt(9.8e5 * mass) / 10.0, rel=1e-12)
    assert paths.get_value(changed, "actuator.quality_factor") == pytest.approx(10.0)
    ground = paths.with_values(spa35xs, {"structure.ground_quality_factor": 5.0})
    assert ground.structure.ground_damping == pytest.approx(math.sqrt(7.4e5 * 1e-3) / 5.0)


@pytest.mark.parametrize("path, message", [
    ("actuator.stroke", "known: capacitance, .*damping, free_stroke"),
    ("contact.friction.mu", "known: dynamic_coefficient"),
    ("structure.nothing.k", "structure has no 'nothing'"),
    ("stiffness", "expected SECTION.KEY"),
])
def test_unknown_path_lists_the_known_keys(spa35xs, path, message):
    with pytest.raises(ConfigError, match=message) as error:
        paths.validate_path(spa35xs, path)
    assert "\n" not in str(error.value)


_SECTIONS = sorted(paths.UNITS)
_KEYS = sorted({key for keys in paths.UNITS.values() for key in keys})


@given(path=st.one_of(
    st.text(max_size=40),
    st.builds(lambda a, b: f"{a}.{b}", st.sampled_from(_SECTIONS + ["__class__", "", "x"]),
              st.sampled_from(_KEYS + ["__init__", "", "k.j"]))))
@settings(max_examples=300, deadline=None)
def test_any_free_path_has_a_unit_and_a_value_or_is_one_line(spa35xs, path):
    """Every path a targets file may name reads as a known key of the motor (its unit and
    value) or is refused with one line, both before and with the motor at hand."""
    for call in (lambda: paths.unit(path), lambda: paths.get_value(spa35xs, path)):
        try:
            result = call()
        except ConfigError as error:
            assert "\n" not in str(error) and str(error).startswith("free parameter path")
            continue
        assert isinstance(result, (str, float))
        if isinstance(result, float):
            assert paths.unit(path) == paths.UNITS[path.rsplit(".", 1)[0]][path.rsplit(".", 1)[1]]


def test_setter_validates_like_a_motor_file(spa35xs):
    with pytest.raises(ConfigError, match="slider.mass"):
        paths.with_values(spa35xs, {"slider.mass": -1.0})
    with pytest.raises(ConfigError, match="static_coefficient"):
        paths.with_values(spa35xs, {"contact.friction.dynamic_coefficient": 0.5})


@settings(max_examples=40, deadline=None)
@given(st.floats(1e-7, 1e-3), st.floats(1e3, 1e8), st.floats(0.05, 50.0))
def test_set_then_get_round_trips(stroke, stiffness, force):
    motor = load_preset("SPA35XS")
    values = {"actuator.free_stroke": stroke, "structure.ground_stiffness": stiffness,
              "contact.normal_force": force}
    changed = paths.with_values(motor, values)
    for path, value in values.items():
        assert paths.get_value(changed, path) == value


@settings(max_examples=60, deadline=None)
@given(st.floats(1e-9, 1e3), st.floats(1.001, 1e4), st.floats(0.0, 1.0), st.booleans())
def test_scaled_coordinates_invert(lower, span, u, log):
    free = FreeParameter("actuator.free_stroke", lower, lower * span, log=log)
    value = free.from_unit(u)
    assert free.lower * (1 - 1e-9) <= value <= free.upper * (1 + 1e-9)
    assert free.to_unit(value) == pytest.approx(u, abs=1e-9)
    h = 1e-6
    slope = (free.from_unit(min(u + h, 1.0)) - free.from_unit(min(u + h, 1.0) - h)) / h
    assert free.derivative(free.from_unit(min(u + h, 1.0) - h / 2)) == pytest.approx(slope,
                                                                                      rel=1e-4)


def test_log_scale_defaults_to_wide_ranges():
    assert FreeParameter("a.b", 1.0, 100.0).log is True
    assert FreeParameter("a.b", 1.0, 5.0).log is False
    with pytest.raises(ConfigError, match="lower"):
        FreeParameter("a.b", 2.0, 1.0)


# -- recovery of known parameters -----------------------------------------------------------------

def test_recovers_parameters_perturbed_by_a_factor_two(spa35xs):
    targets = synthetic(spa35xs, KINDS)
    fit = identify(perturbed(spa35xs, 2.0), targets, FREE, **FAST)
    for path, value in TRUE.items():
        assert fit.values[path] == pytest.approx(value, rel=0.02), path
        assert fit.start_values[path] == pytest.approx(2 * value)
    assert fit.cost < 1e-10
    assert not fit.stats.rank_deficient
    # the fitted motor meets every target
    for target, value in zip(targets, model.evaluate(fit.motor, targets)):
        assert float(value[0]) == pytest.approx(target.value, rel=1e-4)


def test_noisy_targets_fall_within_the_reported_standard_errors(spa35xs):
    targets = synthetic(spa35xs, KINDS, noise=0.005, seed=3)
    fit = identify(perturbed(spa35xs, 0.5), targets, FREE, **FAST)
    for path, value in TRUE.items():
        sigma = fit.standard_errors[path]
        assert 0 < sigma < 0.2 * value, path
        assert abs(fit.values[path] - value) < 3 * sigma, path
    # s² of residuals normalised by their uncertainties is of order one (2 degrees of freedom)
    assert 0.01 < fit.stats.residual_variance < 10


def test_a_product_of_two_parameters_is_flagged_as_not_separable(spa35xs):
    """Dahl friction depends on the friction level μ·F_N only (F_c in dF/dx = σ0(1 − F/F_c)):
    normal force and coefficient appear only as a product."""
    dahl = spa35xs.replace(contact=Contact(5.0, FrictionLaw.create(
        "dahl", sigma0=8e7, dynamic_coefficient=0.3)))
    targets = synthetic(dahl, ({"kind": "speed"}, {"kind": "speed", "frequency": 1000.0},
                               {"kind": "speed", "voltage": 100.0}))
    free = (FreeParameter("contact.normal_force", 1.0, 20.0, log=True),
            FreeParameter("contact.friction.dynamic_coefficient", 0.05, 1.0, log=True))
    fit = identify(paths.with_values(dahl, {"contact.normal_force": 2.5}), targets, free,
                   **FAST)
    product = fit.values["contact.normal_force"] * fit.values[
        "contact.friction.dynamic_coefficient"]
    assert product == pytest.approx(1.5, rel=0.02)  # the product is identified
    assert abs(fit.correlation[0, 1]) > 0.95
    flagged = [w for w in fit.warnings if "not separable" in w or "rank-deficient" in w]
    assert flagged and all(name in flagged[0] for name in (
        "contact.normal_force", "contact.friction.dynamic_coefficient"))


def test_minimax_meets_conflicting_targets_at_equal_residuals_where_least_squares_does_not(
        spa35xs):
    """Two measurements of one anti-resonance, 3000 ± 10 Hz and 3100 ± 30 Hz, one free
    capacitance: least squares takes the weighted mean 3010 Hz (residuals −1 / +3, worst 3);
    the minimax fit equalises them, (f − 3000)/10 = (3100 − f)/30, at 3025 Hz (worst 2.5)."""
    targets = [Target(kind="antiresonance", value=3000.0, uncertainty=10.0, label="1. f_a"),
               Target(kind="antiresonance", value=3100.0, uncertainty=30.0, label="2. f_a")]
    free = (FreeParameter("actuator.capacitance", 0.01e-6, 3e-6),)
    options = dict(FAST, samples=0)
    squares = identify(spa35xs, targets, free, **options)
    minimax = identify(spa35xs, targets, free, objective="minimax", **options)
    assert squares.worst == pytest.approx(3.0, abs=0.01)
    assert float(squares.model_values[0][0]) == pytest.approx(3010.0, abs=0.1)
    assert minimax.worst == pytest.approx(2.5, abs=0.01)
    assert float(minimax.model_values[0][0]) == pytest.approx(3025.0, abs=0.1)
    assert minimax.residual == pytest.approx([2.5, -2.5], abs=0.01)
    assert minimax.objective == "minimax" and minimax.stages[-1].name == "minimax"


def test_minimax_recovers_parameters_perturbed_by_a_factor_two(spa35xs):
    targets = synthetic(spa35xs, KINDS[1:])  # the four stuck-mode and admittance frequencies
    fit = identify(perturbed(spa35xs, 2.0), targets, FREE, objective="minimax", **FAST)
    for path, value in TRUE.items():
        assert fit.values[path] == pytest.approx(value, rel=0.02), path
    assert fit.worst < 1e-3


class _LinearResiduals:
    """An evaluator of r(u) = A·u − b (the interface minimax_stage and jacobian use)."""

    def __init__(self, A, b):
        self.A, self.b, self.requested = A, b, 0

    def residuals(self, points, description=""):
        self.requested += len(points)
        return [self.A @ np.asarray(p) - self.b for p in points]


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 4), st.integers(1, 6), st.integers(0, 2**32 - 1))
def test_minimax_stage_reaches_the_chebyshev_solution_of_linear_residuals(n, extra, seed):
    """On residuals linear in u the linear program is exact: the stage ends at the box's
    Chebyshev optimum (one linear program over the whole box), never above its start."""
    from scipy.optimize import linprog

    from stickslip.identify.fit import Stage, minimax_stage

    rng = np.random.default_rng(seed)
    m = n + extra
    A, b = rng.normal(size=(m, n)), rng.normal(size=m)
    evaluate = _LinearResiduals(A, b)
    start = np.full(n, 0.5)
    stage = minimax_stage(evaluate, Stage("start", start, A @ start - b, 1), 40)
    rows = np.r_[np.c_[A, -np.ones(m)], np.c_[-A, -np.ones(m)]]
    best = linprog(np.r_[np.zeros(n), 1.0], A_ub=rows, b_ub=np.r_[b, -b],
                   bounds=[(0.0, 1.0)] * n + [(0.0, None)], method="highs").fun
    assert stage.worst <= np.max(np.abs(A @ start - b)) + 1e-12
    assert np.all((0.0 <= stage.u) & (stage.u <= 1.0))
    assert stage.worst == pytest.approx(best, abs=1e-7)


def test_an_unknown_objective_is_a_config_error(spa35xs):
    targets = [Target(kind="antiresonance", value=3000.0, uncertainty=10.0)]
    with pytest.raises(ConfigError, match="objective.*minimax"):
        identify(spa35xs, targets, (FreeParameter("actuator.capacitance", 0.01e-6, 3e-6),),
                 objective="chebyshev", **FAST)


def test_capacitance_from_the_antiresonance_matches_the_bvd_closed_form(spa35xs):
    """f_a² = f_r² (1 + C_m/C_0) (Eq.1.10): C_0 = C_m / ((f_a/f_r)² − 1) without losses."""
    # the ground mount's damper is in the motional branch too (the chain's lowest mode)
    lossless = paths.with_values(spa35xs, {"actuator.damping": 0.0,
                                           "structure.ground_damping": 0.0})
    f_a = 3000.0
    fit = identify(lossless, [Target("antiresonance", f_a)],
                   [FreeParameter("actuator.capacitance", 1e-8, 1e-5)], **FAST)
    from stickslip.electrical import bvd_from_motor

    bvd = bvd_from_motor(lossless)
    closed = bvd.motional_capacitance / ((f_a / bvd.resonance_frequency) ** 2 - 1)
    assert fit.values["actuator.capacitance"] == pytest.approx(closed, rel=1e-4)


def test_curve_target_recovers_the_stroke(spa35xs, tmp_path):
    dataset = simulate(spa35xs, 4).dataset
    keep = slice(0, None, max(1, dataset.time.size // 150))
    lines = ["time[ms],oscillating_displacement[um],moving_displacement[um]"]
    lines += [f"{t * 1e3:.9g},{x * 1e6:.9g},{y * 1e6:.9g}" for t, x, y in zip(
        dataset.time.values[keep], dataset["oscillating_displacement"].values[keep],
        dataset["moving_displacement"].values[keep])]
    (tmp_path / "fig5_6.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "t.toml").write_text(
        'source = "synthetic"\n[[target]]\nkind = "curve"\ncsv = "fig5_6.csv"\n'
        '[[free]]\npath = "actuator.free_stroke"\nlower = "10 um"\nupper = "100 um"\n')
    targets = load_targets(tmp_path / "t.toml")
    start = paths.with_values(spa35xs, {"actuator.free_stroke": 80e-6})
    fit = identify(start, targets, **FAST)
    assert fit.values["actuator.free_stroke"] == pytest.approx(TRUE["actuator.free_stroke"],
                                                               rel=1e-3)
    written = fit.write(tmp_path / "out", motor_file="SPA35XS")
    assert "curve-1.png" in written


def test_speed_map_and_threshold_targets_use_the_steady_state_kernel(spa35xs, tmp_path):
    rows = [(800.0, 150.0, 1), (1500.0, 100.0, 1), (1500.0, 100.0, -1)]
    motors = [spa35xs.with_drive(model.target_drive(spa35xs, Target("speed", 1.0), f, v, d))
              for f, v, d in rows]
    speeds = [s.mean_speed for s in steady_speeds(motors)]
    text = "frequency[Hz],voltage[V],speed[mm/s],direction\n" + "".join(
        f"{f},{v},{s * 1e3!r},{d}\n" for (f, v, d), s in zip(rows, speeds))
    (tmp_path / "map.csv").write_text(text)
    target = targets_from_dict({"target": [{"kind": "speed_map", "csv": "map.csv"}]},
                               folder=tmp_path).targets[0]
    assert np.allclose(model.evaluate(spa35xs, [target])[0], speeds, rtol=1e-12)
    threshold = float(model.evaluate(spa35xs, [Target("threshold_voltage", 30.0,
                                                      frequency=2000.0)])[0][0])
    assert 0 < threshold < spa35xs.actuator.max_voltage
    slow, fast = steady_speeds([spa35xs.with_drive(model.target_drive(
        spa35xs, Target("speed", 1.0), voltage=v)) for v in (0.5 * threshold, 150.0)])
    assert abs(slow.mean_speed) < 0.05 * abs(fast.mean_speed)


def test_interrupted_identification_resumes_from_its_store(spa35xs, tmp_path):
    targets = synthetic(spa35xs, KINDS[1:])
    free = FREE[1:]
    store = tmp_path / "evaluations.jsonl"
    first = identify(perturbed(spa35xs, 2.0, free), targets, free, store=store, **FAST)
    lines = store.read_text().splitlines()
    store.write_text("\n".join(lines[: len(lines) // 2]) + "\n")  # an interruption

    class Counting(Serial):
        cases = 0

        def map(self, function, chunks):
            Counting.cases += sum(len(c) for c in chunks)
            yield from super().map(function, chunks)

    again = identify(perturbed(spa35xs, 2.0, free), targets, free, store=store,
                     backend=Counting(),
                     **FAST)
    assert again.values == first.values
    assert 0 < Counting.cases <= first.evaluations - (len(lines) // 2 - 1)


# -- targets file and CLI -----------------------------------------------------------------------

def write_targets(folder, body, free=True):
    text = 'source = "test"\nmotor = "SPA35XS"\n' + body
    if free:
        text += '[[free]]\npath = "actuator.capacitance"\nlower = "0.01 uF"\nupper = "3 uF"\n'
    path = folder / "targets.toml"
    path.write_text(text)
    return path


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_cli_writes_the_fitted_motor_and_refuses_to_overwrite(capsys, tmp_path):
    targets = write_targets(tmp_path, '[[target]]\nkind = "antiresonance"\nvalue = "3 kHz"\n'
                                      'uncertainty = "10 Hz"\nsource = "Table 3.1"\n')
    out = tmp_path / "out"
    code, stdout, err = run(capsys, "identify", targets, "--out", out, "--workers", "1",
                            "--method", "multistart", "--quiet")
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    fitted = summary["parameters"][0]["fitted"]
    assert summary["residuals"][0]["model_value"] == pytest.approx(3000.0, rel=1e-4)
    motor = load_motor(config=out / "motor.toml")
    assert motor.actuator.capacitance == pytest.approx(fitted, rel=1e-6)
    assert motor.provenance["actuator.capacitance"].startswith(
        "identified: targets.toml (least squares, ±")
    assert motor.provenance["actuator.stiffness"] == "§5.3.1 footnote 3"  # the rest kept
    for name in ("residuals.csv", "parameters.csv", "correlation.csv", "sensitivity.csv",
                 "report.md", "targets.png"):
        assert (out / name).is_file(), name
    assert not (out / "evaluations.partial.jsonl").exists()
    code, _, err = run(capsys, "identify", targets, "--out", out, "--workers", "1", "--quiet")
    assert code == 2 and err.count("\n") == 1 and "--overwrite" in err
    code, _, err = run(capsys, "identify", targets, "--out", out, "--workers", "1", "--quiet",
                       "--method", "multistart", "--no-sensitivity", "--overwrite")
    assert code == 0, err


BAD = [
    ('[[target]]\nkind = "speeed"\nvalue = "1 mm/s"\n', "kind 'speeed'"),
    ('[[target]]\nkind = "speed"\nsignal = "x3"\nvalue = "1 mm/s"\n', "signal 'x3'"),
    ('[[target]]\nkind = "speed"\nvalue = "1 mm"\n', "wrong dimension"),
    ('[[target]]\nkind = "resonance"\nvoltage = "1 V"\nvalue = "1 kHz"\n', "does not apply"),
    ('[[target]]\nkind = "curve"\ncsv = "back.csv"\n', "time is not increasing"),
    ('[[target]]\nkind = "curve"\ncsv = "nan.csv"\n', "NaN"),
    ('[[target]]\nkind = "speed"\nvalue = "1 mm/s"\n'
     '[[free]]\npath = "actuator.strok"\nlower = 1\nupper = 2\n', "unknown key 'strok'"),
    # bounds with units: the path is checked before they are read in its unit
    ('[[target]]\nkind = "speed"\nvalue = "1 mm/s"\n'
     '[[free]]\npath = "drive.amplitudee"\nlower = "25 V"\nupper = "150 V"\n',
     "unknown key 'amplitudee' of drive"),
    ('[[target]]\nkind = "speed"\nvalue = "1 mm/s"\n'
     '[[free]]\npath = "__class__.__init__"\nlower = "25 V"\nupper = "150 V"\n',
     "unknown section '__class__'"),
    ('[[target]]\nkind = "speed"\nvalue = "1 mm/s"\n'
     '[[free]]\npath = "actuator.free_stroke"\nlower = "50 um"\nupper = "100 um"\n',
     "outside the bounds"),
    ('[[target]]\nkind = "antiresonance"\nlossless = "yes"\nvalue = "1 kHz"\n',
     "lossless must be true or false"),
    ('[[target]]\nkind = "speed"\nlossless = true\nvalue = "1 mm/s"\n', "does not apply"),
    ('', "no [[target]]"),
]


@pytest.mark.parametrize("body, message", BAD)
def test_bad_targets_are_one_line_errors(capsys, tmp_path, body, message):
    (tmp_path / "back.csv").write_text("time,moving_displacement\n0,0\n2e-3,1e-6\n1e-3,2e-6\n")
    (tmp_path / "nan.csv").write_text("time,moving_displacement\n0,0\n1e-3,nan\n")
    targets = write_targets(tmp_path, body, free="[[free]]" not in body)
    code, stdout, err = run(capsys, "identify", targets, "--out", tmp_path / "out",
                            "--workers", "1", "--quiet")
    assert code == 2
    assert err.startswith("stickslip: error:") and err.count("\n") == 1
    assert message in err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_api_rejects_a_missing_targets_file_and_no_free_parameters(spa35xs, tmp_path):
    with pytest.raises(FileFormatError, match="not found"):
        stickslip.identify(spa35xs, tmp_path / "missing.toml")
    with pytest.raises(ConfigError, match="no free parameters"):
        stickslip.identify(spa35xs, [Target("free_oscillation", 2400.0)])


@pytest.mark.slow
def test_parallel_identification_agrees_with_the_serial_one(spa35xs):
    """The problem pickles to spawned processes; the points asked for do not depend on them."""
    targets = synthetic(spa35xs, KINDS[1:3])
    start = perturbed(spa35xs, 2.0, FREE[1:2])
    serial = identify(start, targets, FREE[1:2], workers=1, **FAST)
    parallel = identify(start, targets, FREE[1:2], workers=2, **FAST)
    assert parallel.values == serial.values
    assert parallel.evaluations == serial.evaluations


def test_quality_factor_fit_writes_the_damping_it_stands_for(spa35xs, tmp_path):
    targets = synthetic(spa35xs, ({"kind": "speed"}, {"kind": "speed", "frequency": 1000.0}))
    start = paths.with_values(spa35xs, {"actuator.quality_factor": 10.0})
    fit = identify(start, targets, [FreeParameter("actuator.quality_factor", 2.0, 30.0)], **FAST)
    true_q = paths.get_value(spa35xs, "actuator.quality_factor")
    assert fit.values["actuator.quality_factor"] == pytest.approx(true_q, rel=0.02)
    fit.write(tmp_path, motor_file="SPA35XS")
    motor = load_motor(config=tmp_path / "motor.toml")
    assert motor.actuator.damping == pytest.approx(spa35xs.actuator.damping, rel=0.02)
    assert "Q = " in motor.provenance["actuator.damping"]


def test_load_curve_targets_and_signal_files(spa35xs, tmp_path):
    from stickslip.experiments.loadcurve import blocked_force_bound, load_curve
    from stickslip.signals import make_signal, save_signal

    # The file's sawtooth at 150 V; the named one states the same voltage (without it, it would
    # take the preset's own 43.3 V, Fig.5.6's drive).
    save_signal(make_signal("sawtooth", frequency=1000.0, amplitude=150.0), tmp_path / "s.toml")
    targets = targets_from_dict({"target": [
        {"kind": "blocked_force", "value": "0.5 N"},
        {"kind": "speed", "signal": "s.toml", "value": "1 mm/s"},
        {"kind": "speed", "signal": "sawtooth", "frequency": "1 kHz", "dead_time": "0 s",
         "voltage": "150 V", "value": "1 mm/s"}]},
        folder=tmp_path).targets
    force, file_speed, named_speed = model.evaluate(spa35xs, targets)
    assert float(force[0]) == pytest.approx(load_curve(spa35xs).blocked_force, rel=1e-12)
    assert 0 < float(force[0]) < blocked_force_bound(spa35xs)
    assert float(file_speed[0]) == pytest.approx(float(named_speed[0]), rel=1e-12)


VALUES = st.one_of(st.text(max_size=12), st.integers(-5, 5), st.floats(allow_nan=True),
                   st.booleans(), st.lists(st.integers(), max_size=2), st.just("3 kHz"),
                   st.just("-2 mm/s"), st.just("1e-3 m/s"))


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(sorted(model.STEADY_KINDS) + ["resonance", "antiresonance", "bogus"]),
       st.dictionaries(st.sampled_from(["value", "uncertainty", "weight", "frequency",
                                        "voltage", "dead_time", "direction", "mode", "signal",
                                        "source"]), VALUES, max_size=5))
def test_any_target_table_parses_or_gives_a_one_line_config_error(kind, table):
    try:
        targets = targets_from_dict({"target": [{"kind": kind, **table}]})
    except ConfigError as error:
        assert "\n" not in str(error) and str(error)
        return
    target = targets.targets[0]
    assert np.all(np.isfinite(target.scale())) and np.all(target.scale() > 0)


def test_a_parameter_no_target_sees_is_unidentifiable_and_ranked_last(spa35xs):
    """The amplifier's current limit does not enter the stuck modes: a zero Jacobian column,
    an infinite standard error, zero Morris effect."""
    targets = synthetic(spa35xs, KINDS[1:3])
    free = (FREE[1], FreeParameter("amplifier.current_limit", 0.1, 10.0))
    fit = identify(perturbed(spa35xs, 2.0, free), targets, free,
                   **{**FAST, "sensitivity": True})
    assert fit.values["structure.ground_stiffness"] == pytest.approx(7.4e5, rel=1e-3)
    assert math.isinf(fit.standard_errors["amplifier.current_limit"])
    assert math.isfinite(fit.standard_errors["structure.ground_stiffness"])  # the other is kept
    assert fit.stats.rank_deficient
    assert any("amplifier.current_limit does not change any target" in w for w in fit.warnings)
    ranking = fit.sensitivity
    assert ranking["ranking"] == ["structure.ground_stiffness", "amplifier.current_limit"]
    assert np.all(ranking["mu_star"][:, 1] == 0) and np.all(ranking["mu_star"][:, 0] > 0)


def test_a_model_that_fails_everywhere_is_an_error_not_nan(spa35xs):
    """A resonance mode the structure does not have fails at every point."""
    with pytest.raises(stickslip.errors.SimulationError, match="fails at the best point"):
        identify(spa35xs, [Target("resonance", 1e4, mode=9)], FREE[1:2], **FAST)
