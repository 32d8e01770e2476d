"""``stickslip platform``: move a multi-motor platform (the 3-DoF M-SPA, Fig.7.8) to a pose."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import ConfigError
from .common import print_json, shown, write_dataset
from .options import (DATASET_FORMATS, add_drive_options, add_output_options,
                      add_progress_option, motor_with_drive, output_targets, read_quantity,
                      report_written)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "platform", help="move a multi-motor platform to a target pose (3-DoF M-SPA)",
        description="Calibrate the platform's step (all motors forward, then backward), turn "
                    "--target z,θx,θy into per-motor step counts and directions through the "
                    "kinematic map, simulate the move and report the pose reached. --json "
                    "prints target, steps [counts per motor, signed], calibration [m per "
                    "period], pose and pose_error [m, rad, rad] and resolution (the tilt of one "
                    "step of one motor [rad]).")
    parser.add_argument("platform_file", metavar="PLATFORM.toml",
                        help="platform file (e.g. stickslip/data/platforms/MSPA-3dof.toml)")
    parser.add_argument("--target", required=True, metavar="Z,θX,θY",
                        help="target pose, e.g. 20um,100urad,-50urad (bare numbers: m, rad)")
    parser.add_argument("--calibration-periods", type=int, default=6,
                        help="periods of each calibration run (default 6)")
    add_drive_options(parser, exclude=("direction",))  # each motor's direction: the plan
    add_output_options(parser, out=DATASET_FORMATS, out_help="write the time series of the move")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def parse_target(text: str) -> np.ndarray:
    """``z,θx,θy`` as SI floats (m, rad, rad)."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) != 3 or not all(parts):
        raise ConfigError(f"--target: expected z,θx,θy (three values), got {text!r:.60}")
    return np.array([read_quantity(parts[0], "length", "--target z"),
                     read_quantity(parts[1], "angle", "--target θx"),
                     read_quantity(parts[2], "angle", "--target θy")])


def with_drive(platform, args):
    """The platform with the command line's drive options applied to every motor."""
    mounts = tuple(dataclasses.replace(m, motor=motor_with_drive(args, m.motor))
                   for m in platform.mounts)
    return dataclasses.replace(platform, mounts=mounts)


def run(args) -> int:
    from ..mechanisms.platform import (calibrate, load_platform, move_report, plan,
                                       plot_platform, simulate_platform)

    target = parse_target(args.target)
    targets = output_targets(args)
    platform = with_drive(load_platform(args.platform_file), args)
    calibration = calibrate(platform, args.calibration_periods)
    moves = plan(platform, target, calibration)
    data = simulate_platform(platform, moves["schedule"])
    report = move_report(platform, data, target, moves, calibration)
    if targets["out"] is not None:
        write_dataset(data, targets["out"], f"stickslip platform move of {platform.name}",
                      what="platform")
    if targets["plot"] is not None:
        plot_platform(data, targets["plot"], target)
    if args.json:
        print_json({"platform": platform.name, **report})
        report_written(args, targets["out"], targets["plot"])
        return 0
    z, tx, ty = report["pose"]
    print(f"{platform.name}: {len(platform.mounts)} motors, target z {shown(target[0], 'µm', '.4g')}, "
          f"θx {shown(target[1], 'µrad', '.4g')}, θy {shown(target[2], 'µrad', '.4g')}")
    print(f"  calibrated step            {shown(calibration.forward_step, 'µm', '10.4f')} up, "
          f"{shown(-calibration.backward_step, 'µm', '.4f')} down per period")
    for name, steps in zip(report["motors"], report["steps"]):
        print(f"  {name:<26} {steps:+6d} steps")
    print(f"  reached                    z {shown(z, 'µm', '.4g')}, θx {shown(tx, 'µrad', '.4g')}, "
          f"θy {shown(ty, 'µrad', '.4g')}")
    print(f"  resolution                 {shown(report['resolution'], 'µrad', '10.3f')} "
          f"(one step of one motor)")
    report_written(args, targets["out"], targets["plot"])
    return 0
