"""Specification of a motor to design: the TOML file `stickslip design` reads (docs/design.md).

Every quantity is a string with its unit (or a bare SI number); a target is either the quantity
itself or ``{ value = "...", tolerance = 0.1 }`` (relative tolerance, default
DEFAULT_TOLERANCE). Sections and keys::

    name = "..."                       # optional
    [targets]   speed (both ways), backward_speed (optional, the other way), force (+ mode =
                "blocked" | "kicking"), frequency and normal_force (optional: imposed values),
                stroke, payload = "36 g" or { mass, angle }, lifetime (cycles)
    [supply]    voltage = "150 V" or ["-20 V", "150 V"], current_limit
    [priority]  noise = true|false, dba (cap, needs calibration), distance, calibration
    [budget]    volume or mass, ceramic = "5x5x20 mm", actuators = [names], catalogue = file,
                guidance (length the guidance and pad allow the pin to travel)
    [mounting]  stiffness (of the frame behind the actuator, default rigid)
    [search]    oscillating_mass, moving_mass, frequency, dead_time (patterns): [low, high]
                ranges; signals = ["x2", "qst3"]; gear_ratio = [low, high] (a gear mechanism's
                ratio as a search variable)
    [environment] notes = "..."
    [mechanism] the driven mechanism, in the keys of a motor file's [mechanism]
                (:mod:`stickslip.mechanisms.files`); the targets speed, backward_speed and
                force are then in the mechanism's coordinate: angular speed [rad/s] and torque
                [N·m] of a rotary body, output speed [m/s] and force [N] after a gear
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..config import read_toml
from ..errors import ConfigError, unknown_name
from ..units import positive, quantity
from .catalogue import parse_ceramic

DEFAULT_TOLERANCE = 0.1
FORCE_MODES = ("blocked", "kicking")
SEARCH_SIGNALS = ("x2", "qst3", "qst2", "sawtooth", "cycloid")

_SECTIONS = {"name", "description", "targets", "supply", "priority", "budget", "mounting",
             "search", "environment", "mechanism"}
_KEYS = {
    "targets": {"speed", "backward_speed", "force", "frequency", "normal_force", "stroke",
                "payload", "lifetime"},
    "supply": {"voltage", "current_limit"},
    "priority": {"noise", "dba", "distance", "calibration", "housing"},
    "budget": {"volume", "mass", "ceramic", "actuators", "catalogue", "guidance"},
    "mounting": {"stiffness"},
    "search": {"oscillating_mass", "moving_mass", "frequency", "dead_time", "signals",
               "gear_ratio"},
    "environment": {"notes"},
}


@dataclass(frozen=True)
class Target:
    """A target value (SI) with its relative tolerance."""

    value: float
    tolerance: float = DEFAULT_TOLERANCE

    @property
    def low(self) -> float:
        """Lower end of the tolerance band."""
        return self.value * (1.0 - self.tolerance)

    @property
    def high(self) -> float:
        """Upper end of the tolerance band."""
        return self.value * (1.0 + self.tolerance)

    def within(self, value: float) -> bool:
        """True when ``value`` lies in the tolerance band."""
        return self.low <= value <= self.high


@dataclass(frozen=True)
class Spec:
    """A parsed specification (SI). ``None`` where the spec leaves a value free."""

    name: str
    speed: Target
    backward_speed: Target
    force: Target | None
    force_mode: str
    frequency: Target | None
    normal_force: Target | None
    stroke: float | None
    payload_mass: float
    payload_angle: float  # [rad] from horizontal, π/2: moving up
    lifetime: float | None  # [cycles]
    voltage: tuple[float, float]
    current_limit: float
    noise_priority: bool
    dba: float | None
    distance: float
    calibration: str | None
    housing: str | None
    volume: float | None
    mass: float | None
    ceramic: tuple[float, float, float] | None
    actuators: tuple[str, ...]
    catalogue: str | None
    mounting_stiffness: float
    oscillating_mass: tuple[float, float] | None
    moving_mass: tuple[float, float] | None
    frequency_range: tuple[float, float] | None
    dead_time: tuple[float, float]
    signals: tuple[str, ...]
    notes: str = ""
    guidance: float | None = None  # [m] length of the guidance / pad track
    mechanism: dict | None = None  # the [mechanism] table, as in a motor file
    gear_ratio: tuple[float, float] | None = None  # [search] range of the gear's ratio
    at_contact_side: bool = False  # targets converted to the contact (:meth:`at_contact`)
    origin: str = field(default="spec", compare=False)

    @property
    def signal_family(self) -> str:
        """The family the milestones assume: QST-3f when noise is the priority (§7.2)."""
        return "qst3" if self.noise_priority else "x2"

    @property
    def nominal_ratio(self) -> float | None:
        """The gear ratio the spec-level milestones use: the low end of ``[search]
        gear_ratio`` (the lowest contact speed), else the mechanism's own (None: no gear)."""
        return None if self.gear_ratio is None else self.gear_ratio[0]

    def mechanism_model(self, ratio: float | None = None):
        """The driven mechanism (:mod:`stickslip.mechanisms`) of the ``[mechanism]`` table,
        with the gear ``ratio`` when given; None without a mechanism."""
        if self.mechanism is None:
            return None
        from ..mechanisms.files import mechanism_from_table

        table = dict(self.mechanism)
        if ratio is not None:
            table["ratio"] = ratio
        return mechanism_from_table(table, {}, Path(self.origin).parent)

    def coordinate(self, ratio: float | None = None):
        """The coordinate the targets and the report are in (the contact's without a
        mechanism): :attr:`stickslip.mechanisms.Coordinate`."""
        from ..mechanisms import LINEAR

        mechanism = self.mechanism_model(ratio)
        return LINEAR if mechanism is None else mechanism.coordinate

    def at_contact(self, ratio: float | None = None) -> "Spec":
        """This spec with its speed and force targets at the contact (what the milestones
        and the simulated contact speed use): speed / scale, force / force_factor (virtual
        work, Coordinate). The one place the mechanism's coordinate is converted."""
        if self.mechanism is None or self.at_contact_side:
            return self
        c = self.coordinate(self.nominal_ratio if ratio is None else ratio)

        def scaled(target, factor):
            return None if target is None else Target(target.value / factor, target.tolerance)

        return dataclasses.replace(
            self, speed=scaled(self.speed, c.scale),
            backward_speed=scaled(self.backward_speed, c.scale),
            force=scaled(self.force, c.force_factor), at_contact_side=True)


