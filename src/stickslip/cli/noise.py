"""``stickslip noise``: predicted sound level of a motor in dBA (thesis §6.1-6.2).

    stickslip noise --preset SPA35XS --signal x2,qst3 --frequency 800Hz \\
        --calibrate "80dBA:x2@800Hz" [--housing FRF.csv|modes.toml] [--distance 0.3m] \\
        [--friction-path] [--json] [--plot FILE]
"""

from __future__ import annotations

import math

from ..units import bounded, positive
from .common import print_json, shown
from .options import (add_drive_options, add_motor_options, add_output_options,
                      add_periods_option, add_progress_option, drive_signals, load_motor_from,
                      motor_source, output_targets, periods, progress, read_quantity,
                      report_written)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "noise", help="predicted sound level (dBA) of a motor and its spectrum",
        description="Steady-state run of a motor, spectrum of the force into its housing (the "
                    "solid path, §6.1.2) through a housing model, sound level at a distance. "
                    "Relative levels unless --calibrate gives one measured level.")
    add_motor_options(parser)
    add_drive_options(parser, several=True)
    add_noise_options(parser)
    add_output_options(parser)
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def add_noise_options(parser) -> None:
    """--housing, --distance, --calibrate, --friction-path, --periods (shared with ``signals``)."""
    group = parser.add_argument_group("noise")
    group.add_argument("--housing", metavar="FILE|NAME",
                       help="housing model: a measured FRF (.csv: frequency, magnitude or "
                            "magnitude[dB]) or modes (.toml: [[mode]] frequency, quality, gain; "
                            "with mass and radius a radiating housing, [[mode]] modal_mass, "
                            "order, docs/noise.md), or a shipped one: SPA-noise (the housing "
                            "of Fig.6.5/6.10), SPA-noise-bench (the bench of Fig.6.13); "
                            "default a small rigid radiator, pressure ∝ dF/dt")
    group.add_argument("--distance", default="0.3m", help="microphone distance (default 0.3m)")
    group.add_argument("--calibrate", metavar="LEVEL:SIGNAL@F",
                       help='one measured level, e.g. "80dBA:x2@1kHz" (at 30 cm; '
                            '"80dBA@0.5m:x2@1kHz" for another distance)')
    group.add_argument("--friction-path", action="store_true",
                       help="add the friction force, the secondary path (§6.1.2)")
    add_periods_option(group, "periods analysed after settling (default 8)")


def noise_options(args) -> dict:
    """The noise group as keyword arguments of the noise functions."""
    from .. import noise

    return {"housing": None if args.housing is None else noise.load_housing(args.housing),
            "distance": bounded(positive(read_quantity(args.distance, "distance",
                                                       "--distance"), "--distance"),
                                "--distance", *noise.DISTANCE_RANGE, "m"),
            "calibration": None if args.calibrate is None
            else noise.Calibration.parse(args.calibrate),
            "include_friction": args.friction_path, "periods": periods(args)}


def checked_motors(motor, signals) -> list:
    """``motor`` with each signal, refused (one line) if the amplifier cannot deliver it."""
    from ..experiments.compare import check_drive

    motors = [motor.with_drive(signal) for signal in signals]
    for candidate in motors:
        check_drive(candidate)
    return motors


def run(args) -> int:
    from .. import noise

    targets = output_targets(args)
    options = noise_options(args)
    motor = load_motor_from(args)
    motors = checked_motors(motor, drive_signals(motor, args))
    calibration = options["calibration"]
    estimates = noise.noise_estimates(motors, **options,
                                      progress=lambda items: progress(items, args, "noise"))
    if targets["plot"] is not None:
        noise.plot_noise(estimates, targets["plot"])
    if args.json:
        payloads = [{**e.to_dict(), **motor_source(args, motor),
                     "calibration": None if calibration is None else str(calibration)}
                    for e in estimates]
        print_json(payloads[0] if len(payloads) == 1 else payloads)
        report_written(args, targets["plot"])
        return 0
    scale = f"calibrated by {calibration}" if calibration else "relative: not calibrated"
    print(f"{motor.name}: sound level at {shown(options['distance'], 'cm', 'g')} ({scale}, "
          f"{estimates[0].housing} housing)")
    for estimate in estimates:
        signal = estimate.signal
        delay = f" +{shown(signal['dead_time'], 'ms', '.3g')}" if signal["dead_time"] else ""
        bands = ", ".join(f"{band.nominal:g}" for band, _ in estimate.dominant_bands())
        paths = "" if len(estimate.path_pressure) == 1 else "  (" + ", ".join(
            f"{path} {level:.1f}" for path, level in estimate.path_levels().items()) + ")"
        if estimate.inaudible:  # §6.2.4: every line above the hearing limit
            print(f"  {signal['type']:<12} {shown(signal['frequency'], 'Hz', '7.4g')}{delay:<10} "
                  f"inaudible: {estimate.ultrasonic_dba:.1f} {estimate.unit} above 20 kHz, "
                  + (f"{estimate.audible_dba:.1f} below" if math.isfinite(estimate.audible_dba)
                     else "no line below"))
            continue
        print(f"  {signal['type']:<12} {shown(signal['frequency'], 'Hz', '7.4g')}{delay:<10} "
              f"{estimate.dba:6.1f} {estimate.unit}{paths}; fundamental "
              f"{shown(estimate.acoustic_fundamental, 'Hz', '.4g')}; loudest bands {bands} Hz")
    report_written(args, targets["plot"])
    return 0
