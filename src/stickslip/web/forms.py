"""The motor form of the workbench: a motor file as a list of fields, and back.

A field is one value of a motor file (``contact.normal_force = "5 N"``) shown as text with its
SI unit and its source. The edited fields are put back into the parsed file and read by the
config loader (:func:`stickslip.config.motor_from_dict`), so a value passes exactly the checks
a motor file passes (units, dimensions, the physical ranges of :mod:`stickslip.limits`); the
one-line error is then attributed to the field it names, for the page to show it beside it.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import tomllib

import numpy as np

from ..errors import ConfigError, StickslipError
from ..identify.paths import UNITS

# The motor file's top-level text keys shown as fields too (not physics: free text).
TEXT_KEYS = ("name",)
MAX_FIELD_CHARS = 400  # one value of a motor file; a longer one is a paste mistake
MAX_SIGNAL_SAMPLES = 1200  # points of the signal preview over two periods
SPECTRUM_HARMONICS = 20  # harmonics of the spectrum preview (Fig.6.11 shows the first 10-20)
EDITED_SOURCE = "edited in the workbench"
# Drive keys the signal registry reads (signals.make_signal), in the order shown.
DRIVE_KEYS = ("signal", "frequency", "amplitude", "dead_time", "direction")
DRIVE_UNITS = {"frequency": "Hz", "amplitude": "V", "dead_time": "s", "direction": ""}


def _is_section(value) -> bool:
    return isinstance(value, dict) and "value" not in value


def _unwrap(value):
    """(value, source) of a motor-file entry, plain or ``{value, source}``."""
    if isinstance(value, dict):
        return value.get("value"), str(value.get("source", ""))
    return value, ""


def value_text(value) -> str:
    """A motor-file value as the text of its field (lists comma-separated, booleans in TOML)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ", ".join(value_text(item) for item in value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def fields_of(data: dict) -> list[dict]:
    """The fields of a parsed motor file, section by section (``path``, ``section``, ``key``,
    ``value`` text, ``kind`` of the original value, SI ``unit`` where known, ``source``)."""
    fields = []
    for key in TEXT_KEYS:
        if key in data:
            fields.append(_field("", key, data[key]))

    def walk(table: dict, section: str) -> None:
        for key, value in table.items():
            if _is_section(value):
                walk(value, f"{section}.{key}")
            else:
                fields.append(_field(section, key, value))

    for section, table in data.items():
        if _is_section(table):
            walk(table, section)
    return fields


def _field(section: str, key: str, entry) -> dict:
    value, source = _unwrap(entry)
    unit = UNITS.get(section, {}).get(key)
    if section == "drive":
        unit = DRIVE_UNITS.get(key, unit)
    return {"path": f"{section}.{key}" if section else key, "section": section, "key": key,
            "value": value_text(value), "kind": _kind(value), "unit": unit, "source": source}


def _kind(value) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, (list, tuple)):
        return "list"
    if isinstance(value, (int, float)):
        return "number"
    return "text"


def parse_value(text, kind: str, path: str):
    """The motor-file value of a field's ``text``: numbers, booleans and lists as TOML reads
    them, anything else (``"5 N"``, ``"x2"``) as the string the config loader parses."""
    if not isinstance(text, str):
        raise ConfigError(f"{path}: expected text, got {type(text).__name__}")
    text = text.strip()
    if len(text) > MAX_FIELD_CHARS:
        raise ConfigError(f"{path}: {len(text)} characters, more than the {MAX_FIELD_CHARS} "
                          "a value may have")
    if any(ord(c) < 32 for c in text):
        raise ConfigError(f"{path}: control characters (a line break?) in the value")
    if not text:
        raise ConfigError(f"{path}: is empty; give a value")
    if kind == "list" and not text.startswith("["):
        text = f"[{text}]"
    if kind == "text" and path.endswith((".signal", ".law", ".type", ".name", ".kind",
                                         ".shape", ".pair", ".file", ".coupling")) \
            or path == "name":
        return text
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, KeyError):
        return text  # a quantity with a unit, read by the config loader


def apply_fields(data: dict, values: dict) -> dict:
    """A copy of the parsed motor file ``data`` with the field ``values`` (path -> text) put in;
    a changed value keeps its entry's form and gets the source :data:`EDITED_SOURCE`."""
    if not isinstance(values, dict):
        raise ConfigError("fields: expected an object of path -> value")
    known = {f["path"]: f for f in fields_of(data)}
    result = copy.deepcopy(data)
    for path, text in values.items():
        field = known.get(path)
        if field is None:
            raise ConfigError(f"{path}: not a field of this motor file")
        if text == field["value"]:
            continue
        value = parse_value(text, field["kind"], path)
        node = result
        for part in field["section"].split(".") if field["section"] else ():
            node = node[part]
        entry = node[field["key"]]
        node[field["key"]] = ({"value": value, "source": EDITED_SOURCE}
                              if isinstance(entry, dict) else value)
    return result


