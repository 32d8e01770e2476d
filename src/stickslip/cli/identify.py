"""``stickslip identify``: fit motor parameters to measured targets (docs/identify.md)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..inputs import read_text
from ..outputs import output_lock
from .common import print_json
from .options import (DEFAULT_PRESET, add_motor_options, add_output_options,
                      add_progress_option, add_workers_option, load_motor_from, report_written,
                      show_progress, workers)

STORE_NAME = "evaluations.partial.jsonl"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "identify", help="fit motor parameters to measurements (a targets file)",
        description="Fit the [[free]] parameters of a motor to the [[target]] values of a "
                    "targets file (docs/identify.md): a global stage (differential evolution or "
                    "multi-start), then bounded least squares (or a minimax fit of the worst "
                    "residual), evaluations in parallel. "
                    "Writes into --out the fitted motor file (motor.toml), residual, parameter, "
                    "correlation and sensitivity tables (CSV and report.md), plots and "
                    "summary.json. An interrupted run resumes when rerun with the same "
                    "arguments.")
    parser.add_argument("targets", metavar="TARGETS.toml", help="targets file")
    add_motor_options(parser)
    add_output_options(parser, out="DIR", out_required=True, plot=None,
                       out_help="folder of the fitted motor file, tables, plots and summary")
    add_workers_option(parser)
    add_progress_option(parser)
    parser.add_argument("--method", choices=("differential_evolution", "multistart"),
                        default="differential_evolution",
                        help="global stage before least squares (default differential_evolution)")
    parser.add_argument("--objective", choices=("least_squares", "minimax"),
                        default="least_squares",
                        help="least_squares: the cost ½Σr² (default); minimax: the largest "
                             "|residual|, so that every target ends within its uncertainty "
                             "where the targets allow it")
    parser.add_argument("--samples", type=int,
                        help="multistart: Sobol points (default: 8 per free parameter)")
    parser.add_argument("--starts", type=int, default=2,
                        help="local runs from the best global points (default 2)")
    parser.add_argument("--no-sensitivity", action="store_true",
                        help="skip the global sensitivity analysis (Morris)")
    parser.set_defaults(handler=run)


def run(args) -> int:
    import json

    from ..config import load_motor, preset_text
    from ..identify import identify, load_targets
    from ..identify.report import check_folder, write_report

    processes = workers(args)
    for name, least in (("samples", 0), ("starts", 1)):
        value = getattr(args, name)
        if value is not None and value < least:
            raise ConfigError(f"--{name} must be >= {least}, got {value}")
    if args.environment is not None:
        raise ConfigError("--environment: identify fits the motor file as written (the fitted "
                          "file is that file with the fitted values); give --environment to "
                          "the commands that run the fitted motor")
    # The motor named on the command line first (its mistakes read as in every command), else
    # the targets file's own motor, else the default preset.
    motor = load_motor_from(args) if args.preset or args.config else None
    targets = load_targets(args.targets)
    preset = args.preset or (None if args.config else targets.motor or DEFAULT_PRESET)
    folder = check_folder(args.out, targets.targets, args.overwrite)
    motor = motor or load_motor(preset=preset)
    text = read_text(args.config, "motor file") if args.config else preset_text(preset)
    try:
        folder.mkdir(exist_ok=True)
    except OSError as error:
        raise ConfigError(f"--out {folder}: cannot create the folder ({error.strerror})") from None
    store = folder / STORE_NAME
    # One identification per folder at a time: a second one on the same --out is refused.
    with output_lock(store):
        if args.overwrite and store.exists():
            store.unlink()
        fit = identify(motor, targets, workers=processes, store=store, method=args.method,
                       samples=args.samples, starts=args.starts, objective=args.objective,
                       sensitivity=not args.no_sensitivity, progress=show_progress(args))
        written = write_report(fit, folder, overwrite=True, motor_text=text)
        store.unlink()
    if args.json:
        report_written(args, *(written[name] for name in sorted(written)))
        print_json(json.loads(Path(written["summary.json"]).read_text()))
        return 0
    print(f"{motor.name} against {targets.name}: cost {fit.cost:.4g}, worst residual "
          f"{fit.worst:.3g} after {fit.evaluations} evaluations ({fit.seconds:.1f} s)")
    for f in fit.problem.free:
        sigma = fit.standard_errors[f.path]
        print(f"  {f.path:<34} {fit.values[f.path]:12.5g} ± {sigma:.3g}")
    for warning in fit.warnings:
        print(f"  warning: {warning}")
    report_written(args, *(written[name] for name in sorted(written)))
    return 0
