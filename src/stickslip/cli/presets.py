"""``stickslip presets``: the built-in motors and where each value comes from."""

from __future__ import annotations

from .common import print_json


def register(subparsers) -> None:
    parser = subparsers.add_parser("presets", help="list the built-in motors (thesis presets)",
                                   description="List the built-in motors, or show one with the "
                                               "source of every value (thesis table/section or "
                                               "assumption).")
    parser.add_argument("--show", metavar="NAME", help="print one preset with its provenance")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..config import load_preset, preset_names, preset_text

    if args.show is None:
        motors = [load_preset(name) for name in preset_names()]
        if args.json:
            print_json([{"name": m.name, "actuator": m.actuator.name} for m in motors])
        else:
            for motor in motors:
                drive = motor.drive
                print(f"{motor.name:16s} {motor.actuator.name:9s} {drive.name} at "
                      f"{drive.frequency:g} Hz, {drive.amplitude:g} V")
        return 0
    motor = load_preset(args.show)
    if args.json:
        print_json({"name": motor.name, "provenance": motor.provenance})
    else:
        print(preset_text(args.show), end="")
    return 0
