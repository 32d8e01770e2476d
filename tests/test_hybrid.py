"""Hybrid FEM-lumped model (§5.1.2, §5.3.1): the simulator on modal structures.

* A modal model that is the exact modal form of a lumped chain reproduces the lumped simulation.
* The soft SPA30µXS (8.0e4 N/m, §5.3.1): with the friction force acting back on the modes
  (two-way) the modal model follows the full-order lumped model; the thesis' one-input form does
  not (Fig.5.21 against Fig.5.22). On a stiff actuator the one-input form comes much closer.
* The tribometer-like FEM geometry rings at its notch-bending mode in the dead time, which the
  lumped SPA-tribometer cannot (Fig.5.18 against Fig.3.10).
"""

import dataclasses
import functools
import json
import math
import pickle

import numpy as np
import pytest

from stickslip import metrics
from stickslip.cli import main
from stickslip.compile import automatic_step, linear_part, stuck_modes
from stickslip.config import load_motor, load_preset
from stickslip.electrical import bvd_from_motor
from stickslip.errors import ConfigError
from stickslip.fem.geometries import load_geometry
from stickslip.signals import make_signal
from stickslip.simulate import simulate
from stickslip.structure.lumped import LumpedStructure
from stickslip.structure.modal import ModalModel
from stickslip.structure.modal_structure import (
    ModalStructure,
    load_modal_structure,
    lumped_modal_model,
)

PERIODS = 10


def proportional(motor, rigid_casing=False):
    """The motor with stiffness-proportional damping (C_g/K_g = c/k): its chain has exact modes."""
    structure = motor.structure
    if rigid_casing:
        chain = LumpedStructure(structure.oscillating_mass)
    else:
        ratio = motor.actuator.damping / motor.actuator.stiffness
        chain = dataclasses.replace(structure, ground_damping=ratio * structure.ground_stiffness)
    return motor.replace(structure=chain)


def modal_twin(motor, coupling="two-way"):
    """The motor on the modes of its own lumped chain."""
    model = lumped_modal_model(motor.structure, motor.actuator.stiffness, motor.actuator.damping)
    return motor.replace(structure=ModalStructure(model, coupling))


def run_on_one_grid(*motors):
    """Simulations of motors with the same drive on one time grid (the first motor's step)."""
    step = automatic_step(motors[0], linear_part(motors[0]))
    return [simulate(motor, PERIODS, step).dataset for motor in motors]


def speed_error(dataset, reference) -> float:
    return abs(metrics.mean_speed(dataset) / metrics.mean_speed(reference) - 1)


def curve_error(dataset, reference, variable="oscillating_displacement") -> float:
    """Largest deviation of a displacement curve, relative to the reference's peak-to-peak."""
    return float(np.max(np.abs(dataset[variable].values - reference[variable].values))
                 / np.ptp(reference[variable].values))


# ---------------------------------------------------------------- exact modal form of a chain
@pytest.mark.parametrize("rigid_casing", [False, True], ids=["casing on ground", "rigid casing"])
def test_modal_form_of_a_lumped_chain_has_its_frequency_response(rigid_casing):
    motor = proportional(load_preset("SPA35XS"), rigid_casing)
    k, c = motor.actuator.stiffness, motor.actuator.damping
    lumped = motor.structure.state_space(k, c)
    modal = modal_twin(motor).structure.state_space(k, c)
    frequencies = [0.0, 500.0, 2300.0, 6000.0, 20e3]
    expected = lumped.frequency_response(frequencies)
    scale = np.max(np.abs(expected), axis=0)  # per output and input
    # every output (contact displacement, velocity, housing force) for both inputs
    assert np.max(np.abs(modal.frequency_response(frequencies) - expected) / scale) < 1e-9


