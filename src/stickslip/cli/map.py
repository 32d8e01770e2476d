"""``stickslip map``: speed map over frequency × voltage, both directions (Fig.2.10)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..units import linspace_spec, quantity
from ..outputs import output_lock, write_dataset
from .common import add_motor_arguments, print_json, writable_path

DATASET_SUFFIXES = (".nc", ".zarr")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "map", help="speed map over actuation frequency × voltage (both directions)",
        description="Steady-state mean speed at every (frequency, voltage) in both directions, "
                    "in parallel; an interrupted map resumes where it stopped when rerun with "
                    "the same arguments.")
    add_motor_arguments(parser)
    parser.add_argument("--frequencies", required=True, metavar="START:STOP:N",
                        help="pattern frequencies, e.g. 100Hz:3kHz:30")
    parser.add_argument("--voltages", required=True, metavar="START:STOP:N",
                        help="voltages ΔV, e.g. 10V:150V:15")
    parser.add_argument("--directions", choices=("both", "1", "-1"), default="both")
    parser.add_argument("--delay", help="dead time after each pattern (default: the motor's)")
    parser.add_argument("--out", required=True, metavar="FILE", help="result Dataset (.nc or .zarr)")
    parser.add_argument("--plot", metavar="FILE", help="heatmap PNG")
    parser.add_argument("--curves", metavar="FILE", help="speed-vs-frequency PNG (Fig.2.8)")
    parser.add_argument("--workers", type=int, help="processes (default: one per core)")
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=run)


def partial_store(out: Path) -> Path:
    """Where the finished points of an unfinished map are kept."""
    return out.with_name(out.name + ".partial.jsonl")


def run(args) -> int:
    from ..config import load_motor
    from ..experiments.speedmap import plot_speed_curves, plot_speed_map, speed_map

    frequencies = linspace_spec(args.frequencies, "Hz", "--frequencies")
    voltages = linspace_spec(args.voltages, "V", "--voltages")
    if frequencies[0] <= 0:
        raise ConfigError("--frequencies: must be > 0")
    out = Path(args.out)
    if out.suffix not in DATASET_SUFFIXES:
        raise ConfigError(f"--out: unknown format {out.suffix!r}; use .nc or .zarr")
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    targets = [writable_path(p, args.overwrite) for p in (args.out, args.plot, args.curves)
               if p is not None]
    motor = load_motor(preset=args.preset, config=args.config)
    dead_time = None if args.delay is None else quantity(args.delay, "s", "--delay")
    directions = (1, -1) if args.directions == "both" else (int(args.directions),)
    store = partial_store(out)
    # The lock on the final file covers its partial store: a second map on the same --out is
    # refused while this one runs. --overwrite replaces the final file only: a partial store of
    # the same map is resumed, one of other arguments restarted (sweep.Store).
    with output_lock(out):
        dataset = speed_map(motor, frequencies, voltages, directions=directions,
                            dead_time=dead_time, store=store, workers=args.workers,
                            progress=not args.quiet, restart_other=args.overwrite)
        write_dataset(dataset, out, overwrite=args.overwrite)
        store.unlink()
    if args.plot:
        plot_speed_map(dataset, args.plot)
    if args.curves:
        plot_speed_curves(dataset, args.curves)
    speeds = dataset["mean_speed"]
    summary = {
        "motor": motor.name, "out": str(out), "points": int(speeds.size),
        "max_speed": {int(d): float(abs(speeds.sel(direction=d)).max()) for d in directions},
        "threshold_voltage": {int(d): dataset["threshold_voltage"].sel(direction=d).values
                              for d in directions},
        "frequency": frequencies,
    }
    if args.json:
        print_json(summary)
    else:
        print(f"{motor.name}: {speeds.size} points -> {out}")
        for d in directions:
            print(f"  direction {d:+d}: max |speed| {summary['max_speed'][d] * 1e3:.3g} mm/s")
        for path in targets[1:]:
            print(f"  wrote {path}")
    return 0
