"""Operating environments (§8.1): cold, hot and vacuum parameter sets applied to a motor.

Belly et al. (2011) showed that SPA work from -180 °C to +60 °C and in vacuum, with changed
speed; the thesis gives no values, so each environment (``data/environments.toml``) is a set of
factors on motor-file paths (the piezo's free stroke, capacitance and stiffness, the friction
couple's coefficients and presliding stiffness), each an assumption with its reason, and a
guidance rule: in vacuum an air bearing cannot run, so a frictionless guidance becomes a rolling
bearing whose friction is ``rolling_coefficient`` times the load it carries (the preload and the
moving mass' weight).
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError, unknown_name
from ..motor import Motor

ENVIRONMENT_FILE = Path(__file__).resolve().parent.parent / "data" / "environments.toml"
GUIDANCE_RULES = ("no-air-bearing",)


@dataclass(frozen=True)
class Environment:
    """Factors on motor-file paths, the guidance rule, and every value's source."""

    name: str
    description: str
    temperature: float  # [°C]
    factors: dict = field(default_factory=dict)  # path -> factor
    guidance: str | None = None
    rolling_coefficient: float = 0.0
    sources: dict = field(default_factory=dict)


def _value(entry):
    return entry["value"] if isinstance(entry, dict) else entry


def environments() -> dict[str, Environment]:
    """The shipped environments by name."""
    content = tomllib.loads(ENVIRONMENT_FILE.read_text(encoding="utf-8"))
    found = {}
    for name, table in content.items():
        sources = {key: entry.get("source", "") for key, entry in table.items()
                   if isinstance(entry, dict)}
        factors = {key: float(_value(entry)) for key, entry in table.items() if "." in key}
        found[name] = Environment(name, table["description"], float(_value(table["temperature"])),
                                  factors, _value(table.get("guidance")),
                                  float(_value(table.get("rolling_coefficient", 0.0))), sources)
    return found


def environment(name: str) -> Environment:
    """The shipped environment ``name`` (an unknown name is a one-line error with the list)."""
    known = environments()
    if not isinstance(name, str) or name not in known:
        raise unknown_name("environment", str(name), tuple(known))
    return known[name]


def in_environment(motor: Motor, name: str) -> Motor:
    """``motor`` operating in the environment ``name`` (its factors applied; named
    ``<motor> (<environment>)``)."""
    from ..identify.paths import get_value, with_values

    if not isinstance(motor, Motor):
        raise ConfigError(f"motor: expected a Motor, got {type(motor).__name__}")
    chosen = environment(name)
    if chosen.name == "ambient":
        return motor
    values = {path: get_value(motor, path) * factor for path, factor in chosen.factors.items()
              if _has(motor, path)}
    changed = with_values(motor, values)
    if chosen.guidance == "no-air-bearing":
        changed = _without_air_bearing(changed, chosen.rolling_coefficient)
    return changed.replace(name=f"{motor.name} ({chosen.name})")


def _without_air_bearing(motor: Motor, coefficient: float) -> Motor:
    """An air-bearing guidance replaced by a rolling bearing of friction ``coefficient`` on the
    load it carries (a mechanism without a guidance, or with another kind, is unchanged)."""
    from ..mechanisms import Guidance

    mechanism = motor.mechanism
    guidance = getattr(mechanism, "guidance", None)
    if guidance is None or guidance.kind != "air":
        return motor
    rolling = Guidance("rolling", coefficient, guidance.load, guidance.damping)
    mechanism = dataclasses.replace(mechanism, guidance=rolling)
    return motor.replace(mechanism=mechanism, slider=mechanism.driven_slider())


def _has(motor: Motor, path: str) -> bool:
    """Whether ``motor`` has the parameter ``path`` (a Coulomb law has no sigma0)."""
    from ..identify.paths import validate_path

    try:
        validate_path(motor, path)
    except ConfigError:
        return False
    return True
