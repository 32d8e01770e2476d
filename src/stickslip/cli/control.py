"""`stickslip control position|track|tribotronic`: closed loops on the motor (§2.2.5, §8.4,
§8.5)."""

from __future__ import annotations

import math

from ..errors import ConfigError
from .common import print_json, shown, write_dataset
from .options import (add_motor_options, add_output_options, load_motor_from, motor_source,
                      output_targets, read_quantity, report_written)

LOADS = ("none", "constant", "gravity")


def register(subparsers) -> None:
    parser = subparsers.add_parser("control", help="closed loops: positioning, tribotronic loop")
    commands = parser.add_subparsers(dest="control_command", metavar="COMMAND")
    commands.required = True

    position = commands.add_parser(
        "position", help="reach a target position: stepping, then scanning mode (§2.2.5)",
        description="Closed-loop positioning of the moving mass: bursts of drive patterns "
                    "towards the target, then the scanning mode (a slow voltage ramp the moving "
                    "mass follows stuck) to the sensor resolution.")
    add_motor_options(position)
    position.add_argument("--target", required=True, help="target position, e.g. 2mm or -50um")
    position.add_argument("--resolution", default="10nm",
                          help="sensor resolution (encoder count), default 10nm")
    position.add_argument("--noise", default="0m", help="sensor rms noise (default 0)")
    position.add_argument("--delay", default="0s", help="sensor delay (default 0)")
    position.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    position.add_argument("--tolerance",
                          help="settled within this error (default the sensor resolution)")
    position.add_argument("--load", choices=LOADS, default="none",
                          help="load on the moving mass: a constant force (--force) or gravity "
                               "(--angle from horizontal)")
    position.add_argument("--force", default="0N", help="constant load force (with --load "
                                                        "constant; negative opposes forward)")
    position.add_argument("--angle", default="90deg", help="mounting angle of --load gravity")
    position.add_argument("--stroke", help="the mechanism's travel: a target beyond is refused")
    position.add_argument("--max-time", default="10s", help="simulated time allowed (10s)")
    add_output_options(position, out=(".nc", ".zarr"),
                       out_help="write the loop's history (one row per action)")
    position.set_defaults(handler=run_position)

    track = commands.add_parser(
        "track", help="resonance tracking of a two-mode motor under a drifting mode (§8.4)",
        description="Run a two-mode (ultrasonic) motor, e.g. --preset US-SPA, in blocks of cycles while one mode's "
                    "frequency drifts; compare the drive tuned once at the start with the drive "
                    "that measures the mode again after each block and retunes C, D and Φ "
                    "(Eq.6.11), and with the undrifted motor.")
    add_motor_options(track)
    track.add_argument("--drift", default="2%", help="drift of the mode over the run (2%%)")
    track.add_argument("--mode", type=int, default=1, help="the drifting mode, 1 or 2 (1)")
    track.add_argument("--blocks", type=int, default=10, help="blocks of the run (10)")
    track.add_argument("--cycles-per-block", type=int, default=200,
                       help="drive cycles per block (200)")
    add_output_options(track, out=(".nc", ".zarr"), out_help="write the per-block speeds")
    track.set_defaults(handler=run_track)

    tribotronic = commands.add_parser(
        "tribotronic", help="3rd-body layer over 1e6 cycles: open-loop signals vs the loop (§8.5)",
        description="On a pin-on-pad motor (e.g. --preset SPA-tribometer), compare open-loop "
                    "sharp (x²), open-loop smooth (QST) and the tribotronic "
                    "loop that forms the 3rd-body layer with the sharp signal, keeps it with "
                    "the smooth one and switches back when the speed drops (a surrogate of the "
                    "full model; the layer model's parameters are assumptions, see "
                    "docs/control.md).")
    add_motor_options(tribotronic)
    tribotronic.add_argument("--cycles", type=float, default=1e6,
                             help="operating cycles studied (1e6)")
    tribotronic.add_argument("--block", type=float, default=1e3,
                             help="cycles between two decisions of the loop (1e3)")
    tribotronic.add_argument("--sharp", default="x2", help="the sharp signal (x2)")
    tribotronic.add_argument("--smooth", default="qst3", help="the smooth signal (qst3)")
    add_output_options(tribotronic, out=(".csv",),
                       out_help="write the per-block history of the three strategies")
    tribotronic.set_defaults(handler=run_tribotronic)


def _load(args):
    from ..motor import Load

    if args.load == "constant":
        return Load("constant", force=read_quantity(args.force, "force", "--force"))
    if args.load == "gravity":
        from ..units import quantity

        return Load("gravity", angle=quantity(args.angle, "rad", "--angle"))
    return None


