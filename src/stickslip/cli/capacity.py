"""``stickslip capacity``: largest load the motor still moves (carrying, gravity, kicking).

The three force modes of §2.2.4 (Fig.2.13 b, c).
"""

from __future__ import annotations

import math

from ..units import linspace_spec, quantity
from .common import print_json
from .options import add_motor_options, add_periods_option, load_motor_from, periods


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "capacity", help="load capacity in carrying, gravity or kicking mode (Fig.2.13)",
        description="Largest load the motor's drive still moves against (experiments."
                    "loadcurve.load_capacity): carrying, a constant force [N]; gravity, a "
                    "payload [kg] at a mounting --angle; kicking, dry guidance friction [N].")
    add_motor_options(parser)
    parser.add_argument("--mode", choices=("carrying", "gravity", "kicking"),
                        default="carrying", help="load mode (default carrying)")
    parser.add_argument("--direction", type=int, choices=(1, -1), default=1,
                        help="the drive as given (1, default) or reversed (-1)")
    parser.add_argument("--angle", default="90deg",
                        help="mounting angle from horizontal for gravity (default 90deg: lifting)")
    parser.add_argument("--loads", metavar="START:STOP:N",
                        help="loads to try, N or kg (default: 9 up to μs·F_N, then bisection)")
    add_periods_option(parser, "drive periods per run (default 20)", default=20)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..experiments.loadcurve import load_capacity

    periods(args)
    unit = "kg" if args.mode == "gravity" else "N"
    loads = None if args.loads is None else linspace_spec(args.loads, unit, "--loads")
    angle = quantity(args.angle, "rad", "--angle")
    motor = load_motor_from(args)
    result = load_capacity(motor, args.mode, args.direction, loads, angle=angle,
                           periods=args.periods)
    if args.json:
        print_json({"motor": motor.name, "angle": angle, **result})
        return 0
    scale, shown = (1e3, "g") if unit == "kg" else (1e3, "mN")
    print(f"{motor.name}: {args.mode} capacity, drive direction {args.direction:+d}"
          + (f", mounted at {math.degrees(angle):.4g}°" if args.mode == "gravity" else ""))
    for load, speed in zip(result["loads"], result["speeds"]):
        print(f"  load {load * scale:10.4g} {shown:<3} speed {speed * 1e3:9.3f} mm/s")
    print(f"  capacity {result['capacity'] * scale:.4g} {shown} "
          f"(force against the motion {result['capacity_force'] * 1e3:.4g} mN)")
    return 0
