"""Checks of `stickslip design` on a motor driving a mechanism (issue 13) on the shipped
``rotary-stage`` specification (Fig.7.5's rotary M-SPA): the designed motors carry the
MSPA-rotary preset's stage (its equivalent mass J/r² at the contact), and a small search finds
a design whose angular speed, in the stage's coordinate, meets Fig.7.5's."""

from __future__ import annotations

import functools
from importlib import resources

from . import check

TOLERANCE = 0.20  # the issue's ±20 % on the M-SPA numbers
RADIUS = 0.040  # [m] contact radius of the stage (MSPA-rotary, assumption)


def _spec():
    from ..design.spec import load_spec

    return load_spec(resources.files("stickslip") / "data" / "specs" / "rotary-stage.toml")


def _preset_slider():
    from ..config import load_preset

    return load_preset("MSPA-rotary").slider


@check("design-rotary-stage-equivalent-mass", quantity="rotary-stage spec: the designed "
       "motor's mass at the contact, (J + J_p)/r² of its [mechanism]",
       source="MSPA-rotary preset (thesis §7.3.1, Fig.7.5): the same stage",
       reference=_preset_slider().mass, unit="kg", rel_tol=1e-12)
def _():
    from ..design import catalogue as cat
    from ..design.search import design_motor

    spec = _spec()
    actuator = cat.select(cat.load_catalogue(None), spec.actuators, spec.ceramic)["APA60S"]
    case = {"actuator": "APA60S", "oscillating_mass": 20.3e-3, "moving_mass": 0.0,
            "normal_force": 5.0, "signal": "x2", "frequency": 800.0, "dead_fraction": 3.0}
    return design_motor(spec, actuator, case).slider.mass


@functools.cache
def _best_angular_speed() -> float:
    from ..design import catalogue as cat
    from ..design.search import search

    spec = _spec()
    result = search(spec, cat.select(cat.load_catalogue(None), spec.actuators, spec.ceramic),
                    budget=16, population=8, workers=1, progress=False)
    best = result.best(1)[0]
    scale = spec.coordinate().scale
    return max(abs(best.result["forward_speed"]), abs(best.result["backward_speed"])) * scale


@check("design-rotary-stage-best-angular-speed", quantity="rotary-stage spec: angular speed "
       "of the best design of a 16-candidate search (the faster direction)",
       source="thesis §7.3.1, Fig.7.5: 1.8 mm/s both ways at the 40 mm contact radius",
       reference=1.8e-3 / RADIUS, unit="mrad/s", rel_tol=TOLERANCE, quick=False)
def _():
    return _best_angular_speed()
