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

A gear's ``backlash`` [m at the output] (``backlash_stiffness`` [N/m], ``backlash_restitution``)
and ``[mechanism.output_guidance]`` (the payload's guidance); every kind's end stops:
``stroke`` (centred on the start position) or ``end_stops = [lower, upper]`` in the mechanism's
coordinate (m; rad for a rotary body), ``stop_stiffness`` [N/m; N·m/rad], ``stop_restitution``
(:mod:`stickslip.mechanisms.transmission`).
"""

from __future__ import annotations

from pathlib import Path

import dataclasses

from ..errors import ConfigError, unknown_name
from . import MECHANISM_KINDS, Gear, Guidance, RotaryBody, SliderMechanism
from .transmission import (DEFAULT_RESTITUTION, DEFAULT_STOP_STIFFNESS, checked_backlash,
                           stops_from, stroke_stops)


def _guidance(table, provenance: dict, section: str = "mechanism.guidance") -> Guidance:
    from ..config import _Reader

    if table is None:
        return Guidance()
    r = _Reader(table, section, provenance)
    guidance = Guidance(kind=r.text("kind", "none"),
                        coefficient=r.get("coefficient", "", default=0.0),
                        load=r.get("load", "N", default=0.0),
                        damping=r.get("damping", "N*s/m", default=0.0))
    r.finish()
    return guidance


def mechanism_from_table(table, provenance: dict, folder: Path):
    """The mechanism of a ``[mechanism]`` table (module docstring)."""
    from ..config import _Reader

    r = _Reader(table, "mechanism", provenance)
    mechanism = _mechanism(r, table, provenance, folder)
    stops = _end_stops(r, mechanism)
    r.finish(allowed_subtables=SUBTABLES[mechanism.kind])
    return dataclasses.replace(mechanism, end_stops=stops) if stops else mechanism


SUBTABLES = {"slider": ("guidance", "load"), "rotary": (), "gear": ("guidance", "output_guidance")}


def _end_stops(r, mechanism) -> tuple:
    """The ``stroke`` or ``end_stops`` keys as EndStop values in the mechanism's coordinate."""
    rotary = mechanism.kind == "rotary"
    unit, stiffness_unit = ("rad", "N*m") if rotary else ("m", "N/m")
    stroke = r.get("stroke", unit, required=False)
    bounds = r.raw("end_stops")
    stiffness = r.get("stop_stiffness", stiffness_unit, default=DEFAULT_STOP_STIFFNESS)
    restitution = r.get("stop_restitution", "", default=DEFAULT_RESTITUTION)
    if stroke is None and bounds is None:
        return ()
    if stroke is not None and bounds is not None:
        raise ConfigError("[mechanism] give stroke or end_stops, not both")
    if stroke is not None:
        if not stroke > 0:
            raise ConfigError(f"[mechanism] stroke must be > 0, got {stroke:g}")
        lower, upper = stroke_stops(stroke)
    else:
        from ..units import quantity

        if not isinstance(bounds, list) or len(bounds) != 2:
            raise ConfigError("[mechanism] end_stops must be [lower, upper] (a value or \"\" "
                              f"for none), got {bounds!r:.60}")
        lower, upper = (None if b in ("", None) else quantity(b, unit, "mechanism.end_stops")
                        for b in bounds)
    return stops_from(mechanism.stop_mass, lower, upper, stiffness, restitution)


def _mechanism(r, table, provenance: dict, folder: Path):
    from ..config import _load

    kind = r.text("kind", "slider")
    if kind not in MECHANISM_KINDS:
        raise unknown_name("mechanism kind", kind, MECHANISM_KINDS)
    if kind == "slider":
        mechanism = SliderMechanism(
            mass=r.get("mass", "kg"),
            guidance=_guidance(table.get("guidance"), provenance),
            load=_load(table.get("load", {}), provenance, folder))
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
        guidance=_guidance(table.get("guidance"), provenance),
        output_guidance=_guidance(table.get("output_guidance"), provenance,
                                  "mechanism.output_guidance"),
        backlash=checked_backlash(r.get("backlash", "m", default=0.0)),
        backlash_stiffness=r.get("backlash_stiffness", "N/m", default=DEFAULT_STOP_STIFFNESS),
        backlash_restitution=r.get("backlash_restitution", "", default=DEFAULT_RESTITUTION))
    return mechanism