def _table(data: dict, section: str) -> dict:
    table = data.get(section, {})
    if not isinstance(table, dict):
        raise ConfigError(f"[{section}] must be a table")
    extra = set(table) - _KEYS[section]
    if extra:
        raise ConfigError(f"[{section}] unknown key {sorted(extra)[0]!r}; known: "
                          f"{', '.join(sorted(_KEYS[section]))}")
    return table


def _target(raw, unit: str, name: str) -> Target:
    tolerance = DEFAULT_TOLERANCE
    if isinstance(raw, dict):
        extra = set(raw) - {"value", "tolerance", "mode"}
        if extra:
            raise ConfigError(f"{name}: unknown key {sorted(extra)[0]!r} (value, tolerance)")
        if "value" not in raw:
            raise ConfigError(f"{name}: needs a value")
        if "tolerance" in raw:
            tolerance = quantity(raw["tolerance"], "dimensionless", f"{name}.tolerance")
            if not 0.0 <= tolerance < 1.0:
                raise ConfigError(f"{name}.tolerance: must be in [0, 1), got {tolerance:g}")
        raw = raw["value"]
    return Target(positive(quantity(raw, unit, name), name), tolerance)


def _range(raw, unit: str, name: str, fixed: bool = False) -> tuple[float, float] | None:
    """[low, high] with 0 <= low < high (``fixed``: low == high too, a value held fixed)."""
    if raw is None:
        return None
    if not isinstance(raw, list) or len(raw) != 2:
        raise ConfigError(f"{name}: expected [low, high], got {raw!r}")
    low, high = (quantity(v, unit, name) for v in raw)
    if not (0.0 <= low < high or (fixed and 0.0 <= low == high)):
        raise ConfigError(f"{name}: expected 0 <= low < high, got {raw!r}")
    return low, high


def _optional(table, key, unit, name):
    return None if key not in table else positive(quantity(table[key], unit, name), name)


