"""``stickslip validate``: every quantitative check of the model, as a report.

    stickslip validate [--quick] [--only PATTERN] --out DIR [--overwrite]

Writes ``DIR/validation.md`` and ``DIR/validation.html`` (plots under ``DIR/validation-plots``)
and prints ``N checks: P pass, D departures, F fail``. Exit 1 when a check fails that is not a
declared departure (or raises), 0 otherwise; 2 for a usage mistake.
"""

from __future__ import annotations

import sys

from .options import add_output_options, add_progress_option, report_written, show_progress


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate", help="check the model against the thesis and closed forms (report)",
        description="Run the registered checks (thesis figures and tables, closed forms, "
                    "published benchmarks) and write a Markdown and an HTML report: quantity, "
                    "source, reference, model value, error, tolerance, status, plots.")
    parser.add_argument("--quick", action="store_true",
                        help="only the cheap checks (the subset the test suite runs)")
    parser.add_argument("--only", metavar="PATTERN",
                        help="checks whose id or topic matches (glob, or a part of the name)")
    add_output_options(parser, out="DIR", out_required=True, plot=None, json=False,
                       out_help="folder for validation.md, validation.html and the plots")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def _progress(total: int, args):
    if not show_progress(args):
        return None

    def report(index, outcome):
        print(f"[{index + 1}/{total}] {outcome.check.id}: {outcome.status} "
              f"({outcome.seconds:.1f} s)", file=sys.stderr)

    return report


def run(args) -> int:
    from ..validation import all_checks, run_checks, select, summary_line
    from ..validation.report import refuse_existing, write_report

    checks = select(all_checks(quick=args.quick), args.only)
    refuse_existing(args.out, args.overwrite)  # before minutes of checks, not after
    command = "stickslip validate" + (" --quick" if args.quick else "") + (
        f" --only '{args.only}'" if args.only else "") + f" --out {args.out}" + (
        " --overwrite" if args.overwrite else "")
    outcomes = run_checks(checks, _progress(len(checks), args))
    written = write_report(outcomes, args.out, overwrite=args.overwrite, quick=args.quick,
                           command=command)
    print(summary_line(outcomes))
    report_written(args, *written)
    return 1 if any(outcome.failed for outcome in outcomes) else 0
