"""``stickslip simulate``: the main job — displacement curves, step size and speed of a motor."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..errors import ConfigError
from ..structure.modal_structure import COUPLINGS, ModalStructure, load_modal_structure
from ..units import quantity
from ..outputs import write_dataset
from .common import add_motor_arguments, add_output_arguments, print_json, writable_path


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="simulate a motor and report step size and speed",
        description="Simulate a motor from rest (default preset SPA35XS with its x² drive) and "
                    "report step size, mean speed, free-oscillation frequency and peak current.")
    add_motor_arguments(parser)
    parser.add_argument("--signal", help="drive signal name (x2, sawtooth, qst3, ...)")
    parser.add_argument("--frequency", help="pattern repetition frequency, e.g. 2kHz")
    parser.add_argument("--voltage", help="peak-to-peak voltage ΔV, e.g. 150V")
    parser.add_argument("--delay", help="dead time after each pattern, e.g. 0.5ms")
    parser.add_argument("--direction", type=int, choices=(1, -1), help="motion direction")
    parser.add_argument("--periods", type=int, default=20, help="drive periods (default 20)")
    parser.add_argument("--step", help="time step, e.g. 1us (default: automatic)")
    parser.add_argument("--modal", metavar="MODES.json",
                        help="run on the modes of this file instead of the motor's structure "
                             "(hybrid FEM-lumped model, §5.1.2)")
    parser.add_argument("--coupling", choices=COUPLINGS,
                        help="contact on a modal structure: two-way (friction acts back on the "
                             "modes, default) or one-input (the thesis' transfer function)")
    parser.add_argument("--contact-separation", action="store_true",
                        help="let the contact open (impact mode, §5.5.2.2) with the motor's "
                             "[contact.separation] parameters")
    parser.add_argument("--out", metavar="FILE", help="write the time series (.nc or .zarr)")
    add_output_arguments(parser)
    parser.set_defaults(handler=run)


def motor_with_drive(args):
    """The motor of --preset/--config with the drive options of the command line applied."""
    from ..config import load_motor
    from ..signals import make_signal

    given = {}  # a motor file may leave out what the command line gives
    if args.frequency is not None:
        given["frequency"] = quantity(args.frequency, "Hz", "--frequency")
    if args.voltage is not None:
        given["amplitude"] = quantity(args.voltage, "V", "--voltage")
    motor = load_motor(preset=args.preset, config=args.config, drive=given)
    drive = motor.drive
    changed = any(v is not None for v in (args.signal, args.frequency, args.voltage, args.delay,
                                          args.direction))
    if not changed:
        return motor
    name = args.signal or drive.name
    if name == drive.name:  # keep the signal's own parameters (slow-phase fraction, ...)
        options = {k: v for k, v in drive.to_dict().items() if k != "type"}
    else:
        options = {"frequency": drive.frequency, "amplitude": drive.amplitude,
                   "dead_time": drive.dead_time, "direction": drive.direction}
    if args.frequency is not None:
        options["frequency"] = quantity(args.frequency, "Hz", "--frequency")
    if args.voltage is not None:
        options["amplitude"] = quantity(args.voltage, "V", "--voltage")
    if args.delay is not None:
        options["dead_time"] = quantity(args.delay, "s", "--delay")
    if args.direction is not None:
        options["direction"] = args.direction
    return motor.with_drive(make_signal(name, **options))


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

    if args.periods < 1:
        raise ConfigError(f"--periods must be >= 1, got {args.periods}")
    step = None if args.step is None else quantity(args.step, "s", "--step")
    if args.out is not None and Path(args.out).suffix not in DATASET_SUFFIXES:
        raise ConfigError(f"--out: unknown format {Path(args.out).suffix!r}; use .nc or .zarr")
    outputs = [p for p in (args.plot, args.out) if p is not None]
    targets = {p: writable_path(p, args.overwrite) for p in outputs}
    motor = with_contact_separation(with_modal_structure(motor_with_drive(args), args), args)
    result = simulate(motor, periods=args.periods, step=step)
    metrics = result.metrics()
    if args.out is not None:
        _write_dataset(result.dataset, targets[args.out])
    if args.plot is not None:
        result.plot(targets[args.plot])
    drive = motor.drive
    if args.json:
        print_json({
            "motor": motor.name,
            "preset": None if args.config else motor.name,
            "config": args.config,
            "signal": drive.to_dict(),
            "periods": args.periods,
            **metrics,
        })
        return 0
    delay = f", dead time {drive.dead_time * 1e3:.3g} ms" if drive.dead_time else ""
    print(f"{motor.name}: {drive.name} at {drive.frequency:.4g} Hz, {drive.amplitude:.4g} V"
          f"{delay}, direction {drive.direction:+d}, {args.periods} periods")
    steady = ("steady from period %d" % metrics["steady_from_period"]
              if metrics["steady_state"] else "not steady yet: run more periods")
    print(f"  step size                  {metrics['step_size'] * 1e6:10.3f} µm   ({steady})")
    print(f"  mean speed                 {metrics['mean_speed'] * 1e3:10.3f} mm/s")
    print(f"  free oscillation           {metrics['free_oscillation_frequency']:10.0f} Hz")
    print(f"  peak current               {metrics['peak_current'] * 1e3:10.1f} mA")
    if "separations_per_period" in metrics:
        print(f"  separations per period     {metrics['separations_per_period']:10.2f}"
              f"     ({metrics['delay_after_slip'] * 1e6:.0f} µs after the stick-to-slip "
              f"transition)")
    for path in outputs:
        print(f"  wrote {path}")
    return 0


DATASET_SUFFIXES = (".nc", ".zarr")


def _write_dataset(dataset, path: Path) -> None:
    write_dataset(dataset, path)
