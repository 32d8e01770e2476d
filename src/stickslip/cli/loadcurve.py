"""``stickslip loadcurve``: load and power curves against a soft spring, both ways (§2.2.4)."""

from __future__ import annotations

from ..units import positive
from .common import in_unit, print_json, shown
from .options import (add_drive_options, add_motor_options, add_output_options,
                      add_periods_option, add_progress_option, motor_source, motor_with_drive,
                      output_targets, periods, progress, read_quantity, report_written,
                      warn_if_against_direction)

DIRECTION_KEYS = {1: "forward", -1: "backward"}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "loadcurve", help="load and power curves: no-load speed, blocked force, max power",
        description="Run the moving mass from rest into a soft spring until it stalls (hanging "
                    "mode, Fig.6.12), in both directions, and report the load curve (speed "
                    "against force), the no-load speed, the blocked force and the power curve "
                    "P = F·v (Fig.2.15). --json prints one object with the keys \"forward\" "
                    "(the drive as given) and \"backward\" (the drive reversed), each with "
                    "no_load_speed [m/s], blocked_force [N], max_power [W], max_power_force [N], "
                    "spring_stiffness [N/m], periods and the arrays force [N], speed [m/s], "
                    "power [W]; forces and speeds are magnitudes, the signed_* values are along "
                    "the axis. A rotary mechanism adds no_load_angular_speed [rad/s] and "
                    "blocked_torque [N·m], a gear output_no_load_speed [m/s] and "
                    "output_blocked_force [N].")
    add_motor_options(parser)
    add_drive_options(parser)
    parser.add_argument("--spring", help="spring stiffness, e.g. 200N/m (default: soft enough "
                                         "for the curve not to depend on it)")
    add_periods_option(parser, "drive periods against the spring (default: long enough to "
                               "stall)")
    add_output_options(parser)
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..experiments.loadcurve import directed, load_curve, plot_load_curves
    from ..mechanisms import coordinate_of, load_curve_keys

    spring = None if args.spring is None else positive(
        read_quantity(args.spring, "stiffness", "--spring"), "--spring")
    periods(args, minimum=2)
    target = output_targets(args)["plot"]
    motor = motor_with_drive(args)
    # load_curves, one direction at a time for the progress bar
    curves = {direction: load_curve(motor, direction, spring_stiffness=spring,
                                    periods=args.periods)
              for direction in progress(DIRECTION_KEYS, args, "load curves")}
    for direction, curve in curves.items():
        warn_if_against_direction(directed(motor, direction),
                                  curve.direction * curve.no_load_speed)
    if target is not None:  # in the mechanism's coordinate (N·m and mrad/s; the output side)
        plot_load_curves(curves, target, coordinate_of(motor))
    if args.json:
        print_json({
            "motor": motor.name,
            **motor_source(args, motor),
            "signal": motor.drive.to_dict(),
            **{DIRECTION_KEYS[d]: {**curve.to_dict(), **load_curve_keys(
                motor, curve.no_load_speed, curve.blocked_force)} for d, curve in curves.items()},
        })
        report_written(args, target)
        return 0
    drive = motor.drive
    delay = f", dead time {shown(drive.dead_time, 'ms', '.3g')}" if drive.dead_time else ""
    print(f"{motor.name}: {drive.name} at {shown(drive.frequency, 'Hz')}, "
          f"{shown(drive.amplitude, 'V')}{delay}; spring "
          f"{shown(curves[1].spring_stiffness, 'N/m')}")
    rows = [("no-load speed", "mm/s", lambda c: c.no_load_speed),
            ("blocked force", "N", lambda c: c.blocked_force),
            ("max power", "mW", lambda c: c.max_power),
            ("force at max power", "N", lambda c: c.max_power_force)]
    print(f"  {'':<20}{'forward':>10}{'backward':>10}")
    for label, unit, value in rows:
        print(f"  {label:<20}{in_unit(value(curves[1]), unit):10.4g}"
              f"{in_unit(value(curves[-1]), unit):10.4g}  {unit}")
    mechanism = {d: load_curve_keys(motor, c.no_load_speed, c.blocked_force)
                 for d, c in curves.items()}
    for key, label, unit in (("no_load_angular_speed", "no-load speed", "mrad/s"),
                             ("blocked_torque", "blocked torque", "mN·m"),
                             ("output_no_load_speed", "output speed", "µm/s"),
                             ("output_blocked_force", "output force", "N")):
        if key in mechanism[1]:  # the mechanism's own coordinate
            print(f"  {label:<20}{in_unit(mechanism[1][key], unit):10.4g}"
                  f"{in_unit(mechanism[-1][key], unit):10.4g}  {unit}")
    print(f"  {'periods simulated':<20}{curves[1].periods:10d}{curves[-1].periods:10d}")
    report_written(args, target)
    return 0
