"""First-body materials of the friction contact, their measured friction and wear rates.

The table is package data (``stickslip/data/materials.toml``): elastic constants from Table 3.2,
friction coefficients measured on the SPA-tribometer (§3.1.2.1, §4.1, Fig.4.9) and specific wear
rates from the literature, each with its source; values the thesis does not give are marked as
assumptions with their reason. Names are the short ids (``ti6al4v``, ``composite``,
``cf-composite``, ``b270``) or their aliases, case-insensitive; ``"composite/ti6al4v"`` names a
pin/pad pair.
"""

from __future__ import annotations

import functools
import tomllib
from dataclasses import dataclass
from importlib import resources

from ..errors import ConfigError, FileFormatError, unknown_name
from ..limits import in_physical_range
from ..units import positive, quantity


def check_poisson_ratio(value: float, name: str) -> float:
    """Return ``value`` if it is a Poisson ratio of a stable isotropic solid (-1 < nu < 0.5)."""
    if not -1.0 < value < 0.5:
        raise ConfigError(f"{name}: must be > -1 and < 0.5, got {value:g}")
    return value


@dataclass(frozen=True)
class Material:
    """An isotropic elastic first body (SI units)."""

    id: str
    name: str
    youngs_modulus: float
    poisson_ratio: float
    source: str
    aliases: tuple[str, ...] = ()
    assumption: str | None = None

    def __post_init__(self):
        positive(self.youngs_modulus, f"{self.id}: youngs_modulus")
        check_poisson_ratio(self.poisson_ratio, f"{self.id}: poisson_ratio")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) of an isotropic solid."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class FrictionMeasurement:
    """A friction coefficient measured on the SPA-tribometer for a pin/pad pair."""

    test: str
    pin: str
    pad: str
    friction_coefficient: tuple[float, float]  # (low, high)
    phase: str
    section: str


@dataclass(frozen=True)
class WearRate:
    """Specific wear rate k [m^3/(N m)] of ``material`` sliding against ``counterface``."""

    material: str
    counterface: str
    specific_wear_rate: float
    source: str
    assumption: str | None = None


@functools.lru_cache(maxsize=1)
def _table():
    text = resources.files("stickslip").joinpath("data", "materials.toml").read_text("utf-8")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"data/materials.toml: {error}") from None


@functools.lru_cache(maxsize=1)
def materials() -> dict[str, Material]:
    """Every tabulated material, by id."""
    table = {}
    for key, entry in _table()["materials"].items():
        table[key] = Material(
            id=key,
            name=entry["name"],
            youngs_modulus=quantity(entry["youngs_modulus"], "Pa", f"{key}: youngs_modulus"),
            poisson_ratio=float(entry["poisson_ratio"]),
            source=entry["source"],
            aliases=tuple(entry.get("aliases", ())),
            assumption=entry.get("assumption"),
        )
    return table


@functools.lru_cache(maxsize=1)
def _by_name() -> dict[str, str]:
    names = {}
    for key, entry in materials().items():
        for name in (key, *entry.aliases):
            names[name.lower()] = key
    return names


def material(name: str) -> Material:
    """The material called ``name`` (id or alias, case-insensitive)."""
    key = _by_name().get(str(name).strip().lower())
    if key is None:
        raise unknown_name("material", str(name), materials())
    return materials()[key]


def material_pair(text: str, name: str = "pair") -> tuple[Material, Material]:
    """``"PIN/PAD"`` (e.g. ``"composite/ti6al4v"``) as two materials, pin first; ``name`` is the
    input named by the messages."""
    parts = str(text).split("/")
    if len(parts) != 2 or not all(part.strip() for part in parts):
        raise ConfigError(f"{name}: expected PIN/PAD (e.g. composite/ti6al4v), got {text!r}")
    try:
        return material(parts[0]), material(parts[1])
    except ConfigError as error:
        raise type(error)(f"{name}: {error}") from None


def friction_measurements(
    pin: str | None = None, pad: str | None = None
) -> list[FrictionMeasurement]:
    """Measured friction coefficients, optionally only those of a pin and/or pad material."""
    pin_id = material(pin).id if pin is not None else None
    pad_id = material(pad).id if pad is not None else None
    found = []
    for entry in _table()["friction"]:
        if pin_id not in (None, entry["pin"]) or pad_id not in (None, entry["pad"]):
            continue
        low, high = entry["friction_coefficient"]
        found.append(
            FrictionMeasurement(
                test=entry["test"],
                pin=entry["pin"],
                pad=entry["pad"],
                friction_coefficient=(float(low), float(high)),
                phase=entry["phase"],
                section=entry["section"],
            )
        )
    return found


def wear_rate(worn: str, counterface: str) -> WearRate:
    """The tabulated specific wear rate of ``worn`` sliding against ``counterface``."""
    worn_id, counterface_id = material(worn).id, material(counterface).id
    for entry in _table()["wear"]:
        if (entry["material"], entry["counterface"]) == (worn_id, counterface_id):
            return WearRate(
                material=worn_id,
                counterface=counterface_id,
                specific_wear_rate=positive(
                    float(entry["specific_wear_rate"]), f"{worn_id}: specific_wear_rate"
                ),
                source=entry["source"],
                assumption=entry.get("assumption"),
            )
    known = [f"{entry['material']}/{entry['counterface']}" for entry in _table()["wear"]]
    raise unknown_name("wear pair", f"{worn_id}/{counterface_id}", known)


def contact_bodies(
    pair: str | None = None,
    moduli: tuple[float | None, float | None] = (None, None),
    ratios: tuple[float | None, float | None] = (None, None),
    base: tuple[Material, Material] | None = None,
    names: tuple[str, ...] = ("pair", "e1", "nu1", "e2", "nu2"),
    source: str = "given",
) -> tuple[Material, Material]:
    """The pin (body 1) and pad (body 2): ``base`` (e.g. the motor's), replaced by the tabulated
    ``pair`` ("PIN/PAD"), then each given modulus/Poisson ratio replaces that of its body only.

    ``names`` are the input names for messages (``pair``, ``e1``, ``nu1``, ``e2``, ``nu2``, as
    the command line's options or the motor file's keys); ``source`` records where values came from.
    """
    bodies = list(material_pair(pair, names[0]) if pair is not None else base or (None, None))
    for index in (0, 1):
        modulus, ratio = moduli[index], ratios[index]
        if modulus is None and ratio is None:
            if bodies[index] is None:
                raise ConfigError(
                    f"materials: give {names[0]} PIN/PAD or all of {' '.join(names[1:])}")
            continue
        known = bodies[index]
        if known is None and (modulus is None or ratio is None):
            raise ConfigError(f"materials: give {names[0]} PIN/PAD or all of {' '.join(names[1:])}")
        e_name, nu_name = names[1 + 2 * index], names[2 + 2 * index]
        modulus = (known.youngs_modulus if modulus is None
                   else in_physical_range(positive(modulus, e_name), e_name, "modulus"))
        ratio = known.poisson_ratio if ratio is None else check_poisson_ratio(ratio, nu_name)
        bodies[index] = Material(
            id=f"body {index + 1}",
            name=f"body {index + 1}" if known is None else f"{known.name} (modified)",
            youngs_modulus=modulus,
            poisson_ratio=ratio,
            source=source,
        )
    return bodies[0], bodies[1]
