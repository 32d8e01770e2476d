"""The targets file: what a motor should reproduce and which parameters may move (docs/identify.md).

TOML, units as strings (:func:`stickslip.units.quantity`), file names relative to the targets
file. ``[[target]]`` tables give a ``kind``, a ``value`` (or a ``csv`` for curves and speed
maps), an ``uncertainty`` (one sigma) or a ``weight`` (default 1 on the relative error), an
optional ``source`` and the drive conditions that apply. ``[[free]]`` tables name motor-file
paths with bounds. Every mistake is a one-line ConfigError/FileFormatError naming the target.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, FileFormatError, unknown_name
from ..signals import Signal, load_signal, signal_names
from ..tabular import header_cell, read_rows
from ..units import positive, quantity
from . import paths

# kind -> (SI unit of value, drive keys that apply)
DRIVE_KEYS = ("signal", "frequency", "voltage", "dead_time", "direction")
KINDS = {
    "speed": ("m/s", DRIVE_KEYS),
    "step": ("m", DRIVE_KEYS),
    "no_load_speed": ("m/s", DRIVE_KEYS),
    "blocked_force": ("N", DRIVE_KEYS),
    "resonance": ("Hz", ()),
    "antiresonance": ("Hz", ()),
    "resonance_admittance": ("Hz", ()),
    "free_oscillation": ("Hz", ()),
    "threshold_voltage": ("V", ("signal", "frequency", "dead_time", "direction")),
    "curve": ("m", DRIVE_KEYS),
    "speed_map": ("m/s", ("signal", "dead_time")),
}
CURVE_COLUMNS = {"time": "s", "oscillating_displacement": "m", "moving_displacement": "m"}
SPEED_MAP_COLUMNS = {"frequency": "Hz", "voltage": "V", "speed": "m/s", "direction": ""}
_COMMON_KEYS = {"kind", "value", "uncertainty", "weight", "source"}
_KIND_KEYS = {"resonance": {"mode"}, "curve": {"csv"}, "speed_map": {"csv"},
              "antiresonance": {"lossless"}, "resonance_admittance": {"lossless"}}
_TOP_KEYS = {"source", "motor", "target", "free", "description"}
_FREE_KEYS = {"path", "lower", "upper", "log", "start"}
LOG_SPAN = 10.0  # upper/lower above this: log scale by default


@dataclass(frozen=True)
class Target:
    """One measured quantity (SI). ``value`` is a float, or None for ``curve``/``speed_map``,
    whose measured columns are in ``table``."""

    kind: str
    value: float | None
    uncertainty: float | None = None  # one sigma, SI
    weight: float = 1.0  # on the relative error, when no uncertainty is given
    source: str = ""
    signal: str | Signal | None = None  # a signal name or a signal read from a file
    frequency: float | None = None
    voltage: float | None = None
    dead_time: float | None = None
    direction: int | None = None
    mode: int = 1
    lossless: bool = False  # admittance kinds: Eq.1.10 without Rm, not the extrema of |Y|
    table: dict = field(default_factory=dict, compare=False)
    label: str = ""

    @property
    def unit(self) -> str:
        """SI unit of the target's measured values."""
        return KINDS[self.kind][0]

    @property
    def measured(self) -> np.ndarray:
        """The measured values as a flat array (one for a scalar target)."""
        if self.kind == "curve":
            return np.concatenate([self.table[c] for c in self.curve_columns])
        if self.kind == "speed_map":
            return self.table["speed"]
        return np.array([self.value])

    @property
    def curve_columns(self) -> list[str]:
        """The displacement columns a curve target holds."""
        return [c for c in ("oscillating_displacement", "moving_displacement") if c in self.table]

    def scale(self) -> np.ndarray:
        """Divisor turning model − measured into the residual: sigma, or |measured|/weight
        (for arrays, the largest |measured| times sqrt(points), so a curve weighs as one
        target)."""
        measured = self.measured
        if self.uncertainty is not None:
            return np.full(measured.size, self.uncertainty)
        size = float(np.max(np.abs(measured))) if measured.size > 1 else abs(float(measured[0]))
        if measured.size > 1:
            size *= math.sqrt(measured.size)
        return np.full(measured.size, max(size, 1e-300) / self.weight)


