"""Sliding distance seen by pin and pad, Archard wear, pressure on a pin worn flat.

On the SPA-tribometer the pin is glued to the oscillating mass and the pad to the moving mass
(§3.1.1.4). An operating cycle is a 2 mm back-and-forth motion of the moving mass: 1e6 cycles are
2 km of equivalent sliding (§3.3, notes 11-12); the thesis' "stroke of a cycle (+/-1 mm)"
(§4.1.2.2) is read as 1 mm forth and 1 mm back, the reading consistent with 2 mm per cycle.

Sliding distance model (§4.1.2.2, §4.3.1: "whereas the pin is always sliding, the sliding distance
seen by the pad depends on the stroke of a cycle"):

- the pin's contact area is always in contact, so the pin sees the whole relative sliding,
  s_pin = integral of |v_om - v_mm| dt;
- a point of the pad is under the contact (width w) only while the pin passes over it. The pin
  sweeps a track of length stroke + w over the pad; with the sliding spread uniformly along the
  track, a pad point sees s_pad = s_pin * w / (stroke + w), which tends to s_pin as the stroke
  vanishes and is far below it for a stroke much longer than the contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import ConfigError
from ..units import non_negative, positive

OPERATING_CYCLE_PATH = 2e-3  # m: a 2 mm back-and-forth of the moving mass (§3.3 note 11)


@dataclass(frozen=True)
class SlidingDistances:
    """Sliding seen by the pin and by a point of the pad, over a record or per operating cycle."""

    pin: float  # m, the whole relative sliding
    pad: float  # m, seen by one point of the pad track
    stroke: float  # m, travel of the pin over the pad (one way)
    track_length: float  # m, stroke + contact width


def _series(time, *displacements):
    time = np.asarray(time, dtype=float)
    arrays = [np.asarray(d, dtype=float) for d in displacements]
    if time.ndim != 1 or time.size < 2:
        raise ConfigError("time: expected a 1-D array of at least 2 samples")
    for name, array in zip(("oscillating_mass_displacement", "moving_mass_displacement"), arrays):
        if array.shape != time.shape:
            raise ConfigError(f"{name}: {array.shape} samples, time has {time.shape}")
        if not np.all(np.isfinite(array)):
            raise ConfigError(f"{name}: contains non-finite values")
    if not np.all(np.diff(time) > 0):
        raise ConfigError("time: must be strictly increasing")
    return arrays


def path_length(displacement) -> float:
    """Integral of |dx/dt| dt of a sampled displacement (exact for linear interpolation)."""
    return float(np.sum(np.abs(np.diff(np.asarray(displacement, dtype=float)))))


def pad_sliding_distance(pin_sliding: float, contact_width: float, stroke: float) -> float:
    """Sliding seen by a point of the pad: s_pin * w / (stroke + w) (module docstring)."""
    non_negative(pin_sliding, "pin_sliding")
    positive(contact_width, "contact_width")
    non_negative(stroke, "stroke")
    return pin_sliding * contact_width / (stroke + contact_width)


def sliding_distances(
    time, oscillating_mass_displacement, moving_mass_displacement, contact_width: float
) -> SlidingDistances:
    """Sliding seen by the pin and the pad over a displacement record.

    The stroke is the peak-to-peak relative displacement of the record.
    """
    om, mm = _series(time, oscillating_mass_displacement, moving_mass_displacement)
    relative = om - mm
    pin = path_length(relative)
    return _distances(pin, contact_width, float(np.ptp(relative)))


def _distances(pin: float, contact_width: float, stroke: float) -> SlidingDistances:
    """The pin's sliding, and the pad's for a track of the stroke plus the contact width."""
    return SlidingDistances(pin=pin, pad=pad_sliding_distance(pin, contact_width, stroke),
                            stroke=stroke, track_length=stroke + contact_width)


def sliding_per_operating_cycle(
    time,
    oscillating_mass_displacement,
    moving_mass_displacement,
    contact_width: float,
    cycle_path: float = OPERATING_CYCLE_PATH,
) -> SlidingDistances:
    """Sliding per operating cycle, scaled from a one-way run of any length (a few drive periods).

    The record's relative sliding per metre of net moving-mass advance is multiplied by the
    cycle's path (2 mm); the way back is taken as symmetric. Ideal stick-slip slides exactly the
    advance (the relative displacement only grows during slip), so s_pin = 2 mm per cycle; slip
    in both directions within a step (an inertial slip at the start of the slow ramp) adds to it.
    The pad's track is the cycle's stroke (cycle_path / 2) plus the contact width.
    """
    positive(cycle_path, "cycle_path")
    record = sliding_distances(
        time, oscillating_mass_displacement, moving_mass_displacement, contact_width
    )
    moving = np.asarray(moving_mass_displacement, dtype=float)
    advance = abs(moving[-1] - moving[0])
    if advance == 0:
        raise ConfigError("moving_mass_displacement: the moving mass does not advance")
    return _distances(record.pin / advance * cycle_path, contact_width, cycle_path / 2.0)


def archard_wear_volume(
    normal_force,
    sliding_distance,
    specific_wear_rate: float | None = None,
    *,
    wear_coefficient: float | None = None,
    hardness: float | None = None,
):
    """Archard's wear volume V = k F s [m^3], k = K / H.

    Give either the specific wear rate k [m^3/(N m)] (e.g. from
    :func:`stickslip.contact.materials.wear_rate`) or the dimensionless coefficient K with the
    hardness H [Pa] of the worn body. Arrays of force and distance broadcast.
    """
    if specific_wear_rate is None:
        if wear_coefficient is None or hardness is None:
            raise ConfigError(
                "wear: give specific_wear_rate, or wear_coefficient together with hardness"
            )
        specific_wear_rate = non_negative(wear_coefficient, "wear_coefficient") / positive(
            hardness, "hardness"
        )
    elif wear_coefficient is not None or hardness is not None:
        raise ConfigError("wear: give specific_wear_rate or wear_coefficient/hardness, not both")
    non_negative(specific_wear_rate, "specific_wear_rate")
    force = np.asarray(normal_force, dtype=float)
    distance = np.asarray(sliding_distance, dtype=float)
    if np.any(force < 0) or np.any(distance < 0):
        raise ConfigError("wear: normal_force and sliding_distance must be >= 0")
    with np.errstate(over="ignore"):
        volume = specific_wear_rate * force * distance
    if not np.all(np.isfinite(volume)):
        raise ConfigError("wear: k·F·s overflows; check the units of the wear rate, force and "
                          "sliding distance")
    return float(volume) if volume.ndim == 0 else volume


def circular_segment_area(radius: float, depth: float) -> float:
    """Area of a circle's segment of height h: R^2 acos((R - h)/R) - (R - h) sqrt(2Rh - h^2).

    Evaluated as R^2/2 (theta - sin theta) with theta = 4 asin(sqrt(h / 2R)), the same area
    without the cancellation of the two terms for the shallow flats of early wear.
    """
    positive(radius, "radius")
    if not 0.0 <= depth <= radius:
        raise ConfigError(f"depth: must be within [0, radius], got {depth:g}")
    angle = 4.0 * math.asin(math.sqrt(depth / (2.0 * radius)))
    return radius**2 / 2.0 * (angle - math.sin(angle))


def flat_width(radius: float, depth: float) -> float:
    """Chord of the flat worn to depth h on a cylinder: 2 sqrt(2Rh - h^2)."""
    circular_segment_area(radius, depth)  # validates the depth
    return 2.0 * math.sqrt(2.0 * radius * depth - depth**2)


def worn_depth(volume: float, radius: float, length: float) -> float:
    """Depth h of the flat worn on a cylinder (radius R, length L) for a wear volume V.

    Solves V = L * segment_area(R, h) for h <= R (a flat at most down to the axis).
    """
    non_negative(volume, "volume")
    positive(length, "length")
    area = volume / length
    if area > circular_segment_area(radius, radius):
        raise ConfigError(f"volume: {volume:g} m^3 wears the cylinder past its axis")
    if area == 0:
        return 0.0
    return brentq(lambda h: circular_segment_area(radius, h) - area, 0.0, radius, xtol=1e-15)


@dataclass(frozen=True)
class WornPin:
    """A cylinder pin worn flat: geometry and mean contact pressure against wear volume."""

    wear_volume: np.ndarray  # m^3
    depth: np.ndarray  # m, height of the worn segment
    flat_width: np.ndarray  # m
    contact_width: np.ndarray  # m, max(flat width, Hertz width)
    mean_pressure: np.ndarray  # Pa, F / (contact_width L)


def worn_pin_pressure(
    wear_volume, radius: float, length: float, normal_force: float, hertz_width: float
) -> WornPin:
    """Mean pressure on a cylinder pin as it wears flat.

    The load rides on the flat (width w from the Archard volume, circular segment geometry) once
    the flat is wider than the elastic Hertz contact; before that the Hertz width carries it, so
    the pressure starts at the Hertz mean pressure F/(2bL) and falls as F/(wL).
    """
    positive(normal_force, "normal_force")
    positive(hertz_width, "hertz_width")
    volumes = np.atleast_1d(np.asarray(wear_volume, dtype=float))
    depths = np.array([worn_depth(v, radius, length) for v in volumes])
    widths = np.array([flat_width(radius, h) for h in depths])
    contact = np.maximum(widths, hertz_width)
    return WornPin(
        wear_volume=volumes,
        depth=depths,
        flat_width=widths,
        contact_width=contact,
        mean_pressure=normal_force / (contact * length),
    )
