"""Motor parameters named by their motor-file path: read, unit, and a validated setter.

``actuator.free_stroke``, ``structure.ground_stiffness``, ``contact.friction.sigma0``,
``slider.load.force``, ``amplifier.current_limit``, ``drive.frequency``, ... are the keys of the
motor file (:mod:`stickslip.config`) and the fields of the frozen dataclasses of ``motor.py``,
``piezo.py``, ``structure/``, ``friction/`` and ``signals.py``. :func:`with_values` rebuilds the
motor along each path with ``dataclasses.replace`` (a friction law through ``FrictionLaw.create``),
so every value passes the same validation as a motor file.

Damping may be named by a quality factor where the motor file's damping is one oscillator's:

* ``actuator.quality_factor``: ``actuator.damping = sqrt(k·(m_OM + m_MM))/Q``, the actuator mode
  with the moving mass stuck (the convention of the presets' damping, §5.2: Q = 5-15);
* ``structure.ground_quality_factor``: ``structure.ground_damping = sqrt(K_ground·M_casing)/Q``.

They are applied after the other values of a set, so a fitted stiffness and its Q agree.
"""

from __future__ import annotations

import dataclasses
import math

from ..errors import ConfigError
from ..friction import PARAMETER_UNITS, FrictionLaw
from ..motor import Motor
from ..structure.lumped import LumpedStructure

# SI unit of each numeric motor-file key (the units config/__init__.py reads them in).
UNITS = {
    "actuator": {"free_stroke": "m", "stiffness": "N/m", "capacitance": "F", "max_voltage": "V",
                 "min_voltage": "V", "damping": "N*s/m", "quality_factor": "",
                 "contraction_force_ratio": ""},
    "structure": {"oscillating_mass": "kg", "casing_mass": "kg", "ground_stiffness": "N/m",
                  "ground_damping": "N*s/m", "ground_quality_factor": ""},
    "contact": {"normal_force": "N"},
    "contact.friction": dict(PARAMETER_UNITS),
    "contact.separation": {"normal_stiffness": "N/m", "preload_stiffness": "N/m",
                           "coupling": "", "normal_damping": "N*s/m", "normal_mass": "kg"},
    "slider": {"mass": "kg", "guidance_damping": "N*s/m", "guidance_friction": "N"},
    "slider.load": {"force": "N", "angle": "rad", "stiffness": "N/m", "position": "m"},
    "amplifier": {"current_limit": "A"},
    "drive": {"frequency": "Hz", "amplitude": "V", "dead_time": "s",
              "slow_phase_fraction": "", "first_mode_weight": "", "second_mode_weight": "",
              "harmonic_phase": "rad"},
    "contact.thrust_offset": {"offset": "m", "arm": "m", "bending_stiffness": "N*m"},
    # The driven mechanism (stickslip.mechanisms): slider, rotary body or gear.
    "mechanism": {"mass": "kg", "inertia": "kg*m**2", "radius": "m", "payload_inertia": "kg*m**2",
                  "bearing_torque": "N*m", "bearing_damping": "N*m*s", "load_torque": "N*m",
                  "ratio": "", "efficiency": "", "input_mass": "kg", "payload_mass": "kg",
                  "output_force": "N", "backlash": "m", "backlash_stiffness": "N/m",
                  "backlash_restitution": ""},
    "mechanism.guidance": {"coefficient": "", "load": "N", "damping": "N*s/m"},
    "mechanism.output_guidance": {"coefficient": "", "load": "N", "damping": "N*s/m"},
}
# Virtual keys: a quality factor standing for the damping key beside it.
QUALITY_FACTORS = {"actuator.quality_factor": "actuator.damping",
                   "structure.ground_quality_factor": "structure.ground_damping"}


def _split(path: str) -> tuple[str, str]:
    if not isinstance(path, str) or "." not in path:
        raise ConfigError(f"free parameter path {path!r}: expected SECTION.KEY, e.g. "
                          f"actuator.free_stroke; sections: {', '.join(_sections())}")
    section, key = path.rsplit(".", 1)
    return section, key


