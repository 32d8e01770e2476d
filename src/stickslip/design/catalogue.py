"""Catalogue of amplified piezoelectric actuators for the design search (§3.1.1.1, Fig.2.5-2.6).

The catalogue is data (``stickslip/data/actuators.toml``), one table per actuator, each value
``{ value, source }`` like the presets: a thesis section, or ``assumption: <reason>``. A user
catalogue in the same form can replace it (``load_catalogue(path)``).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from ..config import read_toml
from ..errors import ConfigError, FileFormatError, unknown_name
from ..piezo import Actuator
from ..units import positive, quantity

# Free strain of a multilayer PZT ceramic at full voltage (assumption: ~0.1 %, the usual
# catalogue figure); the amplification ratio is the shell's stroke over the ceramic's (Fig.2.5).
CERAMIC_FREE_STRAIN = 1e-3
# Quality factor of the actuator mode for its damping (assumption: Q = 5, the lower end of the
# thesis' modal Q = 5-15, §5.2, as in the presets).
ACTUATOR_Q = 5.0

_QUANTITIES = {"stiffness": "N/m", "free_stroke": "m", "blocked_force": "N", "capacitance": "F",
               "resonance": "Hz", "mass": "kg", "casing_mass": "kg", "max_voltage": "V",
               "min_voltage": "V"}
_CERAMIC = re.compile(r"^\s*([\d.]+)\s*x\s*([\d.]+)\s*x\s*([\d.]+)\s*mm\s*$")


def parse_ceramic(text, name: str = "ceramic") -> tuple[float, float, float]:
    """``"5x5x20 mm"`` → (5e-3, 5e-3, 20e-3) [m]; the last dimension is the stacking length."""
    match = _CERAMIC.match(str(text))
    if not match:
        raise ConfigError(f"{name}: expected a ceramic size like '5x5x20 mm', got {text!r}")
    try:
        sizes = tuple(float(v) * 1e-3 for v in match.groups())
    except ValueError:
        raise ConfigError(f"{name}: cannot read {text!r} as a ceramic size") from None
    for size in sizes:
        positive(size, name)
    return sizes


@dataclass(frozen=True)
class CatalogueActuator:
    """One catalogue actuator (SI) with the source of each value."""

    name: str
    stiffness: float
    free_stroke: float
    blocked_force: float
    capacitance: float
    resonance: float
    ceramic: tuple[float, float, float]
    mass: float
    casing_mass: float
    max_voltage: float
    min_voltage: float
    description: str = ""
    sources: dict = field(default_factory=dict, compare=False, repr=False)

    @property
    def ceramic_text(self) -> str:
        return "x".join(f"{v * 1e3:g}" for v in self.ceramic) + " mm"

    @property
    def ceramic_volume(self) -> float:
        return math.prod(self.ceramic)

    @property
    def amplification(self) -> float:
        """Stroke of the shell over the free stroke of its ceramic (Fig.2.5)."""
        return self.free_stroke / (CERAMIC_FREE_STRAIN * self.ceramic[2])

    def actuator(self, moving_mass: float) -> Actuator:
        """The simulator's actuator, damped at Q = ACTUATOR_Q on ``moving_mass`` [kg]."""
        damping = math.sqrt(self.stiffness * positive(moving_mass, "moving_mass")) / ACTUATOR_Q
        return Actuator(name=self.name, free_stroke=self.free_stroke, stiffness=self.stiffness,
                        capacitance=self.capacitance, max_voltage=self.max_voltage,
                        min_voltage=self.min_voltage, damping=damping)


def _entry(name: str, table, origin: str) -> CatalogueActuator:
    if not isinstance(table, dict):
        raise FileFormatError(f"{origin}: [{name}] must be a table")
    values, sources = {}, {}
    for key, raw in table.items():
        if key == "description":
            continue
        if key not in _QUANTITIES and key != "ceramic":
            raise ConfigError(f"{origin}: [{name}] unknown key {key!r}")
        if isinstance(raw, dict):
            if "value" not in raw:
                raise FileFormatError(f"{origin}: [{name}] {key} needs a value")
            sources[key] = str(raw.get("source", ""))
            raw = raw["value"]
        if key == "ceramic":
            values[key] = parse_ceramic(raw, f"{origin}: {name}.ceramic")
        else:
            values[key] = quantity(raw, _QUANTITIES[key], f"{origin}: {name}.{key}")
    missing = [k for k in (*_QUANTITIES, "ceramic") if k not in values]
    if missing:
        raise ConfigError(f"{origin}: [{name}] {missing[0]} is required")
    for key in ("stiffness", "free_stroke", "blocked_force", "capacitance", "resonance", "mass",
                "casing_mass", "max_voltage"):
        positive(values[key], f"{origin}: {name}.{key}")
    if values["min_voltage"] >= values["max_voltage"]:
        raise ConfigError(f"{origin}: {name}.min_voltage must be below max_voltage")
    return CatalogueActuator(name=name, description=str(table.get("description", "")),
                             sources=sources, **values)


def load_catalogue(path=None) -> dict[str, CatalogueActuator]:
    """The actuators of ``path`` (a TOML catalogue), or of the built-in catalogue."""
    if path is None:
        text = resources.files("stickslip").joinpath("data", "actuators.toml").read_text("utf-8")
        data, origin = tomllib.loads(text), "data/actuators.toml"
    else:
        data, origin = read_toml(path), str(Path(path))
    if not data:
        raise FileFormatError(f"{origin}: the catalogue holds no actuator")
    return {name: _entry(name, table, origin) for name, table in data.items()}


def select(catalogue: dict[str, CatalogueActuator], names=None, ceramic=None
           ) -> dict[str, CatalogueActuator]:
    """The actuators named in ``names`` (all by default) whose ceramic is ``ceramic`` (any)."""
    chosen = dict(catalogue)
    if names:
        for name in names:
            if name not in catalogue:
                raise unknown_name("catalogue actuator", name, catalogue)
        chosen = {n: catalogue[n] for n in names}
    if ceramic is not None:
        chosen = {n: a for n, a in chosen.items()
                  if all(math.isclose(x, y, rel_tol=1e-6) for x, y in zip(a.ceramic, ceramic))}
        if not chosen:
            size = "x".join(f"{v * 1e3:g}" for v in ceramic)
            raise ConfigError(f"budget.ceramic: no catalogue actuator has a {size} mm ceramic")
    return chosen