@pytest.mark.parametrize("rigid_casing", [False, True], ids=["casing on ground", "rigid casing"])
def test_exact_modal_form_of_the_chain_reproduces_the_lumped_simulation(rigid_casing):
    """The full-order reference: two-way coupling on the chain's own modes is the chain."""
    motor = proportional(load_preset("SPA35XS"), rigid_casing)
    lumped, modal = run_on_one_grid(motor, modal_twin(motor))
    assert speed_error(modal, lumped) < 5e-3
    for variable in ("oscillating_displacement", "moving_displacement"):
        assert curve_error(modal, lumped, variable) < 1e-6
    assert np.max(np.abs(modal.housing_force.values - lumped.housing_force.values)) \
        < 1e-6 * np.ptp(lumped.housing_force.values)


# ---------------------------------------------------------------- §5.3.1: soft against stiff
@functools.lru_cache(maxsize=None)
def coupling_errors(name: str, stiffness: float | None = None) -> dict:
    """(speed, oscillating-mass curve) errors of the two couplings against the lumped motor.

    ``stiffness`` replaces the actuator's, its damping scaled as √k (same Q); masses, contact and
    drive stay: the actuator's stiffness is then the only change.
    """
    motor = load_preset(name)
    if stiffness is not None:
        scale = stiffness / motor.actuator.stiffness
        motor = motor.replace(actuator=dataclasses.replace(
            motor.actuator, stiffness=stiffness, damping=motor.actuator.damping * math.sqrt(scale)))
    lumped, two_way, one_input = run_on_one_grid(motor, modal_twin(motor),
                                                 modal_twin(motor, "one-input"))
    return {coupling: (speed_error(run, lumped), curve_error(run, lumped))
            for coupling, run in (("two-way", two_way), ("one-input", one_input))}


def test_soft_actuator_needs_the_friction_force_acting_back_on_the_modes():
    """SPA30µXS, 8.0e4 N/m: the friction force μ_d·F_N = 0.6 N deflects the actuator by 7.5 µm,
    a quarter of its free stroke. Two-way coupling keeps it (the lumped decomposition of Fig.5.22
    agrees with measures); the one-input form loses it (Fig.5.21 does not)."""
    errors = coupling_errors("SPA30uXS")
    # The preset's damping is not stiffness-proportional: the modal form drops the off-diagonal
    # modal damping, well below a percent here (modes at 2.6 and 20.6 kHz).
    speed, curve = errors["two-way"]
    assert speed < 0.01 and curve < 0.01  # measured 0.35 %, 0.08 %
    speed, curve = errors["one-input"]
    assert speed > 0.4 and curve > 0.3  # measured 59 % slower, curve off by 48 % of its swing


@pytest.mark.parametrize("name, stiffness", [("SPA30uXS", 1.8e6), ("SPA-tribometer", None)],
                         ids=["SPA30uXS stiffened to 1.8e6 N/m", "SPA-tribometer 1.8e6 N/m"])
def test_one_input_form_comes_much_closer_on_a_stiff_actuator(name, stiffness):
    """Assumption #1 of §5.3.1 holds better as the actuator's force dwarfs the friction force.

    The one-input form still drops the stuck moving mass's inertia, whatever the stiffness: its
    oscillating mass rings at its own frequency, not with the moving mass on it, so the speed
    error stays tens of percent (SPA30µXS at 1.8e6 N/m: 24 %; SPA-tribometer: 35 %) while the
    displacement curve comes within 13 % and 9 % of its swing (48 % on the soft actuator).
    """
    soft_speed, soft_curve = coupling_errors("SPA30uXS")["one-input"]
    speed, curve = coupling_errors(name, stiffness)["one-input"]
    assert curve < soft_curve / 3
    assert speed < soft_speed
    two_way_speed, _ = coupling_errors(name, stiffness)["two-way"]
    assert two_way_speed < 0.05  # modal damping only (SPA-tribometer's preset: 2 %)


# ---------------------------------------------------------------- the tribometer's notch
TRIBOMETER_MODES = 5
NOTCH_DEAD_TIME = 20e-3  # dead time long enough to resolve the notch mode (a few cycles)


@functools.lru_cache(maxsize=1)
def tribometer_modes() -> ModalModel:
    return load_geometry("tribometer").modal_model(TRIBOMETER_MODES)  # coarse: refinement 1


