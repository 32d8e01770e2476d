"""The FMI 2.0 co-simulation face of :class:`~stickslip.fmu.runner.CoSimulation` (pythonfmu).

pythonfmu's binary calls this class inside the importer's process through an embedded Python
interpreter, so the importer needs a Python with stickslip (and pythonfmu) installed
(``docs/fmu.md``). The motor travels in the FMU's resources (``motor.pickle``); its parameters
below are FMI parameters (variability fixed) with their SI units in modelDescription.xml.

A bad value set through the FMU (a negative preload, a static below the dynamic friction
coefficient, ...) is refused where it is set: the FMI call returns ``fmi2Error`` and the
message, one line naming the parameter, goes to the importer's logger. So does a failed run
(a non-finite state, a friction solve that does not converge).
"""

from __future__ import annotations

import ctypes
import functools
import pickle
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.enums import Fmi2Status
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.variables import Integer, Real

from ..errors import ConfigError, FileFormatError, StickslipError
from ..identify import paths
from ..motor import Motor
from .runner import OUTPUTS, CoSimulation

MOTOR_FILE = "motor.pickle"
# Motor-file paths exposed as FMI parameters, where the motor has them: the preload, every
# coefficient of the friction law (added per motor), the masses.
PARAMETER_PATHS = ("contact.normal_force", "slider.mass", "structure.oscillating_mass",
                   "structure.casing_mass")
DESCRIPTIONS = {"contact.normal_force": "preload of the friction contact",
                "slider.mass": "moving mass (slider)",
                "structure.oscillating_mass": "oscillating mass",
                "structure.casing_mass": "casing mass"}
# SI base-unit exponents of the units the FMU declares (FMI 2.0 UnitDefinitions).
BASE_UNITS = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1}, "A": {"A": 1}, "kg": {"kg": 1},
    "N/m": {"kg": 1, "s": -2}, "N*s/m": {"kg": 1, "s": -1}, "s": {"s": 1},
}


def hold_reference(value) -> None:
    """One more reference to ``value``, held by no Python object (never released).

    pythonfmu 0.7's binary releases references it does not own: the entry module's globals at
    each instantiation (a borrowed ``PyModule_GetDict`` released in ``findClass``), and the
    slave, its class and its log queue once more for each Python exception that leaves an FMI
    call (``handle_py_exception`` releases them, the instance's destructor again). Each such
    release is matched here, so that no object is freed while still in use (a crash of the
    importer's process, typically in the garbage collector).
    """
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(value))