@dataclass(frozen=True)
class FreeParameter:
    """A motor-file path to fit between ``lower`` and ``upper`` (SI); ``start`` None: the
    motor's present value."""

    path: str
    lower: float
    upper: float
    log: bool | None = None
    start: float | None = None

    def __post_init__(self):
        if not self.lower < self.upper:
            raise ConfigError(f"free {self.path}: lower ({self.lower:g}) must be below upper "
                              f"({self.upper:g})")
        if self.log is None:
            object.__setattr__(self, "log", bool(self.lower > 0 and self.upper / self.lower
                                                 > LOG_SPAN))
        if self.log and not self.lower > 0:
            raise ConfigError(f"free {self.path}: a log scale needs lower > 0, got "
                              f"{self.lower:g}")

    def check_start(self, value: float) -> float:
        """``value`` if it lies within the bounds, else a one-line ConfigError."""
        if not self.lower <= value <= self.upper:
            raise ConfigError(f"free {self.path}: start value {value:g} {paths.unit(self.path)}"
                              f" is outside the bounds [{self.lower:g}, {self.upper:g}]")
        return value

    def to_unit(self, value: float) -> float:
        """Scaled coordinate in [0, 1] (log10 between the bounds on a log scale)."""
        if self.log:
            return (math.log10(value) - math.log10(self.lower)) / (
                math.log10(self.upper) - math.log10(self.lower))
        return (value - self.lower) / (self.upper - self.lower)

    def from_unit(self, u: float) -> float:
        """The physical value at ``u`` in [0, 1] (log-scaled when ``log``)."""
        if self.log:
            low, high = math.log10(self.lower), math.log10(self.upper)
            return 10.0 ** (low + u * (high - low))
        return self.lower + u * (self.upper - self.lower)

    def derivative(self, value: float) -> float:
        """d value / d u at ``value``."""
        if self.log:
            return value * math.log(10.0) * (math.log10(self.upper) - math.log10(self.lower))
        return self.upper - self.lower


@dataclass(frozen=True)
class Targets:
    """The targets of an identification, its free parameters and the motor it names."""

    targets: tuple[Target, ...]
    free: tuple[FreeParameter, ...] = ()
    source: str = ""
    motor: str | None = None
    path: Path | None = None

    @property
    def name(self) -> str:
        """The targets file's name ("targets" when given in Python)."""
        return self.path.name if self.path is not None else "targets"


def load_targets(path) -> Targets:
    """Read and validate a targets file (see docs/identify.md)."""
    path = Path(path)
    if not path.is_file():
        raise FileFormatError(f"targets file {path} not found")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise FileFormatError(f"{path}: not valid TOML ({error})") from None
    except UnicodeDecodeError:
        raise FileFormatError(f"{path}: not a text file") from None
    return targets_from_dict(data, folder=path.parent, path=path)


def targets_from_dict(data: dict, folder=".", path: Path | None = None) -> Targets:
    """The :class:`Targets` of a targets file's content; paths relative to ``folder``."""
    where = str(path) if path is not None else "targets"
    extra = set(data) - _TOP_KEYS
    if extra:
        raise ConfigError(f"{where}: unknown key {sorted(extra)[0]!r}; known: "
                          f"{', '.join(sorted(_TOP_KEYS))}")
    source = str(data.get("source", ""))
    motor = data.get("motor")
    if motor is not None and not isinstance(motor, str):
        raise ConfigError(f"{where}: motor must be a preset name, got {motor!r}")
    tables = data.get("target", [])
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise ConfigError(f"{where}: targets are [[target]] tables")
    if not tables:
        raise ConfigError(f"{where}: no [[target]] given")
    targets = tuple(parse_target(t, i + 1, Path(folder), source) for i, t in enumerate(tables))
    free_tables = data.get("free", [])
    if not isinstance(free_tables, list) or not all(isinstance(t, dict) for t in free_tables):
        raise ConfigError(f"{where}: free parameters are [[free]] tables")
    free = tuple(parse_free(t, i + 1) for i, t in enumerate(free_tables))
    names = [f.path for f in free]
    duplicated = sorted({n for n in names if names.count(n) > 1})
    if duplicated:
        raise ConfigError(f"{where}: free parameter {duplicated[0]!r} is given twice")
    return Targets(targets, free, source, motor, path)