def run_position(args) -> int:
    from ..control import Sensor, position
    from ..units import quantity

    targets = output_targets(args)
    motor = load_motor_from(args)
    target = quantity(args.target, "m", "--target")
    sensor = Sensor(read_quantity(args.resolution, "length", "--resolution"),
                    quantity(args.noise, "m", "--noise"), quantity(args.delay, "s", "--delay"),
                    args.seed)
    tolerance = None if args.tolerance is None else read_quantity(args.tolerance, "length",
                                                                  "--tolerance")
    stroke = None if args.stroke is None else read_quantity(args.stroke, "length", "--stroke")
    max_time = quantity(args.max_time, "s", "--max-time")
    result = position(motor, target, sensor, tolerance=tolerance, load=_load(args),
                      stroke=stroke, record=targets["plot"] is not None, max_time=max_time)
    summary = result.summary
    if targets["out"] is not None:
        write_dataset(result.history, targets["out"], "stickslip closed-loop positioning",
                      what="control position", metrics=summary)
    if targets["plot"] is not None:
        from ..control.plots import plot_positioning

        plot_positioning(result, targets["plot"])
    if args.json:
        print_json({"motor": motor.name, **motor_source(args, motor), **summary})
    else:
        state = "settled" if summary["converged"] else "NOT settled"
        print(f"{motor.name}: target {shown(target, 'µm', '.6g')}, {state} at "
              f"{shown(summary['final_position'], 'µm', '.6g')}")
        print(f"  final error     {shown(summary['final_error'], 'nm', '.4g')} "
              f"(sensor resolution {shown(summary['resolution'], 'nm', '.4g')})")
        if summary["converged"]:
            print(f"  time to target  {shown(summary['time_to_target'], 'ms', '.4g')}")
        print(f"  patterns        {summary['patterns']} in {summary['actions']} actions; "
              f"scanning voltage held {shown(summary['scan_voltage'], 'V', '.4g')}")
    report_written(args, targets["out"], targets["plot"])
    return 0 if summary["converged"] else 1


def _fraction(text: str, option: str) -> float:
    from ..units import quantity

    value = quantity(text, "dimensionless", option)
    if not math.isfinite(value):
        raise ConfigError(f"{option}: must be finite, got {text!r}")
    return value


def run_track(args) -> int:
    from ..control.tracking import tracking_study

    targets = output_targets(args)
    motor = load_motor_from(args)
    if args.mode not in (1, 2):
        raise ConfigError(f"--mode: 1 or 2, got {args.mode}")
    study = tracking_study(motor, _fraction(args.drift, "--drift"), args.blocks,
                           args.cycles_per_block, args.mode - 1)
    if targets["out"] is not None:
        write_dataset(study, targets["out"], "stickslip resonance tracking",
                      what="control track", metrics=dict(study.attrs))
    if targets["plot"] is not None:
        from ..control.plots import plot_tracking

        plot_tracking(study, targets["plot"])
    report = {"motor": motor.name, **motor_source(args, motor), **study.attrs,
              "speed_undrifted": float(study["speed_undrifted"].values[-1]),
              "speed_fixed": float(study["speed_fixed"].values[-1]),
              "speed_tracked": float(study["speed_tracked"].values[-1]),
              "tracked_frequency": float(study["tracked_frequency"].values[-1])}
    if args.json:
        print_json(report)
    else:
        print(f"{motor.name}: mode {args.mode} drifts {study.attrs['drift'] * 100:.3g} % over "
              f"{args.blocks} blocks of {args.cycles_per_block} cycles")
        for name in ("undrifted", "fixed", "tracked"):
            print(f"  {name:9s} last block {shown(report['speed_' + name], 'mm/s', '8.3g')}")
        print(f"  last third, against the undrifted motor: fixed drive "
              f"{study.attrs['fixed_speed_ratio'] * 100:.1f} %, tracked drive "
              f"{study.attrs['tracked_speed_ratio'] * 100:.1f} % (tracked at "
              f"{shown(report['tracked_frequency'], 'kHz', '.5g')})")
    report_written(args, targets["out"], targets["plot"])
    return 0


def run_tribotronic(args) -> int:
    from ..control.tribotronic import compare_strategies

    targets = output_targets(args)
    if not (math.isfinite(args.cycles) and args.cycles >= 1):
        raise ConfigError(f"--cycles: must be >= 1, got {args.cycles:g}")
    if not (math.isfinite(args.block) and 1 <= args.block <= args.cycles):
        raise ConfigError(f"--block: must be between 1 and --cycles, got {args.block:g}")
    motor = load_motor_from(args)
    studies = compare_strategies(motor, args.sharp, args.smooth, args.cycles, args.block)
    strategies = [key for key in studies if key != "surrogates"]
    if targets["out"] is not None:
        _write_history(studies, strategies, targets["out"])
    if targets["plot"] is not None:
        from ..control.plots import plot_tribotronic

        plot_tribotronic([studies[key] for key in strategies], targets["plot"])
    if args.json:
        print_json({"motor": motor.name, **motor_source(args, motor),
                    "strategies": {key: studies[key].summary for key in strategies}})
    else:
        print(f"{motor.name}: {args.cycles:.3g} operating cycles, sharp {args.sharp}, smooth "
              f"{args.smooth} (3rd-body layer surrogate, assumptions in docs/control.md)")
        print(f"  {'strategy':8s} {'speed':>11s} {'variation':>9s} {'wear':>10s} "
              f"{'fragments':>9s} {'lifetime':>12s}")
        for key in strategies:
            s = studies[key].summary
            print(f"  {key:8s} {shown(s['mean_speed'], 'mm/s', '8.3g')} "
                  f"{s['speed_variation'] * 100:8.2f}% {s['wear_volume'] * 1e9:7.3g} mm³ "
                  f"{s['fragmentations']:9d} {s['lifetime']:12.4g}")
    report_written(args, targets["out"], targets["plot"])
    return 0


def _write_history(studies, strategies, path) -> None:
    from ..outputs import write_text

    lines = ["strategy,cycles,speed[m/s],signal_role,coverage,wear_volume[m^3]"]
    for key in strategies:
        study = studies[key]
        lines += [f"{key},{c:.10g},{v:.10g},{r},{t:.10g},{w:.10g}" for c, v, r, t, w in
                  zip(study.cycles, study.speed, study.role, study.coverage, study.wear_volume)]
    write_text(path, "\n".join(lines) + "\n")