def _without_kind(path: str) -> tuple[str, str | None]:
    """(``path`` without a mechanism kind in it, that kind or None): ``mechanism.gear.ratio``
    is ``mechanism.ratio`` of a gear."""
    from ..mechanisms import MECHANISM_KINDS

    parts = path.split(".") if isinstance(path, str) else []
    if len(parts) > 2 and parts[0] == "mechanism" and parts[1] in MECHANISM_KINDS:
        return ".".join(parts[:1] + parts[2:]), parts[1]
    return path, None


def _mechanism_path(motor: Motor, path: str) -> str:
    """``path`` with a mechanism kind named in it (``mechanism.gear.ratio``) as the motor file
    writes it (``mechanism.ratio``); a kind this motor's mechanism is not, or a ``slider.*``
    path on a motor whose slider is its mechanism's equivalent, is a one-line ConfigError."""
    if not isinstance(path, str):
        return path
    mechanism = getattr(motor, "mechanism", None)
    plain, kind = _without_kind(path)
    if kind is not None:
        if mechanism is None or mechanism.kind != kind:
            have = "no mechanism" if mechanism is None else f"a {mechanism.kind} mechanism"
            raise ConfigError(f"free parameter path {path!r}: this motor has {have}")
        return plain
    if path.split(".")[0] == "slider" and mechanism is not None:
        raise ConfigError(f"free parameter path {path!r}: this motor's slider is the equivalent "
                          f"of its {mechanism.kind} mechanism; name mechanism.* instead")
    return path


def _sections() -> list[str]:
    return sorted(UNITS)


def _node(motor: Motor, section: str):
    """The dataclass (or friction law) at ``section`` of ``motor``."""
    node = motor
    walked = []
    for part in section.split("."):
        known = _known_fields(node)
        if part not in known:
            where = ".".join(walked) or "the motor"
            raise ConfigError(f"free parameter path {section!r}: {where} has no {part!r}; "
                              f"known: {', '.join(known)}")
        node = getattr(node, part)
        walked.append(part)
        if node is None:
            raise ConfigError(f"free parameter path {section!r}: {'.'.join(walked)} is not set "
                              f"in this motor")
    return node


def _known_fields(node) -> list[str]:
    if isinstance(node, FrictionLaw):
        return sorted(node.parameters)
    names = [f.name for f in dataclasses.fields(node) if f.init and f.name != "provenance"]
    return sorted(names)


def _numeric_keys(motor: Motor, section: str) -> list[str]:
    node = _node(motor, section)
    if isinstance(node, FrictionLaw):
        return sorted(node.parameters)
    keys = [f for f in _known_fields(node)
            if isinstance(getattr(node, f), float)]  # int fields (direction) are not continuous
    keys += [k.rsplit(".", 1)[1] for k in QUALITY_FACTORS if k.startswith(section + ".")
             and k.count(".") == section.count(".") + 1]
    return sorted(set(keys))


def validate_path(motor: Motor, path: str) -> str:
    """``path`` if it names a numeric parameter of ``motor``, else a one-line ConfigError listing
    the known keys at that level (``mechanism.gear.ratio`` is ``mechanism.ratio`` of a gear)."""
    path = _mechanism_path(motor, path)
    section, key = _split(path)
    known = _numeric_keys(motor, section)
    if key not in known:
        raise ConfigError(f"free parameter path {path!r}: unknown key {key!r} of {section}; "
                          f"known: {', '.join(known)}")
    if path in QUALITY_FACTORS and not isinstance(motor.structure, LumpedStructure):
        raise ConfigError(f"free parameter path {path!r}: a quality factor needs a lumped "
                          f"structure (a modal structure's modes carry their own Q)")
    if path == "structure.ground_quality_factor" and motor.structure.rigid_casing:
        raise ConfigError(f"free parameter path {path!r}: the casing is rigid (no ground "
                          f"spring to damp)")
    return path


