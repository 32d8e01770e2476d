"""``stickslip map``: speed map over frequency × voltage, both directions (Fig.2.10)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..outputs import output_lock
from .common import in_unit, print_json, write_dataset
from .options import (DATASET_FORMATS, FIGURE_FORMATS, add_drive_options, add_motor_options,
                      add_output_options, add_progress_option, add_workers_option,
                      motor_with_drive, output_path, output_targets, read_grid, report_written,
                      show_progress, workers)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "map", help="speed map over actuation frequency × voltage (both directions)",
        description="Steady-state mean speed at every (frequency, voltage) in both directions, "
                    "in parallel; an interrupted map resumes where it stopped when rerun with "
                    "the same arguments.")
    add_motor_options(parser)
    add_drive_options(parser, exclude=("frequency", "voltage", "direction"))
    parser.add_argument("--frequencies", required=True, metavar="START:STOP:N[log]",
                        help="pattern frequencies, e.g. 100Hz:3kHz:30")
    parser.add_argument("--voltages", required=True, metavar="START:STOP:N[log]",
                        help="voltages ΔV, e.g. 10V:150V:15")
    parser.add_argument("--directions", choices=("both", "1", "-1"), default="both")
    add_workers_option(parser)
    add_output_options(parser, out=DATASET_FORMATS, out_required=True,
                       out_help="the speed map Dataset")
    parser.add_argument("--curves", metavar="FILE",
                        help=f"speed-vs-frequency figure, Fig.2.8 ({'/'.join(FIGURE_FORMATS)})")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def partial_store(out: Path) -> Path:
    """Where the finished points of an unfinished map are kept."""
    return out.with_name(out.name + ".partial.jsonl")


def partial_grid(out: Path) -> Path:
    """The zarr grid a ``.zarr`` map fills while it runs (``map.zarr.partial.zarr``)."""
    return out.with_name(out.name + ".partial.zarr")


def run(args) -> int:
    from ..experiments.speedmap import plot_speed_curves, plot_speed_map, speed_map

    frequencies = read_grid(args.frequencies, "frequency", "--frequencies")
    voltages = read_grid(args.voltages, "voltage", "--voltages")
    if frequencies[0] <= 0:
        raise ConfigError("--frequencies: must be > 0")
    targets = output_targets(args)
    out = targets["out"]
    curves = output_path(args.curves, FIGURE_FORMATS, "--curves", args.overwrite)
    motor = motor_with_drive(args)
    directions = (1, -1) if args.directions == "both" else (int(args.directions),)
    store = partial_store(out)
    # The lock on the final file covers its partial store: a second map on the same --out is
    # refused while this one runs. --overwrite replaces the final file only: a partial store of
    # the same map is resumed, one of other arguments restarted (sweep.Store).
    # A .zarr map is written point by point into its partial grid while it runs (readable
    # meanwhile; zarrgrid), then replaced by the finished map with its derived variables.
    processes = workers(args)
    with output_lock(out):
        grid = None
        if out.suffix == ".zarr":
            from ..experiments.zarrgrid import speed_map_grid

            grid = speed_map_grid(partial_grid(out), motor, frequencies, voltages, directions)
        dataset = speed_map(motor, frequencies, voltages, directions=directions, store=store,
                            workers=processes, progress=show_progress(args),
                            restart_other=args.overwrite, sink=grid)
        write_dataset(dataset, out, f"stickslip speed map of {motor.name}", what="map")
        store.unlink()
        if grid is not None:
            grid.remove()
    if targets["plot"] is not None:
        plot_speed_map(dataset, targets["plot"])
    if curves is not None:
        plot_speed_curves(dataset, curves)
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
        print(f"{motor.name}: {speeds.size} points")
        for d in directions:
            print(f"  direction {d:+d}: max |speed| "
                  f"{in_unit(summary['max_speed'][d], 'mm/s'):.3g} mm/s")
    report_written(args, out, targets["plot"], curves)
    return 0
