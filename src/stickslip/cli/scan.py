"""``stickslip scan``: scanning mode, a slow sine the moving mass follows stuck (§2.2.5)."""

from __future__ import annotations

from ..errors import ConfigError
from ..units import quantity
from .common import print_json
from .options import add_motor_options, load_motor_from


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "scan", help="scanning mode: slip of a slow sine, or its frequency/amplitude limit",
        description="Drive the motor with the scanning sine V = ΔV/2·(1 − cos 2πft) "
                    "(experiments.scanning) and report whether the moving mass stays stuck, its "
                    "slip, drift and displacement per volt; --limit frequency finds the highest "
                    "frequency that sticks at --voltage, --limit amplitude the highest voltage "
                    "at --frequency.")
    add_motor_options(parser)
    parser.add_argument("--frequency", help="sine frequency, e.g. 20Hz (needed but for "
                                            "--limit frequency)")
    parser.add_argument("--voltage", help="peak-to-peak voltage (default the actuator's maximum)")
    parser.add_argument("--limit", choices=("frequency", "amplitude"),
                        help="search the limit instead of one run")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..experiments.scanning import amplitude_limit, frequency_limit, scan

    motor = load_motor_from(args)
    frequency = None if args.frequency is None else quantity(args.frequency, "Hz", "--frequency")
    voltage = None if args.voltage is None else quantity(args.voltage, "V", "--voltage")
    if frequency is None and args.limit != "frequency":
        raise ConfigError("--frequency is needed (except with --limit frequency)")
    if frequency is not None and not frequency > 0:
        raise ConfigError(f"--frequency: must be > 0, got {frequency:g}")
    if args.limit == "frequency":
        result = frequency_limit(motor, voltage)
    elif args.limit == "amplitude":
        if voltage is not None:
            raise ConfigError("--limit amplitude searches the voltage; do not give --voltage")
        result = amplitude_limit(motor, frequency)
    else:
        result = scan(motor, frequency, voltage)
    if args.json:
        print_json({"motor": motor.name, **result})
        return 0
    if args.limit == "frequency":
        print(f"{motor.name}: highest scanning frequency at {result['amplitude']:.4g} V: "
              f"{result['frequency']:.4g} Hz (limited by {result['limited_by']}; inertial "
              f"bound {result['inertial_frequency']:.4g} Hz)")
    elif args.limit == "amplitude":
        print(f"{motor.name}: highest scanning voltage at {result['frequency']:.4g} Hz: "
              f"{result['amplitude']:.4g} V (limited by {result['limited_by']})")
    else:
        print(f"{motor.name}: scanning sine {result['frequency']:.4g} Hz, "
              f"{result['amplitude']:.4g} V: {'stuck' if result['stuck'] else 'slips'}")
        print(f"  slip                  {result['slip'] * 1e9:10.3f} nm")
        print(f"  drift per period      {result['drift'] * 1e9:10.3f} nm")
        print(f"  displacement per volt {result['displacement_per_volt'] * 1e9:10.3f} nm/V "
              f"(quasi-static {result['quasi_static_displacement_per_volt'] * 1e9:.3f} nm/V)")
    return 0
