"""``stickslip run PROTOCOL.toml``: run an experiment protocol (docs/protocols.md)."""

from __future__ import annotations

from pathlib import Path

from ..cf import DATASET_SUFFIXES, write_dataset
from ..errors import ConfigError
from ..units import quantity
from .common import add_motor_arguments, add_output_arguments, print_json, writable_path


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run", help="run an experiment protocol (drive, reverse, hold, load, scan steps)",
        description="Run the steps of a protocol file one after the other, each from the state "
                    "the previous one left, and report each step's travel and speed. The motor "
                    "is the protocol's preset or config, else --preset/--config, else SPA35XS.")
    parser.add_argument("protocol", metavar="PROTOCOL.toml", help="protocol file")
    add_motor_arguments(parser)
    parser.add_argument("--step", help="time step, e.g. 1us (default: the protocol's "
                                       "time_step, else automatic)")
    parser.add_argument("--out", metavar="FILE", help="write the time series (.nc or .zarr)")
    add_output_arguments(parser, plot=False)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..config import load_motor
    from ..protocols import load_protocol, run_protocol, step_metrics

    if args.out is not None and Path(args.out).suffix not in DATASET_SUFFIXES:
        raise ConfigError(f"--out: unknown format {Path(args.out).suffix!r}; use .nc or .zarr")
    target = None if args.out is None else writable_path(args.out, args.overwrite)
    step = None if args.step is None else quantity(args.step, "s", "--step")
    protocol = load_protocol(args.protocol)
    if args.preset is not None or args.config is not None:
        motor = load_motor(preset=args.preset, config=args.config)
    else:
        motor = protocol.motor()
    dataset = run_protocol(motor, protocol, step)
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
        return 0
    print(f"{motor.name}: {protocol.name or Path(args.protocol).name}, "
          f"{dataset.sizes['protocol_step']} steps, {float(dataset['time'][-1]) * 1e3:.4g} ms")
    print(f"  {'#':>3}  {'step':<44} {'travel':>10}  {'speed':>10}")
    for k in range(dataset.sizes["protocol_step"]):
        print(f"  {k:>3}  {str(dataset['step_description'].values[k]):<44} "
              f"{float(dataset['step_distance'][k]) * 1e6:8.3f} µm "
              f"{float(dataset['step_mean_speed'][k]) * 1e3:8.3f} mm/s")
    if target is not None:
        print(f"  wrote {target}")
    return 0