def parse_target(table: dict, number: int, folder: Path, default_source: str = "") -> Target:
    """One ``[[target]]`` table (``number`` counts from 1, for messages)."""
    kind = table.get("kind")
    if not isinstance(kind, str) or kind not in KINDS:
        raise unknown_name(f"target {number}: kind", str(kind), KINDS)
    name = f"target {number} ({kind})"
    unit, drive_keys = KINDS[kind]
    allowed = _COMMON_KEYS | set(drive_keys) | _KIND_KEYS.get(kind, set())
    extra = set(table) - allowed
    if extra:
        raise ConfigError(f"{name}: key {sorted(extra)[0]!r} does not apply; known: "
                          f"{', '.join(sorted(allowed))}")
    table_kind = kind in ("curve", "speed_map")
    if table_kind:
        if "value" in table:
            raise ConfigError(f"{name}: the measured values come from csv = ..., not value")
        if "csv" not in table:
            raise ConfigError(f"{name}: csv = \"FILE.csv\" is required")
        value = None
        columns = (_read_curve if kind == "curve" else _read_speed_map)(folder / str(table["csv"]),
                                                                         name)
    else:
        if "value" not in table:
            raise ConfigError(f"{name}: value is required")
        value = quantity(table["value"], unit or "dimensionless", f"{name} value")
        columns = {}
    uncertainty = weight = None
    if "uncertainty" in table and "weight" in table:
        raise ConfigError(f"{name}: give uncertainty or weight, not both")
    if "uncertainty" in table:
        uncertainty = positive(quantity(table["uncertainty"], unit, f"{name} uncertainty"),
                               f"{name} uncertainty")
    if "weight" in table:
        weight = positive(quantity(table["weight"], "dimensionless", f"{name} weight"),
                          f"{name} weight")
    if uncertainty is None and not table_kind and value == 0:
        raise ConfigError(f"{name}: a zero value needs an uncertainty (its relative error is "
                          f"undefined)")
    mode = table.get("mode", 1)
    if isinstance(mode, bool) or not isinstance(mode, int) or mode < 1:
        raise ConfigError(f"{name}: mode must be an integer >= 1, got {mode!r}")
    lossless = table.get("lossless", False)
    if not isinstance(lossless, bool):
        raise ConfigError(f"{name}: lossless must be true or false, got {lossless!r}")
    direction = table.get("direction")
    if direction is not None and (isinstance(direction, bool) or direction not in (1, -1)):
        raise ConfigError(f"{name}: direction must be +1 or -1, got {direction!r}")
    return Target(
        kind=kind, value=value, uncertainty=uncertainty,
        weight=1.0 if weight is None else weight,
        source=str(table.get("source", default_source)),
        signal=_signal(table.get("signal"), folder, name),
        frequency=_optional(table, "frequency", "Hz", name, positive_value=True),
        voltage=_optional(table, "voltage", "V", name, positive_value=True),
        dead_time=_optional(table, "dead_time", "s", name),
        direction=direction, mode=mode, lossless=lossless, table=columns, label=_label(kind, table, number),
    )


def _optional(table, key, unit, name, positive_value=False):
    if key not in table:
        return None
    value = quantity(table[key], unit, f"{name} {key}")
    if positive_value:
        return positive(value, f"{name} {key}")
    if value < 0:
        raise ConfigError(f"{name} {key}: must be >= 0, got {value:g}")
    return value


def _signal(value, folder: Path, name: str):
    if value is None:
        return None
    if not isinstance(value, str):
        raise ConfigError(f"{name}: signal must be a signal name or a signal file, got {value!r}")
    if value in signal_names():
        return value
    if value.lower().endswith((".toml", ".json")):
        return load_signal(folder / value)
    raise unknown_name(f"{name}: signal", value, signal_names())


def _label(kind: str, table: dict, number: int) -> str:
    conditions = [str(table[k]) for k in ("signal", "frequency", "voltage") if k in table]
    if "direction" in table and table["direction"] == -1:
        conditions.append("backward")
    if kind == "resonance":
        conditions.append(f"mode {table.get('mode', 1)}")
    if "csv" in table:
        conditions.append(str(table["csv"]))
    return f"{number}. {kind}" + (f" ({', '.join(conditions)})" if conditions else "")


