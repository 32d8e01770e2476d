"""Quantities with units, at the boundary only (config files, CLI).

Inside stickslip every number is a float in SI. ``quantity("0.5 g", "kg")`` returns 5e-4;
a bare number is taken as already in SI. Errors name the offending text.
"""

from __future__ import annotations

import functools
import math
import numbers
import re

from .errors import ConfigError, UnitError


@functools.lru_cache(maxsize=1)
def _registry():
    import pint

    return pint.UnitRegistry()


# Data sheets write "um" for micrometre and "uF" for microfarad: read "u" and "µ" as micro.
_MICRO = re.compile(r"(?<![A-Za-z])u(?=[A-Za-z])|µ|μ")


def quantity(value, unit: str, name: str = "value") -> float:
    """Convert ``value`` (number or string with a unit) to a float in the SI ``unit``.

    ``unit`` is the SI unit expected, e.g. ``"kg"``, ``"N/m"``, ``"Hz"``; its dimension is checked.
    A pint ``Quantity`` (of any registry) is accepted wherever a string with a unit is.
    """
    if _is_pint_quantity(value):
        return _from_pint(value, unit, name)
    if isinstance(value, bool):
        raise UnitError(f"{name}: expected a number or a quantity in {unit}, got {value!r}")
    if isinstance(value, numbers.Real):
        number = float(value)
    elif isinstance(value, str):
        text = value.strip()
        if not text:
            raise UnitError(f"{name}: empty quantity, expected a value in {unit}")
        try:
            number = float(text)
        except ValueError:
            number = _parse_with_unit(text, unit, name)
    else:
        raise UnitError(f"{name}: expected a number or a quantity in {unit}, got {value!r}")
    if not math.isfinite(number):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    return number


def _is_pint_quantity(value) -> bool:
    """True for a pint Quantity, without importing pint for plain numbers and strings."""
    return type(value).__module__.startswith("pint") and hasattr(value, "magnitude") \
        and hasattr(value, "units")


def _from_pint(value, unit: str, name: str) -> float:
    """A scalar pint Quantity in the SI ``unit`` (converted in the Quantity's own registry)."""
    import pint

    magnitude = value.magnitude
    if isinstance(magnitude, bool) or not isinstance(magnitude, numbers.Real):
        raise UnitError(f"{name}: expected a scalar quantity in {unit}, got {value!r}")
    try:
        number = float(value.to(unit).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(f"{name}: {value:~P} has the wrong dimension, expected {unit}") from None
    except (pint.errors.PintError, ValueError, TypeError):
        raise UnitError(f"{name}: cannot convert {value!r} to {unit}") from None
    if not math.isfinite(number):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    return number


def _parse_with_unit(text: str, unit: str, name: str) -> float:
    import pint

    registry = _registry()
    normalised = _MICRO.sub("micro", text)
    try:
        parsed = registry.Quantity(normalised)
    except Exception:  # pint's parser on user text: tokenize, assert, zero division, recursion
        raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}") from None
    try:
        return float(parsed.to(unit).magnitude)
    except pint.errors.DimensionalityError:
        raise UnitError(
            f"{name}: {text!r} has the wrong dimension, expected {unit}"
        ) from None


def positive(value: float, name: str) -> float:
    """Return ``value`` if it is > 0, else raise a one-line ConfigError."""
    if not value > 0:
        raise ConfigError(f"{name}: must be > 0, got {value:g}")
    return value


def non_negative(value: float, name: str) -> float:
    """Return ``value`` if it is >= 0, else raise a one-line ConfigError."""
    if not value >= 0:
        raise ConfigError(f"{name}: must be >= 0, got {value:g}")
    return value


def linspace_spec(text: str, unit: str, name: str):
    """Parse ``START:STOP:N`` (units allowed on START and STOP) into a numpy array."""
    import numpy as np

    parts = str(text).split(":")
    if len(parts) != 3:
        raise ConfigError(f"{name}: expected START:STOP:N, got {text!r}")
    start = quantity(parts[0], unit, f"{name} START")
    stop = quantity(parts[1], unit, f"{name} STOP")
    try:
        count = int(parts[2])
    except ValueError:
        raise ConfigError(f"{name}: N must be an integer, got {parts[2]!r}") from None
    if count < 1:
        raise ConfigError(f"{name}: N must be >= 1, got {count}")
    if stop < start:
        raise ConfigError(f"{name}: STOP ({parts[1]}) is below START ({parts[0]})")
    if count > 1 and stop == start:
        raise ConfigError(f"{name}: empty range {text!r} (START == STOP with N > 1)")
    return np.linspace(start, stop, count)
