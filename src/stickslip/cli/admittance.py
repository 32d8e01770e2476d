"""`stickslip admittance`: BVD admittance of an actuator, its resonance and antiresonance (Eq.1.9–1.10).

    stickslip admittance --c0 1.2uF --cm 0.13uF --lm 0.36H [--rm 5ohm] [--json] [--plot Y.png]
    stickslip admittance [--preset NAME | --config FILE]   (default: the SPA35XS actuator)
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..units import non_negative, positive
from .common import print_json, shown
from .options import (add_motor_options, add_output_options, load_motor_from, output_targets,
                      read_grid, read_quantity, report_written)

_CIRCUIT = (("c0", "capacitance"), ("cm", "capacitance"), ("lm", "inductance"),
            ("rm", "resistance"))


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "admittance",
        help="BVD admittance: resonance and antiresonance frequencies",
        description="Admittance of the Butterworth-Van Dyke circuit (Eq.1.9) of a motor's "
        "actuator (--preset/--config, through the electromechanical analogy) or of given "
        "C0, Cm, Lm and Rm; prints f_r and f_a (Eq.1.10). Without any, the default motor's.",
    )
    add_motor_options(parser)
    parser.add_argument("--c0", help="clamped capacitance C0, e.g. 1.2uF")
    parser.add_argument("--cm", help="motional capacitance Cm, e.g. 0.13uF")
    parser.add_argument("--lm", help="motional inductance Lm, e.g. 0.36H")
    parser.add_argument("--rm", help="motional resistance Rm, e.g. 5ohm (default 0)")
    parser.add_argument("--frequencies", metavar="START:STOP:N[log]",
                        help="curve frequencies (default f_r/2 to 3·f_a/2, 2001 points)")
    add_output_options(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..electrical import admittance_curve, plot_admittance

    targets = output_targets(args)
    circuit = _circuit(args)
    f_r, f_a = circuit.resonance_frequency, circuit.antiresonance_frequency
    frequency = None
    if args.frequencies:
        frequency = read_grid(args.frequencies, "frequency", "--frequencies")
        positive(float(frequency[0]), "--frequencies START")
    frequency, admittance = admittance_curve(circuit, frequency)
    if targets["plot"] is not None:
        plot_admittance(targets["plot"], circuit, frequency, admittance)
    if args.json:
        print_json({
            "resonance_frequency": f_r,
            "antiresonance_frequency": f_a,
            "c0": circuit.clamped_capacitance,
            "cm": circuit.motional_capacitance,
            "lm": circuit.motional_inductance,
            "rm": circuit.motional_resistance,
            "curve": {  # [Hz], [S], [rad]
                "frequency": frequency,
                "magnitude": np.abs(admittance),
                "phase": np.angle(admittance),
            },
        })
    else:
        print(f"resonance_frequency: {shown(f_r, 'Hz', '.6g')}")
        print(f"antiresonance_frequency: {shown(f_a, 'Hz', '.6g')}")
    report_written(args, targets["plot"])
    return 0


def _circuit(args):
    """The BVD circuit of the motor (--preset/--config) or of --c0/--cm/--lm/--rm."""
    from ..electrical import BVD, bvd_from_motor

    given = [f"--{name}" for name, _ in _CIRCUIT if getattr(args, name) is not None]
    if args.preset or args.config or not given:
        if given:
            raise ConfigError(f"{', '.join(given)} cannot be combined with --preset/--config")
        return bvd_from_motor(load_motor_from(args))
    values = {}
    for name, kind in _CIRCUIT:
        text = getattr(args, name)
        if text is None and name != "rm":
            raise ConfigError(f"missing --{name} (the circuit needs --c0, --cm and --lm)")
        value = read_quantity("0" if text is None else text, kind, f"--{name}")
        check = non_negative if name == "rm" else positive
        values[name] = check(value, f"--{name}")
    return BVD(clamped_capacitance=values["c0"], motional_capacitance=values["cm"],
               motional_inductance=values["lm"], motional_resistance=values["rm"])