def unit(path: str) -> str:
    """SI unit of the parameter at ``path`` ("" for a dimensionless one); a path that names no
    key of the motor file is a one-line ConfigError (before any motor is at hand, e.g. when a
    targets file's bounds are read in this unit)."""
    section, key = _split(_without_kind(path)[0])
    if section not in UNITS:
        raise ConfigError(f"free parameter path {path!r}: unknown section {section!r}; "
                          f"sections: {', '.join(_sections())}")
    if key not in UNITS[section]:
        raise ConfigError(f"free parameter path {path!r}: unknown key {key!r} of {section}; "
                          f"known: {', '.join(sorted(UNITS[section]))}")
    return UNITS[section][key]


def _oscillator_mass_stiffness(motor: Motor, path: str) -> tuple[float, float]:
    structure = motor.structure
    if path == "actuator.quality_factor":
        return structure.oscillating_mass + motor.slider.mass, motor.actuator.stiffness
    return structure.casing_mass, structure.ground_stiffness


def get_value(motor: Motor, path: str) -> float:
    """Present value of the parameter at ``path`` (SI)."""
    path = validate_path(motor, path)
    if path in QUALITY_FACTORS:
        damping = get_value(motor, QUALITY_FACTORS[path])
        mass, stiffness = _oscillator_mass_stiffness(motor, path)
        return math.sqrt(stiffness * mass) / damping if damping > 0 else math.inf
    section, key = _split(path)
    node = _node(motor, section)
    return float(node.parameters[key] if isinstance(node, FrictionLaw) else getattr(node, key))


def damping_for_quality(motor: Motor, path: str, quality: float) -> float:
    """Damping [N s/m] a quality factor ``path`` stands for: sqrt(k·m)/Q."""
    if not quality > 0:
        raise ConfigError(f"{path}: must be > 0, got {quality:g}")
    mass, stiffness = _oscillator_mass_stiffness(motor, path)
    return math.sqrt(stiffness * mass) / quality


def _replaced(node, changes: dict):
    if isinstance(node, FrictionLaw):
        return FrictionLaw.create(node.name, **{**node.parameters, **changes})
    return dataclasses.replace(node, **changes)


def _set_section(motor: Motor, section: str, changes: dict) -> Motor:
    """``motor`` with the keys of ``changes`` of one section set together (so a pair checked
    against each other, as the static and dynamic friction coefficients, changes at once)."""
    parts = section.split(".")
    chain = [motor]
    for part in parts:
        chain.append(getattr(chain[-1], part))
    node = _replaced(chain[-1], changes)
    for parent, part in zip(reversed(chain[:-1]), reversed(parts)):
        node = dataclasses.replace(parent, **{part: node})
    return node


def with_values(motor: Motor, values: dict[str, float]) -> Motor:
    """A copy of ``motor`` with each path of ``values`` set (SI); invalid values raise the same
    one-line ConfigError as a motor file would. A mechanism's equivalent slider follows its
    mechanism (``Motor.slider`` = ``mechanism.driven_slider()``)."""
    values = {validate_path(motor, path): value for path, value in values.items()}
    sections: dict[str, dict] = {}
    for path, value in values.items():
        if path not in QUALITY_FACTORS:
            section, key = _split(path)
            sections.setdefault(section, {})[key] = float(value)
    for section, changes in sections.items():
        motor = _set_section(motor, section, changes)
    if any(section.split(".")[0] == "mechanism" for section in sections):
        motor = motor.replace(slider=motor.mechanism.driven_slider())
    for path, quality in values.items():
        if path in QUALITY_FACTORS:
            section, key = _split(QUALITY_FACTORS[path])
            motor = _set_section(motor, section, {key: damping_for_quality(motor, path, quality)})
    return motor


def motor_file_key(path: str) -> tuple[str, str]:
    """(motor-file section, key) where the value of ``path`` is written; a quality factor is
    written as the damping it stands for, ``mechanism.gear.ratio`` as ``[mechanism] ratio``."""
    path = _without_kind(path)[0]
    return _split(QUALITY_FACTORS.get(path, path))
