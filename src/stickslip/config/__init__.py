"""Motors from TOML files and built-in presets; units are parsed here, once.

A motor file has the sections ``[actuator]``, ``[structure]``, ``[contact]`` (with
``[contact.friction]``), ``[slider]`` (optionally ``[slider.load]``), ``[amplifier]`` and
``[drive]``. Every value is a number in SI, a string with a unit (``"0.5 g"``, ``"2 kHz"``), or
a table ``{ value = ..., source = "Table 5.1" }`` that records where the value comes from
(presets use this form for every value, see ``stickslip presets --show NAME``).

Optional keys of the asymmetry sources (§2.2.3.3; each defaults to the symmetric motor):

* ``[amplifier] falling_current_limit`` [A]: the current limit while the voltage falls (rise/fall
  asymmetry; Breguet's 2.3 µs/4 µs response is ``current_limit × 2.3/4``);
* ``[actuator] contraction_force_ratio`` [-]: the force factor over the contraction half of the
  stroke (voltage below ΔV/2) over that of the extension half (tension/compression asymmetry);
* ``[contact] reverse_normal_force`` [N]: the preload while the moving mass slides backwards on
  the driver (a direction-dependent normal force);
* ``[contact.thrust_offset]`` ``offset``, ``arm`` [m]: the friction force line off the APA thrust
  axis, F_N = F_N0 + (offset/arm)·F (§3.1.1.4, Fig.3.5; :class:`stickslip.motor.ThrustOffset`).

Instead of ``[slider]``, a ``[mechanism]`` table describes the driven mechanism
(``kind = "slider" | "rotary" | "gear"``, see :mod:`stickslip.mechanisms.files` and
``docs/mechanisms.md``); the motor's slider is then its equivalent at the contact.

``[slider.load] kind = "external"`` with ``file = "force.csv"`` (relative to the motor file; a
header ``time[s],force[N]``, linear between rows, held beyond them) is a time-varying force on
the moving mass.

``[contact.friction]`` with ``law = "coulomb"`` takes ``stribeck_velocity`` [m/s] and
``stribeck_exponent``: the sliding force decays from μs·F_N to μd·F_N as LuGre's g(v).

The optional ``[contact.geometry]`` describes the first bodies, a pin (body 1) on a flat pad
(body 2), for ``stickslip contact hertz``:

* ``shape = "cylinder"`` (line contact; ``length`` [m], the cylinder's length along its axis,
  is required) or ``"sphere"`` (point contact, no ``length``); ``radius`` [m] of the pin;
* ``pair = "PIN/PAD"``: tabulated materials (``stickslip/data/materials.toml``, e.g.
  ``"composite/ti6al4v"``), and/or ``e1``, ``nu1``, ``e2``, ``nu2``: Young's modulus [Pa] and
  Poisson ratio of the pin (1) and pad (2); without ``pair`` all four, with it each replaces
  that of its body.
"""

from __future__ import annotations

import math
import os
import tomllib
from importlib import resources
from pathlib import Path

from ..contact.materials import contact_bodies
from ..errors import ConfigError, FileFormatError, unknown_name
from ..inputs import read_text
from ..friction import PARAMETER_UNITS, FrictionLaw
from ..motor import (Contact, ContactGeometry, ContactSeparation, Load, Motor, Slider,
                     ThrustOffset)
from ..piezo import Actuator, Amplifier
from ..structure.lumped import LumpedStructure
from ..structure.modal_structure import ModalStructure, load_modal_structure
from ..units import expect, quantity

_SECTIONS = {"name", "description", "reference", "actuator", "structure", "contact", "slider",
             "amplifier", "drive", "mechanism"}


def preset_names() -> list[str]:
    """Names of the shipped motor presets, sorted."""
    folder = resources.files(__package__) / "presets"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def preset_text(name: str) -> str:
    """The TOML text of preset ``name`` (matched without regard to case)."""
    names = preset_names()
    matches = [n for n in names if n.lower() == str(name).lower()]
    if not matches:
        raise unknown_name("preset", name, names)
    return (resources.files(__package__) / "presets" / f"{matches[0]}.toml").read_text()


