"""Arguments and output helpers shared by the sub-commands."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import OutputExistsError


def add_motor_arguments(parser) -> None:
    """``--preset NAME`` or ``--config FILE`` (mutually exclusive)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--preset", help="built-in motor preset (see `stickslip presets`)")
    group.add_argument("--config", metavar="FILE", help="motor description in TOML")


def add_drive_arguments(parser) -> None:
    """``--signal``, ``--frequency``, ``--voltage``, ``--delay``, ``--direction``: changes to the
    motor's own drive (see :func:`stickslip.cli.simulate.motor_with_drive`)."""
    parser.add_argument("--signal", help="drive signal name (x2, sawtooth, qst3, ...)")
    parser.add_argument("--frequency", help="pattern repetition frequency, e.g. 2kHz")
    parser.add_argument("--voltage", help="peak-to-peak voltage ΔV, e.g. 150V")
    parser.add_argument("--delay", help="dead time after each pattern, e.g. 0.5ms")
    parser.add_argument("--direction", type=int, choices=(1, -1), help="motion direction")


def add_output_arguments(parser, json_flag: bool = True, plot: bool = True) -> None:
    if json_flag:
        parser.add_argument("--json", action="store_true", help="print one JSON object")
    if plot:
        parser.add_argument("--plot", metavar="FILE", help="write a figure (PNG, or HTML)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")


def writable_path(path, overwrite: bool) -> Path:
    """Return ``path`` as a Path; refuse an existing file unless ``overwrite`` (never lose user data)."""
    target = Path(path)
    if target.exists() and not overwrite:
        raise OutputExistsError(f"{target} exists; pass --overwrite to replace it")
    if not target.parent.exists():
        raise OutputExistsError(f"folder {target.parent} does not exist")
    return target


def to_jsonable(value):
    """Numpy scalars/arrays and nested containers to plain JSON types (NaN -> null)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return [to_jsonable(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def print_json(payload) -> None:
    print(json.dumps(to_jsonable(payload), indent=2))
