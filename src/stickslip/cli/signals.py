"""``stickslip signals``: compare drive signals (Fig.6.13) and search for better ones.

    stickslip signals compare --preset SPA35XS --signal x2,x2-delay,qst2,qst3 --frequency 800Hz \\
        [--calibrate "80dBA:x2@800Hz"] [--json] [--plot TRADEOFF.png] [--fft-plot FFT.png]
    stickslip signals optimise --preset SPA35XS --objectives speed,dba[,force] [--max-dba 70] \\
        [--budget 200] [--seed 1] --out DIR [--overwrite]
"""

from __future__ import annotations

from pathlib import Path

from ..errors import OutputExistsError
from .common import print_json, shown
from .noise import add_noise_options, noise_options
from .options import (FIGURE_FORMATS, add_drive_options, add_motor_options, add_output_options,
                      add_progress_option, add_workers_option, drive_overrides, drive_signals,
                      load_motor_from, output_path, output_targets, progress, report_written,
                      show_progress, warn_if_against_direction, workers)

DEFAULT_SIGNALS = "x2,x2-delay,qst2,qst3"
STORE = "evaluations.jsonl"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "signals", help="compare drive signals (speed, force, dBA) or optimise one",
        description="Drive signals against each other on one motor (Fig.6.13), or a "
                    "multi-objective search of the harmonic family (NSGA-II).")
    commands = parser.add_subparsers(dest="signals_command", metavar="ACTION",
                                     parser_class=type(parser))
    commands.required = True

    compare = commands.add_parser(
        "compare", help="speed ±, blocked force ±, peak current and dBA per signal",
        description="Run each signal on the motor; tabulate both directions' speed and blocked "
                    "force, the peak current and the sound level; plot the trade-off (Fig.6.13) "
                    "and the signals' spectra (Fig.6.11).")
    add_motor_options(compare)
    add_drive_options(compare, several=True)  # --signal default: DEFAULT_SIGNALS
    add_noise_options(compare)
    compare.add_argument("--no-forces", action="store_true",
                         help="skip the load curves (blocked forces), the slow part")
    add_output_options(compare)
    compare.add_argument("--fft-plot", metavar="FILE", help="signals and their spectra (" + "/".join(FIGURE_FORMATS) + ")")
    add_progress_option(compare)
    compare.set_defaults(handler=run_compare)

    optimise = commands.add_parser(
        "optimise", help="NSGA-II over harmonic signals: speed, force, dBA",
        description="Search harmonic signals with a dead time (amplitudes and phases of up to "
                    "--harmonics harmonics) for the best speed / force / noise trade-off within "
                    "the amplifier's voltage and current limits. Resumable: the evaluated "
                    f"candidates are kept in DIR/{STORE}.")
    add_motor_options(optimise)
    add_drive_options(optimise, exclude=("signal", "voltage", "delay", "direction"))
    optimise.add_argument("--objectives", default="speed,dba",
                          help="two or three of speed, force, dba (default speed,dba)")
    optimise.add_argument("--max-dba", type=float, help="constraint on the sound level [dBA]")
    optimise.add_argument("--budget", type=int, default=200, help="evaluations (default 200)")
    optimise.add_argument("--population", type=int, help="per generation (default min(20, budget))")
    optimise.add_argument("--harmonics", type=int, default=3, help="harmonics (default 3)")
    optimise.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    add_noise_options(optimise)
    add_workers_option(optimise)
    add_output_options(optimise, out="DIR", out_required=True, plot=None,
                       out_help="output folder, with the front and its signal files")
    add_progress_option(optimise)
    optimise.set_defaults(handler=run_optimise)


def run_compare(args) -> int:
    from ..experiments.compare import compare_signals, plot_signal_spectra, plot_tradeoff

    targets = output_targets(args)
    fft_plot = output_path(args.fft_plot, FIGURE_FORMATS, "--fft-plot", args.overwrite)
    options = noise_options(args)
    motor = load_motor_from(args)
    if not args.signal:  # the comparison of Fig.6.13, not the motor's own drive alone
        args.signal = [DEFAULT_SIGNALS]
    signals = drive_signals(motor, args)
    comparison = compare_signals(motor, signals, forces=not args.no_forces, **options,
                                 progress=lambda items: progress(items, args, "signals"))
    for row in comparison.rows:
        warn_if_against_direction(motor.with_drive(row.signal), row.speed_forward)
    if targets["plot"] is not None:
        plot_tradeoff(comparison, targets["plot"])
    if fft_plot is not None:
        plot_signal_spectra(signals, fft_plot)
    if args.json:
        print_json(comparison.to_dict())
    else:
        print(comparison.table())
    report_written(args, targets["plot"], fft_plot)
    return 0


def run_optimise(args) -> int:
    from ..experiments.optimise import optimise_signals, write_outputs

    folder = Path(args.out)
    if folder.exists() and not folder.is_dir():
        raise OutputExistsError(f"--out: {folder} exists and is not a folder")
    if (folder / "pareto.csv").exists() and not args.overwrite:
        raise OutputExistsError(f"{folder / 'pareto.csv'} exists; pass --overwrite to replace it")
    if not folder.parent.exists():
        raise OutputExistsError(f"folder {folder.parent} does not exist")
    options = noise_options(args)
    motor = load_motor_from(args)
    frequency = drive_overrides(args).get("frequency")
    processes = workers(args)
    folder.mkdir(exist_ok=True)
    result = optimise_signals(
        motor, objectives=[name.strip() for name in args.objectives.split(",") if name.strip()], harmonics=args.harmonics,
        budget=args.budget, population=args.population, seed=args.seed, frequency=frequency,
        max_dba=args.max_dba, store=folder / STORE,
        discard_other_store=args.overwrite, workers=processes,
        progress=show_progress(args), **options)
    written = write_outputs(result, folder, overwrite=args.overwrite)
    verdict = result.against("qst3")
    if args.json:
        print_json({"out": str(folder), "evaluations": len(result.evaluations),
                    "front": len(result.front), "calibrated": result.calibrated,
                    "unit": result.unit, "against_qst3": verdict,
                    "files": [str(path) for path in written]})
        return 0
    print(f"{result.motor}: {len(result.evaluations)} evaluations at {result.frequency:g} Hz, "
          f"{len(result.front)} on the front ({', '.join(result.objectives)}; {result.unit})")
    for name, reference in result.references.items():
        print(f"  {name:<6} {shown(reference.result['speed'], 'mm/s', '8.2f')} "
              f"{reference.result['dba']:7.1f} {result.unit}")
    for evaluation in result.best():
        print(f"  front  {shown(evaluation.result['speed'], 'mm/s', '8.2f')} "
              f"{evaluation.result['dba']:7.1f} {result.unit}")
    print(f"  against QST-3f on (speed, dBA): {verdict['not_dominated']} of {verdict['front']} "
          f"front signals not dominated by it, {verdict['dominating']} dominate it")
    report_written(args, *written)
    return 0
