"""`stickslip tribology lifetime|circuit`: lifetime-test analysis and tribological circuits."""

from __future__ import annotations

from ..outputs import write_text
from .common import print_json
from .options import add_output_options, output_path, output_targets, report_written


def register(subparsers) -> None:
    parser = subparsers.add_parser("tribology", help="lifetime tests and tribological circuits")
    commands = parser.add_subparsers(dest="tribology_command", metavar="COMMAND")
    commands.required = True

    lifetime = commands.add_parser(
        "lifetime",
        help="running-in, stable band, drops and failure of lifetime-test logs",
        description="Analyse lifetime-test CSV logs (cycles, speed_forward/speed_backward or "
        "speed, friction_coefficient, force; units in brackets, e.g. speed_forward[mm/s]).",
    )
    lifetime.add_argument("logs", nargs="*", metavar="LOG.csv",
                          help="logs to analyse (none: the shipped synthetic sample log)")
    lifetime.add_argument("--sample", action="store_true",
                          help="also analyse the shipped synthetic LT1-like sample log "
                               "(Fig.4.16 shape, not a measurement)")
    lifetime.add_argument(
        "--column", help="logged quantity to analyse (default: mean speed of both directions)"
    )
    lifetime.add_argument(
        "--drop-fraction", type=float, default=0.2, help="relative fall that makes a drop (0.2)"
    )
    lifetime.add_argument(
        "--drop-window", type=float, help="drop window in cycles (default 2%% of the last cycle)"
    )
    lifetime.add_argument(
        "--failure-fraction",
        type=float,
        default=0.25,
        help="failure below this fraction of the stable level",
    )
    lifetime.add_argument("--log-x", action="store_true", help="logarithmic cycles axis")
    add_output_options(lifetime)
    lifetime.set_defaults(handler=run_lifetime)

    circuit = commands.add_parser(
        "circuit",
        help="render a tribological circuit (Markdown, HTML, timeline plot)",
        description="Render a tribological circuit file, or a shipped one by name "
        "(ST1-ST4, LT1, LT2).",
    )
    circuit.add_argument("circuit", metavar="FILE_OR_NAME")
    circuit.add_argument(
        "--markdown", action="store_true", help="print the Markdown table (default)"
    )
    circuit.add_argument("--html", metavar="OUT", help="write the table as an HTML page (.html)")
    circuit.add_argument("--log-x", action="store_true", help="logarithmic cycles axis for --plot")
    add_output_options(circuit, json=False)
    circuit.set_defaults(handler=run_circuit)


def run_lifetime(args) -> int:
    from ..tribology.lifetime import (SAMPLE_LOG, compare_tests, comparison_table,
                                      plot_lifetime, read_lifetime_log)

    plot_path = output_targets(args)["plot"]
    paths = list(args.logs)
    if args.sample or not paths:
        paths.append(SAMPLE_LOG)
    logs = [read_lifetime_log(path) for path in paths]
    events = compare_tests(
        logs,
        column=args.column,
        drop_fraction=args.drop_fraction,
        drop_window=args.drop_window,
        failure_fraction=args.failure_fraction,
    )
    if plot_path is not None:
        plot_lifetime(logs, events, plot_path, log_x=args.log_x)
    if args.json:
        print_json(
            {
                "tests": [event.as_dict() for event in events],
                "plot": str(plot_path) if plot_path else None,
            }
        )
    else:
        print(comparison_table(events))
    report_written(args, plot_path)
    return 0


def run_circuit(args) -> int:
    from ..tribology.circuits import load_circuit, plot_circuit, to_html, to_markdown

    html_path = output_path(args.html, (".html", ".htm"), "--html", args.overwrite)
    plot_path = output_targets(args)["plot"]
    circuit = load_circuit(args.circuit)
    if html_path is not None:
        write_text(html_path, to_html(circuit))
    if plot_path is not None:
        plot_circuit(circuit, plot_path, log_x=args.log_x)
    if args.markdown or (html_path is None and plot_path is None):
        print(to_markdown(circuit), end="")
    report_written(args, html_path, plot_path)
    return 0