def spec_from_dict(data: dict, origin: str = "spec") -> Spec:
    """Build and validate a Spec from a parsed specification file."""
    if not isinstance(data, dict):
        raise ConfigError(f"{origin}: not a table")
    extra = set(data) - _SECTIONS
    if extra:
        raise ConfigError(f"{origin}: unknown section {sorted(extra)[0]!r}")
    targets = _table(data, "targets")
    if "speed" not in targets:
        raise ConfigError(f"{origin}: [targets] speed is required")
    mechanism, gear_ratio = _mechanism(data, origin)
    rotary = mechanism is not None and mechanism.get("kind") == "rotary"
    speed_unit, force_unit = ("rad/s", "N*m") if rotary else ("m/s", "N")
    speed = _target(targets["speed"], speed_unit, "targets.speed")
    backward = (speed if "backward_speed" not in targets
                else _target(targets["backward_speed"], speed_unit, "targets.backward_speed"))
    force = mode = None
    mode = "blocked"
    if "force" in targets:
        force = _target(targets["force"], force_unit, "targets.force")
        if isinstance(targets["force"], dict) and "mode" in targets["force"]:
            mode = str(targets["force"]["mode"])
            if mode not in FORCE_MODES:
                raise unknown_name("targets.force.mode", mode, FORCE_MODES)
    frequency = (None if "frequency" not in targets
                 else _target(targets["frequency"], "Hz", "targets.frequency"))
    normal = (None if "normal_force" not in targets
              else _target(targets["normal_force"], "N", "targets.normal_force"))
    payload = targets.get("payload", 0.0)
    angle = 0.0
    if isinstance(payload, dict):
        extra = set(payload) - {"mass", "angle"}
        if extra:
            raise ConfigError(f"targets.payload: unknown key {sorted(extra)[0]!r} (mass, angle)")
        angle = quantity(payload.get("angle", 0.0), "rad", "targets.payload.angle")
        if not -math.pi / 2 - 1e-12 <= angle <= math.pi / 2 + 1e-12:
            raise ConfigError(f"targets.payload.angle: must be within ±90 deg, got {angle:g} rad")
        payload = payload.get("mass", 0.0)
    payload_mass = quantity(payload, "kg", "targets.payload")
    if payload_mass < 0:
        raise ConfigError(f"targets.payload: must be >= 0, got {payload_mass:g} kg")
    if mechanism is not None and payload_mass:
        raise ConfigError("targets.payload: with a [mechanism] the payload is the "
                          "mechanism's (payload_inertia, payload_mass, load)")
    lifetime = _optional(targets, "lifetime", "dimensionless", "targets.lifetime")

    supply = _table(data, "supply")
    for key in ("voltage", "current_limit"):
        if key not in supply:
            raise ConfigError(f"{origin}: [supply] {key} is required")
    raw = supply["voltage"]
    if isinstance(raw, list):
        if len(raw) != 2:
            raise ConfigError(f"supply.voltage: expected \"150 V\" or [low, high], got {raw!r}")
        voltage = tuple(quantity(v, "V", "supply.voltage") for v in raw)
    else:
        voltage = (0.0, quantity(raw, "V", "supply.voltage"))
    if not voltage[0] < voltage[1] or voltage[1] <= 0:
        raise ConfigError(f"supply.voltage: expected low < high and high > 0, got {raw!r}")
    current_limit = positive(quantity(supply["current_limit"], "A", "supply.current_limit"),
                             "supply.current_limit")

    priority = _table(data, "priority")
    noise = priority.get("noise", False)
    if not isinstance(noise, bool):
        raise ConfigError(f"priority.noise: expected true or false, got {noise!r}")
    dba = None if "dba" not in priority else quantity(
        str(priority["dba"]).replace("dBA", "").strip(), "dimensionless", "priority.dba")
    calibration = priority.get("calibration")
    if dba is not None and calibration is None:
        raise ConfigError("priority.dba: a dBA cap needs priority.calibration (a measured "
                          "level, e.g. \"80dBA:x2@800Hz\"); without it levels are relative")
    if calibration is not None:
        from ..noise import Calibration

        Calibration.parse(calibration)
    distance = _optional(priority, "distance", "m", "priority.distance") or 0.3

    budget = _table(data, "budget")
    ceramic = None if "ceramic" not in budget else parse_ceramic(budget["ceramic"],
                                                                 "budget.ceramic")
    actuators = budget.get("actuators", [])
    if not isinstance(actuators, list) or not all(isinstance(a, str) for a in actuators):
        raise ConfigError(f"budget.actuators: expected a list of names, got {actuators!r}")
    mounting = _table(data, "mounting")
    stiffness = (math.inf if "stiffness" not in mounting
                 else positive(quantity(mounting["stiffness"], "N/m", "mounting.stiffness"),
                               "mounting.stiffness"))

    search = _table(data, "search")
    signals = search.get("signals", ["x2", "qst3"] if noise else ["x2"])
    if not isinstance(signals, list) or not signals:
        raise ConfigError(f"search.signals: expected a list of signal names, got {signals!r}")
    for name in signals:
        if name not in SEARCH_SIGNALS:
            raise unknown_name("search signal", name, SEARCH_SIGNALS)
    dead_time = _range(search.get("dead_time", [0.0, 4.0]), "dimensionless", "search.dead_time",
                       fixed=True)
    environment = _table(data, "environment")
    folder = Path(origin).parent if origin != "spec" else Path(".")
    housing = priority.get("housing")
    return Spec(
        name=str(data.get("name", Path(origin).stem if origin != "spec" else "design")),
        speed=speed, backward_speed=backward, force=force, force_mode=mode,
        frequency=frequency, normal_force=normal,
        stroke=_optional(targets, "stroke", "m", "targets.stroke"),
        payload_mass=payload_mass, payload_angle=angle, lifetime=lifetime,
        voltage=voltage, current_limit=current_limit, noise_priority=noise, dba=dba,
        distance=distance, calibration=calibration,
        housing=None if housing is None else str(folder / str(housing)),
        volume=_optional(budget, "volume", "m**3", "budget.volume"),
        mass=_optional(budget, "mass", "kg", "budget.mass"),
        ceramic=ceramic, actuators=tuple(actuators),
        catalogue=None if "catalogue" not in budget else str(folder / str(budget["catalogue"])),
        mounting_stiffness=stiffness,
        oscillating_mass=_range(search.get("oscillating_mass"), "kg", "search.oscillating_mass"),
        moving_mass=_range(search.get("moving_mass"), "kg", "search.moving_mass"),
        frequency_range=_range(search.get("frequency"), "Hz", "search.frequency"),
        dead_time=dead_time, signals=tuple(signals),
        notes=str(environment.get("notes", "")),
        guidance=_optional(budget, "guidance", "m", "budget.guidance"),
        mechanism=mechanism, gear_ratio=gear_ratio, origin=origin)


