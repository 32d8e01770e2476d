"""`stickslip modes import|fem|cempf`: modal models from FEM results, the embedded FEM, CEMPF.

* ``modes import FILE``: CalculiX ``.dat`` (+ ``.frd`` shapes), CalculiX matrix files
  (``.sti``/``.mas``/``.dof``) or an Abaqus ``.dat`` -> a modes file (JSON, see
  ``docs/modal-format.md``);
* ``modes fem DECK.inp | --geometry NAME_OR_TOML``: the embedded modal FEM -> a modes file;
* ``modes cempf MODES.json``: cumulative effective mass participation and the modes a threshold
  keeps (§5.1.2.1, Fig.5.10), as a table, JSON or a figure.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..structure.modal import DEFAULT_THRESHOLD, DIRECTIONS, TRANSLATIONS, ModalModel, cempf, \
    plot_cempf
from .common import print_json
from .options import add_output_options, output_targets, read_quantity, report_written


def register(subparsers) -> None:
    parser = subparsers.add_parser("modes", help="modal models: import FEM results, embedded "
                                                 "FEM, CEMPF")
    commands = parser.add_subparsers(dest="modes_command", metavar="ACTION")
    commands.required = True

    importer = commands.add_parser("import", help="read CalculiX/Abaqus frequency results")
    importer.add_argument("file", metavar="FILE",
                          help="CalculiX .dat/.frd/.sti/.mas/.dof or Abaqus .dat")
    importer.add_argument("--frd", metavar="FILE", help="CalculiX .frd with the mode shapes "
                                                         "(default: FILE's .frd if present)")
    importer.add_argument("--modes", type=int, metavar="N",
                          help="modes to extract from .sti/.mas matrices (default 10)")
    _add_model_arguments(importer)
    importer.set_defaults(handler=run_import)

    fem = commands.add_parser("fem", help="embedded modal FEM of a deck or a geometry")
    source = fem.add_mutually_exclusive_group(required=True)
    source.add_argument("deck", nargs="?", metavar="DECK.inp", help="CalculiX/Abaqus input deck")
    source.add_argument("--geometry", metavar="NAME_OR_TOML",
                        help="built-in geometry name or geometry TOML file")
    fem.add_argument("--modes", type=int, metavar="N",
                     help="number of modes (default: the deck's *FREQUENCY, else 10)")
    _add_model_arguments(fem)
    fem.set_defaults(handler=run_fem)

    table = commands.add_parser("cempf", help="cumulative effective mass participation")
    table.add_argument("modes_file", metavar="MODES.json")
    table.add_argument("--threshold", type=float, default=DEFAULT_THRESHOLD,
                       help=f"participation to reach (default {DEFAULT_THRESHOLD})")
    table.add_argument("--direction", choices=DIRECTIONS,
                       help="direction (default: the model's actuation axis)")
    add_output_options(table)
    table.set_defaults(handler=run_cempf)


def _add_model_arguments(parser) -> None:
    parser.add_argument("--actuator-nodes", metavar="D1,D2",
                        help="node ids of the actuator ends d1 (pushed +) and d2 (Fig.5.9)")
    contact = parser.add_mutually_exclusive_group()
    contact.add_argument("--contact-node", type=int, metavar="ID", help="contact node D")
    contact.add_argument("--contact-point", metavar="X,Y,Z",
                         help="contact point; the nearest node is used")
    parser.add_argument("--direction", choices=TRANSLATIONS,
                        help="actuation axis (default x, or the geometry's)")
    parser.add_argument("--actuator-axis", choices=TRANSLATIONS,
                        help="axis of the actuator stack (default: the actuation axis)")
    parser.add_argument("--reference-point", metavar="X,Y,Z",
                        help="centre of the rotational participation factors (default origin)")
    parser.add_argument("--quality-factor", type=float, metavar="Q",
                        help="quality factor of every mode (default 10; thesis Q = 5-15)")
    add_output_options(parser, out=(".json",), out_required=True, plot=None,
                       out_help="modes file to write")


def _point(text: str | None, name: str):
    if text is None:
        return None
    parts = text.split(",")
    if len(parts) != 3:
        raise ConfigError(f"{name}: expected X,Y,Z, got {text!r}")
    return tuple(read_quantity(part.strip(), "length", name) for part in parts)


def _node_pair(text: str | None):
    if text is None:
        return None
    try:
        first, second = (int(part) for part in text.split(","))
    except ValueError:
        raise ConfigError(f"--actuator-nodes: expected two node ids D1,D2, got {text!r}") from None
    return first, second


def _ports(args) -> dict:
    return {"actuator_nodes": _node_pair(args.actuator_nodes),
            "contact_node": args.contact_node,
            "contact_point": _point(args.contact_point, "--contact-point"),
            "actuator_axis": args.actuator_axis}


def _finish(model: ModalModel, args, out: Path) -> int:
    if args.quality_factor is not None:
        if not args.quality_factor > 0:
            raise ConfigError(f"--quality-factor: must be > 0, got {args.quality_factor:g}")
        model = model.with_quality_factors(args.quality_factor)
    table = cempf(model)  # refuses a direction no mode participates in, before writing
    model.save(out)
    summary = {
        "out": str(out), "source": model.source, "direction": model.direction,
        "normalised_by": table.normalised_by, "reference_mass": table.reference_mass,
        "ports": dict(model.ports),
        "modes": [{"number": int(n), "frequency": float(f), "effective_mass": float(m),
                   "fraction": float(fraction)}
                  for n, f, m, fraction in zip(table.numbers, table.frequencies,
                                               table.effective_mass, table.fraction)],
    }
    if args.json:
        print_json(summary)
        report_written(args, out)
        return 0
    print(f"{len(model.modes)} modes from {model.source}")
    print(f"{'mode':>5} {'frequency [Hz]':>15} {'m_eff ' + model.direction + ' [kg]':>14} "
          f"{'fraction':>9}")
    for row in summary["modes"]:
        print(f"{row['number']:>5} {row['frequency']:>15.6g} {row['effective_mass']:>14.4g} "
              f"{row['fraction']:>9.1%}")
    report_written(args, out)
    return 0


def run_import(args) -> int:
    from ..fem.importers import read_modes

    out = output_targets(args)["out"]
    reference = _point(args.reference_point, "--reference-point") or (0.0, 0.0, 0.0)
    if args.modes is not None and args.modes < 1:
        raise ConfigError(f"--modes: must be >= 1, got {args.modes}")
    modes = read_modes(args.file, frd=args.frd, n_modes=args.modes, reference_point=reference)
    model = modes.to_modal_model(args.direction or "x", **_ports(args))
    return _finish(model, args, out)


def run_fem(args) -> int:
    from ..fem.deck import parse_inp
    from ..fem.geometries import load_geometry
    from ..fem.solver import frequency_analysis

    out = output_targets(args)["out"]
    reference = _point(args.reference_point, "--reference-point") or (0.0, 0.0, 0.0)
    if args.modes is not None and args.modes < 1:
        raise ConfigError(f"--modes: must be >= 1, got {args.modes}")
    ports = _ports(args)
    if args.geometry is not None:
        geometry = load_geometry(args.geometry)
        deck, direction = geometry.deck, args.direction or geometry.direction
        if ports["actuator_nodes"] is None:
            ports["actuator_points"] = geometry.actuator_points
        if ports["contact_node"] is None and ports["contact_point"] is None:
            ports["contact_point"] = geometry.contact_point
        ports["actuator_axis"] = ports["actuator_axis"] or geometry.actuator_axis
    else:
        deck, direction = parse_inp(args.deck), args.direction or "x"
    modes = frequency_analysis(deck, args.modes, reference_point=reference)
    return _finish(modes.to_modal_model(direction, **ports), args, out)


def run_cempf(args) -> int:
    model = ModalModel.load(args.modes_file)
    plot = output_targets(args)["plot"]
    table = cempf(model, args.direction)
    retained = table.retained(args.threshold)
    if plot is not None:
        plot_cempf(model, table.direction, args.threshold, plot)
    payload = {
        "source": model.source, "direction": table.direction, "threshold": args.threshold,
        "normalised_by": table.normalised_by, "reference_mass": table.reference_mass,
        "modes": [{"number": int(n), "frequency": float(f), "effective_mass": float(m),
                   "fraction": float(fraction), "cempf": float(cumulative),
                   "retained": retained is not None and int(n) in retained}
                  for n, f, m, fraction, cumulative in zip(
                      table.numbers, table.frequencies, table.effective_mass, table.fraction,
                      table.cumulative)],
        "retained": list(retained) if retained is not None else None,
        "reached": retained is not None,
    }
    if plot is not None:
        payload["plot"] = str(plot)
    if args.json:
        print_json(payload)
        report_written(args, plot)
        return 0
    print(f"CEMPF along {table.direction} of {model.source} (fractions of the "
          f"{table.normalised_by}, {table.reference_mass:.6g})")
    print(f"{'mode':>5} {'frequency [Hz]':>15} {'fraction':>9} {'CEMPF':>7}  retained")
    for row in payload["modes"]:
        print(f"{row['number']:>5} {row['frequency']:>15.6g} {row['fraction']:>9.1%} "
              f"{row['cempf']:>7.1%}  {'yes' if row['retained'] else ''}")
    if retained is None:
        print(f"threshold {args.threshold:.0%} not reached: all {len(model.modes)} modes carry "
              f"{table.cumulative[-1]:.1%}; compute more modes")
    else:
        print(f"threshold {args.threshold:.0%}: keep modes {', '.join(map(str, retained))}")
    if table.normalised_by == "listed modes":
        print("note: the file has no total_mass, so fractions are of the listed modes' sum")
    report_written(args, plot)
    return 0
