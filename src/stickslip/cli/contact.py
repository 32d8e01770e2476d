"""`stickslip contact hertz`: Hertz contact of a pin on a flat pad (§3.2.1.2, Table 3.2)."""

from __future__ import annotations

from ..contact.hertz import GEOMETRIES, bristle_stiffness_estimate, hertz_contact
from ..contact.materials import Material, material_pair
from ..errors import ConfigError
from ..units import positive
from .common import print_json, shown
from .options import add_motor_options, load_motor_from, motor_source, read_quantity


def register(subparsers) -> None:
    parser = subparsers.add_parser("contact", help="contact mechanics of the friction interface")
    commands = parser.add_subparsers(dest="contact_command", metavar="COMMAND")
    commands.required = True
    hertz = commands.add_parser(
        "hertz",
        help="Hertz contact width, pressures and stiffnesses",
        description="Hertz contact of a cylinder or sphere (body 1, pin) on a flat (body 2, pad), "
        "pressed by the normal force of the motor's contact (--preset/--config) or --force.",
    )
    add_motor_options(hertz)
    hertz.add_argument("--geometry", choices=GEOMETRIES, required=True)
    hertz.add_argument("--radius", required=True, help="pin radius, e.g. 30mm")
    hertz.add_argument("--length", help="cylinder length along its axis, e.g. 10mm")
    hertz.add_argument("--force", help="normal force, e.g. 5N (default: the motor's preload)")
    hertz.add_argument(
        "--pair", metavar="PIN/PAD", help="tabulated materials, e.g. composite/ti6al4v"
    )
    for body in ("1", "2"):
        hertz.add_argument(
            f"--e{body}", metavar="E", help=f"Young's modulus of body {body}, e.g. 14GPa"
        )
        hertz.add_argument(
            f"--nu{body}", metavar="NU", type=float, help=f"Poisson ratio of body {body}"
        )
    hertz.add_argument("--json", action="store_true", help="print one JSON object")
    hertz.set_defaults(handler=run_hertz)


def _bodies(args) -> tuple[Material, Material]:
    explicit = [args.e1, args.nu1, args.e2, args.nu2]
    if args.pair is not None:
        if any(value is not None for value in explicit):
            raise ConfigError("--pair: give either --pair or --e1 --nu1 --e2 --nu2, not both")
        return material_pair(args.pair)
    if any(value is None for value in explicit):
        raise ConfigError("materials: give --pair PIN/PAD or all of --e1 --nu1 --e2 --nu2")
    bodies = []
    for body, modulus, ratio in (("1", args.e1, args.nu1), ("2", args.e2, args.nu2)):
        bodies.append(
            Material(
                id=f"body {body}",
                name=f"body {body}",
                youngs_modulus=read_quantity(modulus, "modulus", f"--e{body}"),
                poisson_ratio=ratio,
                source="command line",
            )
        )
    return bodies[0], bodies[1]


def run_hertz(args) -> int:
    pin, pad = _bodies(args)
    motor = load_motor_from(args)
    force = motor.contact.normal_force if args.force is None else positive(
        read_quantity(args.force, "force", "--force"), "--force")
    contact = hertz_contact(
        args.geometry,
        radius=read_quantity(args.radius, "length", "--radius"),
        normal_force=force,
        body1=pin,
        body2=pad,
        length=None if args.length is None else read_quantity(args.length, "length", "--length"),
    )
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
