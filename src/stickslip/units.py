"""Quantities with units, at the boundary only (config files, CLI).

Inside stickslip every number is a float in SI. ``quantity("0.5 g", "kg")`` returns 5e-4;
a bare number is taken as already in SI. Errors name the offending text.
"""

from __future__ import annotations

import functools
import math
import numbers
import re
import tokenize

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


# Longest quantity text read; exponents must be plain numbers of at most this size (a chained or
# huge power such as 9**9**9 would make pint compute an integer with millions of digits).
_MAX_TEXT = 200
_MAX_EXPONENT = 100
_EXPONENT = re.compile(r"(\*\*|\^)\s*([-+]?)\s*([^\s*/^()]*)")


def _check_exponents(text: str, unit: str, name: str) -> None:
    for match in _EXPONENT.finditer(text):
        operand = match.group(3)
        try:
            exponent = float(operand)
        except ValueError:
            raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}") from None
        if not abs(exponent) <= _MAX_EXPONENT:
            raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}")
        rest = text[match.end():].lstrip()
        if rest.startswith(("**", "^")):
            raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}")


# "<number> <unit>" in the units data sheets and presets write, read without pint (building its
# registry is most of a warm command's start-up): the SI factor of each text per expected unit.
# The product number·factor is what pint gives, to the bit (tests/test_scale_units.py).
_PLAIN_UNITS = {
    "m": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "nm": 1e-9},
    "kg": {"kg": 1.0, "g": 1e-3, "mg": 1e-6},
    "s": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9},
    "Hz": {"Hz": 1.0, "kHz": 1e3, "MHz": 1e6},
    "V": {"V": 1.0, "mV": 1e-3, "kV": 1e3},
    "A": {"A": 1.0, "mA": 1e-3, "uA": 1e-6, "µA": 1e-6},
    "F": {"F": 1.0, "uF": 1e-6, "µF": 1e-6, "nF": 1e-9, "pF": 1e-12},
    "N": {"N": 1.0, "mN": 1e-3, "kN": 1e3},
    "N/m": {"N/m": 1.0, "N/mm": 1e3, "N/um": 1e6, "N/µm": 1e6},
    "N*s/m": {"N*s/m": 1.0},
    "m/s": {"m/s": 1.0, "mm/s": 1e-3, "um/s": 1e-6, "µm/s": 1e-6},
    "Pa": {"Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9},
}
_PLAIN = re.compile(r"([-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S+)")


def _plain_quantity(text: str, unit: str) -> float | None:
    """``text`` in ``unit`` when it is a number and a unit of ``_PLAIN_UNITS``, else None."""
    factors = _PLAIN_UNITS.get(unit)
    match = _PLAIN.fullmatch(text) if factors else None
    if match is None or match.group(2) not in factors:
        return None
    return float(match.group(1)) * factors[match.group(2)]


def _parse_with_unit(text: str, unit: str, name: str) -> float:
    plain = _plain_quantity(text, unit)
    if plain is not None:
        return plain
    import pint

    if len(text) > _MAX_TEXT:
        raise UnitError(f"{name}: cannot read {text[:20]!r}... as a quantity in {unit}")
    if any(not (c.isprintable()) for c in text):
        raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}")
    _check_exponents(text, unit, name)
    registry = _registry()
    normalised = _MICRO.sub("micro", text)
    # pint evaluates the text as an expression: any arithmetic or tokenizer failure on user text
    # (1/0, an unclosed bracket, a huge power, deep nesting) is a user mistake, named here.
    try:
        parsed = registry.Quantity(normalised)
        if not isinstance(parsed, registry.Quantity):
            parsed = registry.Quantity(parsed, "dimensionless")
        magnitude = parsed.to(unit).magnitude
    except pint.errors.DimensionalityError:
        raise UnitError(
            f"{name}: {text!r} has the wrong dimension, expected {unit}"
        ) from None
    except (pint.errors.PintError, SyntaxError, ValueError, TypeError, AttributeError, KeyError,
            IndexError, AssertionError, ArithmeticError, RecursionError, MemoryError,
            tokenize.TokenError):
        raise UnitError(f"{name}: cannot read {text!r} as a quantity in {unit}") from None
    try:
        return float(magnitude)
    except (TypeError, ValueError, OverflowError):
        raise UnitError(f"{name}: {text!r} is out of range for a quantity in {unit}") from None


def real(value, name: str) -> float:
    """``value`` as a float; a non-number (str, None, bool, array) is a one-line ConfigError."""
    if getattr(value, "ndim", None) == 0 and getattr(value, "dtype", None) is not None \
            and value.dtype.kind in "iuf":  # a numpy 0-d array (an optimiser's coordinate)
        return float(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(f"{name}: expected a number, got {type(value).__name__} {value!r:.60}")
    return float(value)


def positive(value: float, name: str) -> float:
    """Return ``value`` if it is > 0, else raise a one-line ConfigError."""
    if not real(value, name) > 0:
        raise ConfigError(f"{name}: must be > 0, got {value:g}")
    return value


def non_negative(value: float, name: str) -> float:
    """Return ``value`` if it is >= 0, else raise a one-line ConfigError."""
    if not real(value, name) >= 0:
        raise ConfigError(f"{name}: must be >= 0, got {value:g}")
    return value


def expect(value, kind, name: str):
    """``value`` if it is an instance of ``kind`` (a type or tuple), else a one-line ConfigError
    naming the input: the Python API refuses wrong types as the CLI does."""
    if not isinstance(value, kind):
        expected = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
        raise ConfigError(f"{name}: expected a {expected}, got {type(value).__name__}")
    return value


def real_array(values, name: str):
    """``values`` as a finite 1-D float array (sized against the grid limit)."""
    import numpy as np

    from .limits import GRID_POINTS, guard

    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(f"{name}: expected numbers, got {type(values).__name__}") from None
    if array.ndim != 1:
        raise ConfigError(f"{name}: expected a 1-D sequence of numbers, got shape {array.shape}")
    guard(GRID_POINTS, array.size, name)
    if not np.all(np.isfinite(array)):
        raise ConfigError(f"{name}: every value must be finite")
    return array


def bounded(value, name: str, low: float, high: float, unit: str = "") -> float:
    """Return ``value`` as a float if ``low <= value <= high`` (its physical range), else a
    one-line ConfigError naming the input and the range."""
    number = real(value, name)
    if not low <= number <= high:
        suffix = f" {unit}" if unit else ""
        raise ConfigError(f"{name}: {number:g}{suffix} is outside the accepted range "
                          f"{low:g}..{high:g}{suffix}")
    return number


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
    except (ValueError, OverflowError):
        raise ConfigError(f"{name}: N must be an integer, got {parts[2]!r}") from None
    if count < 1:
        raise ConfigError(f"{name}: N must be >= 1, got {count}")
    from .limits import GRID_POINTS, guard

    guard(GRID_POINTS, count, name)
    if stop < start:
        raise ConfigError(f"{name}: STOP ({parts[1]}) is below START ({parts[0]})")
    if count > 1 and stop == start:
        raise ConfigError(f"{name}: empty range {text!r} (START == STOP with N > 1)")
    return np.linspace(start, stop, count)
