"""The exported FMU simulated by FMPy: validation, units, the direct trajectory through the
input at the importer's communication step, reversal, bad parameters refused with a message."""

import ctypes
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

fmpy = pytest.importorskip("fmpy")
pytest.importorskip("pythonfmu")

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE  # noqa: E402
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from stickslip.cli import main  # noqa: E402
from stickslip.config import load_preset  # noqa: E402
from stickslip.fmu import export_fmu  # noqa: E402
from stickslip.limits import PHYSICAL_RANGES  # noqa: E402
from stickslip.protocols import Protocol, Step, run_protocol  # noqa: E402
from stickslip.simulate import simulate  # noqa: E402


@pytest.fixture(scope="module")
def motor():
    return load_preset("SPA35XS")


@pytest.fixture(scope="module")
def fmu(motor, tmp_path_factory):
    return str(export_fmu(motor, tmp_path_factory.mktemp("fmu") / "SPA35XS.fmu"))


def relative_error(values, reference):
    return float(np.max(np.abs(values - reference)) / np.max(np.abs(reference)))


def test_fmpy_validates_it(fmu):
    assert validate_fmu(fmu) == []


def test_the_model_description_has_units_inputs_and_parameters(fmu, motor):
    description = read_model_description(fmu)
    variables = {v.name: v for v in description.modelVariables}
    assert variables["slider_position"].causality == "output"
    assert variables["slider_position"].unit == "m"
    assert variables["slider_velocity"].unit == "m/s"
    assert variables["friction_force"].unit == "N"
    assert variables["current"].unit == "A"
    assert variables["external_force"].causality == "input"
    assert variables["drive_command"].type == "Integer"
    preload = variables["contact.normal_force"]
    assert (preload.causality, preload.unit) == ("parameter", "N")
    assert float(preload.start) == motor.contact.normal_force  # Table 5.1's 5 N
    assert variables["slider.mass"].unit == "kg"
    assert float(variables["slider.mass"].start) == motor.slider.mass
    assert variables["contact.friction.sigma0"].unit == "N/m"
    assert "contact.friction.static_coefficient" in variables
    newton = next(u for u in description.unitDefinitions if u.name == "N")
    assert (newton.baseUnit.kg, newton.baseUnit.m, newton.baseUnit.s) == (1, 1, -2)


def test_a_bare_simulation_is_the_motors_own_drive_forward(fmu, motor):
    result = fmpy.simulate_fmu(fmu, stop_time=0.01)
    direct = simulate(motor, 10).dataset
    expected = np.interp(result["time"], direct["time"].values,
                         direct["moving_displacement"].values)
    assert result["slider_position"][-1] > 5e-6  # forward, several µm in 10 periods
    assert relative_error(result["slider_position"], expected) < 1e-6


@pytest.mark.parametrize("divisions", [6.7, 20])
def test_a_drive_sequence_through_the_input_is_the_direct_trajectory(fmu, motor, divisions):
    """drive_command +1, then -1 from 2.5 periods, 0 from 8.5 (each acts at the next period),
    at a communication step chosen by the importer: run_protocol's drive(3), reverse(6) and
    two one-period holds, to 1e-6 on the slider position."""
    period = motor.drive.period
    table = np.array([(0.0, 1), (2.5 * period, -1), (8.5 * period, 0)],
                     dtype=[("time", np.float64), ("drive_command", np.int32)])
    result = fmpy.simulate_fmu(fmu, stop_time=11 * period, output_interval=period / divisions,
                               input=table)
    protocol = Protocol((Step.drive(3), Step.reverse(6), Step.hold(period), Step.hold(period)))
    reference = run_protocol(motor, protocol)
    expected = np.interp(result["time"], reference["time"].values,
                         reference["moving_displacement"].values)
    assert relative_error(result["slider_position"], expected) < 1e-6
    position = lambda t: np.interp(t, result["time"], result["slider_position"])  # noqa: E731
    assert position(3 * period) > 2e-6
    assert position(9 * period) - position(6 * period) < -2e-6  # the reversed command