def _mechanism(data: dict, origin: str) -> tuple[dict | None, tuple[float, float] | None]:
    """The ``[mechanism]`` table (checked by the motor file's reader) and the ``[search]
    gear_ratio`` range."""
    from ..mechanisms.files import mechanism_from_table

    table = data.get("mechanism")
    search = data.get("search", {})
    raw = search.get("gear_ratio") if isinstance(search, dict) else None
    if table is None:
        if raw is not None:
            raise ConfigError("search.gear_ratio: needs a [mechanism] of kind \"gear\"")
        return None, None
    if not isinstance(table, dict):
        raise ConfigError("[mechanism] must be a table")
    ratio = None
    if raw is not None:
        if table.get("kind", "slider") != "gear":
            raise ConfigError(f"search.gear_ratio: needs a [mechanism] of kind \"gear\", got "
                              f"{str(table.get('kind', 'slider'))!r:.40}")
        ratio = _range(raw, "dimensionless", "search.gear_ratio", fixed=True)
        if not ratio[0] > 0 or not math.isfinite(ratio[1]):
            raise ConfigError(f"search.gear_ratio: a gear ratio must be finite and > 0, got "
                              f"{raw!r:.60}")
        if "ratio" in table:
            raise ConfigError("[mechanism] ratio: give the ratio or search.gear_ratio, not both")
    checked = dict(table) if ratio is None else {**table, "ratio": ratio[0]}
    mechanism_from_table(checked, {}, Path(origin).parent if origin != "spec" else Path("."))
    return dict(table), ratio


def load_spec(path) -> Spec:
    """Read a specification file (one-line errors naming the file and key)."""
    return spec_from_dict(read_toml(path), origin=str(path))
