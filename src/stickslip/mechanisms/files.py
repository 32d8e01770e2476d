"""The ``[mechanism]`` table of a motor file (values as everywhere: SI, a unit string, or
``{ value, source }``).

* ``kind = "slider"``: ``mass``; ``[mechanism.guidance]``; ``[mechanism.load]`` as ``[slider.load]``;
* ``kind = "rotary"``: ``inertia`` [kg·m²], ``radius`` [m], ``payload_inertia``,
  ``bearing_torque`` [N·m] (Coulomb), ``bearing_damping`` [N·m·s/rad], ``load_torque`` [N·m],
  ``bearing`` ("rolling", "air", "dry", "none");
* ``kind = "gear"``: ``ratio`` (contact displacement per output displacement), ``efficiency``,
  ``input_mass``, ``payload_mass`` [kg], ``output_force`` [N], ``vertical`` (true: the payload's
  weight loads the output); ``[mechanism.guidance]`` of the carriage.

``[mechanism.guidance]``: ``kind``, ``coefficient`` (dry friction), ``load`` [N] it carries,
``damping`` [N·s/m].
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError, unknown_name
from . import MECHANISM_KINDS, Gear, Guidance, RotaryBody, SliderMechanism


def _guidance(table, provenance: dict) -> Guidance:
    from ..config import _Reader

    if table is None:
        return Guidance()
    r = _Reader(table, "mechanism.guidance", provenance)
    guidance = Guidance(kind=r.text("kind", "none"),
                        coefficient=r.get("coefficient", "", default=0.0),
                        load=r.get("load", "N", default=0.0),
                        damping=r.get("damping", "N*s/m", default=0.0))
    r.finish()
    return guidance


def mechanism_from_table(table, provenance: dict, folder: Path):
    """The mechanism of a ``[mechanism]`` table (module docstring)."""
    from ..config import _Reader, _load

    r = _Reader(table, "mechanism", provenance)
    kind = r.text("kind", "slider")
    if kind not in MECHANISM_KINDS:
        raise unknown_name("mechanism kind", kind, MECHANISM_KINDS)
    if kind == "slider":
        mechanism = SliderMechanism(
            mass=r.get("mass", "kg"),
            guidance=_guidance(table.get("guidance"), provenance),
            load=_load(table.get("load", {}), provenance, folder))
        r.finish(allowed_subtables=("guidance", "load"))
        return mechanism
    if kind == "rotary":
        if r.raw("inertia") is None:
            raise ConfigError("[mechanism] a rotary body needs its inertia (kg*m^2)")
        mechanism = RotaryBody(
            inertia=r.get("inertia", "kg*m**2"),
            radius=r.get("radius", "m"),
            payload_inertia=r.get("payload_inertia", "kg*m**2", default=0.0),
            bearing_torque=r.get("bearing_torque", "N*m", default=0.0),
            bearing_damping=r.get("bearing_damping", "N*m*s", default=0.0),
            load_torque=r.get("load_torque", "N*m", default=0.0),
            bearing=r.text("bearing", "rolling"))
        r.finish()
        return mechanism
    vertical = r.raw("vertical", False)
    if not isinstance(vertical, bool):
        raise ConfigError(f"[mechanism] vertical must be true or false, got {vertical!r:.40}")
    mechanism = Gear(
        ratio=r.get("ratio", ""),
        efficiency=r.get("efficiency", "", default=1.0),
        input_mass=r.get("input_mass", "kg", default=0.0),
        payload_mass=r.get("payload_mass", "kg", default=0.0),
        output_force=r.get("output_force", "N", default=0.0),
        vertical=vertical,
        guidance=_guidance(table.get("guidance"), provenance))
    r.finish(allowed_subtables=("guidance",))
    return mechanism
