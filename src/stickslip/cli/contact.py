"""`stickslip contact hertz`: Hertz contact of a pin on a flat pad (§3.2.1.2, Table 3.2)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..contact.hertz import GEOMETRIES, bristle_stiffness_estimate
from ..contact.materials import contact_bodies
from ..errors import ConfigError
from ..limits import in_physical_range
from ..units import positive
from .common import print_json, shown
from .options import add_motor_options, load_motor_from, motor_source, read_quantity

if TYPE_CHECKING:
    from ..motor import ContactGeometry


def register(subparsers) -> None:
    parser = subparsers.add_parser("contact", help="contact mechanics of the friction interface")
    commands = parser.add_subparsers(dest="contact_command", metavar="COMMAND")
    commands.required = True
    hertz = commands.add_parser(
        "hertz",
        help="Hertz contact width, pressures and stiffnesses",
        description="Hertz contact of a cylinder or sphere (body 1, pin) on a flat (body 2, pad), "
        "pressed by the normal force of the motor's contact (--preset/--config) or --force; "
        "the pin and pad are the motor's [contact.geometry], each option below replacing its value.",
    )
    add_motor_options(hertz)
    group = hertz.add_argument_group(
        "pin and pad (default: the motor's [contact.geometry]; each option replaces its value)")
    group.add_argument("--geometry", choices=GEOMETRIES, help="pin shape on the flat pad")
    group.add_argument("--radius", help="pin radius, e.g. 30mm")
    group.add_argument("--length", help="cylinder length along its axis, e.g. 10mm")
    group.add_argument("--pair", metavar="PIN/PAD", help="tabulated materials, e.g. composite/ti6al4v")
    for body in ("1", "2"):
        group.add_argument(
            f"--e{body}", metavar="E", help=f"Young's modulus of body {body}, e.g. 14GPa"
        )
        group.add_argument(
            f"--nu{body}", metavar="NU", type=float, help=f"Poisson ratio of body {body}"
        )
    hertz.add_argument("--force", help="normal force, e.g. 5N (default: the motor's preload)")
    hertz.add_argument("--json", action="store_true", help="print one JSON object")
    hertz.set_defaults(handler=run_hertz)


def _length(text, option: str) -> float | None:
    if text is None:
        return None
    value = positive(read_quantity(text, "length", option), option)
    return in_physical_range(value, option, "contact_dimension")


def contact_geometry(args, motor) -> ContactGeometry:
    """The motor's pin and pad with the command line's options replacing their values."""
    from ..motor import ContactGeometry

    known: ContactGeometry | None = motor.contact.geometry
    if known is None and args.geometry is None and args.radius is None:
        raise ConfigError(
            f"motor {motor.name} has no [contact.geometry]: give --geometry, --radius (and "
            "--length for a cylinder) and --pair PIN/PAD or --e1 --nu1 --e2 --nu2")
    shape = args.geometry or (known.shape if known else None)
    if shape is None:
        raise ConfigError(f"--geometry: required, motor {motor.name} has no [contact.geometry]")
    radius = _length(args.radius, "--radius")
    if radius is None:
        if known is None:
            raise ConfigError(f"--radius: required, motor {motor.name} has no [contact.geometry]")
        radius = known.radius
    length = _length(args.length, "--length")
    if length is None and known is not None and shape == known.shape:
        length = known.length  # a sphere given on a cylinder motor drops its length
    if shape == "cylinder" and length is None:
        raise ConfigError("--length: required for a cylinder-on-flat contact")
    if shape == "sphere" and length is not None:
        raise ConfigError("--length: a sphere-on-flat contact has no length")
    pin, pad = contact_bodies(
        args.pair,
        moduli=(_modulus(args.e1, "--e1"), _modulus(args.e2, "--e2")),
        ratios=(args.nu1, args.nu2),
        base=None if known is None else (known.pin, known.pad),
        names=("--pair", "--e1", "--nu1", "--e2", "--nu2"),
        source="command line",
    )
    return ContactGeometry(shape, radius, pin, pad, length)


def _modulus(text, option: str) -> float | None:
    return None if text is None else read_quantity(text, "modulus", option)


def run_hertz(args) -> int:
    motor = load_motor_from(args)
    geometry = contact_geometry(args, motor)
    pin, pad = geometry.pin, geometry.pad
    force = motor.contact.normal_force if args.force is None else positive(
        read_quantity(args.force, "force", "--force"), "--force")
    contact = geometry.hertz(force)
    payload = {
        "motor": motor.name,
        **motor_source(args, motor),
        "pin": pin.name,
        "pad": pad.name,
        **contact.as_dict(),
        "bristle_stiffness_estimate": bristle_stiffness_estimate(contact),
    }
    if args.json:
        print_json(payload)
        return 0
    width_label = (
        "contact width (2b)" if contact.geometry == "cylinder" else "contact diameter (2a)"
    )
    rows = [
        ("pin / pad", f"{pin.name} / {pad.name}"),
        (f"normal force ({motor.name if args.force is None else '--force'})",
         shown(force, "N", ".3g")),
        ("effective modulus E*", shown(contact.effective_modulus, "GPa", ".3g")),
        (width_label, shown(contact.contact_width, "µm", ".3g")),
        ("max pressure p0", shown(contact.max_pressure, "MPa", ".3g")),
        ("mean pressure", shown(contact.mean_pressure, "MPa", ".3g")),
        ("approach", shown(contact.approach, "µm", ".3g")),
        ("normal stiffness", shown(contact.normal_stiffness, "N/m", ".3g")),
        ("tangential stiffness (~ LuGre σ0)", shown(contact.tangential_stiffness, "N/m", ".3g")),
    ]
    width = max(len(label) for label, _ in rows)
    for label, value in rows:
        print(f"{label:<{width}}  {value}")
    return 0
