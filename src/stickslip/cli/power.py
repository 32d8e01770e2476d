"""``stickslip power``: current and power the drive draws from the amplifier (§1.3.1)."""

from __future__ import annotations

from .common import print_json
from .options import add_drive_options, add_motor_options, motor_with_drive


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "power", help="RMS and peak current, active and reactive power of the drive",
        description="Current and power of the motor's drive into its piezo over one period "
                    "(electrical.drive_power): the clamped capacitance C0, or with --bvd the "
                    "Butterworth-Van Dyke circuit of the motor (Table 3.1); ideal edges slewed "
                    "at the amplifier's current limit.")
    add_motor_options(parser)
    add_drive_options(parser)
    parser.add_argument("--bvd", action="store_true",
                        help="include the motional branch (BVD of the motor, lumped structures)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    import dataclasses

    from ..electrical import bvd_from_motor, drive_power

    motor = motor_with_drive(args)
    limit = None if motor.amplifier.ideal else motor.amplifier.current_limit
    if args.bvd:
        power = drive_power(motor.drive, bvd=bvd_from_motor(motor), current_limit=limit)
    else:
        power = drive_power(motor.drive, capacitance=motor.actuator.capacitance,
                            current_limit=limit)
    drive = motor.drive
    if args.json:
        print_json({"motor": motor.name, "signal": drive.to_dict(), "bvd": args.bvd,
                    "current_limit": limit, **dataclasses.asdict(power)})
        return 0
    print(f"{motor.name}: {drive.name} at {drive.frequency:.4g} Hz, {drive.amplitude:.4g} V into "
          f"{'the BVD circuit' if args.bvd else f'C0 = {motor.actuator.capacitance * 1e6:.3g} µF'}")
    print(f"  RMS current      {power.rms_current * 1e3:10.2f} mA")
    print(f"  peak current     {power.peak_current * 1e3:10.2f} mA")
    print(f"  active power     {power.active_power:10.4g} W")
    print(f"  reactive power   {power.reactive_power:10.4g} var")
    print(f"  apparent power   {power.apparent_power:10.4g} VA")
    return 0
