"""``stickslip frf``: linearised speed/voltage transfer function and resonances (Fig.5.7)."""

from __future__ import annotations

from .common import print_json, shown
from .options import (add_motor_options, add_output_options, load_motor_from, motor_source,
                      output_targets, read_grid, report_written)

DEFAULT_FREQUENCIES = "10Hz:20kHz:2000log"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "frf", help="speed/voltage transfer function of the stuck motor and its resonances",
        description="Linearise the motor with the contact as a spring (σ0) and report the "
                    "oscillating-mass speed per volt over a frequency grid (Fig.5.7): resonance "
                    "peaks and the stuck modes' frequencies. --json prints resonances [Hz], "
                    "modes [Hz] and the arrays frequency [Hz], magnitude [m/s/V], phase [°].")
    add_motor_options(parser)
    parser.add_argument("--frequencies", default=DEFAULT_FREQUENCIES, metavar="START:STOP:N[log]",
                        help=f"frequency grid, linear or logarithmic (default "
                             f"{DEFAULT_FREQUENCIES})")
    parser.add_argument("--modal", metavar="MODES.json",
                        help="also the transfer function of the motor on these modes (modal "
                             "superposition, Eq.5.3-5.10), compared with its own (Fig.5.12)")
    parser.add_argument("--coupling", choices=("two-way", "one-input"), default="two-way",
                        help="coupling of the modal structure (default two-way)")
    add_output_options(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..experiments.frf import frf, plot_frf

    frequencies = read_grid(args.frequencies, "frequency", "--frequencies")
    target = output_targets(args)["plot"]
    motor = load_motor_from(args)
    dataset = frf(motor, frequencies)
    compared = None
    if args.modal is not None:
        from ..structure.modal_structure import load_modal_structure

        modal_motor = motor.replace(structure=load_modal_structure(args.modal, args.coupling))
        compared = frf(modal_motor, frequencies)
    if target is not None:
        plot_frf([dataset] if compared is None else [dataset, compared], target)
    resonances, modes = dataset.attrs["resonances"], dataset.attrs["modes"]
    if args.json:
        payload = {
            "motor": motor.name,
            **motor_source(args, motor),
            "structure": dataset.attrs["structure"],
            "resonances": resonances,
            "modes": modes,
            "frequency": frequencies,
            "magnitude": dataset["magnitude"].values,
            "phase": dataset["phase"].values,
        }
        if compared is not None:
            payload["modal"] = {"structure": compared.attrs["structure"],
                                "resonances": compared.attrs["resonances"],
                                "modes": compared.attrs["modes"],
                                "magnitude": compared["magnitude"].values,
                                "phase": compared["phase"].values}
        print_json(payload)
        report_written(args, target)
        return 0
    print(f"{motor.name}: oscillating-mass speed per volt, contact as a spring, "
          f"{shown(frequencies[0], 'Hz')} to {shown(frequencies[-1], 'Hz')} "
          f"({frequencies.size} points)")
    print("  resonance peaks   " + "".join(f"{f:10.0f} Hz" for f in resonances))
    print("  stuck modes       " + "".join(f"{f:10.0f} Hz" for f in modes))
    print(f"  largest |v/V|     {dataset['magnitude'].values.max():10.4g} m/s/V")
    if compared is not None:
        print(f"  {compared.attrs['structure']}:")
        print("  resonance peaks   " + "".join(f"{f:10.0f} Hz" for f in compared.attrs["resonances"]))
        print("  stuck modes       " + "".join(f"{f:10.0f} Hz" for f in compared.attrs["modes"]))
    report_written(args, target)
    return 0