def _guarded(method):
    """``method`` of the slave, holding the objects pythonfmu releases when it raises."""

    @functools.wraps(method)
    def call(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except BaseException:
            for value in (type(self), self, self.log_queue):
                hold_reference(value)
            raise

    call.__doc__ = method.__doc__ or (f"The FMI 2.0 call ``{method.__name__}`` (pythonfmu's); an "
                                      "exception becomes the call's error status.")
    return call


class UnitReal(Real):
    """A Real variable with its ``unit`` in the model description (pythonfmu has none)."""

    def __init__(self, name: str, unit: str = "", **kwargs):
        super().__init__(name, **kwargs)
        self.unit = unit

    def to_xml(self) -> Element:
        node = super().to_xml()
        if self.unit:
            node.find("Real").set("unit", self.unit)
        return node


def parameter_paths(motor: Motor) -> list[str]:
    """The motor-file paths of the FMU's parameters for ``motor``."""
    friction = [f"contact.friction.{key}" for key in sorted(motor.contact.friction.parameters)]
    chosen = []
    for path in (PARAMETER_PATHS[0], *friction, *PARAMETER_PATHS[1:]):
        try:
            chosen.append(paths.validate_path(motor, path))
        except ConfigError:  # e.g. a modal structure has no oscillating_mass field
            continue
    return chosen


def load_embedded_motor(resources) -> Motor:
    """The motor an FMU carries in its ``resources`` folder."""
    source = Path(resources) / MOTOR_FILE
    try:
        motor = pickle.loads(source.read_bytes())
    except OSError as error:
        raise FileFormatError(f"{source}: cannot read the FMU's motor ({error})") from None
    except (pickle.UnpicklingError, AttributeError, ImportError, EOFError) as error:
        raise FileFormatError(f"{source}: not a motor this stickslip can read ({error}); "
                              "export the FMU again with the installed stickslip") from None
    if not isinstance(motor, Motor):
        raise FileFormatError(f"{source}: holds a {type(motor).__name__}, not a motor")
    return motor


class StickslipMotor(Fmi2Slave):
    """A piezoelectric inertia (stick-slip) motor: the voltage drive and the slider's load in,
    the slider, oscillating mass, forces and current out."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.motor = load_embedded_motor(self.resources)
        self.description = (f"stickslip piezoelectric inertia motor {self.motor.name} "
                            "(co-simulation on the kernel's own steps)")
        self.author = "stickslip"
        period = self.motor.drive.period  # a communication step of 1/20 period by default
        self.default_experiment = DefaultExperiment(0.0, 10 * period, period / 20)
        self.values = {path: paths.get_value(self.motor, path)
                       for path in parameter_paths(self.motor)}
        self.simulation: CoSimulation | None = None
        self.start_time = 0.0
        self.drive_command = 1
        self.external_force = 0.0
        self._outputs = {name: 0.0 for name in OUTPUTS}
        self.register_variable(Integer(
            "drive_command", causality=Fmi2Causality.input, variability=Fmi2Variability.discrete,
            description="1: the motor's own drive, -1: the drive reversed, 0: hold the applied "
                        "voltage; acts at the next drive period",
            getter=lambda: self.drive_command, setter=self._set_command))
        self.register_variable(UnitReal(
            "external_force", "N", causality=Fmi2Causality.input,
            variability=Fmi2Variability.continuous,
            description="external force on the slider along the axis (positive forward)",
            getter=lambda: self.external_force, setter=self._set_force))
        for name, (unit, text) in OUTPUTS.items():
            self.register_variable(UnitReal(
                name, unit, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                description=text,
                getter=lambda name=name: self._outputs[name]))
        for path in self.values:
            self.register_variable(UnitReal(
                path, paths.unit(path), causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.fixed, initial=Fmi2Initial.exact,
                description=DESCRIPTIONS.get(path, f"friction law "
                                                   f"{self.motor.contact.friction.name}: "
                                                   f"{path.rsplit('.', 1)[1]}"),
                getter=lambda path=path: self.values[path],
                setter=lambda value, path=path: self._set_parameter(path, value)),
                nested=False)

    # -- the model description ------------------------------------------------------------------
    def to_xml(self, model_options=dict()) -> Element:
        """pythonfmu's model description with the units (UnitDefinitions) and the outputs as
        initial unknowns (FMI 2.0 §2.2.8), which FMPy's validation asks for."""
        root = super().to_xml(model_options)
        used = sorted({v.unit for v in self.vars.values() if isinstance(v, UnitReal) and v.unit})
        definitions = Element("UnitDefinitions")
        for unit in used:
            SubElement(SubElement(definitions, "Unit", {"name": unit}), "BaseUnit",
                       {key: str(value) for key, value in BASE_UNITS[unit].items()})
        # FMI 2.0 order: CoSimulation, UnitDefinitions, ..., LogCategories, ModelVariables
        index = list(root).index(root.find("CoSimulation")) + 1
        root.insert(index, definitions)
        # the outputs are calculated at initialisation (FMI 2.0 §2.2.8: InitialUnknowns)
        structure = root.find("ModelStructure")
        initial = SubElement(structure, "InitialUnknowns")
        for unknown in structure.find("Outputs"):
            SubElement(initial, "Unknown", {"index": unknown.get("index")})
        return root

    # -- setters: refuse a bad value where it is set --------------------------------------------
    def _refuse(self, error: Exception):
        self.log(str(error), Fmi2Status.error)
        raise error

    def _set_parameter(self, path: str, value) -> None:
        if self.simulation is not None:
            self._refuse(ConfigError(f"{path}: a parameter is fixed once initialised"))
        try:
            paths.with_values(self.motor, {**self.values, path: float(value)})
        except (StickslipError, TypeError, ValueError) as error:
            message = str(error)
            self._refuse(ConfigError(message if path in message else f"{path}: {message}"))
        self.values[path] = float(value)

    def _set_command(self, value) -> None:
        try:
            if self.simulation is not None:
                self.simulation.set_command(int(value))
            elif value not in (1, -1, 0):
                raise ConfigError(f"drive_command: must be 1, -1 or 0, got {value!r}")
        except StickslipError as error:
            self._refuse(error)
        self.drive_command = int(value)

    def _set_force(self, value) -> None:
        try:
            if self.simulation is not None:
                self.simulation.set_external_force(value)
        except StickslipError as error:
            self._refuse(error)
        self.external_force = float(value)

    # -- FMI life cycle -------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        """The importer's start time: the motor's time 0."""
        self.start_time = float(start_time or 0.0)

    def exit_initialization_mode(self):
        """Build the motor with the parameters set and start it from rest (its first drive
        period compiled now: a motor that cannot run is refused here, with its message)."""
        try:
            motor = paths.with_values(self.motor, self.values)
            self.simulation = CoSimulation(motor, command=self.drive_command)
            self.simulation.set_external_force(self.external_force)
            self._outputs = self.simulation.advance(0.0)
        except StickslipError as error:
            self._refuse(error)

    def do_step(self, current_time: float, step_size: float) -> bool:
        """Advance to ``current_time + step_size`` on the kernel's steps; a failed run (a
        non-finite state, a friction solve that does not converge) logs its message and
        returns False (fmi2Discard)."""
        try:
            self._outputs = self.simulation.advance(current_time + step_size - self.start_time)
        except StickslipError as error:
            self.log(str(error), Fmi2Status.error)
            return False
        return True


for _name in ("setup_experiment", "enter_initialization_mode", "exit_initialization_mode",
              "do_step", "terminate", "get_real", "get_integer", "get_boolean", "get_string",
              "set_real", "set_integer", "set_boolean", "set_string"):
    setattr(StickslipMotor, _name, _guarded(getattr(StickslipMotor, _name)))