def dead_time_spectrum(dataset):
    """Amplitude spectrum of the oscillating-mass displacement over the last period's dead time."""
    period, pattern = dataset.attrs["period"], 1 / dataset.attrs["frequency"]
    time = dataset.time.values
    start = (dataset.attrs["periods"] - 1) * period + pattern
    window = (time >= start) & (time < start + dataset.attrs["dead_time"])
    x = dataset.oscillating_displacement.values[window]
    samples = 1 << 17  # zero-padded: the peak is read to a fraction of the 1/dead-time bins
    amplitude = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size), samples))
    return np.fft.rfftfreq(samples, np.median(np.diff(time[window]))), amplitude


def lowest_resolved(dataset) -> float:
    """2/dead time: below it the Hann window's main lobe at DC covers the spectrum."""
    return 2.0 / dataset.attrs["dead_time"]


def spectral_peak(dataset) -> float:
    frequency, amplitude = dead_time_spectrum(dataset)
    band = frequency > lowest_resolved(dataset)
    return float(frequency[band][np.argmax(amplitude[band])])


def energy_fraction_below(dataset, limit) -> float:
    frequency, amplitude = dead_time_spectrum(dataset)
    band = (frequency > lowest_resolved(dataset)) & (frequency < limit)
    return float(np.sum(amplitude[band] ** 2) / np.sum(amplitude[frequency > 0] ** 2))


def test_hybrid_tribometer_rings_at_the_notch_bending_mode_in_the_dead_time():
    """Fig.5.18 against Fig.3.10: the hybrid model shows the notch's free oscillation in the dead
    time; the lumped SPA-tribometer has no mode there (its stuck modes: Table 3.1's 731 Hz
    translation mode and the casing's, above 3 kHz). 550 Hz parts the notch (361 Hz, Table 5.4)
    from the translation mode."""
    lumped = load_preset("SPA-tribometer")
    lumped = lumped.with_drive(make_signal("x2", frequency=lumped.drive.frequency,
                                           amplitude=lumped.drive.amplitude,
                                           dead_time=NOTCH_DEAD_TIME))
    # CEMPF keeps the notch-bending and first actuation modes, as Fig.5.16 does (here they carry
    # 76 % of the unconstrained mass along x); Q = 8 and 5 in frequency order (Fig.5.18).
    structure = ModalStructure(tribometer_modes(), retained=0.6)
    notch, actuation = structure.retained_model.modes
    model = structure.retained_model.with_quality_factors({notch.number: 8.0,
                                                           actuation.number: 5.0})
    assert notch.frequency < actuation.frequency

    runs = {}
    for coupling in ("two-way", "one-input"):
        motor = lumped.replace(structure=ModalStructure(model, coupling))
        runs[coupling] = motor, simulate(motor, 3).dataset
    reference = simulate(lumped, 3).dataset

    # One-input (the thesis' form): the oscillating mass rings at the bare notch mode.
    assert spectral_peak(runs["one-input"][1]) == pytest.approx(notch.frequency, rel=0.05)
    # Two-way: at the notch mode with the moving mass stuck on the pin, lowered by its 36 g
    # (the thesis puts the moving mass in its FEM model as a fictive mass for this, §5.2).
    motor, two_way = runs["two-way"]
    stuck, _ = stuck_modes(motor, linear_part(motor))
    loaded_notch = stuck[stuck < notch.frequency].max()  # an added mass lowers the mode
    assert spectral_peak(two_way) == pytest.approx(loaded_notch, rel=0.05)
    for run in (two_way, runs["one-input"][1]):
        assert energy_fraction_below(run, 550.0) > 0.5
    assert energy_fraction_below(reference, 550.0) < 0.05
    assert spectral_peak(reference) > 550.0


# ---------------------------------------------------------------- config, CLI, errors
def spa30_modes_file(tmp_path):
    motor = load_preset("SPA30uXS")
    model = lumped_modal_model(motor.structure, motor.actuator.stiffness, motor.actuator.damping)
    return model.save(tmp_path / "modes.json")