def read_toml(path) -> dict:
    """Parse a TOML file; a missing or malformed file is a one-line FileFormatError."""
    if isinstance(path, (str, os.PathLike)) and not os.path.lexists(path):
        raise FileFormatError(f"config file {path} not found")
    text = read_text(path, "a motor TOML file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"{path}: not valid TOML ({error})") from None


def load_preset(name: str) -> Motor:
    """A built-in motor of the thesis (``SPA35XS``, ``SPA-tribometer``, ...)."""
    return motor_from_dict(tomllib.loads(preset_text(name)), origin=f"preset {name}",
                           folder=_presets_folder())


def _presets_folder() -> Path:
    """Where the presets' own files (a modal preset's modes file) lie."""
    return Path(str(resources.files(__package__) / "presets"))


def load_motor(preset: str | None = None, config=None, default_preset: str = "SPA35XS",
               drive: dict | None = None) -> Motor:
    """The motor named by ``preset`` or described by the TOML file ``config``.

    ``drive``: entries for the file's ``[drive]`` table where it has none (``frequency``,
    ``amplitude``, ...; SI or with units), so a file may leave out what the command line gives;
    the command line then applies its drive options to the motor as usual.
    """
    if preset is not None and config is not None:
        raise ConfigError("give a preset or a config file, not both")
    if preset is not None:
        expect(preset, str, "preset")
    if drive is not None:
        expect(drive, dict, "drive")
    if config is not None:
        data = read_toml(config)
        origin, folder = str(config), Path(config).parent
    else:
        data, origin, folder = tomllib.loads(preset_text(preset or default_preset)), \
            f"preset {preset or default_preset}", _presets_folder()
    if drive:
        table = data.get("drive", {})
        if not isinstance(table, dict):
            raise ConfigError(f"{origin}: [drive] must be a table")
        data = {**data, "drive": {**drive, **table}}
    return motor_from_dict(data, origin=origin, folder=folder)


class _Reader:
    """Reads values of one section, converting units and collecting provenance."""

    def __init__(self, table: dict, section: str, provenance: dict):
        if not isinstance(table, dict):
            raise ConfigError(f"[{section}] must be a table")
        self.table, self.section, self.provenance = table, section, provenance
        self.used: set[str] = set()

    def raw(self, key: str, default=None):
        self.used.add(key)
        value = self.table.get(key, default)
        if isinstance(value, dict) and "value" in value:
            self.provenance[f"{self.section}.{key}"] = value.get("source", "")
            return value["value"]
        return value

    def get(self, key: str, unit: str, default=None, required: bool = True) -> float | None:
        value = self.raw(key)
        if value is None:
            if default is None and required:
                raise ConfigError(f"[{self.section}] {key} is required")
            return default
        return quantity(value, unit or "dimensionless", f"{self.section}.{key}")

    def text(self, key: str, default: str | None = None) -> str:
        value = self.raw(key, default)
        if value is None:
            raise ConfigError(f"[{self.section}] {key} is required")
        return str(value)

    def finish(self, allowed_subtables=()) -> None:
        extra = set(self.table) - self.used - set(allowed_subtables)
        if extra:
            raise ConfigError(f"[{self.section}] unknown key {sorted(extra)[0]!r}")


def _infinite_or(value, unit: str, name: str) -> float:
    if isinstance(value, str) and value.strip().lower() in ("inf", "infinite", "rigid"):
        return math.inf
    return quantity(value, unit, name)


def motor_from_dict(data: dict, origin: str = "config", folder=None) -> Motor:
    """Build and validate a Motor from a parsed motor file; relative file names in it (a modal
    structure's modes file) are read from ``folder``, the config file's folder (default: here)."""
    expect(data, dict, f"{origin}: motor description")
    extra = set(data) - _SECTIONS
    if extra:
        raise ConfigError(f"{origin}: unknown section {sorted(extra)[0]!r}")
    if "mechanism" in data and "slider" in data:
        raise ConfigError(f"{origin}: give [slider] or [mechanism], not both")
    driven = "mechanism" if "mechanism" in data else "slider"
    for section in ("actuator", "structure", "contact", driven, "drive"):
        if section not in data:
            raise ConfigError(f"{origin}: section [{section}] is missing")
    provenance: dict = {}

    a = _Reader(data["actuator"], "actuator", provenance)
    actuator = Actuator(
        name=a.text("name", "actuator"),
        free_stroke=a.get("free_stroke", "m"),
        stiffness=a.get("stiffness", "N/m"),
        capacitance=a.get("capacitance", "F"),
        max_voltage=a.get("max_voltage", "V"),
        min_voltage=a.get("min_voltage", "V", default=0.0),
        damping=a.get("damping", "N*s/m", default=0.0),
        contraction_force_ratio=a.get("contraction_force_ratio", "", default=1.0),
    )
    a.finish()

    structure = _structure(data["structure"], provenance, Path(folder or "."))

    c = _Reader(data["contact"], "contact", provenance)
    normal_force = c.get("normal_force", "N")
    reverse = c.get("reverse_normal_force", "N", required=False)
    c.finish(allowed_subtables=("friction", "separation", "geometry", "thrust_offset"))
    contact = Contact(normal_force, _friction(data["contact"].get("friction"), provenance),
                      _separation(data["contact"].get("separation"), provenance), reverse,
                      _geometry(data["contact"].get("geometry"), provenance, origin),
                      _thrust_offset(data["contact"].get("thrust_offset"), provenance))

    mechanism = None
    if driven == "mechanism":  # stickslip.mechanisms: the slider is its equivalent at the contact
        from ..mechanisms.files import mechanism_from_table

        mechanism = mechanism_from_table(data["mechanism"], provenance, Path(folder or "."))
        slider = mechanism.driven_slider()
    else:
        s = _Reader(data["slider"], "slider", provenance)
        slider = Slider(
            mass=s.get("mass", "kg"),
            guidance_damping=s.get("guidance_damping", "N*s/m", default=0.0),
            guidance_friction=s.get("guidance_friction", "N", default=0.0),
            load=_load(data["slider"].get("load", {}), provenance, Path(folder or ".")),
        )
        s.finish(allowed_subtables=("load",))

    amplifier = _amplifier(data.get("amplifier", {}), provenance)
    drive = drive_from_dict(data["drive"], provenance)
    name = data.get("name", Path(origin).stem if origin != "config" else "motor")
    return Motor(str(name), actuator, structure, contact, slider, drive, amplifier, provenance,
                 mechanism)


def _structure(table: dict, provenance: dict, folder: Path):
    r = _Reader(table, "structure", provenance)
    kind = r.text("type", "lumped")
    if kind not in ("lumped", "modal"):
        raise unknown_name("structure type", kind, ["lumped", "modal"])
    if kind == "modal":
        structure = _modal_structure(r, folder)
        r.finish()
        return structure
    ground = r.raw("ground_stiffness")
    structure = LumpedStructure(
        oscillating_mass=r.get("oscillating_mass", "kg"),
        casing_mass=r.get("casing_mass", "kg", default=0.0),
        ground_stiffness=math.inf if ground is None else _infinite_or(
            ground, "N/m", "structure.ground_stiffness"),
        ground_damping=r.get("ground_damping", "N*s/m", default=0.0),
    )
    r.finish()
    return structure


def _modal_structure(r: _Reader, folder: Path) -> ModalStructure:
    """``type = "modal"``: ``file`` (a modes file, relative to the config file's folder),
    ``coupling`` (two-way, one-input), ``threshold`` (CEMPF; default: every mode) and
    ``casing_mass`` (default: the clamped base is the housing)."""
    return load_modal_structure(
        folder / r.text("file"),
        coupling=r.text("coupling", "two-way"),
        casing_mass=r.get("casing_mass", "kg", required=False),
        retained=r.get("threshold", "", required=False),
    )


def _friction(table, provenance: dict) -> FrictionLaw:
    if table is None:
        raise ConfigError("[contact.friction] is missing")
    r = _Reader(table, "contact.friction", provenance)
    law = r.text("law")
    parameters = {}
    for key in table:
        if key == "law":
            continue
        unit = PARAMETER_UNITS.get(key)
        if unit is None:
            raise ConfigError(f"[contact.friction] unknown parameter {key!r}")
        parameters[key] = r.get(key, unit)
    return FrictionLaw.create(law, **parameters)


def _separation(table, provenance: dict) -> ContactSeparation | None:
    """``[contact.separation]``: impact-mode parameters, used when ``enabled`` (default true)."""
    if table is None:
        return None
    r = _Reader(table, "contact.separation", provenance)
    enabled = r.raw("enabled", True)
    if not isinstance(enabled, bool):
        raise ConfigError(f"[contact.separation] enabled must be true or false, got {enabled!r}")
    separation = ContactSeparation(
        normal_stiffness=r.get("normal_stiffness", "N/m"),
        preload_stiffness=r.get("preload_stiffness", "N/m"),
        coupling=r.get("coupling", ""),
        normal_damping=r.get("normal_damping", "N*s/m", default=0.0),
        normal_mass=r.get("normal_mass", "kg", required=False),
        enabled=enabled,
    )
    r.finish()
    return separation


def _thrust_offset(table, provenance: dict) -> ThrustOffset | None:
    """``[contact.thrust_offset]``: ``offset`` and ``arm`` [m], ``bending_stiffness`` [N·m/rad]
    (motor.ThrustOffset)."""
    if table is None:
        return None
    r = _Reader(table, "contact.thrust_offset", provenance)
    offset = ThrustOffset(offset=r.get("offset", "m"), arm=r.get("arm", "m"),
                          bending_stiffness=r.get("bending_stiffness", "N*m", required=False))
    r.finish()
    return offset


def _geometry(table, provenance: dict, origin: str) -> ContactGeometry | None:
    """``[contact.geometry]``: the pin and pad of the Hertz contact (module docstring)."""
    if table is None:
        return None
    r = _Reader(table, "contact.geometry", provenance)
    pair = r.raw("pair")
    if pair is not None and not isinstance(pair, str):
        raise ConfigError(f"contact.geometry.pair: expected \"PIN/PAD\", got {pair!r:.60}")
    names = ("contact.geometry.pair", *(f"contact.geometry.{key}"
                                        for key in ("e1", "nu1", "e2", "nu2")))
    pin, pad = contact_bodies(
        pair,
        moduli=(r.get("e1", "Pa", required=False), r.get("e2", "Pa", required=False)),
        ratios=(r.get("nu1", "", required=False), r.get("nu2", "", required=False)),
        names=names, source=origin)
    geometry = ContactGeometry(
        shape=r.text("shape"),
        radius=r.get("radius", "m"),
        length=r.get("length", "m", required=False),
        pin=pin,
        pad=pad,
    )
    r.finish()
    return geometry


def _load(table: dict, provenance: dict, folder: Path) -> Load:
    r = _Reader(table, "slider.load", provenance)
    file = r.raw("file")
    load = Load(
        kind=r.text("kind", "none"),
        force=r.get("force", "N", default=0.0),
        angle=r.get("angle", "rad", default=0.0),
        stiffness=r.get("stiffness", "N/m", default=0.0),
        position=r.get("position", "m", default=0.0),
        history=None if file is None else str(folder / str(file)),
    )
    r.finish()
    return load


def _amplifier(table: dict, provenance: dict) -> Amplifier:
    r = _Reader(table, "amplifier", provenance)
    limit = r.raw("current_limit")
    falling = r.raw("falling_current_limit")
    amplifier = Amplifier(
        math.inf if limit is None else _infinite_or(limit, "A", "amplifier.current_limit"),
        None if falling is None else _infinite_or(falling, "A",
                                                  "amplifier.falling_current_limit"))
    r.finish()
    return amplifier


def drive_from_dict(table: dict, provenance: dict | None = None):
    """A Signal from a ``[drive]`` table: ``signal``, ``frequency``, ``amplitude``, ..."""
    from ..signals import make_signal

    r = _Reader(table, "drive", {} if provenance is None else provenance)
    name = r.text("signal")
    for key in ("frequency", "amplitude"):
        if key not in table:
            raise ConfigError(f"[drive] {key} is required (in the motor file or on the command "
                              f"line)")
    options = {key: r.raw(key) for key in table if key != "signal"}
    return make_signal(name, **options)
