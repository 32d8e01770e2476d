"""``stickslip identify``: fit motor parameters to measured targets (docs/identify.md)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from .common import add_motor_arguments, print_json

STORE_NAME = "evaluations.partial.jsonl"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "identify", help="fit motor parameters to measurements (a targets file)",
        description="Fit the [[free]] parameters of a motor to the [[target]] values of a "
                    "targets file (docs/identify.md): a global stage (differential evolution or "
                    "multi-start), then bounded least squares, evaluations in parallel. "
                    "Writes into --out the fitted motor file (motor.toml), residual, parameter, "
                    "correlation and sensitivity tables (CSV and report.md), plots and "
                    "summary.json. An interrupted run resumes when rerun with the same "
                    "arguments.")
    parser.add_argument("targets", metavar="TARGETS.toml", help="targets file")
    add_motor_arguments(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--workers", type=int, help="processes (default: one per core)")
    parser.add_argument("--method", choices=("differential_evolution", "multistart"),
                        default="differential_evolution",
                        help="global stage before least squares (default differential_evolution)")
    parser.add_argument("--samples", type=int,
                        help="multistart: Sobol points (default: 8 per free parameter)")
    parser.add_argument("--starts", type=int, default=2,
                        help="least-squares runs from the best global points (default 2)")
    parser.add_argument("--no-sensitivity", action="store_true",
                        help="skip the global sensitivity analysis (Morris)")
    parser.add_argument("--json", action="store_true", help="print summary.json")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=run)


def run(args) -> int:
    import json

    from ..config import load_motor, preset_text
    from ..identify import identify, load_targets
    from ..identify.report import check_folder, write_report

    for name in ("workers", "samples", "starts"):
        value = getattr(args, name)
        if value is not None and value < (0 if name == "samples" else 1):
            raise ConfigError(f"--{name} must be >= {0 if name == 'samples' else 1}, got {value}")
    targets = load_targets(args.targets)
    preset = args.preset
    if preset is None and args.config is None:
        if targets.motor is None:
            raise ConfigError(f"{args.targets}: no motor = \"PRESET\" in it; give --preset or "
                              f"--config")
        preset = targets.motor
    folder = check_folder(args.out, targets.targets, args.overwrite)
    motor = load_motor(preset=preset, config=args.config)
    text = Path(args.config).read_text(encoding="utf-8") if args.config else preset_text(preset)
    folder.mkdir(exist_ok=True)
    store = folder / STORE_NAME
    if args.overwrite and store.exists():
        store.unlink()
    fit = identify(motor, targets, workers=args.workers, store=store, method=args.method,
                   samples=args.samples,
                   starts=args.starts, sensitivity=not args.no_sensitivity,
                   progress=not args.quiet)
    written = write_report(fit, folder, overwrite=True, motor_text=text)
    store.unlink()
    if args.json:
        print_json(json.loads(Path(written["summary.json"]).read_text()))
        return 0
    print(f"{motor.name} against {targets.name}: cost {fit.cost:.4g} after {fit.evaluations} "
          f"evaluations ({fit.seconds:.1f} s)")
    for f in fit.problem.free:
        sigma = fit.standard_errors[f.path]
        print(f"  {f.path:<34} {fit.values[f.path]:12.5g} ± {sigma:.3g}")
    for warning in fit.warnings:
        print(f"  warning: {warning}")
    print(f"  wrote {folder}/ ({', '.join(sorted(written))})")
    return 0
