"""``stickslip noise``: predicted sound level of a motor in dBA (thesis §6.1-6.2).

    stickslip noise --preset SPA35XS --signal x2 qst3 --frequency 800Hz \\
        --calibrate "80dBA:x2@800Hz" [--housing FRF.csv|modes.toml] [--distance 0.3m] \\
        [--friction-path] [--json] [--plot FILE]
"""

from __future__ import annotations

from pathlib import Path

from ..errors import FileFormatError
from ..units import bounded, positive, quantity
from .common import add_motor_arguments, print_json, writable_path

SIGNAL_FILE_SUFFIXES = (".toml", ".json")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "noise", help="predicted sound level (dBA) of a motor and its spectrum",
        description="Steady-state run of a motor, spectrum of the force into its housing (the "
                    "solid path, §6.1.2) through a housing model, sound level at a distance. "
                    "Relative levels unless --calibrate gives one measured level.")
    add_motor_arguments(parser)
    add_drive_arguments(parser)
    parser.add_argument("--housing", metavar="FILE",
                        help="housing model: a measured FRF (.csv: frequency, magnitude or "
                             "magnitude[dB]) or modes (.toml: [[mode]] frequency, quality, gain); "
                             "default a small rigid radiator, pressure ∝ dF/dt")
    parser.add_argument("--distance", default="0.3m", help="microphone distance (default 0.3m)")
    parser.add_argument("--calibrate", metavar="LEVEL:SIGNAL@F",
                        help='one measured level, e.g. "80dBA:x2@1kHz" (at 30 cm; '
                             '"80dBA@0.5m:x2@1kHz" for another distance)')
    parser.add_argument("--friction-path", action="store_true",
                        help="add the friction force, the secondary path (§6.1.2)")
    parser.add_argument("--periods", type=int, help="periods analysed after settling (default 8)")
    parser.add_argument("--json", action="store_true",
                        help="print JSON: an object, a list of them for several signals")
    parser.add_argument("--plot", metavar="FILE", help="band levels and line spectra (PNG)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")
    parser.set_defaults(handler=run)


def add_drive_arguments(parser, signals_flag: bool = True) -> None:
    """--signal, --frequency, --voltage, --delay (shared with ``stickslip signals``)."""
    if signals_flag:
        parser.add_argument("--signal", nargs="+", action="extend", metavar="S",
                            help="signal names (x2, qst3, ...; commas allowed) or signal files "
                                 "(.toml/.json); default the motor's drive")
    parser.add_argument("--frequency", help="pattern frequency, e.g. 800Hz (default the motor's)")
    parser.add_argument("--voltage",
                        help="peak-to-peak voltage ΔV, e.g. 150V (default the motor's)")
    parser.add_argument("--delay", help="dead time after each pattern, e.g. 1.25ms (default: none, "
                                        "one pattern for the -delay signals)")


def split_names(values) -> list[str]:
    """Signal names from repeated and comma-separated arguments."""
    return [name.strip() for value in values or () for name in value.split(",") if name.strip()]


def drive_signals(motor, names, args) -> list:
    """The signals to run: each name or file with --frequency/--voltage/--delay applied."""
    from ..signals import load_signal, make_signal, signal_from_dict

    overrides = {}
    if args.frequency is not None:
        overrides["frequency"] = positive(quantity(args.frequency, "Hz", "--frequency"),
                                          "--frequency")
    if args.voltage is not None:
        overrides["amplitude"] = quantity(args.voltage, "V", "--voltage")
    if args.delay is not None:
        overrides["dead_time"] = quantity(args.delay, "s", "--delay")
    if not names:
        return [signal_from_dict({**motor.drive.to_dict(), **overrides})]
    signals = []
    for name in names:
        if Path(name).suffix.lower() in SIGNAL_FILE_SUFFIXES:
            signals.append(signal_from_dict({**load_signal(name).to_dict(), **overrides}))
        else:
            settings = {"frequency": motor.drive.frequency, "amplitude": motor.drive.amplitude,
                        **overrides}
            signals.append(make_signal(name, **settings))
    return signals


def checked_motors(motor, signals) -> list:
    """``motor`` with each signal, refused (one line) if the amplifier cannot deliver it."""
    from ..experiments.compare import check_drive

    motors = [motor.with_drive(signal) for signal in signals]
    for candidate in motors:
        check_drive(candidate)
    return motors


def png_target(path, overwrite: bool, option: str):
    target = writable_path(path, overwrite)
    if target.suffix.lower() != ".png":
        raise FileFormatError(f"{option}: writes PNG, got {target.name!r}")
    return target


def run(args) -> int:
    from .. import noise
    from ..config import load_motor

    plot = None if args.plot is None else png_target(args.plot, args.overwrite, "--plot")
    distance = bounded(positive(quantity(args.distance, "m", "--distance"), "--distance"),
                       "--distance", *noise.DISTANCE_RANGE, "m")
    housing = None if args.housing is None else noise.load_housing(args.housing)
    calibration = None if args.calibrate is None else noise.Calibration.parse(args.calibrate)
    motor = load_motor(preset=args.preset, config=args.config)
    motors = checked_motors(motor, drive_signals(motor, split_names(args.signal), args))
    estimates = noise.noise_estimates(motors, housing=housing, distance=distance,
                                      calibration=calibration,
                                      include_friction=args.friction_path, periods=args.periods)
    if plot is not None:
        noise.plot_noise(estimates, plot)
    if args.json:
        payloads = [{**e.to_dict(), "preset": None if args.config else motor.name,
                     "config": args.config,
                     "calibration": None if calibration is None else str(calibration)}
                    for e in estimates]
        print_json(payloads[0] if len(payloads) == 1 else payloads)
        return 0
    scale = f"calibrated by {calibration}" if calibration else "relative: not calibrated"
    print(f"{motor.name}: sound level at {distance * 100:g} cm ({scale}, "
          f"{estimates[0].housing} housing)")
    for estimate in estimates:
        signal = estimate.signal
        delay = f" +{signal['dead_time'] * 1e3:.3g} ms" if signal["dead_time"] else ""
        bands = ", ".join(f"{band.nominal:g}" for band, _ in estimate.dominant_bands())
        paths = "" if len(estimate.path_pressure) == 1 else "  (" + ", ".join(
            f"{path} {level:.1f}" for path, level in estimate.path_levels().items()) + ")"
        print(f"  {signal['type']:<12} {signal['frequency']:7.4g} Hz{delay:<10} "
              f"{estimate.dba:6.1f} {estimate.unit}{paths}; fundamental "
              f"{estimate.acoustic_fundamental:.4g} Hz; loudest bands {bands} Hz")
    if plot is not None:
        print(f"  wrote {plot}")
    return 0
