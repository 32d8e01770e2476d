"""Output helpers shared by the sub-commands (the options themselves are in :mod:`.options`)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

# The output helpers live with the writers; the commands use them from here too.
from ..outputs import to_jsonable, writable_path  # noqa: F401


def write_dataset(dataset, path: Path, title: str = "stickslip output", *, what: str = "",
                  metrics: dict | None = None) -> None:
    """An xarray Dataset to ``path``: a zarr store for ``.zarr``, else netCDF-4 (h5netcdf), with
    the CF attributes of :func:`stickslip.cf.write_dataset` (``title``, ``what`` made it, the
    run's ``metrics``)."""
    from ..cf import write_dataset as write_cf

    write_cf(dataset, path, title, what=what, metrics=metrics)


def print_json(payload) -> None:
    print(json.dumps(to_jsonable(payload), indent=2))


def print_warning(message: str) -> None:
    """One line on stderr, as errors are printed."""
    print(f"stickslip: warning: {message}", file=sys.stderr)


# Display units: how every command prints a quantity (SI value times 1/scale).
DISPLAY_UNITS = {
    "m": 1.0, "cm": 1e-2, "mm": 1e-3, "µm": 1e-6, "nm": 1e-9,
    "m/s": 1.0, "mm/s": 1e-3, "µm/s": 1e-6,
    "s": 1.0, "ms": 1e-3, "µs": 1e-6,
    "Hz": 1.0, "kHz": 1e3,
    "V": 1.0, "A": 1.0, "mA": 1e-3,
    "N": 1.0, "mN": 1e-3, "N/m": 1.0,
    "W": 1.0, "mW": 1e-3,
    "Pa": 1.0, "MPa": 1e6, "GPa": 1e9,
    "F": 1.0, "µF": 1e-6, "nF": 1e-9, "H": 1.0, "Ω": 1.0,
    "°": math.pi / 180, "rad": 1.0, "mrad": 1e-3, "µrad": 1e-6, "rad/s": 1.0, "mrad/s": 1e-3,
    "N·m": 1.0, "mN·m": 1e-3, "": 1.0,
}


def in_unit(value: float, unit: str) -> float:
    """``value`` (SI) as a number in the display ``unit`` (a key of DISPLAY_UNITS)."""
    if unit not in DISPLAY_UNITS:
        raise KeyError(f"display unit {unit!r} is not in DISPLAY_UNITS")
    return value / DISPLAY_UNITS[unit]


def shown(value: float, unit: str, spec: str = ".6g") -> str:
    """``value`` (SI) printed in the display ``unit``: ``shown(7.23e-5, "µm", ".3g")`` is
    ``"72.3 µm"``. One spelling everywhere: µm, µs, mA, °, Ω (never "um", "deg", "ohm")."""
    return f"{in_unit(value, unit):{spec}} {unit}".rstrip()
