"""Build the FMU of a motor: pythonfmu's builder on a one-line entry script and the motor."""

from __future__ import annotations

import pickle
import sys
import tempfile
from pathlib import Path

from .. import __version__
from ..errors import ConfigError, FileFormatError
from ..motor import Motor
from ..outputs import atomic_path
from ..units import expect
from .runner import CoSimulation
from .slave import MOTOR_FILE

ENTRY_MODULE = "stickslip_motor_fmu"
ENTRY_SCRIPT = '''"""Entry point of a stickslip motor FMU: pythonfmu's binary imports it from the resources."""

from stickslip.fmu.slave import StickslipMotor, hold_reference  # noqa: F401  (the model class)

# pythonfmu runs this file again at each instantiation and then releases these globals once
# (see stickslip.fmu.slave.hold_reference): one reference per run keeps them alive.
hold_reference(globals())
'''


def export_fmu(motor: Motor, out, overwrite: bool = False) -> Path:
    """Write ``motor`` as an FMI 2.0 co-simulation FMU to ``out`` (a ``.fmu`` file, written
    atomically; an existing file only with ``overwrite``). The motor is checked first: it
    compiles, and its load takes the FMU's external force (see
    :func:`stickslip.fmu.runner.with_force_input`)."""
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise ConfigError("the FMU export needs pythonfmu: pip install 'stickslip[fmu]'") from None

    expect(motor, Motor, "motor")
    target = Path(out)
    if target.suffix.lower() != ".fmu":
        raise FileFormatError(f"{target}: an FMU file ends in .fmu")
    CoSimulation(motor)  # the FMU's first period: a motor it cannot run fails here, not later
    try:
        content = pickle.dumps(motor)
    except (pickle.PicklingError, AttributeError, TypeError) as error:
        raise ConfigError(f"motor {motor.name}: cannot be embedded in an FMU ({error}); an "
                          "external load given as a Python function cannot travel, give it "
                          "as a table or CSV file") from None
    with tempfile.TemporaryDirectory(prefix="stickslip-fmu-") as folder:
        folder = Path(folder)
        script = folder / f"{ENTRY_MODULE}.py"
        script.write_text(ENTRY_SCRIPT, encoding="utf-8")
        data = folder / "data"
        data.mkdir()
        (data / MOTOR_FILE).write_bytes(content)
        # what the importer's Python needs (`pythonfmu deploy -f motor.fmu` installs it)
        (data / "requirements.txt").write_text(
            f"stickslip=={__version__}\npythonfmu>=0.7,<0.8\n", encoding="utf-8")
        with atomic_path(target, overwrite) as temporary:
            try:
                FmuBuilder.build_FMU(script, dest=temporary,
                                     project_files=[data / MOTOR_FILE, data / "requirements.txt"],
                                     needsExecutionTool="true")
            finally:  # the builder leaves the script's folder on sys.path
                while str(folder) in sys.path:
                    sys.path.remove(str(folder))
    return target
