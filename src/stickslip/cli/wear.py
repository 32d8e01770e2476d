"""``stickslip wear``: Archard wear volume V = k·F·s and the depth of a pin worn flat (§4.3)."""

from __future__ import annotations

from ..errors import ConfigError
from ..units import quantity
from .common import print_json


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "wear", help="Archard wear volume V = k·F·s (and worn depth of a cylindrical pin)",
        description="Archard's wear volume (tribology.wear.archard_wear_volume) from the normal "
                    "force, the sliding distance and the specific wear rate k, or the wear "
                    "coefficient K with the hardness H (k = K/H); with --pin-radius and "
                    "--pin-length also the depth of the flat worn on a cylindrical pin.")
    parser.add_argument("--force", required=True, help="normal force, e.g. 5N")
    parser.add_argument("--distance", required=True, help="sliding distance, e.g. 2km")
    parser.add_argument("--wear-rate", help="specific wear rate k, e.g. 1e-15m^3/N/m")
    parser.add_argument("--wear-coefficient", type=float, help="dimensionless Archard K")
    parser.add_argument("--hardness", help="hardness H of the worn body, e.g. 7GPa")
    parser.add_argument("--pin-radius", help="radius of a cylindrical pin, e.g. 1mm")
    parser.add_argument("--pin-length", help="contact length of that pin, e.g. 2mm")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..tribology.wear import archard_wear_volume, worn_depth

    force = quantity(args.force, "N", "--force")
    distance = quantity(args.distance, "m", "--distance")
    rate = None if args.wear_rate is None else quantity(args.wear_rate, "m^3/(N*m)",
                                                         "--wear-rate")
    hardness = None if args.hardness is None else quantity(args.hardness, "Pa", "--hardness")
    volume = archard_wear_volume(force, distance, rate, wear_coefficient=args.wear_coefficient,
                                 hardness=hardness)
    depth = None
    if (args.pin_radius is None) != (args.pin_length is None):
        raise ConfigError("give --pin-radius and --pin-length together")
    if args.pin_radius is not None:
        depth = worn_depth(volume, quantity(args.pin_radius, "m", "--pin-radius"),
                           quantity(args.pin_length, "m", "--pin-length"))
    if args.json:
        used = rate if rate is not None else args.wear_coefficient / hardness  # k = K/H
        print_json({"normal_force": force, "sliding_distance": distance,
                    "specific_wear_rate": used, "wear_volume": volume, "worn_depth": depth})
        return 0
    print(f"Archard wear: {force:g} N over {distance:g} m")
    print(f"  wear volume   {volume * 1e9:12.5g} mm³")
    if depth is not None:
        print(f"  worn depth    {depth * 1e6:12.5g} µm (flat on the pin)")
    return 0
