"""``stickslip run PROTOCOL.toml``: run an experiment protocol (docs/protocols.md)."""

from __future__ import annotations

from pathlib import Path

from ..units import quantity
from .common import print_json, write_dataset
from .options import (DATASET_FORMATS, add_motor_options, add_output_options,
                      add_progress_option, load_motor_from, output_targets, progress_callback,
                      report_written)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="run an experiment protocol (drive, reverse, hold, load, scan steps)",
        description="Run the steps of a protocol file one after the other, each from the state "
                    "the previous one left, and report each step's travel and speed. The motor "
                    "is the protocol's preset or config, else --preset/--config, else SPA35XS.")
    parser.add_argument("protocol", metavar="PROTOCOL.toml", help="protocol file")
    add_motor_options(parser)
    parser.add_argument("--step", help="time step, e.g. 1us (default: the protocol's "
                                       "time_step, else automatic)")
    add_output_options(parser, out=DATASET_FORMATS, plot=None, out_help="write the time series")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..protocols import load_protocol, run_protocol, step_metrics

    target = output_targets(args)["out"]
    step = None if args.step is None else quantity(args.step, "s", "--step")
    given = args.preset is not None or args.config is not None
    motor = load_motor_from(args) if given else None  # the command line's motor first
    protocol = load_protocol(args.protocol)
    if motor is None:
        motor = protocol.motor()
    with progress_callback(args, "protocol", unit="step") as report:
        dataset = run_protocol(motor, protocol, step, progress=report)
    metrics = step_metrics(dataset)
    if target is not None:
        title = f"stickslip protocol {protocol.name or Path(args.protocol).name} on {motor.name}"
        write_dataset(dataset, target, title, what=f"run {Path(args.protocol).name}",
                      metrics=metrics)
    if args.json:
        steps = [{key.removeprefix("step_"): dataset[key].values[k].item()
                  for key in dataset.data_vars if dataset[key].dims == ("protocol_step",)}
                 for k in range(dataset.sizes["protocol_step"])]
        print_json({"motor": motor.name, "protocol": str(args.protocol), "steps": steps,
                    "out": None if target is None else str(target)})
        report_written(args, target)
        return 0
    print(f"{motor.name}: {protocol.name or Path(args.protocol).name}, "
          f"{dataset.sizes['protocol_step']} steps, {float(dataset['time'][-1]) * 1e3:.4g} ms")
    print(f"  {'#':>3}  {'step':<44} {'travel':>10}  {'speed':>10}")
    for k in range(dataset.sizes["protocol_step"]):
        print(f"  {k:>3}  {str(dataset['step_description'].values[k]):<44} "
              f"{float(dataset['step_distance'][k]) * 1e6:8.3f} µm "
              f"{float(dataset['step_mean_speed'][k]) * 1e3:8.3f} mm/s")
    report_written(args, target)
    return 0