def _read_columns(path: Path, name: str, known: dict, expected: str) -> dict:
    source, rows = read_rows(path, expected)
    header = [header_cell(cell) for cell in rows[0][1]]
    if any(h is None for h in header):
        raise FileFormatError(f"{source}: the first line must name the columns ({expected})")
    columns, scales = [], []
    for column, given_unit in header:
        if column not in known:
            raise FileFormatError(f"{source}: unknown column {column!r}; known: "
                                  f"{', '.join(known)}")
        columns.append(column)
        scales.append(quantity(f"1 {given_unit}", known[column] or "dimensionless",
                               f"{source} column {column}") if given_unit else 1.0)
    values = []
    for number, cells in rows[1:]:
        if len(cells) != len(columns):
            raise FileFormatError(f"{source} line {number}: {len(cells)} cells, expected "
                                  f"{len(columns)}")
        try:
            row = [float(cell) for cell in cells]
        except ValueError:
            raise FileFormatError(f"{source} line {number}: not a number in {cells}") from None
        if not all(math.isfinite(v) for v in row):
            raise FileFormatError(f"{source} line {number}: NaN or infinite value")
        values.append(row)
    if len(values) < 2:
        raise FileFormatError(f"{source}: fewer than two data lines")
    array = np.array(values) * np.array(scales)
    return {column: array[:, i] for i, column in enumerate(columns)}


def _read_curve(path: Path, name: str) -> dict:
    columns = _read_columns(path, name, CURVE_COLUMNS,
                            "time and oscillating_displacement and/or moving_displacement")
    if "time" not in columns or len(columns) < 2:
        raise FileFormatError(f"{path}: a curve needs a time column and oscillating_displacement "
                              f"and/or moving_displacement")
    time = columns["time"]
    bad = np.nonzero(np.diff(time) <= 0)[0]
    if bad.size:
        raise FileFormatError(f"{path}: time is not increasing at data line {bad[0] + 2} "
                              f"({time[bad[0]]:g} s then {time[bad[0] + 1]:g} s)")
    if time[0] < 0:
        raise FileFormatError(f"{path}: time starts at {time[0]:g} s; it counts from the start "
                              f"of the drive (>= 0)")
    return columns


def _read_speed_map(path: Path, name: str) -> dict:
    columns = _read_columns(path, name, SPEED_MAP_COLUMNS,
                            "frequency, voltage, speed and optionally direction")
    missing = [c for c in ("frequency", "voltage", "speed") if c not in columns]
    if missing:
        raise FileFormatError(f"{path}: column {missing[0]!r} is missing")
    if np.any(columns["frequency"] <= 0) or np.any(columns["voltage"] <= 0):
        raise FileFormatError(f"{path}: frequencies and voltages must be > 0")
    if "direction" in columns and not np.all(np.isin(columns["direction"], (1.0, -1.0))):
        raise FileFormatError(f"{path}: direction must be +1 or -1 on every line")
    return columns


def parse_free(table: dict, number: int) -> FreeParameter:
    """A :class:`FreeParameter` from the ``number``-th ``[[free]]`` table."""
    extra = set(table) - _FREE_KEYS
    if extra:
        raise ConfigError(f"free {number}: unknown key {sorted(extra)[0]!r}; known: "
                          f"{', '.join(sorted(_FREE_KEYS))}")
    path = table.get("path")
    if not isinstance(path, str):
        raise ConfigError(f"free {number}: path = \"SECTION.KEY\" is required")
    for key in ("lower", "upper"):
        if key not in table:
            raise ConfigError(f"free {path}: {key} is required")
    si = paths.unit(path) or "dimensionless"
    log = table.get("log")
    if log is not None and not isinstance(log, bool):
        raise ConfigError(f"free {path}: log must be true or false, got {log!r}")
    start = table.get("start")
    return FreeParameter(path, quantity(table["lower"], si, f"free {path} lower"),
                         quantity(table["upper"], si, f"free {path} upper"), log,
                         None if start is None else quantity(start, si, f"free {path} start"))
