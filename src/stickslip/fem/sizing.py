"""Sizing a shell by FEM so that its two actuation modes sit at f and ratio·f (§6.2.4, Fig.6.17).

The ultrasonic SPA drives a two-harmonic QST (Eq.6.11) through two structural modes at once, so
the second actuation mode must sit at twice the first. The thesis sizes the shaft's thickness
(Fig.6.17 a) and length (Fig.6.17 b) by FEM and ends at 21.9 and 42.2 kHz (Table 6.3): 3.7 % below
the ideal 2 × 21.9 = 43.8 kHz.

* :func:`actuation_modes`: the modes of a frequency analysis that move the structure along the
  actuation axis (effective mass fraction above a threshold, §5.1.2.1), lowest first;
* :func:`actuation_frequencies`: f1, f2 of a geometry (asks the solver for more modes until two
  actuation modes are found: the thin shaft's bending modes come first);
* :func:`size_shell`: the value of one geometry parameter (``shaft_thickness`` or
  ``shaft_length``) giving f2/f1 = ``ratio``, by Brent's method on the FEM, with f1 checked
  against a lower bound (20 kHz: above the audible range, §6.1.1);
* :func:`refinement_study`: f1, f2 over mesh refinements and their relative changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..errors import ConfigError
from ..structure.modal import ModalModel
from .geometries import Geometry, load_geometry
from .modeset import AXES, ModeSet
from .solver import frequency_analysis

ACTUATION_THRESHOLD = 0.01  # effective-mass fraction along the actuation axis of an actuation mode
AUDIBLE_LIMIT = 20e3  # [Hz] §6.1.1: above 20 kHz sound is no longer heard
FIRST_MODES = 12  # modes asked of the solver first; doubled until two actuation modes appear
MAX_MODES = 96


def actuation_modes(modes: ModeSet, direction: str = "x",
                    threshold: float = ACTUATION_THRESHOLD) -> np.ndarray:
    """Indices of the modes whose effective mass along ``direction`` exceeds ``threshold`` of the
    unconstrained mass (the CEMPF measure of §5.1.2.1), by increasing frequency."""
    axis = AXES[direction]
    total = float(modes.total_mass[axis]) if modes.total_mass is not None else float(
        modes.effective_mass[:, axis].sum())
    fraction = modes.effective_mass[:, axis] / total
    return np.nonzero(fraction > threshold)[0]


def actuation_analysis(geometry: Geometry, count: int = 2) -> tuple[ModeSet, np.ndarray]:
    """The frequency analysis of ``geometry`` with at least ``count`` actuation modes, and their
    indices; ConfigError when even MAX_MODES modes hold fewer."""
    n_modes = FIRST_MODES
    while True:
        modes = frequency_analysis(geometry.deck, n_modes)
        found = actuation_modes(modes, geometry.direction)
        if found.size >= count:
            return modes, found[:count]
        if n_modes >= MAX_MODES:
            raise ConfigError(f"{geometry.name}: fewer than {count} actuation modes along "
                              f"{geometry.direction} among the lowest {n_modes} modes")
        n_modes = min(2 * n_modes, MAX_MODES)


def actuation_frequencies(geometry: Geometry) -> tuple[float, float]:
    """(f1, f2) [Hz]: the first two actuation modes of ``geometry`` (embedded FEM)."""
    modes, found = actuation_analysis(geometry)
    return float(modes.frequencies[found[0]]), float(modes.frequencies[found[1]])


def actuation_model(geometry: Geometry, quality_factors=(50.0, 50.0)) -> ModalModel:
    """The first two actuation modes of ``geometry`` as a :class:`ModalModel` with its ports
    (d1, d2, D) and the given Q per mode: the hybrid model's structure (§5.1.2, §6.2.4)."""
    modes, found = actuation_analysis(geometry, len(quality_factors))
    full = modes.to_modal_model(geometry.direction, actuator_points=geometry.actuator_points,
                                contact_point=geometry.contact_point,
                                actuator_axis=geometry.actuator_axis)
    kept = tuple(full.modes[int(i)] for i in found)
    model = ModalModel(modes=kept, direction=full.direction, actuator_axis=full.actuator_axis,
                       total_mass=full.total_mass, reference_point=full.reference_point,
                       ports=full.ports, source=f"embedded FEM of geometry {geometry.name}")
    return model.with_quality_factors({m.number: q for m, q in zip(kept, quality_factors)})


def ratio_error(first: float, second: float, ratio: float = 2.0) -> float:
    """(ratio·f1 − f2) / (ratio·f1): how far f2 sits below the ideal harmonic (Table 6.3:
    (43.8 − 42.2)/43.8 = 3.7 %)."""
    ideal = ratio * first
    return (ideal - second) / ideal


@dataclass(frozen=True)
class Sizing:
    """The result of :func:`size_shell`."""

    geometry: str
    parameter: str
    value: float  # [m] the sized parameter
    first: float  # [Hz] f1
    second: float  # [Hz] f2
    ratio: float  # the requested f2/f1
    min_first: float  # [Hz] the lower bound on f1
    evaluations: list = field(default_factory=list)  # (value, f1, f2) of every FEM run

    @property
    def achieved_ratio(self) -> float:
        """f2/f1 at the sized value."""
        return self.second / self.first

    @property
    def ratio_error(self) -> float:
        """(ratio·f1 − f2)/(ratio·f1) at the sized value (see :func:`ratio_error`)."""
        return ratio_error(self.first, self.second, self.ratio)

    @property
    def first_above_target(self) -> bool:
        """Whether f1 >= min_first."""
        return self.first >= self.min_first

    def to_dict(self) -> dict:
        """Plain values (SI) for reports."""
        return {"geometry": self.geometry, "parameter": self.parameter, "value": self.value,
                "f1": self.first, "f2": self.second, "ratio": self.achieved_ratio,
                "requested_ratio": self.ratio, "ratio_error": self.ratio_error,
                "min_f1": self.min_first, "f1_above_target": self.first_above_target,
                "evaluations": [list(e) for e in self.evaluations]}