MOTOR_FILE = """\
name = "SPA30uXS-modal"
[actuator]
stiffness = "8.0e4 N/m"
free_stroke = "30 um"
max_voltage = "150 V"
min_voltage = "-20 V"
capacitance = "0.1 uF"
damping = "1.6 N*s/m"
[structure]
type = "modal"
file = "modes.json"
coupling = "{coupling}"
threshold = {threshold}
[contact]
normal_force = "2 N"
[contact.friction]
law = "coulomb"
static_coefficient = 0.4
dynamic_coefficient = 0.3
[slider]
mass = "0.5 g"
[drive]
signal = "x2"
frequency = "1 kHz"
amplitude = "150 V"
"""


def test_config_reads_a_modal_structure_relative_to_its_folder(tmp_path, monkeypatch):
    folder = tmp_path / "motor"
    folder.mkdir()
    spa30_modes_file(folder)
    config = folder / "motor.toml"
    config.write_text(MOTOR_FILE.format(coupling="one-input", threshold=0.3))
    monkeypatch.chdir(tmp_path)  # the modes file is found beside the config, not here
    structure = load_motor(config=config.relative_to(tmp_path)).structure
    assert isinstance(structure, ModalStructure) and structure.coupling == "one-input"
    # threshold 0.3: the casing mode alone (66 % of the 0.9 g; the actuator mode carries 34 %)
    assert [m.number for m in structure.retained_model.modes] == [2]


def test_simulate_command_runs_on_a_modes_file(tmp_path, capsys):
    path = spa30_modes_file(tmp_path)
    speeds = {}
    for coupling in ("two-way", "one-input"):
        assert main(["simulate", "--preset", "SPA30uXS", "--modal", str(path), "--coupling",
                     coupling, "--periods", "4", "--json"]) == 0
        speeds[coupling] = json.loads(capsys.readouterr().out)["mean_speed"]
    motor = load_preset("SPA30uXS")
    expected = metrics.mean_speed(simulate(modal_twin(motor), 4).dataset)
    assert speeds["two-way"] == pytest.approx(expected, rel=1e-9)
    assert speeds["one-input"] < 0.7 * speeds["two-way"]


def without_contact(path):
    data = json.loads(path.read_text())
    del data["modes"][0]["contact"]
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("make, message", [
    (lambda path: path.unlink(), "no such file"),
    (lambda path: path.write_text('{"format": "stickslip-modes"}'), "not a modes file"),
    (without_contact, "mode 1: no mode-shape value at the contact port"),
])
def test_bad_modes_files_are_one_line_errors(tmp_path, capsys, make, message):
    path = spa30_modes_file(tmp_path)
    make(path)
    assert main(["simulate", "--preset", "SPA30uXS", "--modal", str(path)]) == 2
    error = capsys.readouterr().err
    assert message in error and str(path) in error and error.count("\n") == 1


def test_coupling_needs_a_modal_structure(capsys):
    assert main(["simulate", "--preset", "SPA30uXS", "--coupling", "one-input"]) == 2
    assert "lumped structure" in capsys.readouterr().err


def test_modal_structures_refuse_what_they_cannot_be():
    model = modal_twin(load_preset("SPA30uXS")).structure.model
    with pytest.raises(ConfigError, match="unknown coupling 'three-way'"):
        ModalStructure(model, "three-way")
    with pytest.raises(ConfigError, match="casing_mass needs coupling two-way"):
        ModalStructure(model, "one-input", casing_mass=1e-3)
    with pytest.raises(ConfigError, match="one-branch BVD"):
        bvd_from_motor(modal_twin(load_preset("SPA30uXS")))


def test_modal_structure_pickles_for_sweeps_on_processes():
    structure = ModalStructure(tribometer_modes(), "one-input", retained=0.6)
    again = pickle.loads(pickle.dumps(structure))
    assert again == structure
    np.testing.assert_array_equal(again.state_space(0, 0).A, structure.state_space(0, 0).A)


def test_load_modal_structure_names_the_file_for_a_threshold_it_cannot_reach(tmp_path):
    path = ModalModel(modes=tribometer_modes().modes[:2],
                      total_mass=tribometer_modes().total_mass).save(tmp_path / "two.json")
    with pytest.raises(ConfigError, match=rf"^{path}: .*below the 95% threshold"):
        load_modal_structure(path, retained=0.95)
