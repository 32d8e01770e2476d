"""``stickslip datasheet``: an HTML page of a motor's figures and headline numbers."""

from __future__ import annotations

from pathlib import Path

from ..errors import OutputExistsError
from .options import (add_motor_options, add_output_options, add_progress_option,
                      add_workers_option, load_motor_from, read_grid, report_written,
                      show_progress, workers)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "datasheet", help="HTML datasheet: speed map, load/power curves, FRF, admittance",
        description="Compute a motor's speed map, load and power curves, transfer function and "
                    "admittance and write DIR/index.html with the figures and a table of "
                    "headline numbers.")
    add_motor_options(parser)
    parser.add_argument("--frequencies", metavar="START:STOP:N[log]",
                        help="speed-map frequencies (default 0.1 to 1.5 times the drive's, 13)")
    parser.add_argument("--voltages", metavar="START:STOP:N[log]",
                        help="speed-map voltages (default 0.02 to 1 times the drive's, 10)")
    add_workers_option(parser)
    add_output_options(parser, out="DIR", out_required=True, plot=None, json=False,
                       out_help="output folder of index.html and its figures")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..experiments.datasheet import FIGURES, write_datasheet

    folder = Path(args.out)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"{folder} exists and is not a folder")
    for name in ("index.html", *FIGURES):
        if (folder / name).exists() and not args.overwrite:
            raise OutputExistsError(f"{folder / name} exists; pass --overwrite to replace it")
    grids = {name: None if text is None else read_grid(text, kind, f"--{name}")
             for name, kind, text in (("frequencies", "frequency", args.frequencies),
                                      ("voltages", "voltage", args.voltages))}
    motor = load_motor_from(args)
    page = write_datasheet(motor, folder, **grids, workers=workers(args),
                           progress=show_progress(args))
    print(f"{motor.name}: datasheet")
    report_written(args, page, *(folder / name for name in FIGURES if (folder / name).exists()))
    return 0