def with_drive(data: dict, drive: dict) -> dict:
    """``data`` with its ``[drive]`` table replaced by ``drive`` (key -> text, as the signal
    panel edits it: a new signal brings its own parameters)."""
    if not isinstance(drive, dict):
        raise ConfigError("drive: expected an object of key -> value")
    table = {}
    own = data.get("drive", {}) if isinstance(data.get("drive"), dict) else {}
    for key, text in drive.items():
        if not isinstance(key, str) or not re.fullmatch(r"[a-z_]{1,40}", key):
            raise ConfigError(f"drive: {key!r:.40} is not a drive key")
        if text is None or (isinstance(text, str) and not text.strip()):
            continue  # left empty: the signal's own default
        if key in own and text == value_text(_unwrap(own[key])[0]):
            table[key] = own[key]  # unchanged: kept with its source
            continue
        kind = "list" if key in ("coefficients", "phases") else (
            "text" if key == "signal" else "number")
        value = parse_value(text, kind, f"drive.{key}")
        table[key] = {"value": value, "source": EDITED_SOURCE} if isinstance(
            own.get(key), dict) else value
    return {**copy.deepcopy(data), "drive": table}


def motor_of(data: dict, origin: str = "workbench"):
    """The Motor of a parsed motor file, through the config loader; a modal structure's modes
    file is looked up beside the presets (a preset's own, e.g. US-SPA.modes.json)."""
    from ..config import _presets_folder, motor_from_dict

    return motor_from_dict(data, origin=origin, folder=_presets_folder())


def field_of(message: str, paths) -> str | None:
    """The field path a one-line error message names, else None (a form-wide error)."""
    paths = list(paths)
    by_length = sorted(paths, key=len, reverse=True)
    for path in by_length:  # "contact.normal_force: ...", "[contact] normal_force is required"
        section, _, key = path.rpartition(".")
        if message.startswith(f"{path}:") or (section and f"[{section}] {key}" in message):
            return path
    law = re.match(r"friction law '[^']+': (\w+)", message)
    if law and f"contact.friction.{law.group(1)}" in paths:
        return f"contact.friction.{law.group(1)}"
    drive = re.match(r"(?:drive |signal '[^']+': (?:parameter |unknown parameter )?'?)?(\w+)",
                     message)
    if message.startswith("unknown signal") and "drive.signal" in paths:
        return "drive.signal"
    if drive and f"drive.{drive.group(1)}" in paths:
        return f"drive.{drive.group(1)}"
    if "exceeds the actuator's voltage range" in message and "drive.amplitude" in paths:
        return "drive.amplitude"
    return None


def checked(data: dict, paths=None):
    """(motor, None) or (None, {"message", "field"}) for a parsed motor file."""
    try:
        return motor_of(data), None
    except StickslipError as error:
        message = str(error)
        names = paths if paths is not None else [f["path"] for f in fields_of(data)]
        return None, {"message": message, "field": field_of(message, names)}


def signal_parameters() -> dict:
    """Each registered signal's own parameters with their defaults (the signal panel's extra
    fields): ``{name: {parameter: default text or ""}}``."""
    from ..signals import SIGNALS, _parameter_names

    table = {}
    for name, cls in SIGNALS.items():
        defaults = {f.name: f.default for f in dataclasses.fields(cls)}
        table[name] = {key: ("" if defaults[key] in (dataclasses.MISSING, None)
                             else value_text(defaults[key]))
                       for key in _parameter_names(cls)}
    return table


def signal_preview(signal) -> dict:
    """Two periods of the drive voltage and its line spectrum (Eq.6.8-6.9: |c_n| of the first
    :data:`SPECTRUM_HARMONICS` harmonics), for the signal panel."""
    period = signal.period
    time = np.linspace(0.0, 2.0 * period, MAX_SIGNAL_SAMPLES)
    breaks = np.asarray(signal.breakpoints(), dtype=float)
    breaks = breaks[(breaks >= 0) & (breaks <= period)]
    time = np.unique(np.concatenate([time, breaks, breaks + period]))
    a0, a_n, b_n = signal.fourier(SPECTRUM_HARMONICS)
    harmonics = np.arange(1, SPECTRUM_HARMONICS + 1)
    return {"time": time.tolist(), "voltage": signal.voltage(time).tolist(),
            "harmonic_frequency": (harmonics / period).tolist(),
            "harmonic_amplitude": np.hypot(a_n, b_n).tolist(), "mean": float(a0),
            "period": period, "name": signal.name}