SIZED_PARAMETERS = ("shaft_thickness", "shaft_length")


def size_shell(geometry: str = "us-spa", parameter: str = "shaft_thickness", ratio: float = 2.0,
               min_first: float = AUDIBLE_LIMIT, bounds: tuple[float, float] | None = None,
               overrides: dict | None = None, tolerance: float = 1e-3) -> Sizing:
    """The ``parameter`` [m] of ``geometry`` giving f2/f1 = ``ratio`` (Fig.6.17).

    ``bounds`` [m] bracket the search (default: 0.5 and 2 times the geometry's value; the ratio
    must change sign across them). The root is found to ``tolerance`` relative on f2/f1 (default
    0.1 %). ``overrides`` replace other parameters or mesh settings (``refinement``, ``pinned_pin``).
    A first mode below ``min_first`` is reported (``first_above_target``), not hidden: the other
    dimension then has to change, as Fig.6.17 sizes both.
    """
    if parameter not in SIZED_PARAMETERS:
        raise ConfigError(f"parameter: expected one of {', '.join(SIZED_PARAMETERS)}, got "
                          f"{parameter!r}")
    if not (math.isfinite(ratio) and 1.0 < ratio <= 10.0):
        raise ConfigError(f"ratio: expected f2/f1 in (1, 10], got {ratio!r}")
    if not (math.isfinite(tolerance) and 0 < tolerance < 0.1):
        raise ConfigError(f"tolerance: expected a relative tolerance in (0, 0.1), got {tolerance!r}")
    overrides = dict(overrides or {})
    nominal = load_geometry(geometry, overrides)
    if bounds is None:
        value = _parameter_value(geometry, parameter, overrides)
        bounds = (0.5 * value, 2.0 * value)
    low, high = (float(b) for b in bounds)
    if not (0 < low < high and math.isfinite(high)):
        raise ConfigError(f"bounds: expected 0 < low < high [m], got {bounds!r}")
    evaluations = []

    def mismatch(value):
        for known, f1, f2 in evaluations:  # Brent re-evaluates the bracket's ends
            if known == float(value):
                return f2 / f1 - ratio
        f1, f2 = actuation_frequencies(load_geometry(geometry, {**overrides, parameter: value}))
        evaluations.append((float(value), f1, f2))
        return f2 / f1 - ratio

    at_low, at_high = mismatch(low), mismatch(high)
    if at_low * at_high > 0:
        raise ConfigError(
            f"{nominal.name}: f2/f1 stays {'above' if at_low > 0 else 'below'} {ratio:g} for "
            f"{parameter} in [{low:g}, {high:g}] m (f2/f1 = {at_low + ratio:.4g} and "
            f"{at_high + ratio:.4g}); widen the bounds")
    value = brentq(mismatch, low, high, xtol=1e-5 * tolerance * high, maxiter=40)
    known = {e[0]: e[1:] for e in evaluations}
    f1, f2 = known[float(value)] if float(value) in known else actuation_frequencies(
        load_geometry(geometry, {**overrides, parameter: value}))
    return Sizing(nominal.name, parameter, float(value), f1, f2, float(ratio), float(min_first),
                  evaluations)


def _parameter_value(geometry: str, parameter: str, overrides: dict) -> float:
    """The SI value of ``parameter`` in the geometry's file (or ``overrides``)."""
    import tomllib
    from importlib import resources
    from pathlib import Path

    from ..units import quantity
    from .geometries import known_geometries

    if parameter in overrides:
        return quantity(overrides[parameter], "m", parameter)
    if str(geometry) in known_geometries():
        text = (resources.files("stickslip.fem") / "geometries" / f"{geometry}.toml").read_text()
    else:
        text = Path(geometry).read_text()
    parameters = tomllib.loads(text).get("parameters", {})
    if parameter not in parameters:
        raise ConfigError(f"{geometry}: has no parameter {parameter!r} to size")
    return quantity(parameters[parameter], "m", parameter)


@dataclass(frozen=True)
class RefinementStudy:
    """f1, f2 per mesh refinement (:func:`refinement_study`)."""

    refinements: tuple[int, ...]
    nodes: tuple[int, ...]
    first: tuple[float, ...]
    second: tuple[float, ...]

    def relative_changes(self) -> list[tuple[float, float]]:
        """|Δf|/f of f1 and f2 from each refinement to the next."""
        return [(abs(b1 - a1) / b1, abs(b2 - a2) / b2) for a1, b1, a2, b2 in
                zip(self.first[:-1], self.first[1:], self.second[:-1], self.second[1:])]

    def converged(self, tolerance: float = 0.01) -> bool:
        """Whether the last refinement changed f1 and f2 by less than ``tolerance``."""
        return bool(self.relative_changes()) and max(self.relative_changes()[-1]) < tolerance


def refinement_study(geometry: str = "us-spa", refinements=(1, 2, 3),
                     overrides: dict | None = None) -> RefinementStudy:
    """f1 and f2 of ``geometry`` at each mesh refinement (the convergence of Table 6.3's
    frequencies with the mesh; slow above refinement 2 on a small machine)."""
    rows = []
    for refinement in refinements:
        built = load_geometry(geometry, {**(overrides or {}), "refinement": int(refinement)})
        rows.append((int(refinement), len(built.deck.node_ids), *actuation_frequencies(built)))
    columns = list(zip(*rows))
    return RefinementStudy(*(tuple(c) for c in columns))
