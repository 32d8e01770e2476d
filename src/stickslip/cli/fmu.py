"""``stickslip fmu export``: the motor as an FMI 2.0 co-simulation FMU (``docs/fmu.md``)."""

from __future__ import annotations

from .common import print_json, shown
from .options import (add_drive_options, add_motor_options, add_output_options, motor_source,
                      motor_with_drive, output_targets, report_written)


def register(subparsers) -> None:
    parser = subparsers.add_parser("fmu", help="the motor as an FMU for Simulink, Dymola, "
                                               "OpenModelica or a Python co-simulation")
    commands = parser.add_subparsers(dest="fmu_command", metavar="COMMAND")
    commands.required = True
    export = commands.add_parser(
        "export", help="write an FMI 2.0 co-simulation FMU of the motor",
        description="Write the motor (--preset/--config, with the drive options applied) as an "
                    "FMI 2.0 co-simulation FMU. Inputs: drive_command (1 the motor's drive, -1 "
                    "reversed, 0 hold; from the next drive period) and external_force [N] on "
                    "the slider; outputs: slider_position, slider_velocity, "
                    "oscillating_mass_position, oscillating_mass_velocity, friction_force, "
                    "housing_force, voltage, current; parameters: the preload, the friction "
                    "law's coefficients and the masses, with their units. The FMU runs on the "
                    "kernel's own steps whatever the communication step. The importing tool "
                    "needs a Python with stickslip installed (pythonfmu FMUs call Python). "
                    "--json prints motor, path and the FMU's variables.")
    add_motor_options(export)
    add_drive_options(export)
    add_output_options(export, out=(".fmu",), out_required=True, plot=None,
                       out_help="the FMU to write")
    export.set_defaults(handler=run_export)


def run_export(args) -> int:
    from ..fmu import export_fmu
    from ..fmu.slave import StickslipMotor, parameter_paths
    from ..fmu.runner import OUTPUTS
    from ..identify.paths import unit

    target = output_targets(args)["out"]
    motor = motor_with_drive(args)
    export_fmu(motor, target, overwrite=args.overwrite)
    parameters = {path: unit(path) for path in parameter_paths(motor)}
    if args.json:
        print_json({"motor": motor.name, **motor_source(args, motor), "fmu": str(target),
                    "model": StickslipMotor.__name__, "fmi_version": "2.0",
                    "signal": motor.drive.to_dict(),
                    "inputs": {"drive_command": "", "external_force": "N"},
                    "outputs": {name: unit_ for name, (unit_, _) in OUTPUTS.items()},
                    "parameters": parameters})
        report_written(args, target)
        return 0
    drive = motor.drive
    print(f"{motor.name}: FMI 2.0 co-simulation FMU, drive {drive.name} at "
          f"{shown(drive.frequency, 'Hz')}, {shown(drive.amplitude, 'V')}")
    print("  inputs: drive_command (1, -1, 0), external_force [N]")
    print(f"  outputs: {', '.join(OUTPUTS)}")
    print(f"  parameters: {', '.join(parameters)}")
    report_written(args, target)
    return 0
