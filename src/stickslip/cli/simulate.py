"""``stickslip simulate``: the main job — displacement curves, step size and speed of a motor."""

from __future__ import annotations

import dataclasses

from ..errors import ConfigError
from ..structure.modal_structure import COUPLINGS, ModalStructure, load_modal_structure
from ..units import positive
from .common import print_json, shown, write_dataset
from .options import (DATASET_FORMATS, add_drive_options, add_motor_options, add_output_options,
                      add_periods_option,
                      add_progress_option, add_tolerance_option, motor_source, motor_with_drive,
                      output_targets, periods, progress_callback, read_quantity,
                      report_written, tolerance, warn_if_against_direction)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="simulate a motor and report step size and speed",
        description="Simulate a motor from rest (default preset SPA35XS with its x² drive) and "
                    "report step size, mean speed, free-oscillation frequency and peak current.")
    add_motor_options(parser)
    add_drive_options(parser)
    add_periods_option(parser, "drive periods (default 20)", default=20)
    parser.add_argument("--step", help="fixed time step, e.g. 1us (default: error-controlled, "
                                       "see --tolerance)")
    add_tolerance_option(parser)
    parser.add_argument("--modal", metavar="MODES.json",
                        help="run on the modes of this file instead of the motor's structure "
                             "(hybrid FEM-lumped model, §5.1.2)")
    parser.add_argument("--coupling", choices=COUPLINGS,
                        help="contact on a modal structure: two-way (friction acts back on the "
                             "modes, default) or one-input (the thesis' transfer function)")
    parser.add_argument("--record", default="all", metavar="WHICH",
                        help="which drive patterns keep their full-rate samples: all (default), "
                             "none, every:N (one pattern in N) or window:START:STOP (patterns "
                             "START..STOP-1, from 0); anything but all streams the run in "
                             "constant memory with its metrics per pattern")
    parser.add_argument("--contact-separation", action="store_true",
                        help="let the contact open (impact mode, §5.5.2.2) with the motor's "
                             "[contact.separation] parameters")
    add_output_options(parser, out=DATASET_FORMATS, out_help="write the time series")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def with_modal_structure(motor, args):
    """The motor on the modes of --modal, or its own modal structure with --coupling applied."""
    if args.modal is not None:
        return motor.replace(structure=load_modal_structure(args.modal,
                                                            args.coupling or "two-way"))
    if args.coupling is None:
        return motor
    if not isinstance(motor.structure, ModalStructure):
        raise ConfigError(f"--coupling: {motor.name} has a lumped structure; give --modal "
                          "MODES.json or a config with a modal structure")
    return motor.replace(structure=dataclasses.replace(motor.structure, coupling=args.coupling))


def with_contact_separation(motor, args):
    """The motor with its normal degree of freedom turned on by --contact-separation."""
    if not args.contact_separation:
        return motor
    separation = motor.contact.separation
    if separation is None:
        raise ConfigError(f"--contact-separation: {motor.name} has no [contact.separation] "
                          "parameters (normal_stiffness, preload_stiffness, coupling)")
    contact = dataclasses.replace(motor.contact,
                                  separation=dataclasses.replace(separation, enabled=True))
    return motor.replace(contact=contact)


def run(args) -> int:
    from ..simulate import simulate

    periods(args)
    step = None if args.step is None else positive(read_quantity(args.step, "time", "--step"),
                                                   "--step")
    from ..streaming import parse_record

    record = parse_record(args.record, "--record")
    accuracy = tolerance(args)
    if step is not None and accuracy is not None:
        raise ConfigError("--step and --tolerance: give one of them")
    targets = output_targets(args)
    if record.kind == "none" and targets["plot"] is not None:
        raise ConfigError("--plot: --record none keeps no time series to plot")
    motor = with_contact_separation(with_modal_structure(motor_with_drive(args), args), args)
    with progress_callback(args, "simulate") as report:
        result = simulate(motor, periods=args.periods, step=step, progress=report, record=record,
                          tolerance=accuracy)
    metrics = result.metrics()
    if targets["out"] is not None:
        write_dataset(result.dataset, targets["out"], f"stickslip simulation of {motor.name}",
                      what="simulate", metrics=metrics)
    if targets["plot"] is not None:
        result.plot(targets["plot"])
    warn_if_against_direction(motor, metrics["mean_speed"])
    drive = motor.drive
    if args.json:
        print_json({"motor": motor.name, **motor_source(args, motor), "signal": drive.to_dict(),
                    "periods": args.periods, "record": str(record), **metrics})
        report_written(args, targets["out"], targets["plot"])
        return 0
    delay = f", dead time {shown(drive.dead_time, 'ms', '.3g')}" if drive.dead_time else ""
    print(f"{motor.name}: {drive.name} at {shown(drive.frequency, 'Hz')}, "
          f"{shown(drive.amplitude, 'V')}{delay}, direction {drive.direction:+d}, "
          f"{args.periods} periods")
    steady = ("steady from period %d" % metrics["steady_from_period"]
              if metrics["steady_state"] else "not steady yet: run more periods")
    print(f"  step size                  {shown(metrics['step_size'], 'µm', '10.3f')}   ({steady})")
    print(f"  mean speed                 {shown(metrics['mean_speed'], 'mm/s', '10.3f')}")
    if "angular_speed" in metrics:  # a rotary body: its own coordinate
        print(f"  angular speed              {shown(metrics['angular_speed'], 'mrad/s', '10.3f')}")
        print(f"  angular step               {shown(metrics['angular_step'], 'µrad', '10.2f')}")
    if "output_speed" in metrics:  # after a gear: the output side
        print(f"  output speed               {shown(metrics['output_speed'], 'µm/s', '10.3f')}")
        print(f"  output step                {shown(metrics['output_step'], 'nm', '10.1f')}")
    print(f"  free oscillation           {shown(metrics['free_oscillation_frequency'], 'Hz', '10.0f')}")
    print(f"  peak current               {shown(metrics['peak_current'], 'mA', '10.1f')}")
    if "separations_per_period" in metrics:
        print(f"  separations per period     {metrics['separations_per_period']:10.2f}"
              f"     ({shown(metrics['delay_after_slip'], 'µs', '.0f')} after the stick-to-slip "
              f"transition)")
    report_written(args, targets["out"], targets["plot"])
    return 0