def test_a_reversed_command_reverses_the_motion(fmu, motor):
    result = fmpy.simulate_fmu(fmu, stop_time=0.01, start_values={"drive_command": -1})
    reversed_drive = motor.with_drive(motor.drive.reversed())
    direct = simulate(reversed_drive, 10).dataset
    expected = np.interp(result["time"], direct["time"].values,
                         direct["moving_displacement"].values)
    assert result["slider_position"][-1] < -5e-6
    assert relative_error(result["slider_position"], expected) < 1e-6


def test_the_preload_parameter_reaches_the_model(fmu, motor):
    result = fmpy.simulate_fmu(fmu, stop_time=0.005, start_values={"contact.normal_force": 4.0})
    lighter = motor.replace(contact=__import__("dataclasses").replace(motor.contact,
                                                                       normal_force=4.0))
    direct = simulate(lighter, 5).dataset
    expected = np.interp(result["time"], direct["time"].values,
                         direct["moving_displacement"].values)
    assert relative_error(result["slider_position"], expected) < 1e-6


class _Instance:
    """A low-level FMU instance whose log messages are collected."""

    def __init__(self, fmu, name):
        self.description = read_model_description(fmu)
        self.references = {v.name: v.valueReference for v in self.description.modelVariables}
        self.messages = []

        def log(environment, instance, status, category, message):
            self.messages.append((status, message.decode()))

        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=_folder(fmu),
                               modelIdentifier=self.description.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(loggingOn=True, callbacks=self._callbacks)

    def set_real(self, name, value):
        self.slave.setReal([self.references[name]], [value])

    def close(self):
        self.slave.freeInstance()


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p


def _calloc(count, size):
    return _libc.calloc(count, size)


def _free(pointer):
    _libc.free(ctypes.c_void_p(pointer))


_FOLDERS = {}


def _folder(fmu):
    if fmu not in _FOLDERS:
        _FOLDERS[fmu] = extract(fmu)
    return _FOLDERS[fmu]


@pytest.mark.parametrize("name, value, message", [
    ("contact.normal_force", -1.0, "contact.normal_force: must be > 0"),
    ("slider.mass", 0.0, "slider.mass: must be > 0"),
    ("contact.friction.static_coefficient", 0.01, "below dynamic_coefficient"),
])
def test_a_bad_parameter_is_an_fmi_error_with_its_message(fmu, name, value, message):
    instance = _Instance(fmu, "bad")
    try:
        with pytest.raises(FMICallException) as raised:
            instance.set_real(name, value)
        assert raised.value.status >= 3  # fmi2Error or fmi2Fatal, never a crash
        errors = [text for status, text in instance.messages if status == 3]
        assert any(message in text for text in errors), instance.messages
        assert all("\n" not in text for text in errors)  # one line
    finally:
        instance.close()
    # the importer's process lives on: a new instance simulates as before
    assert fmpy.simulate_fmu(fmu, stop_time=0.001)["slider_position"][-1] > 0


@settings(max_examples=15, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True, width=64))
def test_any_preload_value_is_taken_or_refused_with_a_message(fmu, motor, value):
    instance = _Instance(fmu, "any")
    try:
        instance.set_real("contact.normal_force", value)
        accepted = True
    except FMICallException:
        accepted = False
    finally:
        instance.close()
    low, high, _ = PHYSICAL_RANGES["force"]  # the range a motor file accepts for a force
    assert accepted == (math.isfinite(value) and low <= value <= high)
    if not accepted:
        assert any("contact.normal_force" in text for _, text in instance.messages)


def test_the_command_line_writes_it_once(tmp_path, capsys):
    target = tmp_path / "motor.fmu"
    assert main(["fmu", "export", "--preset", "SPA35XS", "--out", str(target)]) == 0
    assert f"wrote {target}" in capsys.readouterr().out
    assert validate_fmu(str(target)) == []
    before = target.read_bytes()
    assert main(["fmu", "export", "--out", str(target)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "exists" in error
    assert target.read_bytes() == before  # nothing a user wrote is overwritten
    assert main(["fmu", "export", "--out", str(tmp_path / "motor.zip")]) == 2
    assert "writes .fmu" in capsys.readouterr().err
